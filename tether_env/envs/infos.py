"""The infos of a row of an episode batch, built once for the single and the vector env.

Three infos, each of one row of :class:`~tether_env.envs.batch.EpisodeBatch`:

* :func:`reset_info` - what ``reset`` returns: ``{"scenario": Scenario}``;
* :func:`step_info` - every step: ``cost``, ``slack_fraction_step`` and ``reward_<term>`` (the
  terms of :data:`~tether_env.envs.rows.REWARD_NAMES`, which sum to the reward);
* :func:`last_info` - the step that ends an episode: the step info and :func:`episode_info`
  (``is_success``, ``termination_reason``, ...; the compiled :mod:`~tether_env.envs.metrics`).

The single env returns them as dicts of scalars. The vector env batches them as Gymnasium does
(``VectorEnv._add_info``: an array per key with a ``_key`` mask), built from whole columns for all
the rows concerned at once (:func:`batched_reset_info`, :func:`batched_step_info`,
:func:`batched_last_info`), equal to ``_add_info`` row by row (tested) at a fraction of the cost.
:func:`unbatched` is the inverse, in one pass over the keys: the list of the sub-envs' infos (what
the SB3 adapter returns); :func:`row_info` is one sub-env's.
"""

from __future__ import annotations

from itertools import repeat
from typing import Any

import numpy as np

from ..physics.kernel import STAT_COL
from .batch import EpisodeBatch
from .metrics import batched_metrics, metrics_dict, metrics_table
from .rows import REWARD, REWARD_NAMES

STEP_KEYS = ("cost", "slack_fraction_step", *(f"reward_{name}" for name in REWARD_NAMES))
_STEP_MASK_KEYS = tuple(f"_{key}" for key in STEP_KEYS)
assert list(REWARD) == list(REWARD_NAMES) and REWARD.size == len(REWARD_NAMES)  # one column each


def reset_info(batch: EpisodeBatch, i: int) -> dict[str, Any]:
    """The info ``reset`` returns for row ``i``: the episode's :class:`Scenario`."""
    return {"scenario": batch.scenarios[i]}


def batched_reset_info(batch: EpisodeBatch, rows) -> dict[str, np.ndarray]:
    """:func:`reset_info` of ``rows``, batched as ``VectorEnv._add_info`` batches it (an object
    array, None elsewhere, and its mask; no key when ``rows`` is empty)."""
    if len(rows) == 0:
        return {}
    scenarios = np.full(len(batch.scenarios), None, dtype=object)
    mask = np.zeros(len(batch.scenarios), dtype=np.bool_)
    for i in rows:
        scenarios[i] = batch.scenarios[i]
    mask[rows] = True
    return {"scenario": scenarios, "_scenario": mask}


def step_table(batch: EpisodeBatch, rows=slice(None)) -> np.ndarray:
    """The per-step info of ``rows``: a float64 array (len(STEP_KEYS), number of rows), one line
    per key of :data:`STEP_KEYS` in that order.

    ``cost`` is 1 when any substep of the interval had a slack tether, ``slack_fraction_step`` the
    fraction of such substeps; ``reward_<term>`` is this step's reward term.
    """
    istats, parts = batch.istats[rows], batch.parts[rows]
    table = np.empty((len(STEP_KEYS), parts.shape[0]))
    np.divide(
        istats[:, STAT_COL.slack_evals], np.maximum(istats[:, STAT_COL.evals], 1.0), out=table[1]
    )
    table[0] = table[1] > 0.0
    table[2:] = parts.T  # the reward terms in REWARD_NAMES order (rows.REWARD)
    return table


def step_info(batch: EpisodeBatch, i: int) -> dict[str, float]:
    """The per-step info of row ``i`` as floats (see :func:`step_table`)."""
    return dict(zip(STEP_KEYS, step_table(batch, slice(i, i + 1))[:, 0].tolist(), strict=True))


def episode_info(batch: EpisodeBatch, i: int) -> dict[str, Any]:
    """The end-of-episode metrics of row ``i`` (``EpisodeBatch.episode_metrics``)."""
    return batch.episode_metrics(i)


def batched_episode_info(batch: EpisodeBatch, rows) -> dict[str, np.ndarray]:
    """:func:`episode_info` of ``rows``, batched (:func:`~tether_env.envs.metrics.batched_metrics`,
    one compiled pass)."""
    return batched_metrics(batch, rows, batch.codes.shape[0])


def last_info(batch: EpisodeBatch, i: int) -> dict[str, Any]:
    """The info of the step that ends row ``i``'s episode: step info and episode metrics."""
    return {**step_info(batch, i), **episode_info(batch, i)}


def batched_last_info(batch: EpisodeBatch, rows) -> dict[str, np.ndarray]:
    """:func:`last_info` of ``rows``, batched: step info and episode metrics (no key when
    ``rows`` is empty)."""
    if len(rows) == 0:
        return {}
    has_info = np.zeros(batch.codes.shape[0], dtype=np.bool_)
    has_info[rows] = True
    return {**batched_step_info(batch, has_info), **batched_episode_info(batch, rows)}


def step_infos(batch: EpisodeBatch) -> list[dict[str, float]]:
    """:func:`step_info` of every row, as a list (what the SB3 adapter returns), from one table."""
    columns = step_table(batch).T.tolist()
    return list(map(dict, map(zip, repeat(STEP_KEYS, len(columns)), columns)))  # at C speed


def last_infos(batch: EpisodeBatch, rows: list[int]) -> list[dict[str, Any]]:
    """:func:`last_info` of each of ``rows``, as a list, from one table of each kind."""
    index = np.asarray(rows, dtype=np.int64)
    steps = step_table(batch, index).T.tolist()
    metrics = metrics_table(batch, index)
    return [
        {**dict(zip(STEP_KEYS, step, strict=True)), **metrics_dict(row)}
        for step, row in zip(steps, metrics, strict=True)
    ]


def batched_step_info(batch: EpisodeBatch, has_info: np.ndarray) -> dict[str, np.ndarray]:
    """:func:`step_info` of the rows where ``has_info`` is set, batched as Gymnasium's
    ``VectorEnv._add_info`` batches it row by row (0 elsewhere, a ``_key`` mask per key; no key
    when no row has it)."""
    every = has_info.all()
    if not every and not has_info.any():
        return {}
    table = step_table(batch)
    if not every:
        table[:, ~has_info] = 0.0
    infos: dict[str, np.ndarray] = dict(zip(STEP_KEYS, table, strict=True))
    for mask_key in _STEP_MASK_KEYS:
        infos[mask_key] = has_info.copy()
    return infos


def unbatched(infos: dict[str, Any], num_envs: int) -> list[dict[str, Any]]:
    """The info of each of ``num_envs`` sub-envs out of batched ``infos`` (the inverse of
    ``_add_info``) in one pass over the keys: each key whose ``_key`` mask is set for the sub-env,
    nested dicts (``final_info``) unbatched too. Numbers come back as Python scalars (as the single
    env gives them), arrays of more dimensions and object arrays as their entries. Keys with the
    same mask (the step info's) are assigned together, row by row."""
    groups: dict[bytes, tuple[list, list, list]] = {}  # mask -> (rows, keys, entries per key)
    for key, value in infos.items():
        if key[0] == "_":
            continue
        mask = infos.get(f"_{key}")
        if mask is None:  # a key without a mask (not Gymnasium's batching): every row has it
            mask = np.ones(num_envs, dtype=np.bool_)
        if isinstance(value, dict):
            entries = unbatched(value, num_envs)
        elif value.ndim == 1 and value.dtype != object:
            entries = value.tolist()
        else:
            entries = value
        rows_of = mask.tobytes()
        group = groups.get(rows_of)
        if group is None:
            group = groups[rows_of] = (np.flatnonzero(mask).tolist(), [], [])
        group[1].append(key)
        group[2].append(entries)
    out: list[dict[str, Any]] | None = None
    for rows, keys, columns in groups.values():
        if len(rows) == num_envs and out is None:  # the first group has every row: build them
            out = [dict(zip(keys, values, strict=True)) for values in zip(*columns, strict=True)]
            continue
        if out is None:
            out = [{} for _ in range(num_envs)]
        for i in rows:
            out[i].update(zip(keys, [column[i] for column in columns], strict=True))
    return out if out is not None else [{} for _ in range(num_envs)]


def row_info(infos: dict[str, Any], i: int) -> dict[str, Any]:
    """The info of sub-env ``i`` out of batched ``infos`` (:func:`unbatched`)."""
    masks = [v for k, v in infos.items() if k.startswith("_")]
    if not masks:
        return {}
    return unbatched(infos, masks[0].shape[0])[i]
