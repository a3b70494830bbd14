"""The vector env's infos, resets and seeds follow Gymnasium's SyncVectorEnv over the single env.

The oracle is ``SyncVectorEnv`` of single envs (``gym.make_vec(..., vectorization_mode="sync")``):
same observations, rewards, terminations and infos (every key, mask and value, exactly), in the
three autoreset modes, across autoresets, with reset options given once and with masked resets
(Gymnasium's ``reset_mask`` option).
"""

import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from tests.envs.conftest import SOFT_IDS, steps_of
from tests.envs.info_checks import assert_info_equal, assert_infos_equal, assert_same_value
from tether_env.envs import TetherFormationEnv, core
from tether_env.envs.config import Scenario
from tether_env.envs.infos import (
    STEP_KEYS,
    batched_last_info,
    batched_reset_info,
    batched_step_info,
    last_info,
    reset_info,
    row_info,
    step_info,
    unbatched,
)
from tether_env.envs.vector_env import TetherFormationVectorEnv

# short episodes (<= 0.3 orbits: 108 steps of 1 deg) so a few hundred steps cross autoresets in
# every version; the first episode's options make it shorter still
SHORT = {"duration_orbits_range": (0.1, 0.2), "settle_orbits": 0.1}
OPTIONS = {"duration_orbits": 0.05}
MODES = {
    "next_step": AutoresetMode.NEXT_STEP,
    "same_step": AutoresetMode.SAME_STEP,
    "disabled": AutoresetMode.DISABLED,
}
AUTORESETTING = ("next_step", "same_step")


def _assert_same_reset(a, b, where: str) -> None:
    np.testing.assert_array_equal(a[0], b[0], err_msg=where)
    assert_infos_equal(a[1], b[1], where)


def _pair(env_id, mode, n=3, **kwargs):
    """(native vector env, SyncVectorEnv of single envs) with the same arguments."""
    native = gym.make_vec(
        env_id, n, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs
    )
    sync = gym.make_vec(
        env_id,
        n,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": MODES[mode]},
        **kwargs,
    )
    return native, sync


# The current task in both autoreset modes in the default suite; the frozen ids in the slow one
# (their bit-identity is also held by the golden records).
# The stiff reconfiguration runs the same orbits in ten times the steps (slow suite too).
EQUIVALENCE_IDS = [
    "tether_env/Deploy-v2",
    "tether_env/Reconfigure-v2",
    "tether_env/StationKeep-v2",
] + [pytest.param(i, marks=pytest.mark.slow) for i in (*SOFT_IDS, "tether_env/ReconfigureStiff-v2")]


@pytest.mark.parametrize("mode", AUTORESETTING)
@pytest.mark.parametrize("env_id", EQUIVALENCE_IDS)
def test_vector_env_equals_sync_vector_env_of_single_envs(env_id, mode):
    native, sync = _pair(env_id, mode, **SHORT)
    (a, ia), (b, ib) = native.reset(seed=40, options=OPTIONS), sync.reset(seed=40, options=OPTIONS)
    np.testing.assert_array_equal(a, b)
    assert_infos_equal(ia, ib, "reset")
    assert all(sc.duration_orbits == 0.05 for sc in ia["scenario"])
    rng = np.random.default_rng(1)
    episodes, later = 0, []
    for k in range(steps_of(env_id, 400)):
        actions = rng.uniform(-1, 1, (3, 3)).astype(np.float32)
        a, b = native.step(actions), sync.step(actions)
        for x, y in zip(a[:4], b[:4], strict=True):
            np.testing.assert_array_equal(x, y, err_msg=f"step {k}")
        assert_infos_equal(a[4], b[4], f"step {k}")
        episodes += int(a[2].sum())
        if "scenario" in a[4]:  # the reset info of the sub-envs that restart
            later += [sc.duration_orbits for sc in a[4]["scenario"][a[4]["_scenario"]]]
    assert episodes >= 6
    # options apply to the reset that gets them; autoresets draw from the task's range
    assert later and all(0.1 <= d <= 0.2 for d in later)


@pytest.mark.parametrize("env_id", ("tether_env/Deploy-v2", "tether_env/Deploy-v0"))
def test_same_step_final_info_has_every_key_of_the_single_envs_last_info(env_id):
    single = gym.make(env_id, **SHORT)
    single.reset(seed=0)
    terminated = False
    while not terminated:
        last_obs, _, terminated, _, last = single.step(np.zeros(3))
    venv = TetherFormationVectorEnv(
        2, autoreset_mode="same_step", **gym.spec(env_id).kwargs, **SHORT
    )
    venv.reset(seed=0)
    while True:
        obs, _, terminated, _, infos = venv.step(np.zeros((2, 3)))
        if terminated[0]:
            break
    final = row_info(infos["final_info"], 0)
    assert set(final) == set(last) and set(final) >= set(STEP_KEYS)
    assert {"cost", "slack_fraction_step", "is_success", "termination_reason"} <= set(final)
    for key in last:
        assert_same_value(final[key], last[key], key)
    np.testing.assert_array_equal(infos["final_obs"][0], last_obs)
    # the step's own infos hold the new episode's reset info, not the ended episode's
    assert isinstance(infos["scenario"][0], Scenario) and infos["_scenario"][0]
    assert not infos["_cost"][0]
    assert obs[0, 19] == pytest.approx(1.0)  # remaining time: a new episode


def test_next_step_mode_gives_the_reset_info_on_the_restart_step():
    venv = TetherFormationVectorEnv(2, **gym.spec("tether_env/Deploy-v1").kwargs)
    _, info = venv.reset(seed=3)
    assert set(info) == {"scenario", "_scenario"} and info["_scenario"].all()
    single_reset_keys = set(
        TetherFormationEnv(**gym.spec("tether_env/Deploy-v1").kwargs).reset(seed=3)[1]
    )
    assert {k for k in info if not k.startswith("_")} == single_reset_keys
    terminated = np.zeros(2, dtype=bool)
    while not terminated.any():
        _, _, terminated, _, info = venv.step(np.ones((2, 3)))
    i = int(np.flatnonzero(terminated)[0])
    assert info["_is_success"][i] and info["_cost"][i] and not info.get("_scenario", [0, 0])[i]
    _, reward, terminated2, _, info = venv.step(np.ones((2, 3)))
    assert info["_scenario"][i] and not info.get("_cost", np.zeros(2, bool))[i]
    assert reward[i] == 0.0 and not terminated2[i]
    assert info["scenario"][i] == venv._batch.scenarios[i]


def test_batched_step_info_equals_add_info_row_by_row():
    venv = TetherFormationVectorEnv(4, **gym.spec("tether_env/Deploy-v2").kwargs)
    venv.reset(seed=2)
    venv.step(np.random.default_rng(0).uniform(-1, 1, (4, 3)))
    has_info = np.array([True, False, True, True])
    expected: dict = {}
    for i in np.flatnonzero(has_info):
        venv._add_info(expected, step_info(venv._batch, i), i)
    assert_infos_equal(batched_step_info(venv._batch, has_info), expected)
    assert batched_step_info(venv._batch, np.zeros(4, dtype=bool)) == {}
    assert set(last_info(venv._batch, 0)) > set(STEP_KEYS)


@pytest.mark.parametrize("seed", [np.int64(5), np.int32(5), np.uint8(5)])
def test_numpy_integer_seeds_are_accepted_by_both_envs(seed):
    kwargs = gym.spec("tether_env/Deploy-v2").kwargs
    obs, info = TetherFormationEnv(**kwargs).reset(seed=seed)
    ref, ref_info = TetherFormationEnv(**kwargs).reset(seed=5)
    np.testing.assert_array_equal(obs, ref)
    assert info == ref_info
    venv = TetherFormationVectorEnv(3, **kwargs)
    vobs, _ = venv.reset(seed=seed)
    np.testing.assert_array_equal(vobs[0], ref)
    seeds = np.array([5, 9, 2], dtype=np.int64)
    listed, _ = TetherFormationVectorEnv(3, **kwargs).reset(seed=seeds)
    np.testing.assert_array_equal(listed[1], TetherFormationEnv(**kwargs).reset(seed=9)[0])


def test_a_none_seed_entry_keeps_that_sub_envs_generator():
    kwargs = gym.spec("tether_env/Deploy-v2").kwargs
    venv = TetherFormationVectorEnv(2, **kwargs)
    venv.reset(seed=[10, 20])
    obs, _ = venv.reset(seed=[None, 30])
    single = TetherFormationEnv(**kwargs)
    single.reset(seed=10)
    np.testing.assert_array_equal(obs[0], single.reset()[0])  # as single.reset(seed=None)
    np.testing.assert_array_equal(obs[1], TetherFormationEnv(**kwargs).reset(seed=30)[0])


@pytest.mark.parametrize("seed", [1.5, "3", True])
def test_non_integer_seeds_are_refused_naming_the_seed(seed):
    kwargs = gym.spec("tether_env/Deploy-v2").kwargs
    with pytest.raises(TypeError, match="seed"):
        TetherFormationEnv(**kwargs).reset(seed=seed)
    with pytest.raises(TypeError, match="seed"):
        TetherFormationVectorEnv(2, **kwargs).reset(seed=seed)
    with pytest.raises(TypeError, match=r"seed\[1\]"):
        TetherFormationVectorEnv(2, **kwargs).reset(seed=[1, seed])
    with pytest.raises(ValueError, match="seed list must have 2 entries"):
        TetherFormationVectorEnv(2, **kwargs).reset(seed=[1, 2, 3])


@pytest.mark.parametrize("mode", ["human", "rgb", ""])
def test_render_mode_is_validated_by_both_envs(mode):
    with pytest.raises(ValueError, match=f"render_mode must be None or 'rgb_array', got '{mode}'"):
        TetherFormationEnv(render_mode=mode)
    with pytest.raises(ValueError, match=f"render_mode must be None or 'rgb_array', got '{mode}'"):
        TetherFormationVectorEnv(2, render_mode=mode)
    with pytest.raises(ValueError, match="render_mode"):
        gym.make_vec(
            "tether_env/Deploy-v2", 2, vectorization_mode="vector_entry_point", render_mode=mode
        )


def test_sb3_adapter_gives_the_last_info_at_done_and_the_reset_info_in_reset_infos():
    pytest.importorskip("stable_baselines3")
    from tether_env.envs.sb3 import TetherSB3VecEnv

    env_id = "tether_env/Deploy-v1"
    single = gym.make(env_id)
    single.reset(seed=7)
    terminated = False
    while not terminated:
        *_, terminated, _, last = single.step(np.ones(3))
    adapter = TetherSB3VecEnv(env_id, num_envs=2, seed=7)
    adapter.reset()
    assert all(isinstance(info["scenario"], Scenario) for info in adapter.reset_infos)
    while True:
        _, _, dones, out = adapter.step(np.ones((2, 3), dtype=np.float32))
        if dones[0]:
            break
    assert set(out[0]) == set(last) | {"terminal_observation", "TimeLimit.truncated"}
    for key in last:
        assert_same_value(out[0][key], last[key], key)
    assert adapter.reset_infos[0]["scenario"] != single.unwrapped.scenario  # the next episode's


@pytest.mark.parametrize("options", [{}, {"duration_orbits": 0.05, "nominal": True}])
@pytest.mark.parametrize("mode", sorted(MODES))
def test_reset_mask_equals_sync_vector_env(mode, options):
    """Masked resets (some seeded, with and without other options) between steps, and in the
    disabled mode the caller's resets of the ended rows: as SyncVectorEnv, step for step."""
    n = 4
    native, sync = _pair("tether_env/Deploy-v2", mode, n=n, **SHORT)
    _assert_same_reset(native.reset(seed=7), sync.reset(seed=7), "reset")
    rng = np.random.default_rng(3)
    ended = np.zeros(n, dtype=bool)
    episodes = 0
    for k in range(300):
        planned = k % 60 == 30  # a masked reset every 60 steps (episodes last 36-108 steps)
        if planned or (mode == "disabled" and ended.any()):
            mask = ended | (rng.random(n) < 0.4) if planned else ended.copy()
            mask[k % n] |= planned
            seed = 100 + k if k % 120 == 30 else None
            a = native.reset(seed=seed, options={**options, "reset_mask": mask.copy()})
            b = sync.reset(seed=seed, options={**options, "reset_mask": mask.copy()})
            _assert_same_reset(a, b, f"masked reset before step {k}")
            if options:  # the options reach the masked rows, and only those
                assert [sc.duration_orbits for sc in a[1]["scenario"][mask]] == [0.05] * mask.sum()
                assert not a[1]["_scenario"][~mask].any()
        actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        a, b = native.step(actions), sync.step(actions)
        for x, y in zip(a[:4], b[:4], strict=True):
            np.testing.assert_array_equal(x, y, err_msg=f"step {k}")
        assert_infos_equal(a[4], b[4], f"step {k}")
        ended = a[2] | a[3]
        episodes += int(ended.sum())
    assert episodes >= 6  # episode ends (and, disabled, the caller's resets) are compared too


def test_disabled_mode_never_resets_and_refuses_a_step_of_an_ended_sub_env():
    venv = TetherFormationVectorEnv(
        2, autoreset_mode="disabled", **gym.spec("tether_env/Deploy-v1").kwargs
    )
    assert venv.metadata["autoreset_mode"] is AutoresetMode.DISABLED
    venv.reset(seed=3)
    terminated = np.zeros(2, dtype=bool)
    while not terminated.any():
        obs, _, terminated, _, info = venv.step(np.ones((2, 3)))
    i = int(np.flatnonzero(terminated)[0])
    assert info["_is_success"][i] and "_scenario" not in info  # the last info; no reset
    assert obs[i, core.OBS_COL.remaining_time] < 1.0  # the episode's last observation, kept
    ended = re.escape(str(np.flatnonzero(terminated).tolist()))
    with pytest.raises(RuntimeError, match=rf"sub-envs {ended} have ended and autoreset_mode is"):
        venv.step(np.ones((2, 3)))
    obs, info = venv.reset(options={"reset_mask": terminated})
    assert info["_scenario"].tolist() == terminated.tolist()
    assert obs[i, core.OBS_COL.remaining_time] == pytest.approx(1.0)
    venv.step(np.ones((2, 3)))  # every sub-env runs again


@pytest.mark.parametrize("mode", ["sometimes", "NEXT_STEP", 3])
def test_unknown_autoreset_modes_are_refused_naming_the_valid_ones(mode):
    with pytest.raises(
        ValueError, match=r"autoreset_mode must be one of \['disabled', 'next_step', 'same_step'\]"
    ):
        TetherFormationVectorEnv(2, autoreset_mode=mode)


def test_batched_reset_and_last_infos_equal_add_info_row_by_row_and_unbatch_back():
    """The infos built for all rows at once equal Gymnasium's ``_add_info`` row by row (keys,
    masks, dtypes: bool, float64, int64, object for strings and scenarios, (n, 3) arrays), and
    ``unbatched`` gives back each row's dict with the single env's types."""
    venv = TetherFormationVectorEnv(4, **gym.spec("tether_env/Deploy-v1").kwargs)
    venv.reset(seed=2)
    rows = [0, 2, 3]
    expected: dict = {}
    for i in rows:
        venv._add_info(expected, reset_info(venv._batch, i), i)
    assert_infos_equal(batched_reset_info(venv._batch, rows), expected)
    terminated = np.zeros(4, dtype=bool)
    while terminated.sum() < 2:
        _, _, terminated, _, _ = venv.step(np.ones((4, 3)))
    ended = np.flatnonzero(terminated).tolist()
    expected = {}
    for i in ended:
        venv._add_info(expected, last_info(venv._batch, i), i)
    assert expected["termination_reason"].dtype == object
    assert expected["final_lengths_m"].shape == (4, 3)
    assert_infos_equal(batched_last_info(venv._batch, ended), expected)
    back = unbatched(expected, 4)
    for i in range(4):
        reference_info = last_info(venv._batch, i) if i in ended else {}
        assert back[i].keys() == reference_info.keys()
        for key, value in back[i].items():
            reference = reference_info[key]
            assert type(value) is type(reference), (key, type(value), type(reference))
            assert_same_value(value, reference, key)
    assert_info_equal(row_info(expected, ended[0]), last_info(venv._batch, ended[0]))
    assert batched_last_info(venv._batch, []) == {} and batched_reset_info(venv._batch, []) == {}


def test_episode_metrics_treat_a_nan_strain_as_numpy_does():
    """The compiled max/min of the tally's strains propagate NaN, as np.max/np.min did."""
    env = TetherFormationEnv(**gym.spec("tether_env/Deploy-v2").kwargs)
    env.reset(seed=0)
    env.step(np.zeros(3))
    tally = env.unwrapped._batch.tally[0]
    tally[core.TALLY["max_strain"].start + 1] = np.nan
    metrics = env.unwrapped._batch.episode_metrics(0)
    assert np.isnan(metrics["max_strain"])
    assert metrics["min_strain"] == np.min(tally[core.TALLY["min_strain"]])
    tally[core.TALLY["min_strain"].start] = np.nan
    assert np.isnan(env.unwrapped._batch.episode_metrics(0)["min_strain"])
