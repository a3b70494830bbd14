"""Python side of the functional core: the batch's arrays, batched steps, episode metrics.

Resets (scenario -> initial row, both paths) are :mod:`.reset`'s; this module calls it, never the
other way round.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..physics.kernel import N_STATS
from . import core, reset
from .config import Scenario, TaskConfig, max_episode_steps
from .metrics import metrics_dict, metrics_table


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
    task: TaskConfig  # the task of the rows reset from now on (``reset.use_task``)
    task_row: np.ndarray  # its constants (``reset.TASK_ROW``)
    task_weights: np.ndarray  # its weights row (``tasks.WEIGHTS``), copied into ``wts`` at a reset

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
            wts=np.tile(reset.task_weights(task), (n, 1)),
            ctrl=np.zeros((n, core.N_CTRL)),
            tally=np.zeros((n, core.N_TALLY)),
            istats=np.zeros((n, N_STATS)),
            obs=np.zeros((n, core.obs_size(task.action_dim, task.version, task.family))),
            parts=np.zeros((n, core.N_REWARD)),
            ripple_hist=np.zeros((n, max_steps + 1)),
            codes=np.zeros(n, dtype=np.int64),
            scenarios=[None] * n,
            work=np.zeros((n, core.N_ROW_WORK)),
            steps=np.zeros((n, 1), dtype=np.int64),
            task=task,
            task_row=reset.task_row(task),
            task_weights=reset.task_weights(task),
        )

    def reset_row(self, i: int, scenario: Scenario, task: TaskConfig) -> None:
        """Load ``scenario`` into row ``i`` and compute its first observation (the Python path of
        reset options; :func:`tether_env.envs.reset.reset_row`)."""
        reset.reset_row(self, i, scenario, task)

    def reset_rows(self, rows: np.ndarray, rngs, task: TaskConfig) -> None:
        """Start a sampled episode (no options) in each of ``rows``, drawing from ``rngs[row]``:
        ``sample_scenario`` then :meth:`reset_row` for each row, in one compiled pass."""
        reset.reset_rows(self, rows, rngs, task)

    def step(self, action: np.ndarray, active: np.ndarray, parallel: bool) -> None:
        """Advance the ``active`` rows by one control interval (in place)."""
        fn = core.step_batch_parallel if parallel else core.step_batch_serial
        fn(*self.rows, action, self.codes, active)

    def episode_metrics(self, i: int) -> dict:
        """End-of-episode metrics of row ``i`` (see the env docstring, 'Info'): the compiled
        :func:`tether_env.envs.metrics.metrics_rows`, the vector env's source too."""
        return metrics_dict(metrics_table(self, np.array([i]))[0])


def row_constants(scenario: Scenario, task: TaskConfig) -> np.ndarray:
    """The ``prm`` row of a scenario (:func:`tether_env.envs.reset.fill_row_constants`)."""
    row = np.zeros(core.N_PRM)
    reset.fill_row_constants(reset.scenario_row(scenario), reset.task_row(task), row)
    return row
