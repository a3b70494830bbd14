"""Compiled, batched resets: scenario draws -> steady-spin start -> row constants -> first obs.

:func:`reset_rows` starts new episodes in a set of rows of an :class:`EpisodeBatch` at once, as
``sample_scenario`` then ``EpisodeBatch.reset_row`` would row by row, with the same result bit for
bit (tested): the random numbers come from each row's own generator in the order
:func:`~tether_env.envs.config.sample_scenario` draws them (three uniforms, five normals, two
uniforms; a uniform or normal draw is ``low + (high - low) u`` and ``loc + scale z`` in numpy
too), the start is :func:`~tether_env.physics.equilibrium.perturbed_equilibrium_states` (the one
source of the single-state function), the row constants are :func:`fill_row_constants` (the one
source of ``batch.row_constants``) and the observation is ``core.observe_row``.

Rows that reset options would change, or whose draws fail a check of ``validate_scenario`` or the
steady-spin solve, take the Python path (``sample_scenario`` / :func:`reset_row`), which raises
the same errors as before.

Both paths end in :func:`load`, which applies the batch's task (:func:`use_task`: its constants
row, its weights row and the ripple history's length, all taken from the task at each row's
reset). This module reads and writes the arrays of an ``EpisodeBatch`` but never calls it:
``batch`` imports ``reset``, not the other way round.
"""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np
from numba import njit

from ..physics import FormationParams, perturbed_equilibrium_state
from ..physics.equilibrium import EQ43_RELATIVE_TOL, EQ_OK, perturbed_equilibrium_states
from ..physics.layout import Layout
from ..physics.orbit import time_from_anomaly
from ..physics.reel import LAW_CONSTANT, LAW_SINE
from ..physics.simulate import steps_per_orbit_of
from ..physics.steady_strain import unstretched_from_stretched
from ..physics.topology import inertia_sum, spin_rate_after_inertia_change
from . import core, tasks
from .config import Scenario, TaskConfig, control_steps, validate_scenario
from .rows import FAMILY_STATION_KEEP, FAMILY_TRANSFER, PRM_COL
from .targets import draw_target_lengths

# A scenario as a float row: the fields of ``config.Scenario``, in order.
SCENARIO = Layout(
    "Scenario",
    [
        ("spin_rate", 1),
        ("duration_orbits", 1),
        ("eccentricity", 1),
        ("out_of_plane_rate", 2),
        ("tilt_deg", 1),
        ("spin_rate_error", 2),
        ("stiffness_m", 1),
        ("mass_ratios", 3),
        ("initial_lengths_m", 3),
        ("final_lengths_m", 3),
    ],
)
SCENARIO_COL = SCENARIO.index
# The random numbers of one scenario, in the order ``config.sample_scenario`` draws them: spin,
# duration, eccentricity (uniform); out-of-plane rates (2), tilt, spin errors (2) (normal);
# stiffness, mass ratio (uniform).
DRAWS = Layout(
    "Draws", [("spin", 1), ("tau", 1), ("ecc", 1), ("normal", 5), ("stiff", 1), ("mu1", 1)]
)
DRAW_COL = DRAWS.index
N_HEAD_UNIFORMS, N_NORMALS, N_TAIL_UNIFORMS = 3, 5, 2
# A task's constants as a float row (what scenario draws and row constants read).
TASK_ROW = Layout(
    "TaskRow",
    [
        ("spin_rate_range", 2),
        ("duration_orbits_range", 2),
        ("eccentricity_range", 2),
        ("out_of_plane_rate_std", 1),
        ("tilt_std_deg", 1),
        ("spin_rate_error_scale", 1),
        ("stiffness_m", 1),
        ("stiffness_spread", 1),
        ("mass_ratio_spread", 1),
        ("initial_lengths_m", 3),
        ("final_lengths_m", 3),
        ("settle_orbits", 1),
        ("offset_limit_fraction", 1),
        ("action_scale_factor", 1),
        ("phase_per_step_rad", 1),
        ("control_interval_rad", 1),
        ("max_eta_rad", 1),
        ("success_length_tolerance", 1),
        ("slope_mode", 1),
        ("damping", 1),
        ("family", 1),
    ],
)
TASK_ROW_COL = TASK_ROW.index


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


def task_row(task: TaskConfig) -> np.ndarray:
    """The ``TASK_ROW`` of ``task``."""
    values = {
        name: getattr(task, name)
        for name in TASK_ROW
        if name not in ("max_eta_rad", "slope_mode", "control_interval_rad", "family")
    }
    values["family"] = task.family
    values["control_interval_rad"] = task.control_interval_rad
    values["max_eta_rad"] = math.radians(task.max_out_of_plane_deg)
    values["slope_mode"] = 1.0 if task.action_mode == "value_slope" else 0.0
    row = np.zeros(TASK_ROW.size)
    for name in TASK_ROW:
        row[TASK_ROW[name]] = values[name]
    return row


def scenario_row(scenario: Scenario) -> np.ndarray:
    """The ``SCENARIO`` row of ``scenario``."""
    row = np.empty(SCENARIO.size)
    for name in SCENARIO:
        row[SCENARIO[name]] = getattr(scenario, name)
    return row


def scenario_of(row: list, task: TaskConfig) -> Scenario:
    """The :class:`Scenario` of a ``SCENARIO`` row (a list of floats), unvalidated."""
    return Scenario(
        spin_rate=row[SCENARIO_COL.spin_rate],
        duration_orbits=row[SCENARIO_COL.duration_orbits],
        eccentricity=row[SCENARIO_COL.eccentricity],
        out_of_plane_rate=(
            row[SCENARIO_COL.out_of_plane_rate],
            row[SCENARIO_COL.out_of_plane_rate + 1],
        ),
        tilt_deg=row[SCENARIO_COL.tilt_deg],
        spin_rate_error=(row[SCENARIO_COL.spin_rate_error], row[SCENARIO_COL.spin_rate_error + 1]),
        stiffness_m=row[SCENARIO_COL.stiffness_m],
        mass_ratios=tuple(row[SCENARIO_COL.mass_ratios : SCENARIO_COL.mass_ratios + 3]),
        initial_lengths_m=tuple(
            row[SCENARIO_COL.initial_lengths_m : SCENARIO_COL.initial_lengths_m + 3]
        ),
        final_lengths_m=tuple(row[SCENARIO_COL.final_lengths_m : SCENARIO_COL.final_lengths_m + 3]),
    )


def draw_numbers(rngs, rows: np.ndarray) -> np.ndarray:
    """The random numbers (len(rows), ``DRAWS.size``) of one scenario for each row, from
    ``rngs[row]``, in ``sample_scenario``'s order."""
    out = np.empty((rows.shape[0], DRAWS.size))
    tail = N_HEAD_UNIFORMS + N_NORMALS
    for k, i in enumerate(rows.tolist()):
        rng = rngs[i]
        out[k, :N_HEAD_UNIFORMS] = rng.random(N_HEAD_UNIFORMS)
        out[k, N_HEAD_UNIFORMS:tail] = rng.standard_normal(N_NORMALS)
        out[k, tail:] = rng.random(N_TAIL_UNIFORMS)
    return out


@njit(cache=True, error_model="numpy", inline="always")
def _uniform(u, low, high):
    return low + (high - low) * u  # numpy's Generator.uniform


@njit(cache=True, error_model="numpy")
def scenarios_from_numbers(numbers, task, out):
    """``SCENARIO`` rows ``out`` (N, ...) from the draws ``numbers`` (N, ``DRAWS.size``) of
    :func:`draw_numbers`, as ``config.sample_scenario`` builds them without options."""
    for n in range(numbers.shape[0]):
        d, s = numbers[n], out[n]
        spin = _uniform(
            d[DRAW_COL.spin],
            task[TASK_ROW_COL.spin_rate_range],
            task[TASK_ROW_COL.spin_rate_range + 1],
        )
        s[SCENARIO_COL.spin_rate] = spin
        s[SCENARIO_COL.duration_orbits] = _uniform(
            d[DRAW_COL.tau],
            task[TASK_ROW_COL.duration_orbits_range],
            task[TASK_ROW_COL.duration_orbits_range + 1],
        )
        s[SCENARIO_COL.eccentricity] = _uniform(
            d[DRAW_COL.ecc],
            task[TASK_ROW_COL.eccentricity_range],
            task[TASK_ROW_COL.eccentricity_range + 1],
        )
        for k in range(2):
            s[SCENARIO_COL.out_of_plane_rate + k] = (
                0.0 + task[TASK_ROW_COL.out_of_plane_rate_std] * d[DRAW_COL.normal + k]
            )
        s[SCENARIO_COL.tilt_deg] = 0.0 + task[TASK_ROW_COL.tilt_std_deg] * d[DRAW_COL.normal + 2]
        error_scale = task[TASK_ROW_COL.spin_rate_error_scale] * (1.0 + spin)
        for k in range(2):
            s[SCENARIO_COL.spin_rate_error + k] = error_scale * (
                0.0 + 1.0 * d[DRAW_COL.normal + 3 + k]
            )
        spread = task[TASK_ROW_COL.stiffness_spread]
        s[SCENARIO_COL.stiffness_m] = task[TASK_ROW_COL.stiffness_m] * (
            1.0 + _uniform(d[DRAW_COL.stiff], -spread, spread)
        )
        spread = task[TASK_ROW_COL.mass_ratio_spread]
        mu1 = 1.0 / 3.0 + _uniform(d[DRAW_COL.mu1], -spread, spread)
        s[SCENARIO_COL.mass_ratios] = mu1
        s[SCENARIO_COL.mass_ratios + 1] = 0.5 * (1.0 - mu1)
        s[SCENARIO_COL.mass_ratios + 2] = 0.5 * (1.0 - mu1)
        for j in range(3):
            s[SCENARIO_COL.initial_lengths_m + j] = task[TASK_ROW_COL.initial_lengths_m + j]
            s[SCENARIO_COL.final_lengths_m + j] = task[TASK_ROW_COL.final_lengths_m + j]


@njit(cache=True, error_model="numpy")
def fill_row_constants(scenario, task, prm):
    """The ``prm`` row (``core.PRM``) of a ``SCENARIO`` row under a ``TASK_ROW``: the sine law
    (Eqs 57-58), the offset limit and action scale, the integration step from the fastest mode at
    the shortest reachable lengths and the faster of the initial and final spins (Eq 63)."""
    li = scenario[SCENARIO_COL.initial_lengths_m : SCENARIO_COL.initial_lengths_m + 3]
    lf = scenario[SCENARIO_COL.final_lengths_m : SCENARIO_COL.final_lengths_m + 3]
    mu = scenario[SCENARIO_COL.mass_ratios : SCENARIO_COL.mass_ratios + 3]
    spin, tau = scenario[SCENARIO_COL.spin_rate], scenario[SCENARIO_COL.duration_orbits]
    e, c = scenario[SCENARIO_COL.eccentricity], scenario[SCENARIO_COL.stiffness_m]
    family = int(task[TASK_ROW_COL.family])
    holds = family == FAMILY_STATION_KEEP
    delta = 0.0
    for j in range(3):  # the manoeuvre's size: its largest change, or the held lengths
        delta = max(delta, li[j] if holds else abs(lf[j] - li[j]))
    offset_limit = task[TASK_ROW_COL.offset_limit_fraction] * delta
    inertia0 = inertia_sum(mu, li)
    final_spin = spin_rate_after_inertia_change(spin, inertia0, inertia_sum(mu, lf))
    shortest = np.empty(3)
    for j in range(3):
        short = min(li[j], lf[j])
        shortest[j] = max(short - offset_limit, core.LENGTH_MIN_FACTOR * short)
    fastest_spin = max(abs(spin), abs(final_spin))
    spo = steps_per_orbit_of(
        mu, c, e, shortest, fastest_spin, task[TASK_ROW_COL.phase_per_step_rad]
    )
    prm[PRM_COL.e], prm[PRM_COL.c], prm[PRM_COL.damping] = e, c, task[TASK_ROW_COL.damping]
    for j in range(3):
        prm[PRM_COL.mu + j], prm[PRM_COL.li + j], prm[PRM_COL.lf + j] = mu[j], li[j], lf[j]
    prm[PRM_COL.law_kind], prm[PRM_COL.law_start], prm[PRM_COL.law_span] = (
        LAW_CONSTANT if holds else LAW_SINE,
        0.0,
        2.0 * math.pi * tau,
    )
    prm[PRM_COL.action_scale] = task[TASK_ROW_COL.action_scale_factor] * delta / (4.0 * tau)
    prm[PRM_COL.offset_limit] = offset_limit
    prm[PRM_COL.spin0], prm[PRM_COL.tau] = spin, tau
    prm[PRM_COL.theta_end] = 0.0 + 2 * math.pi * (tau + task[TASK_ROW_COL.settle_orbits])
    prm[PRM_COL.steps_per_orbit] = spo
    prm[PRM_COL.dtheta] = task[TASK_ROW_COL.control_interval_rad]
    prm[PRM_COL.max_eta] = task[TASK_ROW_COL.max_eta_rad]
    prm[PRM_COL.length_tolerance] = task[TASK_ROW_COL.success_length_tolerance]
    prm[PRM_COL.inertia0] = inertia0
    prm[PRM_COL.slope_mode] = task[TASK_ROW_COL.slope_mode]
    prm[PRM_COL.family] = family
    for j in range(3):
        scale = lf[j] - li[j] if family == FAMILY_TRANSFER else delta
        prm[PRM_COL.length_scale + j] = scale
    prm[PRM_COL.gravity_gradient] = 1.0


@njit(cache=True, error_model="numpy")
def load_rows(
    rows, scenarios, task, task_wts, start_pos, start_vel, pos, vel, time, theta, prm, wts, ctrl,
    tally, obs, parts, ripple_hist, codes, work, finite,
):  # fmt: skip
    """Start episode ``scenarios[k]`` from ``start_pos[k]``, ``start_vel[k]`` (3, 3) at perigee
    in batch row ``rows[k]``: row constants of the ``TASK_ROW`` ``task``, its weights row
    ``task_wts``, zero control, fresh tally, first observation; ``finite[k]`` says whether that
    observation is finite."""
    for k in range(rows.shape[0]):
        i = rows[k]
        pos[i] = start_pos[k]
        vel[i] = start_vel[k]
        theta[i] = 0.0
        time[i] = time_from_anomaly(0.0, scenarios[k, SCENARIO_COL.eccentricity])
        fill_row_constants(scenarios[k], task, prm[i])
        wts[i] = task_wts
        ctrl[i] = 0.0
        core.reset_tally(tally[i])
        ripple_hist[i] = 0.0
        parts[i] = 0.0
        codes[i] = core.END_NONE
        finite[k] = core.observe_row(
            pos[i], vel[i], theta[i], prm[i], wts[i], ctrl[i], work[i], obs[i]
        )


@njit(cache=True, error_model="numpy")
def _steady_start_checks(scenarios, task_max_tilt_deg, k, stretched, status, ok):
    """Rows whose draws pass ``validate_scenario``'s tilt check, whose steady spin solved and
    meets Eq 43 with every tether taut (else the Python path raises or warns as before)."""
    for n in range(scenarios.shape[0]):
        c = scenarios[n, SCENARIO_COL.stiffness_m]
        l30 = scenarios[n, SCENARIO_COL.initial_lengths_m + 2]
        implied = unstretched_from_stretched(stretched[n, 2], k[n, 2], c)
        ok[n] = (
            status[n] == EQ_OK
            and abs(scenarios[n, SCENARIO_COL.tilt_deg]) < task_max_tilt_deg
            and abs(implied - l30) <= EQ43_RELATIVE_TOL * l30
            and k[n, 0] > 0.0
            and k[n, 1] > 0.0
            and k[n, 2] > 0.0
        )


def steady_starts(scenarios: np.ndarray, task_max_tilt_deg: float):
    """(pos, vel) (N, 3, 3) of the perturbed orbit-consistent steady spin at perigee of each
    ``SCENARIO`` row (:func:`initial_state`), and which rows are fine (see
    :func:`_steady_start_checks`)."""
    sc = SCENARIO
    pos, vel, k, stretched, status = perturbed_equilibrium_states(
        np.ascontiguousarray(scenarios[:, sc["mass_ratios"]]),
        scenarios[:, SCENARIO_COL.stiffness_m].copy(),
        scenarios[:, SCENARIO_COL.eccentricity].copy(),
        np.ascontiguousarray(scenarios[:, sc["initial_lengths_m"]]),
        scenarios[:, SCENARIO_COL.spin_rate].copy(),
        np.zeros(scenarios.shape[0]),
        np.ascontiguousarray(scenarios[:, sc["spin_rate_error"]]),
        np.ascontiguousarray(scenarios[:, sc["out_of_plane_rate"]]),
        np.radians(scenarios[:, SCENARIO_COL.tilt_deg]),
        True,
    )
    ok = np.empty(scenarios.shape[0], dtype=np.bool_)
    _steady_start_checks(scenarios, task_max_tilt_deg, k, stretched, status, ok)
    return pos, vel, ok


def load(batch, rows: np.ndarray, scenarios: np.ndarray, task: TaskConfig, pos, vel) -> None:
    """Load ``SCENARIO`` rows ``scenarios`` with starts ``pos``, ``vel`` into batch ``rows``,
    under ``task`` (:func:`use_task`)."""
    use_task(batch, task)
    if rows.size:
        fit_ripple_history(
            batch, int(control_steps(scenarios[:, SCENARIO_COL.duration_orbits], task).max())
        )
    finite = np.empty(rows.shape[0], dtype=np.bool_)
    load_rows(
        rows, scenarios, batch.task_row, batch.task_weights, pos, vel, batch.pos, batch.vel,
        batch.time, batch.theta, batch.prm, batch.wts, batch.ctrl, batch.tally, batch.obs,
        batch.parts, batch.ripple_hist, batch.codes, batch.work, finite,
    )  # fmt: skip
    if not finite.all():
        bad = int(rows[np.flatnonzero(~finite)[0]])
        raise FloatingPointError(
            f"the initial observation of {batch.scenarios[bad]!r} is not finite"
        )


def reset_row(batch, i: int, scenario: Scenario, task: TaskConfig) -> None:
    """Load ``scenario`` into row ``i`` of ``batch`` and compute its first observation (the
    Python path of reset options; sampled resets take :func:`reset_rows`)."""
    _, state = initial_state(scenario, task.damping)
    batch.scenarios[i] = scenario
    load(
        batch,
        np.array([i]),
        scenario_row(scenario)[None],
        task,
        # writable copies: the state's read-only arrays would compile load_rows a second time
        np.array(state.position_m)[None],
        np.array(state.velocity)[None],
    )


def reset_rows(batch, rows: np.ndarray, rngs, task: TaskConfig) -> None:
    """Start a new sampled episode (no reset options) in each of ``rows`` of ``batch``, drawing
    from ``rngs[row]``: ``sample_scenario`` then :func:`reset_row` for every row, compiled."""
    rows = np.asarray(rows, dtype=np.int64)
    if rows.size == 0:
        return
    use_task(batch, task)
    scenarios = np.empty((rows.shape[0], SCENARIO.size))
    scenarios_from_numbers(draw_numbers(rngs, rows), batch.task_row, scenarios)
    if task.manoeuvre == "reconfigure":  # after the other numbers, as ``sample_scenario``
        final = SCENARIO["final_lengths_m"]
        for k, i in enumerate(rows.tolist()):
            scenarios[k, final] = draw_target_lengths(rngs[i], task)
    pos, vel, ok = steady_starts(scenarios, task.max_out_of_plane_deg)
    values = scenarios.tolist()
    for k, i in enumerate(rows.tolist()):
        batch.scenarios[i] = scenario_of(values[k], task)
    if not ok.all():  # the Python path raises (or warns) as it did
        for k in np.flatnonzero(~ok):
            reset_row(batch, int(rows[k]), _validated(batch.scenarios[rows[k]], task), task)
        rows, scenarios, pos, vel = rows[ok], scenarios[ok], pos[ok], vel[ok]
    load(batch, rows, scenarios, task, pos, vel)


def use_task(batch, task: TaskConfig) -> None:
    """Make ``task`` the batch's task, for the rows reset from now on: its ``TASK_ROW`` and its
    weights row (each row keeps its episode's until its reset). A scenario curriculum sets a new
    ``TaskConfig`` on the env between resets; one that would change the observation or action
    space is refused (the spaces are fixed when the env is made)."""
    if batch.task is task:
        return
    if not isinstance(task, TaskConfig):
        raise TypeError(f"task must be a TaskConfig, got {type(task).__name__}: {task!r}")
    old, new = _spaces_of(batch.task), _spaces_of(task)
    if old != new:
        raise ValueError(
            f"task: the new task changes the spaces (observation size, action size) from {old} "
            f"to {new} (action_mode {batch.task.action_mode!r} -> {task.action_mode!r}, version "
            f"{batch.task.version} -> {task.version}); they are fixed when the env is made, so "
            f"make a new env for this task"
        )
    batch.task_row = task_row(task)
    batch.task_weights = task_weights(task)
    batch.task = task


def _spaces_of(task: TaskConfig) -> tuple:
    """What fixes the spaces: (observation size, action size), and the manoeuvre when it is not a
    transfer (its own fields have a meaning, not only a size)."""
    spaces = (core.obs_size(task.action_dim, task.version, task.family), task.action_dim)
    return spaces if task.family == 0 else (*spaces, task.manoeuvre)


def task_weights(task: TaskConfig) -> np.ndarray:
    """The compiled weights row of ``task`` (``tasks.WEIGHTS``)."""
    return tasks.task_weights_row(task.version, task.reward, task.control_interval_deg)


def fit_ripple_history(batch, steps: int) -> None:
    """Grow the per-step ripple history (for the episode's median ripple) to at least ``steps`` +
    1 entries; reset options and curricula can lengthen episodes beyond the task's range."""
    if batch.ripple_hist.shape[1] <= steps:
        grown = np.zeros((batch.ripple_hist.shape[0], steps + 1))
        grown[:, : batch.ripple_hist.shape[1]] = batch.ripple_hist
        batch.ripple_hist = grown


def _validated(scenario: Scenario, task: TaskConfig) -> Scenario:
    return validate_scenario(asdict(scenario), task)
