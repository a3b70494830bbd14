"""Each satellite's share of the formation env: the entries it observes and the tether it reels.

Satellite i (``satellite_1`` .. ``satellite_3``) reels tether i, the tether that leaves it
(:data:`tether_env.physics.topology.TETHER_ENDS`: tether 1 joins satellites 1-2, 2 joins 2-3, 3
joins 3-1), and its instruments measure the two tethers at its own end: tether i and the tether
that arrives at it, i - 1 (tether 3 for satellite 1). Its observation is a sub-vector of the
single env's observation, picked by name from the env's one observation layout
(:func:`tether_env.envs.core.observation_layout`) through :data:`FIELD_SCOPE`, which classifies
every field (a field a future version adds must be classified here before any multi-agent env of
that version can be built):

* ``"tethers"``: one entry per tether; the satellite gets its two tethers, [reeled, arriving];
* ``"reel"``: one entry per tether (per tether and per action entry for ``prev_action``); the
  satellite gets its own reel's;
* ``"shared"``: a value every satellite knows (the common clock and the scenario uploaded
  before the manoeuvre);
* ``"central"``: not observed (satellite 1's attitude and the out-of-plane angles of satellites
  1 and 2: only ``state()``, the full single-agent observation, holds them).

The joint action is the single env's: satellite i's action is tether i's entries of it, with the
same meaning and bounds (:func:`joint_action`, :func:`local_actions`).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from ..envs import core
from ..envs.config import TaskConfig
from ..physics.layout import Layout
from ..physics.topology import TETHER_ENDS

AGENTS = ("satellite_1", "satellite_2", "satellite_3")
N_AGENTS = len(AGENTS)
# the tether satellite i reels (it leaves the satellite) and the one that arrives at it
REELED_TETHER = tuple(next(j for j, (a, _) in enumerate(TETHER_ENDS) if a == i) for i in range(3))
ARRIVING_TETHER = tuple(next(j for j, (_, b) in enumerate(TETHER_ENDS) if b == i) for i in range(3))

# What each satellite observes of each field of the single env's observation (module docstring).
FIELD_SCOPE = {
    "strain": "tethers",
    "min_strain": "tethers",
    "max_strain": "tethers",
    "remaining_length": "reel",
    "target_length": "shared",  # the target triangle, uploaded before the manoeuvre
    "eccentricity": "shared",  # the orbit, known to every satellite
    "anomaly": "shared",
    "reel_rate": "reel",
    "offset": "reel",
    "phase": "shared",
    "remaining_time": "shared",
    "sin_2beta": "central",
    "cos_2beta": "central",
    "spin": "central",
    "spin_error": "central",
    "eta": "central",
    "eta_rate": "central",
    "spin0": "shared",
    "tau": "shared",
    "prev_action": "reel",
    "strain_deviation": "tethers",
    "strain_deviation_rate": "tethers",
}
SCOPES = ("tethers", "reel", "shared", "central")
assert set(FIELD_SCOPE.values()) <= set(SCOPES)


def _check_classified(layout: Layout) -> None:
    unknown = [name for name in layout if name not in FIELD_SCOPE]
    if unknown:
        raise NotImplementedError(
            f"observation field(s) {unknown} of {layout.name} have no scope in "
            "tether_env.multiagent.satellites.FIELD_SCOPE: say what a satellite observes of them"
        )


def _field_columns(layout: Layout, name: str, satellite: int) -> list[int]:
    """Columns of field ``name`` of the single observation that ``satellite`` observes."""
    cols = range(layout[name].start, layout[name].stop)
    scope = FIELD_SCOPE[name]
    if scope == "central":
        return []
    if scope == "shared":
        return list(cols)
    if len(cols) % 3:
        raise AssertionError(f"field {name!r} of scope {scope!r} must hold 3 entries per group")
    # per-tether fields come in groups of 3 (prev_action in value-slope mode: values, slopes)
    tethers = (
        (REELED_TETHER[satellite], ARRIVING_TETHER[satellite])
        if scope == "tethers"
        else (REELED_TETHER[satellite],)
    )
    return [cols[group + j] for group in range(0, len(cols), 3) for j in tethers]


@cache
def _layouts(action_dim: int, version: int, family: int) -> tuple[Layout, Layout, np.ndarray]:
    single = core.observation_layout(action_dim, version, family)
    _check_classified(single)
    columns = [
        [c for name in single for c in _field_columns(single, name, i)] for i in range(N_AGENTS)
    ]
    fields = [
        (name, len(_field_columns(single, name, 0)))
        for name in single
        if FIELD_SCOPE[name] != "central"
    ]
    local = Layout(f"Local{single.name}", fields)
    index = np.array(columns, dtype=np.int64)
    index.setflags(write=False)
    return single, local, index


def single_layout(task: TaskConfig) -> Layout:
    """The single env's observation layout for ``task``."""
    return _layouts(task.action_dim, task.version, task.family)[0]


def local_layout(task: TaskConfig) -> Layout:
    """The layout of one satellite's observation for ``task`` (the same for every satellite;
    per-tether fields list the reeled tether first, then the arriving one)."""
    return _layouts(task.action_dim, task.version, task.family)[1]


def local_index(task: TaskConfig) -> np.ndarray:
    """(3, n_local) int64, read-only: row i holds the columns of the single observation that
    satellite i observes, in :func:`local_layout` order."""
    return _layouts(task.action_dim, task.version, task.family)[2]


def local_observations(obs: np.ndarray, task: TaskConfig) -> np.ndarray:
    """Every satellite's observation out of single-env observations: (..., N) -> (..., 3,
    n_local), the same dtype (a copy)."""
    return np.asarray(obs)[..., local_index(task)]


def embed_local(local_obs: np.ndarray, satellite: int, task: TaskConfig) -> np.ndarray:
    """A single-env observation holding ``satellite``'s entries and NaN everywhere else:
    (..., n_local) -> (..., N) float64. The inverse of :func:`local_observations` for one
    satellite; a law computed on it that reads an entry the satellite lacks gives NaN."""
    local_obs = np.asarray(local_obs, dtype=np.float64)
    full = np.full((*local_obs.shape[:-1], single_layout(task).size), np.nan)
    full[..., local_index(task)[satellite]] = local_obs
    return full


def local_action_dim(task: TaskConfig) -> int:
    """Entries of one satellite's action: 1 (its tether's rate offset) or 2 (and its slope)."""
    return task.action_dim // 3


def action_columns(task: TaskConfig) -> np.ndarray:
    """(3, local_action_dim) int64, read-only: row i holds the columns of the joint action that
    satellite i sets (tether i's value, and its slope in value-slope mode)."""
    return _action_columns(task.action_dim)


@cache
def _action_columns(action_dim: int) -> np.ndarray:
    groups = range(0, action_dim, 3)
    cols = np.array([[g + REELED_TETHER[i] for g in groups] for i in range(N_AGENTS)])
    cols.setflags(write=False)
    return cols


def joint_action(actions: np.ndarray, task: TaskConfig) -> np.ndarray:
    """The single env's action from every satellite's: (..., 3, local_action_dim) -> (...,
    action_dim), float64."""
    actions = np.asarray(actions, dtype=np.float64)
    out = np.empty((*actions.shape[:-2], task.action_dim))
    out[..., action_columns(task)] = actions
    return out


def local_actions(action: np.ndarray, task: TaskConfig) -> np.ndarray:
    """Every satellite's share of single-env actions: (..., action_dim) -> (..., 3,
    local_action_dim)."""
    return np.asarray(action)[..., action_columns(task)]


def _columns_text(cols) -> str:
    cols = list(cols)
    if not cols:
        return "-"
    if cols == list(range(cols[0], cols[-1] + 1)):
        return str(cols[0]) if len(cols) == 1 else f"{cols[0]}-{cols[-1]}"
    return ", ".join(str(c) for c in cols)


SCOPE_TEXT = {
    "tethers": "its two tethers (i, then i-1)",
    "reel": "its own tether i",
    "shared": "as the single env",
    "central": "not observed",
}


def observation_table(task: TaskConfig) -> list[tuple[str, str, str, str]]:
    """(field, single-env columns, what a satellite observes, its columns: the same for all) for
    every field of the single env's observation: the table of docs/multiagent.md, computed."""
    single, local = single_layout(task), local_layout(task)
    rows = []
    for name in single:
        cols = range(single[name].start, single[name].stop)
        mine = range(local[name].start, local[name].stop) if name in local else []
        rows.append((name, _columns_text(cols), SCOPE_TEXT[FIELD_SCOPE[name]], _columns_text(mine)))
    return rows


# --- agents as rows (shared-parameter training) --------------------------------------------------
AGENT_ID = np.eye(N_AGENTS, dtype=np.float32)  # the agent-id feature: one-hot, satellite order


def agent_row_size(task: TaskConfig) -> int:
    """Entries of an agent row: the satellite's observation, then the one-hot agent id."""
    return local_layout(task).size + N_AGENTS


def agent_rows(obs: np.ndarray, task: TaskConfig) -> np.ndarray:
    """The agent rows of single-env observations: (n, N) -> (3 n, n_local + 3), formation-major
    (row 3 f + i is satellite i of formation f), each a satellite's observation followed by its
    one-hot agent id, in ``obs``'s dtype."""
    obs = np.asarray(obs)
    local = local_observations(obs, task)
    n, n_local = obs.shape[0], local.shape[-1]
    rows = np.empty((n, N_AGENTS, n_local + N_AGENTS), dtype=obs.dtype)
    rows[..., :n_local] = local
    rows[..., n_local:] = AGENT_ID
    return rows.reshape(n * N_AGENTS, n_local + N_AGENTS)


def joint_actions_of_rows(actions: np.ndarray, task: TaskConfig) -> np.ndarray:
    """The single-env actions of agent-row actions: (3 n, local_action_dim) -> (n,
    action_dim), float64 (the inverse of the row order of :func:`agent_rows`)."""
    actions = np.asarray(actions, dtype=np.float64)
    dim = local_action_dim(task)
    if actions.ndim == 1 and dim == 1:
        actions = actions[:, None]
    if actions.ndim != 2 or actions.shape[1] != dim or actions.shape[0] % N_AGENTS:
        raise ValueError(
            f"agent-row actions must have shape (3 n, {dim}), one row per agent, got "
            f"{actions.shape}"
        )
    return joint_action(actions.reshape(-1, N_AGENTS, dim), task)
