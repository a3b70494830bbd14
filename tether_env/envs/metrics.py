"""End-of-episode metrics, compiled: one pass over the rows that ended, for both envs.

:func:`metrics_rows` is the one definition of the episode metrics (``is_success``,
``slack_fraction``, ..., the env docstring's 'Info' at the end); the single env reads its one row
as a dict (:func:`metrics_dict`, through ``EpisodeBatch.episode_metrics``) and the vector env
reads all its ended rows at once as Gymnasium-batched arrays (:func:`batched_metrics`).

Each metric is a column (or three, ``final_lengths_m``) of the float row :data:`METRICS`; its
Python type in an info is :data:`METRIC_TYPES` (bool, float, int, the reason string for the end
code, or a float64 array).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..physics.frames import KINEMATICS_COL, N_KINEMATICS, formation_kinematics
from ..physics.layout import Layout
from ..physics.topology import inertia_sum, spin_rate_after_inertia_change
from . import core
from .rows import PRM_COL, TALLY_COL
from .tasks.common import final_length_error, succeeded

# The metrics of an episode, in the order of the info: name -> (columns, type in the info).
_FIELDS = (
    ("is_success", 1, bool),
    ("slack_fraction", 1, float),
    ("max_strain", 1, float),
    ("min_strain", 1, float),
    ("ripple", 1, float),  # median of the per-step ripple rho
    ("final_length_error_m", 1, float),
    ("final_length_error_relative", 1, float),
    ("final_lengths_m", 3, np.ndarray),
    ("final_spin_rate", 1, float),
    ("predicted_final_spin_rate", 1, float),  # Eq 63
    ("collapsed", 1, bool),
    ("termination_reason", 1, str),  # the end code; the info holds core.END_REASONS[code]
    ("episode_steps", 1, int),
)
METRICS = Layout("Metrics", [(name, width) for name, width, _ in _FIELDS])
METRIC_COL = METRICS.index
METRIC_TYPES = {name: kind for name, _, kind in _FIELDS}
_DTYPES = {bool: np.bool_, float: np.float64, int: np.int64}


@njit(cache=True, error_model="numpy")
def metrics_rows(rows, pos, vel, theta, prm, ctrl, tally, ripple_hist, codes, out):
    """The ``METRICS`` row ``out[k]`` of batch row ``rows[k]`` at the end of its episode.

    Final lengths are the law plus offset at the last anomaly, the final spin is beta'_1 of the
    last state, the predicted one Eq 63 (``analysis.spin_rate_after_length_change``) from the
    row's constants, unvalidated; ``ripple`` is the median of the per-step ripple history.
    """
    lengths, rates = np.empty(3), np.empty(3)
    kin = np.empty(N_KINEMATICS)
    for k in range(rows.shape[0]):
        i = rows[k]
        row, tal, o = prm[i], tally[i], out[k]
        core.unstretched_lengths(row, ctrl[i], theta[i], lengths, rates)
        err_m, err_rel, _ = final_length_error(row, lengths)
        steps = int(tal[TALLY_COL.steps])
        code = codes[i]
        formation_kinematics(
            pos[i], vel[i], theta[i], row[PRM_COL.e], row[PRM_COL.mu : PRM_COL.mu + 3], kin
        )
        final_inertia = inertia_sum(
            row[PRM_COL.mu : PRM_COL.mu + 3], row[PRM_COL.lf : PRM_COL.lf + 3]
        )
        o[METRIC_COL.is_success] = 1.0 if succeeded(row, tal, lengths, code) else 0.0
        o[METRIC_COL.slack_fraction] = tal[TALLY_COL.slack_evals] / max(tal[TALLY_COL.evals], 1.0)
        o[METRIC_COL.max_strain] = np.max(
            tal[TALLY_COL.max_strain : TALLY_COL.max_strain + 3]
        )  # NaN propagates
        o[METRIC_COL.min_strain] = np.min(tal[TALLY_COL.min_strain : TALLY_COL.min_strain + 3])
        o[METRIC_COL.ripple] = np.median(ripple_hist[i, : max(steps, 1)])
        o[METRIC_COL.final_length_error_m] = err_m
        o[METRIC_COL.final_length_error_relative] = err_rel
        o[METRIC_COL.final_lengths_m : METRIC_COL.final_lengths_m + 3] = lengths
        o[METRIC_COL.final_spin_rate] = kin[KINEMATICS_COL.beta1_rate]
        o[METRIC_COL.predicted_final_spin_rate] = spin_rate_after_inertia_change(
            row[PRM_COL.spin0], row[PRM_COL.inertia0], final_inertia
        )
        o[METRIC_COL.collapsed] = 1.0 if math.isfinite(tal[TALLY_COL.collapse_anomaly]) else 0.0
        o[METRIC_COL.termination_reason] = code
        o[METRIC_COL.episode_steps] = steps


def metrics_table(batch, rows: np.ndarray) -> np.ndarray:
    """The ``METRICS`` rows (len(rows), METRICS.size) of ``rows`` of an ``EpisodeBatch``."""
    rows = np.asarray(rows, dtype=np.int64)
    out = np.empty((rows.shape[0], METRICS.size))
    metrics_rows(
        rows, batch.pos, batch.vel, batch.theta, batch.prm, batch.ctrl, batch.tally,
        batch.ripple_hist, batch.codes, out,
    )  # fmt: skip
    return out


def _column(table: np.ndarray, name: str) -> np.ndarray:
    columns = METRICS[name]
    return table[:, columns] if METRICS.width(name) > 1 else table[:, columns.start]


def _as_info(name: str, column: np.ndarray):
    """A metric's column as the values of its info type (a list, or an array of arrays)."""
    kind = METRIC_TYPES[name]
    if kind is np.ndarray:
        return column
    if kind is str:
        return [core.END_REASONS[int(c)] for c in column.tolist()]
    if kind is bool:
        return (column != 0.0).tolist()
    if kind is int:
        return column.astype(np.int64).tolist()
    return column.tolist()


def metrics_dict(table_row: np.ndarray) -> dict:
    """The episode-metrics info of one ``METRICS`` row (see the env docstring, 'Info')."""
    table = table_row[None]
    out = {}
    for name in METRICS:
        value = _as_info(name, _column(table, name))[0]
        out[name] = value.copy() if METRIC_TYPES[name] is np.ndarray else value
    return out


def batched_metrics(batch, rows: np.ndarray, num_envs: int) -> dict[str, np.ndarray]:
    """The episode metrics of ``rows`` batched as Gymnasium's ``VectorEnv._add_info`` batches the
    single env's dicts row by row: per key an array (zeros, or None for strings, elsewhere) and a
    ``_key`` mask; no key when ``rows`` is empty."""
    if len(rows) == 0:
        return {}
    table = metrics_table(batch, rows)
    mask = np.zeros(num_envs, dtype=np.bool_)
    mask[rows] = True
    infos: dict[str, np.ndarray] = {}
    for name in METRICS:
        kind = METRIC_TYPES[name]
        column = _column(table, name)
        if kind is np.ndarray:
            array = np.zeros((num_envs, column.shape[1]))
            array[rows] = column
        elif kind is str:
            array = np.full(num_envs, None, dtype=object)
            array[rows] = _as_info(name, column)
        else:  # bool, float64 or int64, as _add_info makes them of bool, float and int
            array = np.zeros(num_envs, dtype=_DTYPES[kind])
            array[rows] = column
        infos[name], infos[f"_{name}"] = array, mask.copy()
    return infos
