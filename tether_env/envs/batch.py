"""Python side of the functional core: scenario -> initial row, batched steps, episode metrics."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..physics import FormationParams, perturbed_equilibrium_state
from ..physics.kernel import N_STATS
from . import core, reset, tasks
from .config import Scenario, TaskConfig
from .metrics import metrics_dict, metrics_table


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
    wts: np.ndarray
    ctrl: np.ndarray
    tally: np.ndarray
    istats: np.ndarray
    obs: np.ndarray
    parts: np.ndarray
    ripple_hist: np.ndarray
    codes: np.ndarray
    scenarios: list
    work: np.ndarray
    steps: np.ndarray
    task_row: np.ndarray  # the task's constants (``reset.TASK_ROW``)

    @property
    def rows(self) -> tuple:
        """The row arrays in the order the compiled step takes them (``core.step_batch_*``)."""
        return (
            self.pos,
            self.vel,
            self.time,
            self.theta,
            self.prm,
            self.wts,
            self.ctrl,
            self.tally,
            self.istats,
            self.obs,
            self.parts,
            self.ripple_hist,
            self.work,
            self.steps,
        )

    @classmethod
    def allocate(cls, n: int, task: TaskConfig) -> EpisodeBatch:
        max_steps = max_episode_steps(task)
        return cls(
            pos=np.zeros((n, 3, 3)),
            vel=np.zeros((n, 3, 3)),
            time=np.zeros(n),
            theta=np.zeros(n),
            prm=np.zeros((n, core.N_PRM)),
            wts=np.tile(
                tasks.task_weights_row(task.version, task.reward, task.control_interval_deg),
                (n, 1),
            ),
            ctrl=np.zeros((n, core.N_CTRL)),
            tally=np.zeros((n, core.N_TALLY)),
            istats=np.zeros((n, N_STATS)),
            obs=np.zeros((n, core.obs_size(task.action_dim, task.version))),
            parts=np.zeros((n, core.N_REWARD)),
            ripple_hist=np.zeros((n, max_steps + 1)),
            codes=np.zeros(n, dtype=np.int64),
            scenarios=[None] * n,
            work=np.zeros((n, core.N_ROW_WORK)),
            steps=np.zeros((n, 1), dtype=np.int64),
            task_row=reset.task_row(task),
        )

    def reset_row(self, i: int, scenario: Scenario, task: TaskConfig) -> None:
        """Load ``scenario`` into row ``i`` and compute its first observation (the Python path of
        reset options; sampled resets take :func:`tether_env.envs.reset.reset_rows`)."""
        _, state = initial_state(scenario, task.damping)
        self._fit_ripple_history(episode_steps(scenario, task))
        self.scenarios[i] = scenario
        reset.load(
            self,
            np.array([i]),
            reset.scenario_row(scenario)[None],
            task,
            state.position_m[None],
            state.velocity[None],
        )

    def reset_rows(self, rows: np.ndarray, rngs, task: TaskConfig) -> None:
        """Start a sampled episode (no options) in each of ``rows``, drawing from ``rngs[row]``:
        ``sample_scenario`` then :meth:`reset_row` for each row, in one compiled pass."""
        reset.reset_rows(self, rows, rngs, task)

    def _fit_ripple_history(self, steps: int) -> None:
        """Grow the per-step ripple history (for the episode's median ripple) to ``steps`` + 1
        entries; reset options and curricula can lengthen episodes beyond the task's range."""
        if self.ripple_hist.shape[1] <= steps:
            grown = np.zeros((self.ripple_hist.shape[0], steps + 1))
            grown[:, : self.ripple_hist.shape[1]] = self.ripple_hist
            self.ripple_hist = grown

    def step(self, action: np.ndarray, active: np.ndarray, parallel: bool) -> None:
        """Advance the ``active`` rows by one control interval (in place)."""
        fn = core.step_batch_parallel if parallel else core.step_batch_serial
        fn(*self.rows, action, self.codes, active)

    def episode_metrics(self, i: int) -> dict:
        """End-of-episode metrics of row ``i`` (see the env docstring, 'Info'): the compiled
        :func:`tether_env.envs.metrics.metrics_rows`, the vector env's source too."""
        return metrics_dict(metrics_table(self, np.array([i]))[0])


def _steps(duration_orbits: float, task: TaskConfig) -> int:
    orbits = duration_orbits + task.settle_orbits
    return int(math.ceil(orbits * 360.0 / task.control_interval_deg)) + 1


def max_episode_steps(task: TaskConfig) -> int:
    """Upper bound on control steps per episode for ``task``'s scenario range."""
    return _steps(task.duration_orbits_range[1], task)


def episode_steps(scenario: Scenario, task: TaskConfig) -> int:
    """Upper bound on the control steps of one episode of ``scenario``."""
    return _steps(scenario.duration_orbits, task)


def row_constants(scenario: Scenario, task: TaskConfig) -> np.ndarray:
    """The ``prm`` row of a scenario (:func:`tether_env.envs.reset.fill_row_constants`)."""
    row = np.zeros(core.N_PRM)
    reset.fill_row_constants(reset.scenario_row(scenario), reset.task_row(task), row)
    return row
