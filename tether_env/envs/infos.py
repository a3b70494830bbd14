"""The infos of a row of an episode batch, built once for the single and the vector env.

Three infos, each of one row of :class:`~tether_env.envs.batch.EpisodeBatch`:

* :func:`reset_info` - what ``reset`` returns: ``{"scenario": Scenario}``;
* :func:`step_info` - every step: ``cost``, ``slack_fraction_step`` and ``reward_<term>`` (the
  terms of :data:`~tether_env.envs.rows.REWARD_NAMES`, which sum to the reward);
* :func:`last_info` - the step that ends an episode: the step info and :func:`episode_info`
  (``is_success``, ``termination_reason``, ...; ``EpisodeBatch.episode_metrics``).

The single env returns them as dicts of scalars. The vector env batches them as Gymnasium does
(``VectorEnv._add_info``: an array per key with a ``_key`` mask), except the per-step info, which
every active row has on every step: :func:`batched_step_info` builds it from whole columns, equal to
``_add_info`` row by row (tested) at a fraction of the cost. :func:`row_info` is the inverse: the
info of one sub-env out of batched infos.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..physics.kernel import S
from .batch import EpisodeBatch
from .rows import REWARD, REWARD_NAMES

STEP_KEYS = ("cost", "slack_fraction_step", *(f"reward_{name}" for name in REWARD_NAMES))
assert list(REWARD) == list(REWARD_NAMES) and REWARD.size == len(REWARD_NAMES)  # one column each


def reset_info(batch: EpisodeBatch, i: int) -> dict[str, Any]:
    """The info ``reset`` returns for row ``i``: the episode's :class:`Scenario`."""
    return {"scenario": batch.scenarios[i]}


def step_table(batch: EpisodeBatch, rows=slice(None)) -> np.ndarray:
    """The per-step info of ``rows``: a float64 array (len(STEP_KEYS), number of rows), one line
    per key of :data:`STEP_KEYS` in that order.

    ``cost`` is 1 when any substep of the interval had a slack tether, ``slack_fraction_step`` the
    fraction of such substeps; ``reward_<term>`` is this step's reward term.
    """
    istats, parts = batch.istats[rows], batch.parts[rows]
    table = np.empty((len(STEP_KEYS), parts.shape[0]))
    np.divide(istats[:, S.slack_evals], np.maximum(istats[:, S.evals], 1.0), out=table[1])
    table[0] = table[1] > 0.0
    table[2:] = parts.T  # the reward terms in REWARD_NAMES order (rows.REWARD)
    return table


def step_info(batch: EpisodeBatch, i: int) -> dict[str, float]:
    """The per-step info of row ``i`` as floats (see :func:`step_table`)."""
    return dict(zip(STEP_KEYS, step_table(batch, slice(i, i + 1))[:, 0].tolist(), strict=True))


def episode_info(batch: EpisodeBatch, i: int) -> dict[str, Any]:
    """The end-of-episode metrics of row ``i`` (``EpisodeBatch.episode_metrics``)."""
    return batch.episode_metrics(i)


def last_info(batch: EpisodeBatch, i: int) -> dict[str, Any]:
    """The info of the step that ends row ``i``'s episode: step info and episode metrics."""
    return {**step_info(batch, i), **episode_info(batch, i)}


def batched_step_info(batch: EpisodeBatch, has_info: np.ndarray) -> dict[str, np.ndarray]:
    """:func:`step_info` of the rows where ``has_info`` is set, batched as Gymnasium's
    ``VectorEnv._add_info`` batches it row by row (0 elsewhere, a ``_key`` mask per key; no key
    when no row has it)."""
    if not has_info.any():
        return {}
    table = step_table(batch)
    if not has_info.all():
        table[:, ~has_info] = 0.0
    infos: dict[str, np.ndarray] = dict(zip(STEP_KEYS, table, strict=True))
    for key in STEP_KEYS:
        infos[f"_{key}"] = has_info.copy()
    return infos


def row_info(infos: dict[str, Any], i: int) -> dict[str, Any]:
    """The info of sub-env ``i`` out of batched ``infos`` (the inverse of ``_add_info``): each key
    whose ``_key`` mask is set for ``i``, nested dicts (``final_info``) unbatched too."""
    out: dict[str, Any] = {}
    for key, value in infos.items():
        mask = infos.get(f"_{key}")
        if key.startswith("_") or (mask is not None and not mask[i]):
            continue
        out[key] = row_info(value, i) if isinstance(value, dict) else value[i]
    return out
