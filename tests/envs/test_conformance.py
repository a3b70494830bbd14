"""Gymnasium and SB3 conformance, docstrings, spaces."""

import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from tests.envs.conftest import ALL_IDS
from tether_env.envs import TaskConfig, TetherFormationEnv, core, tasks
from tether_env.envs.config import ACTION_MODES


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id):
    sb3_check = pytest.importorskip("stable_baselines3.common.env_checker").check_env
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check(env.unwrapped, warn=True)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_make_vec_uses_the_native_vector_env(env_id):
    from tether_env.envs.vector_env import TetherFormationVectorEnv

    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, TetherFormationVectorEnv)
    obs, _ = venv.reset(seed=0)
    version = int(env_id.rsplit("-v", 1)[1])
    family = venv.unwrapped.task.family  # a manoeuvre's own fields (Reconfigure: the targets)
    assert obs.shape == (3, core.obs_size(3, version, family)) and obs.dtype == np.float32
    assert venv.unwrapped.task.version == version


def test_docstring_has_gymnasium_sections():
    doc = TetherFormationEnv.__doc__
    for section in (
        "## Description",
        "## Action Space",
        "## Observation Space",
        "## Rewards",
        "## Starting State",
        "## Episode End",
        "## Arguments",
        "## Version History",
    ):
        assert section in doc


# a table row "| a-b | ..." or "| a | ...", optionally "(c-d)" or "(d)": the indices with the
# six-number value_slope action where they differ
TABLE_ROW = re.compile(r"\|\s*(\d+)(?:\s*-\s*(\d+))?(?:\s*\((\d+)(?:\s*-\s*(\d+))?\))?\s*\|(.*)")


def _section(title: str) -> str:
    doc = TetherFormationEnv.__doc__
    start = doc.index(f"## {title}")
    end = doc.find("\n    ## ", start + 1)
    return doc[start : end if end > 0 else None]


def _table_rows(title: str) -> list[tuple[tuple[int, int], tuple[int, int], str]]:
    """(first, last) index of each table row of a docstring section, for the hold and the
    value_slope action, and the row's text."""
    rows = []
    for line in _section(title).splitlines():
        m = TABLE_ROW.fullmatch(line.strip())
        if m:
            first, last = int(m[1]), int(m[2] or m[1])
            if m[3] is None:
                other = (first, last)
            elif m[4] is None:
                other = (first, int(m[3]))
            else:
                other = (int(m[3]), int(m[4]))
            rows.append(((first, last), other, m[5]))
    return rows


def _field_ranges(layout) -> list[tuple[int, int]]:
    return [(layout[f].start, layout[f].stop - 1) for f in layout]


def _action_dims() -> dict[str, int]:
    return {mode: TaskConfig(action_mode=mode).action_dim for mode in ACTION_MODES}


def test_observation_table_has_a_row_per_field_of_the_newest_layout():
    """The docstring's observation table, row by row, against ``core.observation_layout`` of the
    newest version (hold and value_slope indices), whose first fields are ``rows.OBS_BASE``;
    the last row is Reconfigure's targets, after every field of the transfer tasks."""
    rows = _table_rows("Observation Space")
    dims = _action_dims()
    family = core.FAMILY_RECONFIGURE
    hold = core.observation_layout(dims["hold"], tasks.NEWEST_VERSION, family)
    slope = core.observation_layout(dims["value_slope"], tasks.NEWEST_VERSION, family)
    transfer = core.observation_layout(dims["hold"], tasks.NEWEST_VERSION)
    assert _field_ranges(hold)[: len(list(transfer))] == _field_ranges(transfer)
    for layout, k in ((hold, 0), (slope, 1)):
        documented = [r[k] for r in rows]
        fields = {f: r for f, r in zip(layout, _field_ranges(layout), strict=True)}
        assert documented == list(fields.values()), f"table {documented} vs layout {fields}"
    assert _field_ranges(hold)[: len(list(core.OBS_BASE))] == _field_ranges(core.OBS_BASE)


@pytest.mark.parametrize("version", tasks.TASK_VERSIONS)
@pytest.mark.parametrize("mode", ACTION_MODES)
def test_every_versions_observation_is_a_prefix_of_the_documented_one(version, mode):
    """One table serves every version: each version's fields sit where the newest version has
    them, and its size is one the docstring states."""
    dim = _action_dims()[mode]
    layout = core.observation_layout(dim, version)
    newest = core.observation_layout(dim, tasks.NEWEST_VERSION)
    for field in layout:
        assert layout[field] == newest[field], field
    stated = re.search(r"n = ([^;]*);", _section("Observation Space"))[1]
    sizes = {int(n) for n in re.findall(r"(?<![\w.-])\d+(?![\w.])", stated)}
    assert layout.size in sizes, (stated, layout.size)
    assert sizes == {
        core.obs_size(d, v) for d in _action_dims().values() for v in tasks.TASK_VERSIONS
    }


def test_info_section_names_every_info_key():
    """Every key of the reset, per-step and last info is documented (``reward_<term>`` once)."""
    env = gym.make("tether_env/Deploy-v2", duration_orbits_range=(0.1, 0.1), settle_orbits=0.1)
    _, reset = env.reset(seed=0)
    terminated = False
    while not terminated:
        *_, terminated, _, last = env.step(np.zeros(3))
    section = _section("Info")
    keys = {k for k in (*reset, *last) if not k.startswith("reward_")} | {"reward_<term>"}
    assert sorted(k for k in keys if f"``{k}``" not in section) == []


def test_action_table_covers_each_action_mode_once():
    rows = _table_rows("Action Space")
    for mode, dim in _action_dims().items():
        covered = [
            k
            for (first, last), _, text in rows
            if mode == "value_slope" or "value_slope" not in text
            for k in range(first, last + 1)
        ]
        assert covered == list(range(dim)), (mode, covered)
    shapes = {int(n) for n in re.findall(r"\((\d+),\)", _section("Action Space"))}
    assert shapes == set(_action_dims().values())


@pytest.mark.parametrize("version", tasks.TASK_VERSIONS)
def test_value_slope_mode_has_six_actions(version):
    """The six-number action is observed back, in the layout's previous-action field."""
    env = gym.make(f"tether_env/Deploy-v{version}", action_mode="value_slope")
    assert env.action_space.shape == (6,)
    obs, _ = env.reset(seed=0)
    layout = core.observation_layout(6, version)
    assert obs.shape == (layout.size,)
    action = np.linspace(-0.9, 0.9, 6, dtype=np.float32)
    obs, *_ = env.step(action)
    np.testing.assert_array_equal(obs[layout["prev_action"]], action)
    assert np.all(np.isfinite(obs))


def test_unknown_constructor_kwarg_lists_valid_ones():
    with pytest.raises(TypeError, match="valid arguments are"):
        gym.make("tether_env/Deploy-v0", stiffnes_m=1e6)
    with pytest.raises(ValueError, match="action_mode must be one of"):
        gym.make("tether_env/Deploy-v0", action_mode="ramp")
    with pytest.raises(ValueError, match="control_interval_deg must be > 0"):
        gym.make("tether_env/Deploy-v0", control_interval_deg=0.0)
