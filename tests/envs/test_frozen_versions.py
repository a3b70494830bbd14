"""Released task versions are frozen by code: each version module pins every value its ids read
(``TASK_CONSTANTS``, ``DEFAULT_WEIGHTS``), so no class default of ``TaskConfig`` or
``RewardWeights`` reaches a released task. Oracle: with every class default replaced by a value
that fails validation, every id still builds the same task and replays its golden records."""

from __future__ import annotations

from dataclasses import fields

import gymnasium as gym
import pytest

import tether_env
from tests.envs.golden import record as golden
from tests.envs.test_golden import check_case, load_records
from tether_env.envs import RewardWeights, TaskConfig
from tether_env.envs.tasks import NEWEST_VERSION, TASKS
from tether_env.envs.vector_env import TetherFormationVectorEnv


class _Poison:
    """A class default no released task may read (it fails every validation)."""

    def __repr__(self) -> str:
        return "<class default read>"


def _poison(patcher) -> None:
    """Replace every default of the two dataclasses by a poison (``reward=None`` stays: it means
    'the version's weights', not a value)."""
    for cls in (TaskConfig, RewardWeights):
        defaults = tuple(
            None if (cls is TaskConfig and f.name == "reward") else _Poison() for f in fields(cls)
        )
        assert len(defaults) == len(cls.__init__.__defaults__)
        patcher.setattr(cls.__init__, "__defaults__", defaults)


@pytest.fixture
def poisoned_defaults(monkeypatch):
    _poison(monkeypatch)


@pytest.mark.parametrize("module", TASKS, ids=lambda m: f"v{m.VERSION}")
def test_each_version_module_names_every_field(module):
    task_fields = {f.name for f in fields(TaskConfig)} - {"version", "reward"}
    assert set(module.TASK_CONSTANTS) == task_fields
    assert set(module.DEFAULT_WEIGHTS) == {f.name for f in fields(RewardWeights)}


def test_class_defaults_are_the_newest_version():
    assert TaskConfig() == TaskConfig.for_version(NEWEST_VERSION)
    assert TaskConfig().reward == RewardWeights.for_version(NEWEST_VERSION)


@pytest.mark.parametrize("module", TASKS, ids=lambda m: f"v{m.VERSION}")
def test_a_task_built_directly_is_its_versions_task(module):
    """``TaskConfig(version=v)`` reads v's module, not the newest version's values (v0's step is
    0.5 rad, not v2's 0.8); an explicit field still wins."""
    direct = TaskConfig(version=module.VERSION)
    assert direct == TaskConfig.for_version(module.VERSION)
    assert {name: getattr(direct, name) for name in module.TASK_CONSTANTS} == module.TASK_CONSTANTS
    assert direct.reward == RewardWeights.for_version(module.VERSION)
    assert TaskConfig(version=module.VERSION, damping=0.25).damping == 0.25


def test_poisoned_defaults_fail(poisoned_defaults):
    """The fixture works: a task built from class defaults is refused."""
    with pytest.raises(ValueError):
        TaskConfig()
    with pytest.raises(ValueError):
        RewardWeights()


def test_released_ids_read_no_class_default(monkeypatch):
    made = {i: gym.make(i).unwrapped.task for i in tether_env.ENV_IDS}
    with monkeypatch.context() as m:
        _poison(m)
        for env_id, task in made.items():
            assert gym.make(env_id).unwrapped.task == task, env_id
            kwargs = gym.spec(env_id).kwargs
            assert TetherFormationVectorEnv(2, **kwargs).task == task, env_id
    assert made["tether_env/Deploy-v0"].phase_per_step_rad == 0.5  # the ids' step, as released
    assert made["tether_env/Deploy-v1"].phase_per_step_rad == 0.8


GOLDEN = [
    c
    for c in golden.cases()
    if not c.slow and not c.kwargs and c.kind in ("single", "same_step") and "Stiff" in c.env_id
]


@pytest.mark.parametrize("case", GOLDEN, ids=lambda c: c.name)
def test_golden_records_hold_with_poisoned_defaults(case, poisoned_defaults):
    check_case(case, load_records()[case.name])
