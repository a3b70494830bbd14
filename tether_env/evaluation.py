"""The benchmark's evaluation protocol: held-out seeds, episodes, the per-policy summary and the
failure taxonomy.

Every table of the benchmark (``train.evaluate``, run reports, docs/results.md) scores a policy
the same way: episodes on the sub-envs of the registered env's native vector env, episode i reset
with seed ``HELD_OUT_SEED + i`` (training and EvalCallback seeds lie below that range, see
``train/running/seeds.py``), the deterministic action of any SB3-style predictor
(``predict(obs, deterministic=True)``) on batches of exactly ``EVAL_CHUNK`` observations, and
:func:`summarize` of the per-episode metrics, the failure taxonomy (:func:`failure_class`) and
the mean first actions among them. This module imports no deep-learning stack, so ``import
tether_env`` stays light.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from .envs.tasks.common import outside_tolerance
from .physics.state import to_orbital_frame

HELD_OUT_SEED = 2_000_000
TEST_SEED = 3_000_000  # unit tests of the shipped agents: seeds TEST_SEED + i
# The policy acts on batches of exactly EVAL_CHUNK observations (see run_episodes)
EVAL_CHUNK = 50
# The failure taxonomy: slack first seen before this control step is "early" (the start-up
# transient of the sine law's initial reel-rate jump); the mean action is kept for the first
# FIRST_ACTION_STEPS steps
EARLY_SLACK_STEPS = 20
FIRST_ACTION_STEPS = 3
FAILURE_CLASSES = ("slack_early", "slack_late", "termination", "length")
FAILURE_LABELS = {
    "slack_early": f"slack in the first {EARLY_SLACK_STEPS} steps",
    "slack_late": "slack later",
    "termination": "collapse / out of plane / other end",
    "length": "final length out of tolerance",
}

EPISODE_KEYS = (
    "is_success",
    "slack_fraction",
    "ripple",
    "max_strain",
    "min_strain",
    "final_length_error_m",
    "termination_reason",
    "episode_steps",
)


@dataclass
class Trace:
    """One episode of one policy, row 0 of the batch: theta [rad], lengths [m], strain,
    orbital-frame positions (steps, 3 satellites, x0 y0 z0) [m]."""

    theta: list = field(default_factory=list)
    lengths: list = field(default_factory=list)
    strain: list = field(default_factory=list)
    position: list = field(default_factory=list)

    def record(self, env) -> None:
        """Append sub-env 0 of ``env`` (a ``TetherFormationVectorEnv``)."""
        try:
            params, state = env.formation_state(0)
        except ValueError:  # the state went non-finite: the trace ends at the last finite one
            return
        self.theta.append(state.anomaly_rad)
        self.lengths.append(state.unstretched_lengths_m.copy())
        self.strain.append(state.strain())
        pos, _ = to_orbital_frame(
            state.position_m[None],
            state.velocity[None],
            np.array([state.anomaly_rad]),
            params.eccentricity,
        )
        self.position.append(pos[0])

    def arrays(self) -> dict:
        return {k: np.asarray(getattr(self, k)) for k in ("theta", "lengths", "strain", "position")}


class EpisodeTally:
    """The running return, step count and first slack step of each row's episode in progress:
    the one bookkeeping of :func:`run_episodes` and of the training EvalCallback
    (``train.running.callbacks.RunEvaluator``). ``rows`` below is an index, an index array or a
    mask. With ``gamma`` set, also the discounted return from the episode's start,
    ``sum_k gamma^k r_k`` (``discounted``): the objective a learner with that discount ranks the
    start by."""

    def __init__(self, n: int, gamma: float | None = None) -> None:
        if gamma is not None and not 0.0 < float(gamma) <= 1.0:
            raise ValueError(f"gamma must lie in (0, 1], got {gamma!r}")
        self.gamma = None if gamma is None else float(gamma)
        self.returns = np.zeros(n)
        self.discounted = np.zeros(n)
        self.steps = np.zeros(n, dtype=np.int64)
        self.first_slack = np.full(n, -1, dtype=np.int64)

    def add(self, rows, rewards, costs) -> None:
        """One step of ``rows``: their rewards and ``info["cost"]`` (> 0: a slack substep), both
        shaped like ``rows``; the first slack step is the control step (from 0) it happened on."""
        first = self.first_slack[rows]
        self.first_slack[rows] = np.where(
            (first < 0) & (np.asarray(costs) > 0), self.steps[rows], first
        )
        if self.gamma is not None:
            self.discounted[rows] += self.gamma ** self.steps[rows] * np.asarray(rewards)
        self.steps[rows] += 1
        self.returns[rows] += rewards

    def restart(self, rows) -> None:
        """``rows`` start a new episode."""
        self.returns[rows], self.steps[rows], self.first_slack[rows] = 0.0, 0, -1
        self.discounted[rows] = 0.0


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (scipy's ``proportion_ci``); (0, 1) for
    no trials."""
    from scipy.stats import binomtest

    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(int(successes), int(n)).proportion_ci(confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def run_episodes(
    env_id: str,
    policy,
    episodes: int,
    seed: int,
    trace: bool = True,
    options: dict | None = None,
    chunk_size: int = EVAL_CHUNK,
    gamma: float | None = None,
    **env_kwargs,
):
    """Episode i on seed ``seed + i`` (reset with ``options``, env built with ``env_kwargs``);
    returns (per-episode dicts, Trace of episode 0 or None). With ``gamma``, each dict also
    holds ``discounted_return`` (:class:`EpisodeTally`).

    The episodes run ``chunk_size`` at a time, one per sub-env of a native vector env, and the
    policy always acts on exactly ``chunk_size`` observations (a short last chunk is padded with
    copies of its last row, whose actions are dropped): every sub-env is independent, so episode
    i's outcome depends on its seed only, not on ``episodes`` (a batched matmul may round
    differently at another batch size). A policy that must see one row per episode in a single
    batch passes ``chunk_size=episodes``.
    """
    episodes, chunk_size = int(episodes), int(chunk_size)
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
    out: list[dict] = []
    rec = Trace() if trace else None
    for first in range(0, episodes, chunk_size):
        n = min(chunk_size, episodes - first)
        out += _run_chunk(
            env_id,
            policy,
            n,
            chunk_size,
            seed + first,
            rec if first == 0 else None,
            options,
            env_kwargs,
            gamma,
        )
    return out, rec


def _run_chunk(env_id, policy, n, batch, seed, rec, options, env_kwargs, gamma) -> list[dict]:
    """Episodes ``seed .. seed + n - 1`` in one vector env, the policy acting on ``batch`` rows."""
    env = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **env_kwargs)
    formation = env.unwrapped  # its formation_state() feeds the trace plots
    tolerance = formation.task.success_length_tolerance
    obs, reset_infos = env.reset(seed=seed, options=options)
    targets = np.array([s.final_lengths_m for s in reset_infos["scenario"]])
    done = np.zeros(n, dtype=bool)
    tally = EpisodeTally(n, gamma)
    first_actions = np.full((n, FIRST_ACTION_STEPS, env.single_action_space.shape[0]), np.nan)
    out: list[dict] = [{} for _ in range(n)]
    if rec is not None:
        rec.record(formation)
    step = 0
    while not done.all():
        action = _act(policy, obs, batch)
        if step < FIRST_ACTION_STEPS:
            first_actions[:, step] = action
        obs, reward, terminated, truncated, info = env.step(action)
        running = ~done
        tally.add(running, reward[running], info["cost"][running])
        end = (terminated | truncated) & running
        if rec is not None and not done[0]:
            rec.record(formation)
        for i in np.flatnonzero(end):
            out[i] = {k: _plain(info[k][i]) for k in EPISODE_KEYS if k in info}
            out[i].update(
                seed=int(seed + i),
                episode_return=float(tally.returns[i]),
                first_actions=first_actions[i].tolist(),
                **episode_outcome(
                    out[i], tally.first_slack[i], info["final_lengths_m"][i], targets[i], tolerance
                ),
            )
            if gamma is not None:
                out[i]["discounted_return"] = float(tally.discounted[i])
        done |= end
        step += 1
    env.close()
    return out


def _act(policy, obs: np.ndarray, batch: int) -> np.ndarray:
    """The policy's deterministic actions for ``obs``, computed on exactly ``batch`` rows."""
    n = obs.shape[0]
    padded = obs if n == batch else np.concatenate([obs, np.repeat(obs[-1:], batch - n, axis=0)])
    action, _ = policy.predict(padded, deterministic=True)
    return np.asarray(action)[:n]


def episode_outcome(
    end_info: dict, first_slack_step: int, final_lengths_m, target_lengths_m, tolerance: float
) -> dict:
    """The failure-taxonomy fields of one ended episode, from its last info (``is_success``,
    ``termination_reason``), the control step of its first slack substep (the first step whose
    ``info["cost"]`` is set; < 0 for none), its final and target unstretched lengths [m] and the
    success tolerance (of the target length, ``TaskConfig.success_length_tolerance``).

    Returns ``first_slack_step`` (None for none), ``length_error_m`` (final - target per tether
    [m]), ``length_out_of_tolerance`` (per tether, the env's own success test,
    :func:`tether_env.envs.tasks.common.outside_tolerance`) and ``failure``
    (:func:`failure_class`).
    """
    final = np.asarray(final_lengths_m, dtype=float)
    target = np.asarray(target_lengths_m, dtype=float)
    fields = {
        "first_slack_step": None if first_slack_step < 0 else int(first_slack_step),
        "length_error_m": (final - target).tolist(),
        "length_out_of_tolerance": [
            bool(outside_tolerance(f, t, float(tolerance)))
            for f, t in zip(final, target, strict=True)
        ],
    }
    fields["failure"] = failure_class({**end_info, **fields})
    return fields


def failure_class(episode: dict) -> str | None:
    """The one failure class (a key of ``FAILURE_CLASSES``) of an episode, None for a success.

    In this order: slack first seen before control step ``EARLY_SLACK_STEPS`` (``slack_early``)
    or later (``slack_late``); else an end before the horizon (``termination``: collapse, out of
    plane, a length out of range, non-finite); else a final length out of tolerance
    (``length``). Success needs all three, so every failure has exactly one class.
    """
    if episode["is_success"]:
        return None
    step = episode["first_slack_step"]
    if step is not None:
        return "slack_early" if step < EARLY_SLACK_STEPS else "slack_late"
    if episode["termination_reason"] != "horizon":
        return "termination"
    if any(episode["length_out_of_tolerance"]):
        return "length"
    raise ValueError(
        f"episode {episode.get('seed', '?')} failed with no slack, no early end and every length "
        f"within tolerance: {episode!r}"
    )


def failure_taxonomy(episodes: list[dict]) -> dict:
    """Counts and shares (of all episodes) of each failure class; the termination reasons; per
    tether, the length failures out of tolerance and their signed errors (final - target) [m]."""
    n = len(episodes)
    classes = [e["failure"] for e in episodes]
    counts = {c: classes.count(c) for c in FAILURE_CLASSES}
    reasons: dict[str, int] = {}
    length: dict[str, list[float]] = {f"tether {j + 1}": [] for j in range(3)}
    for e in episodes:
        if e["failure"] == "termination":
            reasons[e["termination_reason"]] = reasons.get(e["termination_reason"], 0) + 1
        if e["failure"] == "length":
            for j, (err, out) in enumerate(
                zip(e["length_error_m"], e["length_out_of_tolerance"], strict=True)
            ):
                if out:
                    length[f"tether {j + 1}"].append(float(err))
    return {
        "episodes": n,
        "failures": sum(counts.values()),
        "counts": counts,
        "shares": {c: counts[c] / n for c in FAILURE_CLASSES},
        "termination_reasons": dict(sorted(reasons.items())),
        "length_errors_m": {k: v for k, v in length.items() if v},
    }


def mean_first_actions(episodes: list[dict]) -> list[list[float]]:
    """The mean action over episodes at control steps 0 .. FIRST_ACTION_STEPS - 1, (steps,
    action entries); entries 0-2 are the three tethers' reel-rate offsets."""
    actions = np.array([e["first_actions"] for e in episodes], dtype=float)
    return np.nanmean(actions, axis=0).tolist()


def _plain(value):
    return value.item() if hasattr(value, "item") else value


def summarize(episodes: list[dict]) -> dict:
    """Aggregate metrics of a list of per-episode dicts."""
    n = len(episodes)
    col = lambda key: np.array([e[key] for e in episodes], dtype=float)  # noqa: E731
    succ = int(col("is_success").sum())
    low, high = wilson_interval(succ, n)
    ret = col("episode_return")
    return {
        "episodes": n,
        "success_rate": succ / n,
        "success_ci95": [low, high],
        "return_mean": float(ret.mean()),
        "return_std": float(ret.std()),
        "slack_fraction_mean": float(col("slack_fraction").mean()),
        "ripple_median": float(np.median(col("ripple"))),
        "max_strain_mean": float(col("max_strain").mean()),
        "final_length_error_m_mean": float(col("final_length_error_m").mean()),
        "final_length_error_m_median": float(np.median(col("final_length_error_m"))),
        "failure_taxonomy": failure_taxonomy(episodes),
        "mean_first_actions": mean_first_actions(episodes),
    }
