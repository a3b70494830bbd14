"""Augmented Random Search (sb3-contrib's ``ARS``): +/- pairs on common scenarios, candidates
side by side, env steps counted once.

ARS (Mania et al. 2018) ranks 2 ``n_delta`` perturbed copies of a policy (here linear in the
normalised observation) by their undiscounted episode returns, and steps along the return
differences of each +/- pair. It needs no discount, so the ~9,000-step episodes of the stiff
tasks are ranked by the task's own return, which rises along the damper's hold-back, where PPO's
discounted objective does not (docs/results.md, "The start under discounting").

Three changes to sb3-contrib's class, all in :meth:`ARS.evaluate_candidates`, and two options:

* **Common random numbers.** sb3-contrib runs each candidate on whatever scenarios its vector
  env resets to next, so the two members of a pair see different scenarios, and their return
  difference carries the spread between scenarios besides the effect of the perturbation. Here
  episode e of both members of pair j of update u starts from the same scenario, seed
  :func:`pair_seeds` ``(seed, u, j)[e]``: a 64-bit state of ``SeedSequence(seed,
  spawn_key=(PAIR_STREAM, u, j))``, a stream disjoint from the training env's own children
  ``(k,)`` and from the plain held-out seeds (2,000,000 + i).
* **Candidates side by side.** sb3-contrib runs one candidate at a time through SB3's
  ``evaluate_policy`` (one ``predict`` per step on ``n_envs`` rows). Here the ``n_envs`` sub-envs
  run the update's (candidate, episode) jobs in batches of ``n_envs``, each candidate's rows
  through one forward pass a step (``python benchmarks/bench_ars.py``: the env steps per second
  against sb3-contrib's loop, in the same run).
* **Env steps counted once.** ``evaluate_policy`` calls its callback once per sub-env and vector
  step, and sb3-contrib adds ``n_envs`` at each call: ``num_timesteps`` grew by ``n_envs ** 2`` per
  vector step. Here it grows by ``n_envs`` per vector step and the callbacks' ``on_step`` runs
  once, as under SB3's other algorithms, so ``n_timesteps``, ``eval_freq`` and ``save_freq`` count
  env steps. A sub-env whose episode has ended idles until its batch ends; its steps count.
* **A horizon curriculum** (``horizon_start``, ``horizon_doubling``; off by default): each
  candidate is scored on the first K steps of its episodes only, K = ``horizon_start`` x 2^(env
  steps / ``horizon_doubling``), until K passes the episode's length. An update on the first 250
  steps of a stiff task costs 1/36 of one on whole episodes, so the start, where every
  candidate slackens, gets that many more updates. The truncated return is honest about the
  offset it leaves: under v2's length shaping its sum telescopes to the length potential at step
  K (minus that at the start), so a candidate is charged the final-length penalty it would pay
  if the episode ended at K. Training side only: the EvalCallback and the held-out reports run
  whole episodes.
* **The observation statistics** (``obs_stats``): ``online`` (sb3-contrib's: VecNormalize
  updated at every step the candidates take), ``frozen`` (fitted on ``warmup_episodes``
  episodes of the start policy, each to the current horizon, then fixed) or ``preserved``
  (refitted after each update on the steps it scored, the policy's first linear layer
  re-expressed so that its actions do not change, :meth:`ARS._refit_stats`). Under the horizon
  curriculum the scored states move from the episodes' starts to whole episodes, and ``online``
  statistics moved what the weights meant with them (:meth:`ARS.warm_up`). Under ``frozen``
  and ``preserved`` a field that has not varied yet keeps raw units
  (:meth:`ARS._normalizer_stats`): the zero policy leaves ``offset`` and ``prev_action``
  exactly constant.
* **A late stage in a subspace** (``subspace``: ``from``, ``fields``, ``delta_std``,
  ``learning_rate``, optionally ``step``; off by default): from env step ``from`` on, each
  perturbation moves only the first layer's weights on the observation fields ``fields``, in
  raw units: action j moves by sum_k d_jk x_k, x_k the raw field (the bias takes the shift,
  W_jk += d_jk s_k, b_j += d_jk mu_k), so a move vanishes where the fields are 0. On the v2
  tasks the schedule phase (field 18) is 0 at the start and 1 at the end: a move along it
  leaves alone the stiff start, which sits on a ridge that perturbations of every weight at
  once must keep below ~1e-3, and moves the final lengths by metres per unit
  (docs/results.md, "ARS: a late stage along the schedule phase"). The stage has its own
  ``delta_std``, ``learning_rate`` and ``step`` (``rms`` or ``adam``,
  :meth:`ARS._subspace_update`).
* **Weights tied across the tethers** (``tied_groups``; off by default): a list of groups of
  observation fields, one field per action (tether j's own strain, length, offset, ...). Every
  perturbation then moves all actions alike: action j by the same multiple of its own tether's
  field of each group, of each field in no group (phase, spin, tau, ...) and of the bias. The
  search runs in 9 + 12 + 1 = 22 dimensions on the v2 tasks instead of 120, and a policy cannot
  treat one tether unlike the others (on RetrieveStiff-v2 the untied stage stalled on tether
  3's length alone). The tie holds in raw units (:meth:`ARS.tied_basis`), so the preserved
  statistics' refits keep it. A tied linear policy fitted to the damper scores what the untied
  fit does (docs/results.md, "ARS with the tethers' weights tied").
* **An MLP that starts at the sine law** (``zero_last_layer``, with ``zero_policy: false``):
  sb3-contrib's ``zero_policy`` zeroes every weight, which suits the linear policy; an MLP
  whose hidden layers are zero responds to a perturbation only at second order. With
  ``zero_last_layer`` the hidden layers keep torch's seeded initialisation (random features of
  the normalised observation) and the output layer starts at zero, so the first action is the
  sine law's, as the linear policy's.
"""

from __future__ import annotations

import copy

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib import ARS as _ContribARS
from stable_baselines3.common.running_mean_std import RunningMeanStd

from .ars_directions import (
    TETHERS,
    check_subspace,
    check_tied_groups,
    stage_basis,
    tether_groups,
    tied_basis,
)

# the first spawn-key entry of the pair scenarios' seed sequences (the training env uses (k,))
PAIR_STREAM = 1 << 20
WARMUP_STREAM = PAIR_STREAM + 1  # the warm-up episodes' (ARS.warm_up)
# the observation statistics (VecNormalize) during training: updated at every step (sb3-contrib's
# way), frozen after the warm-up, or refitted after each update on the scored steps with the
# policy re-expressed in them (ARS._refit_stats)
ONLINE, FROZEN, PRESERVED = "online", "frozen", "preserved"
OBS_STATS = (ONLINE, FROZEN, PRESERVED)


def _no_moments(shape) -> RunningMeanStd:
    """Moments of no observation yet: SB3's RunningMeanStd starts from a prior (count 1e-4,
    mean 0, var 1), which gives a field that never moved a variance of ~1e-4 / count instead of
    0 (6e-8 after 1,600 steps: above VecNormalize's epsilon, see ARS._normalizer_stats)."""
    return RunningMeanStd(epsilon=0.0, shape=shape)


ADAM_BETAS, ADAM_EPS = (0.9, 0.999), 1e-8


def pair_seeds(seed: int, update: int, pair: int, n_envs: int) -> list[int]:
    """Scenario seeds of the sub-envs for pair ``pair`` of update ``update`` (both members)."""
    sequence = np.random.SeedSequence(int(seed), spawn_key=(PAIR_STREAM, int(update), int(pair)))
    return [int(s) for s in sequence.generate_state(n_envs, np.uint64)]


class ARS(_ContribARS):
    """sb3-contrib's ARS, its +/- pairs evaluated on common scenarios and its env steps counted
    once (module docstring). Same constructor, same archive; ``seed`` is required, as the pair
    scenarios are drawn from it."""

    def __init__(
        self,
        *args,
        horizon_start: int | None = None,
        horizon_doubling: int | None = None,
        warmup_episodes: int = 0,
        obs_stats: str | None = None,
        zero_last_layer: bool = False,
        subspace: dict | None = None,
        tied_groups: list | None = None,
        **kwargs,
    ) -> None:
        if horizon_start is not None:
            if isinstance(horizon_start, bool) or not isinstance(horizon_start, int | np.integer):
                raise ValueError(
                    f"horizon_start must be a whole number of steps, got {horizon_start!r}"
                )
            if horizon_start < 1:
                raise ValueError(f"horizon_start must be >= 1 control step, got {horizon_start}")
            if not (isinstance(horizon_doubling, int | np.integer) and horizon_doubling >= 1):
                raise ValueError(
                    "horizon_doubling (env steps per doubling of the horizon) must be a whole "
                    f"number >= 1 with horizon_start, got {horizon_doubling!r}"
                )
        elif horizon_doubling is not None:
            raise ValueError("horizon_doubling needs horizon_start")
        self.horizon_start = horizon_start
        self.horizon_doubling = horizon_doubling
        if isinstance(warmup_episodes, bool) or not isinstance(warmup_episodes, int | np.integer):
            raise ValueError(f"warmup_episodes must be a whole number, got {warmup_episodes!r}")
        if warmup_episodes < 0:
            raise ValueError(f"warmup_episodes must be >= 0, got {warmup_episodes}")
        self.warmup_episodes = int(warmup_episodes)
        if obs_stats is None:
            obs_stats = FROZEN if warmup_episodes else ONLINE
        if obs_stats not in OBS_STATS:
            raise ValueError(f"obs_stats must be one of {list(OBS_STATS)}, got {obs_stats!r}")
        self.obs_stats = obs_stats
        if not isinstance(zero_last_layer, bool):
            raise ValueError(f"zero_last_layer must be true or false, got {zero_last_layer!r}")
        if zero_last_layer and kwargs.get("zero_policy", True):
            raise ValueError(
                "zero_last_layer needs zero_policy: false (zero_policy zeroes every layer, and an "
                "MLP whose hidden layers are zero moves only at second order in the perturbation)"
            )
        self.zero_last_layer = zero_last_layer
        self.subspace = check_subspace(subspace)
        self.tied_groups = check_tied_groups(tied_groups)
        self._scored: RunningMeanStd | None = None  # this update's scored raw observations
        # frozen / preserved: the moments of every scored raw observation so far (the warm-up's,
        # then each update's); VecNormalize applies them through _normalizer_stats
        self._moments: RunningMeanStd | None = None
        super().__init__(*args, **kwargs)

    def _setup_learn(self, *args, **kwargs):
        """SB3's set-up of ``learn`` (which may reset ``num_timesteps``), then :meth:`warm_up`
        on a fresh model (its steps count in the budget) and the statistics frozen."""
        out = super()._setup_learn(*args, **kwargs)
        if self.warmup_episodes and self._n_updates == 0 and self.num_timesteps == 0:
            self.warm_up()
        norm = self.get_vec_normalize_env()
        if norm is not None and self.obs_stats != ONLINE:
            norm.training = False  # frozen, or refitted by _refit_stats (a resume loads it on)
        return out

    def _do_one_update(self, callback, async_eval) -> None:
        if self.subspace_active():
            self._subspace_update(callback, async_eval)
        elif self.tied():
            self._tied_update(callback, async_eval)
        else:
            super()._do_one_update(callback, async_eval)
        if self.obs_stats == PRESERVED and self._scored is not None:
            self._refit_stats(self._scored)
        self._scored = None

    def subspace_active(self) -> bool:
        """Whether this update searches the ``subspace`` stage (from its ``from`` env step on)."""
        stage = getattr(self, "subspace", None)  # None in archives from before the option
        return stage is not None and self.num_timesteps >= stage["from"]

    def tied(self) -> bool:
        """Whether the search ties the actions' weights (``tied_groups``)."""
        return getattr(self, "tied_groups", None) is not None  # None in older archives

    def _statistics(self) -> tuple[np.ndarray, np.ndarray]:
        """The mean and std VecNormalize applies now (0 and 1 without VecNormalize)."""
        norm = self.get_vec_normalize_env()
        n_obs = self._first_layer().in_features
        if norm is None:
            return np.zeros(n_obs), np.ones(n_obs)
        return norm.obs_rms.mean, np.sqrt(norm.obs_rms.var + norm.epsilon)

    def subspace_basis(self) -> th.Tensor:
        """The stage's directions in the parameter vector (:func:`agents.ars_directions.stage_basis`
        under the statistics VecNormalize applies now), one column each."""
        return stage_basis(
            self.policy,
            self._first_layer(),
            *self._statistics(),
            self.subspace["fields"],
            self.tied_groups if self.tied() else None,
        ).to(self.weights.dtype)

    def tied_basis(self) -> th.Tensor:
        """The tied search's directions in the parameter vector
        (:func:`agents.ars_directions.tied_basis`), one column each."""
        return tied_basis(
            self.policy, self._first_layer(), *self._statistics(), self.tied_groups
        ).to(self.weights.dtype)

    def _pairs_in(self, basis: th.Tensor, delta_std: float, callback, async_eval):
        """Run ``n_delta`` +/- pairs of perturbations drawn in the span of ``basis``'s columns
        (unit N(0, 1) coordinates, times ``delta_std``); returns the top ``n_top`` pairs' unit
        coordinates, parameter directions and + and - returns (ARS's V1-t selection: the pairs
        ranked by their better member)."""
        unit = th.normal(0.0, 1.0, size=(self.n_delta, basis.shape[1]), device=self.device)
        deltas = unit @ basis.T  # (n_delta, n_params)
        step = delta_std * deltas
        candidates = th.cat([self.weights + step, self.weights - step])
        with th.no_grad():
            returns = self.evaluate_candidates(candidates, callback, async_eval)
        plus, minus = returns[: self.n_delta], returns[self.n_delta :]
        top = th.argsort(th.maximum(plus, minus), descending=True)[: self.n_top]
        return unit[top], deltas[top], plus[top], minus[top]

    def _tied_update(self, callback, async_eval) -> None:
        """ARS's own update (sb3-contrib's: ``delta_std``, ``learning_rate`` and the step scaled
        by the std of the top pairs' returns) with the perturbations drawn in the tied search's
        span (:meth:`tied_basis`) instead of over every parameter."""
        delta_std = self.delta_std_schedule(self._current_progress_remaining)
        rate = self.lr_schedule(self._current_progress_remaining)
        _, deltas, plus, minus = self._pairs_in(self.tied_basis(), delta_std, callback, async_eval)
        return_std = th.cat([plus, minus]).std()
        step_size = rate / (self.n_top * return_std + 1e-6)
        self.weights = self.weights + step_size * ((plus - minus) @ deltas)
        self.policy.load_from_vector(self.weights.cpu())
        self.logger.record("train/iterations", self._n_updates, exclude="tensorboard")
        self.logger.record("train/delta_std", delta_std)
        self.logger.record("train/learning_rate", rate)
        self.logger.record("train/step_size", step_size.item())
        self.logger.record("rollout/return_std", return_std.item())
        self._n_updates += 1

    def _subspace_update(self, callback, async_eval) -> None:
        """ARS's update (Mania et al. 2018, V1-t: the top ``n_top`` pairs by their better
        member) with the perturbations drawn in the stage's subspace (:meth:`subspace_basis`) at
        its own ``delta_std`` and ``learning_rate``. The step (``step``):

        * ``rms`` (the default): scaled by the RMS of the top pairs' return differences instead
          of their returns' std, so it moves the weights by about ``learning_rate`` along the
          estimated gradient's direction. Under common scenarios the returns spread with the
          scenarios (std ~10 on RetrieveStiff-v2, most of it shared by both members of a pair)
          while a move of 0.05 along the phase changes a return by ~0.3: ARS's scale made the
          step ~30x smaller than the learning rate.
        * ``adam``: Adam (Kingma and Ba 2015; betas 0.9, 0.999) on the estimated gradient
          g_c = sum_i (R+_i - R-_i) u_ic / n_top in the stage's coordinates c (one per action and
          field, the raw-unit weights, whose meaning the statistics' refits do not change). The
          final-length terms are |error| per tether, steep within the tolerance and flat
          outside: a tether at its target flips the sign of its gradient at every step, and
          the direction-normalised step then spends itself across that kink instead of along
          the tether still off target; Adam's momentum and per-coordinate scale keep moving the
          coordinates whose gradient keeps its sign. (On RetrieveStiff-v2's seed 11 neither step
          reached the third tether: its way runs along a valley that no coordinate follows;
          docs/results.md.)"""
        basis = self.subspace_basis()
        unit, deltas, plus, minus = self._pairs_in(
            basis, self.subspace["delta_std"], callback, async_eval
        )
        difference = plus - minus
        scale = th.sqrt(th.mean(difference**2))
        rate = self.subspace["learning_rate"]
        if self.subspace.get("step", "rms") == "adam":
            gradient = (difference.double() @ unit.double()).numpy() / self.n_top
            move = self._adam_move(gradient, rate)
            self.weights = self.weights + basis @ th.as_tensor(move, dtype=basis.dtype)
            self.logger.record("train/step_size", float(np.linalg.norm(move)))
        else:
            step_size = rate / (self.n_top * scale + 1e-6)
            self.weights = self.weights + step_size * (difference @ deltas)
            self.logger.record("train/step_size", step_size.item())
        self.policy.load_from_vector(self.weights.cpu())
        self.logger.record("train/iterations", self._n_updates, exclude="tensorboard")
        self.logger.record("train/subspace", 1)
        self.logger.record("train/delta_std", self.subspace["delta_std"])
        self.logger.record("train/learning_rate", rate)
        self.logger.record("rollout/return_std", th.cat([plus, minus]).std().item())
        self.logger.record("rollout/difference_rms", scale.item())
        self._n_updates += 1

    def _adam_move(self, gradient: np.ndarray, rate: float) -> np.ndarray:
        """Adam's ascent step for ``gradient`` in the stage's coordinates; its moments
        (``_adam``: first, second, count) go through saves and resumes."""
        state = getattr(self, "_adam", None)
        if state is None or state[0].shape != gradient.shape:
            state = (np.zeros_like(gradient), np.zeros_like(gradient), 0)
        first, second, count = state
        (beta1, beta2), count = ADAM_BETAS, count + 1
        first = beta1 * first + (1 - beta1) * gradient
        second = beta2 * second + (1 - beta2) * gradient**2
        self._adam = (first, second, count)
        unbiased = first / (1 - beta1**count), second / (1 - beta2**count)
        return rate * unbiased[0] / (np.sqrt(unbiased[1]) + ADAM_EPS)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_scored"]

    def _normalizer_stats(self, moments: RunningMeanStd) -> RunningMeanStd:
        """The statistics VecNormalize applies (``frozen``, ``preserved``): the scored moments,
        but a field whose variance is below VecNormalize's epsilon, which has not varied yet,
        kept in raw units (var 1, VecNormalize's own start). Under the zero policy the v2
        observation's ``offset`` and ``prev_action`` (fields 15-17, 30-32) are exactly 0; with
        their variance 0, z = (x - mu) / 1e-4 turned the first perturbations' moves of ~1e-3
        into z of order 10 (VecNormalize's clip), and no frozen or preserved pilot learnt
        anything (docs/results.md, "ARS: why the frozen and preserved statistics learnt
        nothing")."""
        norm = self.get_vec_normalize_env()
        stats = RunningMeanStd(shape=moments.mean.shape)
        stats.mean = moments.mean.copy()
        stats.var = np.where(moments.var < norm.epsilon, 1.0, moments.var)
        stats.count = moments.count
        return stats

    def _refit_stats(self, scored: RunningMeanStd) -> None:
        """Update the observation statistics with this update's scored raw observations and
        re-express the policy's first linear layer in them, so that its actions do not change:
        with z = (x - mu) / s, W z + b = W' z' + b' for W' = W diag(s' / s), b' = b + W (mu' -
        mu) / s (exact but for VecNormalize's clip of |z| at clip_obs)."""
        norm = self.get_vec_normalize_env()
        if self._moments is None:  # no warm-up: nothing scored before this update
            self._moments = _no_moments(scored.mean.shape)
        old_mean, old_std = norm.obs_rms.mean.copy(), np.sqrt(norm.obs_rms.var + norm.epsilon)
        self._moments.combine(scored)
        norm.obs_rms = self._normalizer_stats(self._moments)
        new_mean, new_std = norm.obs_rms.mean, np.sqrt(norm.obs_rms.var + norm.epsilon)
        self.logger.record("train/raw_unit_fields", int(np.sum(self._moments.var < norm.epsilon)))
        layer = self._first_layer()
        with th.no_grad():
            weight = layer.weight.double()
            shift = th.as_tensor((new_mean - old_mean) / old_std)
            layer.bias += (weight @ shift).float()
            layer.weight.copy_((weight * th.as_tensor(new_std / old_std)).float())
        self.weights = th.nn.utils.parameters_to_vector(self.policy.parameters()).detach()

    def warm_up(self) -> None:
        """Run the policy (at its start: zero, the sine law) for ``warmup_episodes`` episodes
        on the training env (each to the current horizon, or whole without a horizon
        curriculum) and set its observation statistics (``VecNormalize``) to those of the steps
        they scored; ``learn`` then freezes them (``obs_stats: frozen``) or refits them after
        each update (``preserved``: without a warm-up its first update acts on the raw
        observation, whose fields spread over tens, std up to ~70 on DeployStiff-v2). With a
        horizon curriculum and ``online`` statistics the candidates' states are first the
        episodes' starts only, and the statistics move as the horizon doubles, and with them
        what the policy does at the start: on DeployStiff-v2 a policy whose first action was the
        damper's (-0.82 to -0.86) paid out at half that (-0.41 to -0.48) under the statistics of
        11.5M env steps later, and every episode slackened early (docs/results.md, "ARS on the
        stiff tasks"). The steps count."""
        norm = self.get_vec_normalize_env()
        scored = _no_moments(self.observation_space.shape) if norm is not None else None
        n_envs = self.env.num_envs

        def act(obs):
            with th.no_grad():
                return self.policy(th.as_tensor(obs, dtype=th.float32)).numpy()

        for first in range(0, self.warmup_episodes, n_envs):
            sequence = np.random.SeedSequence(self.seed, spawn_key=(WARMUP_STREAM, first))
            seeds = [int(x) for x in sequence.generate_state(n_envs, np.uint64)]
            self._run_batch(seeds, act, min(n_envs, self.warmup_episodes - first), scored)
        if norm is not None:  # the statistics of the steps the warm-up scored
            self._moments = scored
            norm.obs_rms = self._normalizer_stats(scored)

    def _run_batch(self, seeds, act, rows: int, scored=None, callback=None):
        """Reset the training env's sub-envs to ``seeds`` and step them with ``act`` (obs ->
        network output) until each of the first ``rows`` has ended its episode or reached the
        horizon; the others idle along. Each vector step counts ``n_envs`` env steps and calls
        ``callback.on_step`` once; ``scored`` (a RunningMeanStd) takes the raw observations the
        scored rows act on. Returns each sub-env's scored return and length."""
        env, n_envs, horizon = self.env, self.env.num_envs, self.horizon()
        norm = self.get_vec_normalize_env()
        env.seed(list(seeds))
        obs = env.reset()
        total = np.zeros(n_envs)
        length = np.zeros(n_envs, dtype=np.int64)
        running = np.arange(n_envs) < rows
        while running.any():
            out = act(obs)
            if scored is not None:
                scored.update(norm.get_original_obs()[running])
            obs, rewards, dones, _ = env.step(self._to_action(out))
            total += np.where(running, rewards, 0.0)
            length += running
            running &= ~dones
            if horizon is not None:
                running &= length < horizon
            self.num_timesteps += n_envs
            if callback is not None:
                callback.on_step()
        return total, length

    def horizon(self) -> int | None:
        """The steps each candidate episode is scored on now: ``horizon_start`` x 2^(env steps /
        ``horizon_doubling``), or None (whole episodes) without a horizon curriculum."""
        if self.horizon_start is None:
            return None
        return int(self.horizon_start * 2.0 ** min(self.num_timesteps / self.horizon_doubling, 60))

    def _setup_model(self) -> None:
        if self.seed is None:
            raise ValueError("ARS needs an integer seed (the pair scenarios are drawn from it)")
        n_envs = self.env.num_envs if self.env is not None else 1
        per_update = 2 * self.n_delta * self.n_eval_episodes
        if self.n_eval_episodes < 1 or per_update % n_envs:
            raise ValueError(
                f"2 n_delta x n_eval_episodes (the episodes of one update, {per_update}) must be a "
                f"positive multiple of the {n_envs} sub-envs, which run them in batches; got "
                f"n_delta={self.n_delta}, n_eval_episodes={self.n_eval_episodes}"
            )
        if self.obs_stats == FROZEN and not self.warmup_episodes:
            raise ValueError(
                "obs_stats 'frozen' needs warmup_episodes >= 1 (the episodes the frozen "
                "statistics are fitted on), got warmup_episodes=0"
            )
        super()._setup_model()
        if self.zero_last_layer:  # the hidden layers keep torch's (seeded) init: random features
            last = self._linear_layers()[-1]
            with th.no_grad():
                last.weight.zero_()
                if last.bias is not None:
                    last.bias.zero_()
            self.weights = th.nn.utils.parameters_to_vector(self.policy.parameters()).detach()
        if self.subspace is not None and (
            len(self._linear_layers()) != 1 or self._first_layer().bias is None
        ):
            raise ValueError(
                "subspace needs a linear policy with a bias (policy: LinearPolicy, "
                "policy_kwargs: {with_bias: true}): its moves act through the one layer"
            )
        if self.tied_groups == TETHERS:
            self.tied_groups = tether_groups(self._task())
        if self.tied():
            layer = self._first_layer() if len(self._linear_layers()) == 1 else None
            if layer is None or layer.bias is None:
                raise ValueError(
                    "tied_groups needs a linear policy with a bias (policy: LinearPolicy, "
                    "policy_kwargs: {with_bias: true}): its ties act through the one layer"
                )
            for group in self.tied_groups:
                if len(group) != layer.out_features or max(group) >= layer.in_features:
                    raise ValueError(
                        f"tied_groups: group {group} must list one observation field (0-"
                        f"{layer.in_features - 1}) per action, {layer.out_features} in all"
                    )
            if self.subspace is not None:
                grouped = {k for group in self.tied_groups for k in group}
                if grouped & set(self.subspace["fields"]):
                    raise ValueError(
                        f"subspace fields {self.subspace['fields']} under tied_groups must be "
                        "fields in no group (a tied stage moves every action by the same field)"
                    )
        if self.obs_stats == PRESERVED and self._first_layer().bias is None:
            raise ValueError(
                "obs_stats 'preserved' needs a first layer with a bias (policy_kwargs: "
                "{with_bias: true}): re-expressing the policy in new statistics shifts it"
            )

    def _task(self):
        """The task of the training env (under its VecNormalize and other vec wrappers)."""
        env = self.env
        while not hasattr(env, "task") and hasattr(env, "venv"):
            env = env.venv
        if not hasattr(env, "task"):
            raise ValueError(
                f"tied_groups {TETHERS!r} needs a tether_env training env, got {type(env).__name__}"
            )
        return env.task

    def _linear_layers(self) -> list[th.nn.Linear]:
        return [m for m in self.policy.action_net if isinstance(m, th.nn.Linear)]

    def _first_layer(self) -> th.nn.Linear:
        return self._linear_layers()[0]

    def _to_action(self, out: np.ndarray) -> np.ndarray:
        """The network's output as an action: what ``BasePolicy.predict`` does with it (a
        squashed output rescaled to the action bounds, otherwise clipped to them), without its
        per-call overhead (the candidates of a batch run one forward pass each per step)."""
        space = self.action_space
        if isinstance(space, spaces.Box):
            if self.policy.squash_output:
                return self.policy.unscale_action(out)
            return np.clip(out, space.low, space.high)
        return out

    def evaluate_candidates(self, candidate_weights, callback, async_eval):
        """The undiscounted return of each candidate, summed over ``n_eval_episodes`` episodes.

        Candidates run side by side: the vector env's ``n_envs`` sub-envs each run one
        (candidate, episode) at a time, in batches of ``n_envs`` episodes, and pair j's two
        members run episode e from the same scenario (module docstring). A sub-env whose
        episode has ended idles (its steps still count) until its batch ends."""
        if async_eval is not None:
            raise ValueError(
                "async_eval is not supported: its workers reset to scenarios of their own, "
                "which breaks the pairing of the +/- candidates"
            )
        n_envs, episodes = self.env.num_envs, self.n_eval_episodes
        jobs = [(c, e) for c in range(self.pop_size) for e in range(episodes)]
        pair_scenarios = [
            pair_seeds(self.seed, self._n_updates, pair, episodes) for pair in range(self.n_delta)
        ]
        policies = []
        for weights in candidate_weights:
            policy = copy.deepcopy(self.policy)
            policy.load_from_vector(weights.cpu())
            policies.append(policy)
        returns = np.zeros(self.pop_size)
        norm = self.get_vec_normalize_env()
        collect = self.obs_stats == PRESERVED and norm is not None
        self._scored = _no_moments(self.observation_space.shape) if collect else None
        if self.horizon() is not None:
            self.logger.record("train/horizon", self.horizon())
        self.ep_info_buffer = []  # the logs show the mean over this update's candidates
        callback.on_rollout_start()
        for start in range(0, len(jobs), n_envs):
            batch = jobs[start : start + n_envs]
            candidate = np.array([c for c, _ in batch])
            groups = [
                (c, th.as_tensor(np.flatnonzero(candidate == c))) for c in np.unique(candidate)
            ]
            order = np.concatenate([rows.numpy() for _, rows in groups])

            def act(obs, groups=groups, order=order):
                obs_t = th.as_tensor(obs, dtype=th.float32)
                with th.no_grad():
                    out = th.cat([policies[c](obs_t[rows]) for c, rows in groups]).numpy()
                actions = np.empty_like(out)
                actions[order] = out
                return actions

            seeds = [pair_scenarios[c % self.n_delta][e] for c, e in batch]
            total, length = self._run_batch(seeds, act, n_envs, self._scored, callback)
            for row, (c, _) in enumerate(batch):
                returns[c] += total[row] + self.alive_bonus_offset * length[row]
            self._mimic_monitor_wrapper(total, length)
        callback.on_rollout_end()
        return th.as_tensor(returns, dtype=th.float32, device=self.device)
