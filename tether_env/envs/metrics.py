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

from ..physics.frames import KINEMATICS, N_KINEMATICS, formation_kinematics
from ..physics.layout import Layout
from ..physics.topology import inertia_sum, spin_rate_after_inertia_change
from . import core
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
M = METRICS.index
METRIC_TYPES = {name: kind for name, _, kind in _FIELDS}
_DTYPES = {bool: np.bool_, float: np.float64, int: np.int64}
KIN = KINEMATICS.index
P, T = core.P, core.T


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
        steps = int(tal[T.steps])
        code = codes[i]
        formation_kinematics(pos[i], vel[i], theta[i], row[P.e], row[P.mu : P.mu + 3], kin)
        final_inertia = inertia_sum(row[P.mu : P.mu + 3], row[P.lf : P.lf + 3])
        o[M.is_success] = 1.0 if succeeded(row, tal, lengths, code) else 0.0
        o[M.slack_fraction] = tal[T.slack_evals] / max(tal[T.evals], 1.0)
        o[M.max_strain] = np.max(tal[T.max_strain : T.max_strain + 3])  # NaN propagates
        o[M.min_strain] = np.min(tal[T.min_strain : T.min_strain + 3])
        o[M.ripple] = np.median(ripple_hist[i, : max(steps, 1)])
        o[M.final_length_error_m] = err_m
        o[M.final_length_error_relative] = err_rel
        o[M.final_lengths_m : M.final_lengths_m + 3] = lengths
        o[M.final_spin_rate] = kin[KIN.beta1_rate]
        o[M.predicted_final_spin_rate] = spin_rate_after_inertia_change(
            row[P.spin0], row[P.inertia0], final_inertia
        )
        o[M.collapsed] = 1.0 if math.isfinite(tal[T.collapse_anomaly]) else 0.0
        o[M.termination_reason] = code
        o[M.episode_steps] = steps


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
