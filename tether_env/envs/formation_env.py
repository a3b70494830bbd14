"""Gymnasium env: deploy or retrieve the tethers of a spinning three-satellite formation."""

from __future__ import annotations

import numbers
from typing import Any

import gymnasium as gym
import numpy as np

from ..physics import FormationParams, FormationState
from . import core, infos
from .batch import EpisodeBatch
from .config import sample_scenario
from .interface import (
    TASK_PROPERTY,
    action_space,
    as_seed,
    check_render_mode,
    formation_state,
    make_task,
    observation_space,
    validate_action,
)

_ROW_0 = np.zeros(1, dtype=np.int64)  # the single env's one batch row


class TetherFormationEnv(gym.Env):
    r"""Deploy or retrieve the three tethers of a spinning triangular formation.

    ## Description
    Three point-mass satellites joined by three elastic tethers (1: sats 1-2, 2: 2-3, 3: 3-1) spin
    in the orbital plane of a Keplerian orbit (Kumar et al., rotating formation flying with three
    tethers). The unstretched lengths follow the paper's sine law (Eq 57) from ``initial_lengths_m``
    to ``final_lengths_m`` in tau orbits; the agent adds a reel-rate offset per tether. The sine law
    starts at full rate and excites the tethers' undamped breathing mode; a slack tether pulls
    nothing, and a formation that slackens can collapse. The task: change the lengths without a
    slack tether and end within 1 % of the target lengths.

    Physics: ``tether_env.physics`` (SRKN6b symplectic integrator, numba). One step is one control
    interval of ``control_interval_deg`` of true anomaly theta.

    ## Action Space
    ``Box(-1, 1, (3,), float32)`` (``action_mode="hold"``) or ``(6,)`` (``"value_slope"``).

    | index | meaning | unit after scaling |
    |---|---|---|
    | 0-2 | reel-rate offset of tethers 1-3 around the sine law, x U | m/rad |
    | 3-5 | (value_slope only) slope of that offset over the interval, x U / dtheta | m/rad^2 |

    U = ``action_scale_factor`` |l_f - l_i| / (4 tau). Action k acts at once, at the start of
    interval k, and is held through it (zero-order hold; value_slope adds a first-order term). The
    all-zero action is exactly the paper's sine law. Finite actions outside [-1, 1] are clipped;
    non-finite actions raise ``ValueError``. The accumulated length offset saturates at
    +-``offset_limit_fraction`` |l_f - l_i|: the rate is reduced so the offset lands on the limit.

    ## Observation Space
    ``Box(-100, 100, (n,), float32)``, n = 33 (36 with value_slope) in v0 and 39 (42) in v1 and
    v2; eps_bar is the mean equal-mass steady-spin strain at the current lengths and measured spin
    (continuous form of Eqs 14-30). Every entry saturates at +-100 (only a collapsing formation,
    strain ~ -0.5, gets there); a non-finite entry is never clamped: it ends the episode
    ("nonfinite") with an all-zero observation.

    | index | observation | unit / normalisation |
    |---|---|---|
    | 0-2 | strain eps_j at the end of the interval | / eps_bar |
    | 3-5 | minimum strain over the interval (every substep) | / eps_bar |
    | 6-8 | maximum strain over the interval | / eps_bar |
    | 9-11 | remaining length (l_f - l_j0) | / (l_f - l_i) |
    | 12-14 | reel rate d l_j0/d theta (law + offset) | / U |
    | 15-17 | accumulated length offset | / offset limit |
    | 18 | schedule phase (theta - theta_r0) / (2 pi tau), clipped to [0, 1] | - |
    | 19 | remaining fraction of the episode | - |
    | 20 | sin 2 beta_1 | - |
    | 21 | cos 2 beta_1 | - |
    | 22 | beta'_1 (spin of satellite 1 in the orbital frame) | / 10 |
    | 23 | spin error (1 + beta'_1)/(1 + beta'_Eq63) - 1 | x 10 |
    | 24-25 | eta_1, eta_2 (out-of-plane angles) | / max_out_of_plane |
    | 26-27 | eta'_1, eta'_2 (a tilted spin plane gives ~ (1 + beta') tilt) | / 0.5 |
    | 28 | nominal initial spin beta'_0 of the scenario | / 10 |
    | 29 | tau of the scenario | / 1.5 orbits |
    | 30-32 (35) | previous action | - |
    | 33-35 (36-38) | v1, v2: strain deviation (eps_j - eps_ss,j) / eps_bar | x 10 |
    | 36-38 (39-41) | v1, v2: its rate d eps_j/dt / (eps_bar omega_j) (v1: d eps_j/d theta) | x 10 |
    | 39-41 (42-44) | Reconfigure: l_f,j / l_i,j - 1; StationKeep: e, cos, sin theta | - |

    On Reconfigure (``manoeuvre="reconfigure"``) the remaining length is over the largest change
    max_j |l_f,j - l_i,j| (every tether), on StationKeep (``"station_keep"``) over the held length
    max_j l_j, and in both eps_ss is the rigid spin's strain through the current positions
    (``tether_env.physics.rigid_spin``; for Deploy and Retrieve the equal-mass form).

    The v1/v2 pair is the phase plane of each tether's breathing mode, with the steady-spin and
    tidal strain removed; omega_j = 3 sqrt(C/l_j) is the equal-mass breathing frequency in 1/rad.
    v1 divides the d/d theta rate by it (off by the factor theta', +-4 % at e = 0.02, and frozen);
    v2 takes the rate per unit time. Why these entries: ``tether_env.envs.tasks.v1``.

    ## Rewards
    The task version's, one module each (``tether_env.envs.tasks.v0``, ``v1``, ``v2``): its
    docstring gives the reason for each term and the guarantees (each tested), and
    ``TaskConfig`` checks them for any weights given. ``info["reward_<term>"]`` holds each term;
    their sum is the reward. The per-step weights are per degree of true anomaly and are
    multiplied by ``control_interval_deg`` (0.1 on the stiff envs), so an episode's return does
    not depend on the control interval. Notation: f_slack the fraction of the interval's substeps
    with a slack tether, rho = mean_j |eps_j - eps_ss,j| / eps_bar the strain ripple relative to
    the steady-spin strain, o_j the length offset (o_max its limit), a the action, u_j the offset
    rate actually applied (it differs from a_j U only when the offset limit cuts the rate), L =
    w_final_length mean_j |o_j| / |l_f,j - l_i,j| + w_tolerance mean_j min(1, |o_j| / (tol
    l_f,j)) the length penalty the episode would pay if it ended now (tol =
    ``success_length_tolerance``). ``info["cost"]`` is the slack indicator for safe-RL users.

    **Task version 0** (the ``-v0`` ids; ``tether_env.envs.tasks.v0``). Per step k:
    r_k = -w_slack f_slack - w_ripple rho - w_tracking mean_j |o_j| / o_max - w_effort mean(a^2).
    On the last step: - w_final_length min(1, max_j |l_j - l_f,j| / |l_f - l_i|) - w_collapse
    [collapse or non-finite] + w_success [success]. Defaults
    (``RewardWeights.for_version(0)``): slack 1, ripple 0.05, tracking 0.02, effort 0.01,
    final_length 300, collapse 100, success 50, alive 0.

    **Task version 1** (the ``-v1`` ids; ``tether_env.envs.tasks.v1``). Per step k:
    r_k = w_alive - w_ripple min(rho, rho_cap)/rho_cap - w_effort mean(a^2)
    - w_saturation mean_j |a_j - u_j/U| - (L_k+1 - L_k). The first slack substep ends the episode
    with - w_slack (reason "slack"); collapse, out-of-plane, length or non-finite ends with
    - w_collapse; a success adds w_success at the horizon. Defaults
    (``RewardWeights.for_version(1)``): alive 0.2, ripple 0.05 (rho_cap 1), effort 0.02,
    saturation 0.05, final_length 300, tolerance 100, slack 200, collapse 200, success 50.

    **Task version 2** (the ``-v2`` ids, the default; ``tether_env.envs.tasks.v2``). Per step k:
    r_k = - w_ripple min(rho, rho_cap)/rho_cap - w_effort mean(a^2) - w_saturation mean_j |a_j -
    u_j/U| - w_slack f_slack - w_slack_depth d/(d + d_0) - w_first_slack [first slack]
    + (Phi_k+1 - Phi_k), with d = max(0, -min_j min-strain over the interval)/eps_bar the depth of
    the slack, d_0 = ``slack_depth_scale``, [first slack] = 1 on the step that holds the episode's
    first slack substep, Phi = -L and Phi = 0 at a failure terminal (``reward=dict(shaping_gamma=
    gamma)``: gamma Phi_k+1 - Phi_k). Slack does not end the episode; collapse, out-of-plane,
    length or non-finite cost w_collapse + w_alive x the degrees not lived (``reward_collapse``,
    ``reward_alive``); success adds w_success. Defaults (``RewardWeights.for_version(2)``):
    ripple 1 (rho_cap 1), effort 0.02, saturation 0.05, slack 1, slack_depth 5 (d_0 0.25),
    first_slack 100, final_length 300, tolerance 100, alive 7.2, collapse 300, success 50.

    ## Starting State
    The orbit-consistent steady spin of Eqs 35-43 at perigee (satellite 1 on the local vertical,
    rigid rotation at beta'_0), then per reset, from ``np_random`` only:
    beta'_0 ~ U(spin_rate_range),
    tau ~ U(duration_orbits_range), spin errors of sats 1, 2 ~ N(0, s (1 + beta'_0)), eta'_0 ~
    N(0, 0.02) for sats 1, 2, a rigid tilt about the local vertical ~ N(0, 2 deg), e ~
    U(eccentricity_range), C x (1 + U(-0.1, 0.1)), mu_1 = 1/3 + U(-0.03, 0.03) with mu_2 = mu_3.
    ``reset(options=...)`` overrides any ``Scenario`` field by name (``spin_rate``,
    ``duration_orbits``, ``eccentricity``, ``out_of_plane_rate``, ``tilt_deg``, ``spin_rate_error``,
    ``stiffness_m``, ``mass_ratios``, ``initial_lengths_m``, ``final_lengths_m``) and
    ``nominal=True`` removes the perturbations (spin and tau are still drawn unless given).
    Reconfigure draws each episode's target triangle after these numbers (``tether_env.envs.
    targets``: sides U(``target_lengths_range_m``), not flat, a change, taut at the Eq 63 final
    spin with 5 % to spare); ``final_lengths_m`` as an option sets it, and an infeasible one is
    refused by name.

    ## Episode End
    ``terminated=True`` when the formation collapses (a tether shorter than half its unstretched
    length), |eta_i| > ``max_out_of_plane_deg``, a length leaves [0.25 min, 2 max] of the manoeuvre,
    the state is non-finite, or theta reaches theta_r0 + 2 pi (tau + ``settle_orbits``). The horizon
    is part of the task (the final-length reward is paid there and the remaining time is observed),
    so it is a termination, not a truncation: nothing is left to bootstrap. In task version 1 the
    first substep with a slack tether also ends the episode ("slack"); v0 and v2 run on through
    slack. ``truncated`` is only
    set by wrappers such as ``TimeLimit``. ``info["termination_reason"]`` says which.

    ## Info
    At reset: ``scenario`` (the episode's :class:`Scenario`). Every step: ``cost`` (1 if any
    substep was slack), ``slack_fraction_step``, ``reward_<term>`` (one per reward term, their sum
    is the reward; terms a version does not use are 0). At the end: ``is_success`` (no slack
    substep in the whole episode, final unstretched lengths within 1 % of target, no collapse),
    ``slack_fraction``, ``max_strain``, ``min_strain``, ``ripple`` (median of rho over steps),
    ``final_length_error_m``, ``final_length_error_relative`` (of |l_f - l_i|),
    ``final_lengths_m``, ``final_spin_rate``, ``predicted_final_spin_rate`` (Eq 63),
    ``collapsed``, ``termination_reason``, ``episode_steps``. The vector env gives the same keys
    with Gymnasium's ``_key`` masks (and ``final_info`` in same-step autoreset mode).

    ## Arguments
    Every field of :class:`tether_env.envs.TaskConfig` is a keyword argument (stiffness, manoeuvre,
    ranges, control interval, action mode, reward weights as ``reward=dict(...)``), plus
    ``render_mode`` in {None, "rgb_array"}.

    ## Version History
    * Reconfigure-v2 (a new id of task version 2, issue 24): Deploy-v2's start, a target triangle
      per reset, the targets observed; reward, termination and success as v2.
    * ReconfigureStiff-v2 (a new id of task version 2, issue 24): Reconfigure-v2 with what
      DeployStiff-v2 changes from Deploy-v2: C = 1e8 m, a control every 0.1 deg, spin errors
      scaled by 1e-3.
    * StationKeep-v2 (a new id of task version 2, issue 24): hold the 1000 m triangle for 3
      orbits plus a quarter orbit, spin U[0.65, 1.2], e U(0, 0.3), the reel law constant, the
      orbit observed; reward, termination and success as v2.
    * v2: the v1 bounded terms plus a graded slack duration and depth signal over whole slack
      events (slack no longer ends the episode), the length term as potential-based shaping
      given back at a failure, a one-off first-slack charge (first_slack 100), success 50 as in
      v1, and the breathing rate per unit time. Dynamics,
      scenarios, action, integration step and success are those of v1.
    * v1: bounded reward with a telescoping length term, termination at the first slack substep,
      breathing-mode observations (strain deviation and rate), ``phase_per_step_rad`` 0.8 (strain
      error 8.5e-5 of the mean strain against a 4x finer step, no baseline verdict changed on
      100 seeds: ``python benchmarks/step_size.py``). Dynamics, scenarios, action, info keys and
      the success definition are those of v0, so v1 and v0 numbers compare one for one.
    * v0: initial release (frozen).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}
    task = TASK_PROPERTY

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        self.render_mode = check_render_mode(render_mode)
        self.task = make_task(kwargs)
        self.observation_space = observation_space(self.task)
        self.action_space = action_space(self.task)
        self._batch = EpisodeBatch.allocate(1, self.task)
        self._active = np.ones(1, dtype=np.bool_)
        self._needs_reset = True

    # -- Gymnasium API -----------------------------------------------------------------------------
    def reset(self, *, seed: numbers.Integral | None = None, options: dict | None = None):
        super().reset(seed=as_seed(seed))
        if options:  # the Python path (reset options change the scenario)
            scenario = sample_scenario(self.np_random, self.task, options)
            self._batch.reset_row(0, scenario, self.task)
        else:  # the same episode, compiled
            self._batch.reset_rows(_ROW_0, [self.np_random], self.task)
        self._needs_reset = False
        return self._obs(), infos.reset_info(self._batch, 0)

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("call reset() before step() (the episode has ended)")
        act = validate_action(action, self.task.action_dim)
        self._batch.step(act[None], self._active, parallel=False)
        code = int(self._batch.codes[0])
        reward = float(self._batch.parts[0].sum())
        terminated = code != core.END_NONE
        if terminated:
            info = infos.last_info(self._batch, 0)
            self._needs_reset = True
        else:
            info = infos.step_info(self._batch, 0)
        return self._obs(), reward, terminated, False, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import render_frame

        return render_frame(self._batch, 0)

    # -- helpers ---------------------------------------------------------------------------------
    def _obs(self) -> np.ndarray:
        return self._batch.obs[0].astype(np.float32)

    @property
    def scenario(self):
        """The current episode's :class:`Scenario`."""
        return self._batch.scenarios[0]

    def formation_state(self) -> tuple[FormationParams, FormationState]:
        """The formation now, read-only: see :func:`formation_state`."""
        return formation_state(self._batch, 0)
