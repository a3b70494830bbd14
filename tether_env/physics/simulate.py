"""High-level simulation: integrate a formation and sample the paper's variables."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numba import njit

from .. import _validation as check
from .kernel import (
    N_WORK,
    STAT_COL,
    STATS,
    advance,
    new_stats,
)
from .orbit import TWO_PI, anomaly_rate, time_from_anomaly_v
from .params import FormationParams
from .reel import ConstantLengths, ReelLaw, ReelRateOffset, law_lengths
from .state import FormationState, paper_coordinates, strains, to_orbital_frame
from .topology import inverse_length_sums

# Phase advance of the fastest mode per integrator step [rad]. 0.30 rad gives < 1e-6 relative strain
# error over an orbit at C_t = 1e5 (see benchmarks/bench_physics.py and tests/physics).
PHASE_PER_STEP_RAD = 0.30
# Largest accepted phase advance of the fastest mode per integrator step. The strain error scales
# as h^4: 8.5e-5 of the mean strain at 0.8 rad against a 4x finer step (benchmarks/step_size.py),
# so ~2e-4 at 1.0; beyond it the results drift from the physics without any sign (6-20 rad run
# and are wrong, 50 rad goes non-finite), so larger values are refused.
MAX_PHASE_PER_STEP_RAD = 1.0


def check_phase_per_step(value: float) -> float:
    """``phase_per_step_rad`` as float, in (0, MAX_PHASE_PER_STEP_RAD]; the error names it."""
    out = check.finite_float("phase_per_step_rad", value)
    if not 0.0 < out <= MAX_PHASE_PER_STEP_RAD:
        raise ValueError(
            f"phase_per_step_rad must lie in (0, {MAX_PHASE_PER_STEP_RAD}] (the phase of the "
            f"fastest mode per integrator step the SRKN6b integrator resolves to ~1e-4 of the "
            f"strain), got {value!r}"
        )
    return out


@dataclass(frozen=True)
class SubstepStats:
    """Statistics accumulated by the kernel at every force evaluation (substep).

    Attributes:
        min_strain, max_strain: (3,) extreme strains of tethers 1..3.
        slack_fraction: fraction of substeps with at least one slack tether.
        collapse_anomaly_rad: first anomaly with a tether shorter than half its unstretched length,
            or None if the formation never collapsed.
        substeps: number of force evaluations.
        nonfinite: the state became non-finite (the run stopped there).
    """

    min_strain: np.ndarray
    max_strain: np.ndarray
    slack_fraction: float
    collapse_anomaly_rad: float | None
    substeps: int
    nonfinite: bool

    @classmethod
    def from_array(cls, stats: np.ndarray) -> SubstepStats:
        """Decode the kernel's statistics vector."""
        evals = stats[STAT_COL.evals]
        collapse = stats[STAT_COL.collapse_anomaly]
        return cls(
            min_strain=stats[STATS["min_strain"]].copy(),
            max_strain=stats[STATS["max_strain"]].copy(),
            slack_fraction=float(stats[STAT_COL.slack_evals] / evals) if evals else 0.0,
            collapse_anomaly_rad=None if math.isinf(collapse) else float(collapse),
            substeps=int(evals),
            nonfinite=bool(stats[STAT_COL.nonfinite]),
        )


@dataclass(frozen=True)
class Trajectory:
    """Sampled trajectory. N samples; satellites along axis 1 (index 0 = satellite 1).

    Attributes:
        anomaly: (N,) true anomaly theta [rad].
        time: (N,) Omega t since perigee.
        r, beta, eta: (N, 3) the paper's coordinates of each satellite [m, rad, rad]
            (beta unwrapped).
        r_rate, beta_rate, eta_rate: (N, 3) their d/dtheta rates [m/rad, -, -].
        strain: (N, 3) tether strains (tether 1: sats 1-2, 2: 2-3, 3: 3-1); negative = slack.
        unstretched_length_m: (N, 3) l_j0 [m].
        position_m: (N, 3, 3) positions in the orbital frame, axes (x0 normal, y0 local vertical,
            z0 along-track) [m].
        inertial_position_m, inertial_velocity: (N, 3, 3) integration-frame state.
        stats: :class:`SubstepStats` over every substep of the run.
        steps_per_orbit: integrator steps per 2 pi of time used.
    """

    anomaly: np.ndarray
    time: np.ndarray
    r: np.ndarray
    beta: np.ndarray
    eta: np.ndarray
    r_rate: np.ndarray
    beta_rate: np.ndarray
    eta_rate: np.ndarray
    strain: np.ndarray
    unstretched_length_m: np.ndarray
    position_m: np.ndarray
    inertial_position_m: np.ndarray
    inertial_velocity: np.ndarray
    stats: SubstepStats
    steps_per_orbit: int

    def state(self, index: int = -1) -> FormationState:
        """The :class:`FormationState` at sample ``index`` (default: the last, to chain runs)."""
        return FormationState(
            self.inertial_position_m[index],
            self.inertial_velocity[index],
            float(self.anomaly[index]),
            float(self.time[index]),
            self.unstretched_length_m[index],
        )


@njit(cache=True, error_model="numpy")
def fastest_frequency_of(mu, stiffness_m, e, min_lengths_m, spin_rate):
    """:func:`fastest_frequency` of arrays mu, min_lengths_m (3,) [rad per 1/Omega]."""
    at_sat = np.empty(3)
    inverse_length_sums(min_lengths_m, at_sat)
    elastic = -np.inf
    for i in range(3):
        elastic = max(elastic, 2.0 * stiffness_m * at_sat[i] / mu[i])
    orbit = anomaly_rate(0.0, e) * (1.0 + abs(spin_rate))
    return math.sqrt(elastic + 3.0 * orbit * orbit)


@njit(cache=True, error_model="numpy")
def steps_per_orbit_of(mu, stiffness_m, e, min_lengths_m, spin_rate, phase_per_step_rad):
    """:func:`default_steps_per_orbit` of arrays mu, min_lengths_m (3,), unchecked."""
    frequency = fastest_frequency_of(mu, stiffness_m, e, min_lengths_m, spin_rate)
    return int(math.ceil(TWO_PI * frequency / phase_per_step_rad))


def fastest_frequency(params: FormationParams, min_lengths_m, spin_rate: float = 0.0) -> float:
    """Upper estimate of the fastest natural frequency [rad per 1/Omega] of the formation.

    Gershgorin bound on the tether stiffness matrix, max_i (2 C / mu_i) sum_{j at i} 1/l_j0,
    combined
    with the spin rate (centrifugal stiffening) and the perigee tidal rate.
    """
    lengths = check.triple("min_lengths_m", min_lengths_m)
    return fastest_frequency_of(
        params.mu, params.stiffness_m, params.eccentricity, lengths, float(spin_rate)
    )


def default_steps_per_orbit(
    params: FormationParams,
    min_lengths_m,
    spin_rate: float = 0.0,
    phase_per_step_rad: float = PHASE_PER_STEP_RAD,
) -> int:
    """Integrator steps per orbit chosen from the stiffness: the fastest mode advances
    ``phase_per_step_rad`` per step (scales as sqrt(C_t))."""
    phase_per_step_rad = check_phase_per_step(phase_per_step_rad)
    lengths = check.triple("min_lengths_m", min_lengths_m)
    return steps_per_orbit_of(
        params.mu,
        params.stiffness_m,
        params.eccentricity,
        lengths,
        float(spin_rate),
        phase_per_step_rad,
    )


def law_kernel_args(reel: ReelLaw, offset: ReelRateOffset | None) -> tuple[tuple, tuple]:
    """The kernel's (law, offset) tuples for a reel law plus an optional rate offset."""
    return reel.kernel_args(), (offset or ReelRateOffset()).kernel_args()


def simulate(
    params: FormationParams,
    state: FormationState,
    anomaly_end_rad: float,
    reel: ReelLaw | None = None,
    output_step_deg: float = 1.0,
    steps_per_orbit: int | None = None,
    *,
    offset: ReelRateOffset | None = None,
) -> Trajectory:
    """Integrate from ``state`` to anomaly ``anomaly_end_rad``, sampling every ``output_step_deg``.

    Args:
        params: formation parameters.
        state: initial state (e.g. from :func:`equilibrium_state`).
        anomaly_end_rad: final true anomaly [rad], > state.anomaly_rad.
        reel: unstretched-length law; default keeps ``state.unstretched_lengths_m``.
        output_step_deg: sampling interval in true anomaly [deg] (> 0).
        steps_per_orbit: integrator steps per orbit (2 pi of Omega t). Default: from the stiffness
            (:func:`default_steps_per_orbit`).
        offset: optional additive reel-rate offset (the control channel).

    Returns:
        :class:`Trajectory`. If the state becomes non-finite the trajectory stops at the last finite
        sample, ``stats.nonfinite`` is True and a RuntimeWarning is issued.
    """
    theta0 = state.anomaly_rad
    theta_end = check.finite_float("anomaly_end_rad", anomaly_end_rad)
    if theta_end <= theta0:
        raise ValueError(
            f"anomaly_end_rad must be > the state's anomaly {theta0!r}, got {anomaly_end_rad!r}"
        )
    step = math.radians(check.positive_float("output_step_deg", output_step_deg))
    reel = reel or ConstantLengths(state.unstretched_lengths_m)
    e = params.eccentricity
    n_out = int(math.ceil((theta_end - theta0) / step - 1e-9))
    anomalies = np.minimum(theta0 + step * np.arange(1, n_out + 1), theta_end)
    targets = time_from_anomaly_v(anomalies, e)
    if steps_per_orbit is None:
        lengths = np.minimum(reel.initial_lengths_m, reel.final_lengths_m)
        spin = float(
            np.max(
                np.abs(
                    paper_coordinates(
                        state.position_m[None], state.velocity[None], np.array([theta0]), e
                    )["beta_rate"]
                )
            )
        )
        steps_per_orbit = default_steps_per_orbit(params, lengths, spin)
    else:
        value = check.finite_float("steps_per_orbit", steps_per_orbit)
        if value < 1 or not value.is_integer():
            raise ValueError(f"steps_per_orbit must be an integer >= 1, got {steps_per_orbit!r}")
        steps_per_orbit = int(value)
    durations = np.diff(np.concatenate([[state.time], targets]))
    n_steps = np.maximum(1, np.ceil(durations * steps_per_orbit / TWO_PI - 1e-9)).astype(np.int64)
    pos = np.array(state.position_m)
    vel = np.array(state.velocity)
    out_pos = np.empty((n_out, 3, 3))
    out_vel = np.empty((n_out, 3, 3))
    stats = new_stats()
    done = advance(
        pos,
        vel,
        state.time,
        targets,
        n_steps,
        (e, params.mu, params.stiffness_m, params.damping, params.gravity_gradient),
        *law_kernel_args(reel, offset),
        out_pos,
        out_vel,
        stats,
        np.empty(N_WORK),
    )
    if done < n_out:
        warnings.warn(
            f"the state became non-finite near anomaly {anomalies[done]!r} rad; "
            "trajectory truncated",
            RuntimeWarning,
            stacklevel=2,
        )
    return _trajectory(
        params,
        state,
        anomalies[:done],
        targets[:done],
        out_pos[:done],
        out_vel[:done],
        reel,
        offset,
        stats,
        steps_per_orbit,
    )


def _trajectory(params, state, anomalies, times, pos, vel, reel, offset, stats, steps_per_orbit):
    anomaly = np.concatenate([[state.anomaly_rad], anomalies])
    time = np.concatenate([[state.time], times])
    pos = np.concatenate([state.position_m[None], pos])
    vel = np.concatenate([state.velocity[None], vel])
    lengths = law_lengths(*law_kernel_args(reel, offset), anomaly)[0]
    coords = paper_coordinates(pos, vel, anomaly, params.eccentricity)
    orbital_pos, _ = to_orbital_frame(pos, vel, anomaly, params.eccentricity)
    return Trajectory(
        anomaly=anomaly,
        time=time,
        **coords,
        strain=strains(pos, lengths),
        unstretched_length_m=lengths,
        position_m=orbital_pos,
        inertial_position_m=pos,
        inertial_velocity=vel,
        stats=SubstepStats.from_array(stats),
        steps_per_orbit=steps_per_orbit,
    )
