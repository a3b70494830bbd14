"""Where ARS's perturbations may move (:class:`agents.ars.ARS`): the late stage's subspace
(``subspace``) and the tied search (``tied_groups``), their settings checked, and their
directions as vectors of the policy's parameters.

Every direction here is a move of the linear policy's raw-unit function: action j moves by
(x_k - c) / s for the raw observation field x_k, expressed in the standardised coordinates the
policy acts in (W_jk += sigma_k / s, b_j += (mu_k - c) / s, with mu, sigma the statistics
VecNormalize applies). The preserved statistics' refits keep the raw-unit function, so a stage
or a tie defined in raw units survives them.
"""

from __future__ import annotations

import numpy as np
import torch as th

SUBSPACE_KEYS = ("from", "fields", "delta_std", "learning_rate")
# the stage's step rules: the learning rate along the estimated gradient's direction (``rms``),
# or Adam on the estimated gradient in the stage's coordinates (``adam``)
SUBSPACE_STEPS = ("rms", "adam")


def check_subspace(subspace: dict | None) -> dict | None:
    """The ``subspace`` stage's settings checked, as a plain dict (None: no stage)."""
    if subspace is None:
        return None
    if not isinstance(subspace, dict) or not set(SUBSPACE_KEYS) <= set(subspace) <= {
        *SUBSPACE_KEYS,
        "step",
    }:
        raise ValueError(
            f"subspace must be a mapping with exactly the keys {list(SUBSPACE_KEYS)} (and "
            f"optionally step), got {subspace!r}"
        )
    step = subspace.get("step", "rms")
    if step not in SUBSPACE_STEPS:
        raise ValueError(f"subspace step must be one of {list(SUBSPACE_STEPS)}, got {step!r}")
    start, fields = subspace["from"], subspace["fields"]
    if isinstance(start, bool) or not isinstance(start, int | np.integer) or start < 0:
        raise ValueError(f"subspace from (env steps) must be a whole number >= 0, got {start!r}")
    if (
        not isinstance(fields, list | tuple)
        or not fields
        or any(isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 0 for k in fields)
        or len(set(fields)) != len(fields)
    ):
        raise ValueError(
            f"subspace fields must be a non-empty list of distinct observation field indices "
            f">= 0, got {fields!r}"
        )
    out = {"from": int(start), "fields": [int(k) for k in fields]}
    for key in ("delta_std", "learning_rate"):
        value = subspace[key]
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not (np.isfinite(value) and value > 0)
        ):
            raise ValueError(f"subspace {key} must be a finite number > 0, got {value!r}")
        out[key] = float(value)
    if "step" in subspace:
        out["step"] = step
    return out


TETHERS = "tethers"  # tied_groups: the observation's per-tether fields (tether_groups)


def tether_groups(task) -> list[list[int]]:
    """The observation fields with one entry per tether (strains, lengths, reel rates, offsets,
    the previous action, ...), as ``tied_groups``: entry j of each is tether j's, and action j
    reels tether j. Needs the 3-number action (one reel rate per tether)."""
    from tether_env.envs.core import observation_layout

    if task.action_dim != 3:
        raise ValueError(
            f"tied_groups {TETHERS!r} needs one action per tether (action_dim 3), got "
            f"action_dim={task.action_dim} (the value-slope mode's two numbers per tether)"
        )
    layout = observation_layout(task.action_dim, task.version, task.family)
    return [list(range(layout[f].start, layout[f].stop)) for f in layout if layout.width(f) == 3]


def check_tied_groups(groups) -> list[list[int]] | str | None:
    """The ``tied_groups`` setting checked: None (no tie), ``"tethers"`` (:func:`tether_groups`
    of the env's task, resolved when the model is set up) or lists of ints. Each group lists
    distinct observation field indices >= 0, one per action, and no field is in two groups; the
    group's length against the action dimension is checked when the model is set up."""
    if groups is None or groups == TETHERS:
        return groups

    def whole(k):
        return not isinstance(k, bool) and isinstance(k, int | np.integer) and k >= 0

    if (
        not isinstance(groups, list | tuple)
        or not groups
        or any(not isinstance(g, list | tuple) or not g or not all(map(whole, g)) for g in groups)
    ):
        raise ValueError(
            f"tied_groups must be {TETHERS!r} or a non-empty list of lists of observation field "
            f"indices >= 0 (one field per action in each), got {groups!r}"
        )
    fields = [int(k) for g in groups for k in g]
    if len(set(fields)) != len(fields):
        twice = sorted({k for k in fields if fields.count(k) > 1})
        raise ValueError(f"tied_groups: fields {twice} appear more than once in {groups!r}")
    return [[int(k) for k in g] for g in groups]


def raw_column(policy, layer, mean, std, entries, scale: float = 1.0, centre: float = 0.0):
    """The parameter vector (``policy``'s order) of a move that adds (x_k - centre) / scale to
    action j for each (j, k) of ``entries``, x_k the raw field k, through ``layer`` (the policy's
    one linear layer) under the statistics ``mean``, ``std``: W_jk += std_k / scale, b_j +=
    (mean_k - centre) / scale. ``k`` None is the constant 1 (b_j += 1)."""
    weight, bias = th.zeros_like(layer.weight), th.zeros_like(layer.bias)
    for j, k in entries:
        if k is None:
            bias[j] += 1.0
            continue
        weight[j, k] += float(std[k] / scale)
        bias[j] += float((mean[k] - centre) / scale)
    parts = [
        weight if p is layer.weight else bias if p is layer.bias else th.zeros_like(p)
        for p in policy.parameters()
    ]
    return th.nn.utils.parameters_to_vector(parts)


def stage_basis(policy, layer, mean, std, fields, groups=None) -> th.Tensor:
    """The ``subspace`` stage's directions, one column each: for each field k of the stage, one
    column per action j (action j moves by x_k, the raw field, for a unit step, so a move
    vanishes where the field is 0), or with tied ``groups`` one column moving every action by
    x_k."""
    n_obs, actions = layer.in_features, range(layer.out_features)
    if max(fields) >= n_obs:
        raise ValueError(
            f"subspace fields {fields}: the observation has {n_obs} fields (0-{n_obs - 1})"
        )
    column = lambda entries: raw_column(policy, layer, mean, std, entries)  # noqa: E731
    if groups is not None:
        columns = [column([(j, k) for j in actions]) for k in fields]
    else:
        columns = [column([(j, k)]) for j in actions for k in fields]
    return th.stack(columns, dim=1)


def tied_basis(policy, layer, mean, std, groups) -> th.Tensor:
    """The tied search's directions (``tied_groups``), one column each, every one moving all
    actions alike in raw units:

    * per group, action j by (x_{g_j} - m) / s, g_j the group's field of action j, m and s the
      group's pooled mean and std (its fields' moments under ``mean``, ``std``);
    * per field k in no group, every action by (x_k - mean_k) / std_k, the standardised field;
    * the bias, every action by 1.

    A unit step moves each action by about 1 per unit of standardised input, as ARS's N(0, 1)
    per weight does. The preserved statistics' refits keep the raw-unit tie."""
    actions = range(layer.out_features)
    columns = []
    for group in groups:
        centre = float(np.mean(mean[group]))
        spread = float(np.sqrt(np.mean(std[group] ** 2 + (mean[group] - centre) ** 2)))
        entries = list(zip(actions, group, strict=True))
        columns.append(raw_column(policy, layer, mean, std, entries, spread, centre))
    grouped = {k for group in groups for k in group}
    for k in range(layer.in_features):
        if k not in grouped:
            entries = [(j, k) for j in actions]
            columns.append(
                raw_column(policy, layer, mean, std, entries, float(std[k]), float(mean[k]))
            )
    columns.append(raw_column(policy, layer, mean, std, [(j, None) for j in actions]))
    return th.stack(columns, dim=1)
