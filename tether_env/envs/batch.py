"""Python side of the functional core: scenario -> initial row, batched steps, episode metrics."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis import spin_rate_after_length_change
from ..physics import (
    FormationParams,
    SineLaw,
    default_steps_per_orbit,
    perturbed_equilibrium_state,
)
from ..physics.kernel import N_STATS
from . import core
from .config import Scenario, TaskConfig


def initial_state(scenario: Scenario, damping: float = 0.0):
    """(params, state) of a scenario: the orbit-consistent steady spin of Eqs 35-43 at perigee,
    with the scenario's spin-rate errors, out-of-plane rates and a rigid tilt about the vertical."""
    params = FormationParams(
        mass_ratios=scenario.mass_ratios,
        stiffness_m=scenario.stiffness_m,
        eccentricity=scenario.eccentricity,
        damping=damping,
    )
    state = perturbed_equilibrium_state(
        params,
        scenario.spin_rate,
        scenario.initial_lengths_m,
        0.0,
        orbit_consistent=True,
        spin_rate_error=scenario.spin_rate_error,
        out_of_plane_rate=scenario.out_of_plane_rate,
        tilt_rad=math.radians(scenario.tilt_deg),
    )
    return params, state


@dataclass
class EpisodeBatch:
    """Arrays of B episodes (see ``core`` for the column layout)."""

    pos: np.ndarray
    vel: np.ndarray
    time: np.ndarray
    theta: np.ndarray
    prm: np.ndarray
    ctrl: np.ndarray
    acc: np.ndarray
    istats: np.ndarray
    obs: np.ndarray
    parts: np.ndarray
    ripple_hist: np.ndarray
    codes: np.ndarray
    scenarios: list

    @classmethod
    def allocate(cls, n: int, task: TaskConfig) -> EpisodeBatch:
        max_steps = max_episode_steps(task)
        return cls(
            pos=np.zeros((n, 3, 3)),
            vel=np.zeros((n, 3, 3)),
            time=np.zeros(n),
            theta=np.zeros(n),
            prm=np.zeros((n, core.N_PRM)),
            ctrl=np.zeros((n, core.N_CTRL)),
            acc=np.zeros((n, core.N_ACC)),
            istats=np.zeros((n, N_STATS)),
            obs=np.zeros((n, core.obs_size(task.action_dim, task.version))),
            parts=np.zeros((n, core.N_REWARD)),
            ripple_hist=np.zeros((n, max_steps + 1)),
            codes=np.zeros(n, dtype=np.int64),
            scenarios=[None] * n,
        )

    def reset_row(self, i: int, scenario: Scenario, task: TaskConfig) -> None:
        """Load ``scenario`` into row ``i`` and compute its first observation."""
        params, state = initial_state(scenario, task.damping)
        self.pos[i] = state.position_m
        self.vel[i] = state.velocity
        self.time[i] = state.time
        self.theta[i] = state.anomaly_rad
        self.prm[i] = row_constants(scenario, task, params)
        self.ctrl[i] = 0.0
        self.acc[i] = 0.0
        self.acc[i, core.A_MIN : core.A_MIN + 3] = np.inf
        self.acc[i, core.A_MAX : core.A_MAX + 3] = -np.inf
        self.acc[i, core.A_COLLAPSE] = np.inf
        self.ripple_hist[i] = 0.0
        self.parts[i] = 0.0
        self.codes[i] = core.END_NONE
        self.scenarios[i] = scenario
        core.observe_row(
            self.pos[i], self.vel[i], self.theta[i], self.prm[i], self.ctrl[i], self.obs[i]
        )

    def step(self, action: np.ndarray, active: np.ndarray, parallel: bool) -> None:
        """Advance the ``active`` rows by one control interval (in place)."""
        fn = core.step_batch_parallel if parallel else core.step_batch_serial
        fn(
            self.pos,
            self.vel,
            self.time,
            self.theta,
            self.prm,
            self.ctrl,
            self.acc,
            self.istats,
            action,
            self.obs,
            self.parts,
            self.ripple_hist,
            self.codes,
            active,
        )

    def episode_metrics(self, i: int) -> dict:
        """End-of-episode metrics of row ``i`` (see the env docstring, 'Info')."""
        prm, acc = self.prm[i], self.acc[i]
        lengths, rates = np.empty(3), np.empty(3)
        core.unstretched_lengths(prm, self.ctrl[i], self.theta[i], lengths, rates)
        err_m, err_rel, within = core.final_length_error(prm, lengths)
        steps = int(acc[core.A_STEPS])
        code = int(self.codes[i])
        kin = np.empty(10)
        core.formation_kinematics(
            self.pos[i],
            self.vel[i],
            self.theta[i],
            prm[core.P_E],
            prm[core.P_MU : core.P_MU + 3],
            kin,
        )
        sc = self.scenarios[i]
        predicted = spin_rate_after_length_change(
            sc.mass_ratios, sc.spin_rate, sc.initial_lengths_m, sc.final_lengths_m
        )
        slack = float(acc[core.A_SLACK] / max(acc[core.A_EVALS], 1.0))
        collapsed = bool(np.isfinite(acc[core.A_COLLAPSE]))
        return {
            "is_success": bool(code == core.END_HORIZON and within and acc[core.A_SLACK] == 0),
            "slack_fraction": slack,
            "max_strain": float(np.max(acc[core.A_MAX : core.A_MAX + 3])),
            "min_strain": float(np.min(acc[core.A_MIN : core.A_MIN + 3])),
            "ripple": float(np.median(self.ripple_hist[i, : max(steps, 1)])),
            "final_length_error_m": float(err_m),
            "final_length_error_relative": float(err_rel),
            "final_lengths_m": lengths.copy(),
            "final_spin_rate": float(kin[1]),
            "predicted_final_spin_rate": float(predicted),
            "collapsed": collapsed,
            "termination_reason": core.END_REASONS[code],
            "episode_steps": steps,
        }


REWARD_REFERENCE_INTERVAL_DEG = 1.0


def max_episode_steps(task: TaskConfig) -> int:
    """Upper bound on control steps per episode for ``task``."""
    orbits = task.duration_orbits_range[1] + task.settle_orbits
    return int(math.ceil(orbits * 360.0 / task.control_interval_deg)) + 1


def row_constants(scenario: Scenario, task: TaskConfig, params: FormationParams) -> np.ndarray:
    """The ``prm`` row of a scenario."""
    law = SineLaw(scenario.initial_lengths_m, scenario.final_lengths_m, scenario.duration_orbits)
    li = np.asarray(scenario.initial_lengths_m)
    lf = np.asarray(scenario.final_lengths_m)
    delta = float(np.max(np.abs(lf - li)))
    offset_limit = task.offset_limit_fraction * delta
    final_spin = spin_rate_after_length_change(
        scenario.mass_ratios,
        scenario.spin_rate,
        scenario.initial_lengths_m,
        scenario.final_lengths_m,
    )
    shortest = np.maximum(
        np.minimum(li, lf) - offset_limit, core.LENGTH_MIN_FACTOR * np.minimum(li, lf)
    )
    spo = default_steps_per_orbit(
        params, shortest, max(abs(scenario.spin_rate), abs(final_spin)), task.phase_per_step_rad
    )
    mu = params.mu
    row = np.zeros(core.N_PRM)
    row[core.P_E] = params.eccentricity
    row[core.P_MU : core.P_MU + 3] = mu
    row[core.P_C] = params.stiffness_m
    row[core.P_DAMP] = params.damping
    row[core.P_LAW_KIND] = law.kind
    row[core.P_LAW_START] = law.start_anomaly_rad
    row[core.P_LAW_SPAN] = law.span_rad
    row[core.P_LI : core.P_LI + 3] = li
    row[core.P_LF : core.P_LF + 3] = lf
    row[core.P_U] = task.action_scale_factor * delta / (4.0 * scenario.duration_orbits)
    row[core.P_OFF_LIM] = offset_limit
    row[core.P_SPIN0] = scenario.spin_rate
    row[core.P_TAU] = scenario.duration_orbits
    row[core.P_THETA_END] = law.start_anomaly_rad + 2 * math.pi * (
        scenario.duration_orbits + task.settle_orbits
    )
    row[core.P_SPO] = spo
    row[core.P_DTHETA] = task.control_interval_rad
    row[core.P_MAX_ETA] = math.radians(task.max_out_of_plane_deg)
    row[core.P_LEN_TOL] = task.success_length_tolerance
    row[core.P_INERTIA0] = (
        mu[0] * mu[1] * li[0] ** 2 + mu[1] * mu[2] * li[1] ** 2 + mu[2] * mu[0] * li[2] ** 2
    )
    row[core.P_TIDAL] = 1.0
    row[core.P_SLOPE_MODE] = 1.0 if task.action_mode == "value_slope" else 0.0
    w = task.reward
    # per-step terms are rates per degree of true anomaly, so returns do not depend on the
    # control interval (1 deg soft, 0.1 deg stiff)
    per_step = task.control_interval_deg / REWARD_REFERENCE_INTERVAL_DEG
    # v1 ends the episode at the first slack substep: its slack weight is a one-off penalty
    slack = w.slack if task.version >= 1 else w.slack * per_step
    row[core.P_W_SLACK : core.P_W_SUCCESS + 1] = (
        slack,
        w.ripple * per_step,
        w.tracking * per_step,
        w.effort * per_step,
        w.final_length,
        w.collapse,
        w.success,
    )
    row[core.P_VERSION] = task.version
    row[core.P_W_ALIVE] = w.alive * per_step
    row[core.P_RIPPLE_CAP] = w.ripple_cap
    row[core.P_W_SATURATION] = w.saturation * per_step
    return row
