"""The SB3 adapter behaves as SB3's DummyVecEnv of single envs, as SB3 users use a VecEnv.

The oracle is ``DummyVecEnv`` of ``gym.make`` of the same id (SB3's reference VecEnv, one Python
env per sub-env): with the same seeds, options and actions, the adapter gives the same
observations, rewards, dones, infos (``terminal_observation``, ``TimeLimit.truncated``) and reset
infos, with options given as one dict or as a list of one per sub-env (issue 18, defects 2, 8).
"""

import warnings

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.evaluation import evaluate_policy  # noqa: E402
from stable_baselines3.common.monitor import Monitor  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor  # noqa: E402

from tests.envs.info_checks import assert_info_equal  # noqa: E402
from tether_env.envs.sb3 import TetherSB3VecEnv  # noqa: E402

# short episodes (<= 0.3 orbits) so a few hundred steps cross several autoresets
SHORT = {"duration_orbits_range": (0.1, 0.2), "settle_orbits": 0.1}
N = 3


def _pair(env_id, monitor=False, render_mode=None, **kwargs):
    """(adapter, DummyVecEnv of gym.make) with the same arguments (Monitor-wrapped if asked)."""

    def make():
        env = gym.make(env_id, render_mode=render_mode, **kwargs)
        return Monitor(env) if monitor else env

    adapter = TetherSB3VecEnv(
        env_id, num_envs=N, monitor=monitor, render_mode=render_mode, **kwargs
    )
    return adapter, DummyVecEnv([make for _ in range(N)])


def _without_time(infos: list[dict]) -> list[dict]:
    """Monitor's wall-clock ``t`` differs between any two runs: drop it (after checking it)."""
    out = []
    for info in infos:
        info = dict(info)
        if "episode" in info:
            assert isinstance(info["episode"]["t"], float) and info["episode"]["t"] >= 0.0
            info["episode"] = {k: v for k, v in info["episode"].items() if k != "t"}
        out.append(info)
    return out


def _assert_same_step(a, b, where: str) -> None:
    for x, y, name in zip(a[:3], b[:3], ("obs", "rewards", "dones"), strict=True):
        assert x.dtype == y.dtype, (where, name, x.dtype, y.dtype)
        np.testing.assert_array_equal(x, y, err_msg=f"{where}: {name}")
    infos_a, infos_b = _without_time(a[3]), _without_time(b[3])
    for i, (u, v) in enumerate(zip(infos_a, infos_b, strict=True)):
        assert_info_equal(u, v, f"{where}: info of env {i}")


def _assert_same_reset_infos(adapter, dummy, where: str) -> None:
    for i in range(N):
        assert_info_equal(adapter.reset_infos[i], dummy.reset_infos[i], f"{where}: reset {i}")


@pytest.mark.parametrize(
    "options",
    [
        None,
        {"duration_orbits": 0.05},
        [{"duration_orbits": 0.05}, {}, {"duration_orbits": 0.08, "nominal": True}],
    ],
    ids=["none", "one-dict", "list"],
)
@pytest.mark.parametrize("env_id", ["tether_env/Deploy-v1", "tether_env/Deploy-v2"])
def test_adapter_equals_dummy_vec_env_of_single_envs(env_id, options):
    adapter, dummy = _pair(env_id, **SHORT)
    for env in (adapter, dummy):
        env.seed(40)
        if options is not None:
            env.set_options(options)
    obs_a, obs_b = adapter.reset(), dummy.reset()
    np.testing.assert_array_equal(obs_a, obs_b)
    _assert_same_reset_infos(adapter, dummy, "reset")
    rng = np.random.default_rng(1)
    ends = 0
    for k in range(300):
        actions = rng.uniform(-1, 1, (N, 3)).astype(np.float32)
        a, b = adapter.step(actions), dummy.step(actions)
        _assert_same_step(a, b, f"step {k}")
        _assert_same_reset_infos(adapter, dummy, f"step {k}")
        ends += int(a[2].sum())
    assert ends >= 6  # several autoresets compared, terminal observations included
    # a second reset with new options: options are used once, then the task's range again
    for env in (adapter, dummy):
        env.set_options([{"spin_rate": 7.5}, {"spin_rate": 6.5}, {}])
    np.testing.assert_array_equal(adapter.reset(), dummy.reset())
    _assert_same_reset_infos(adapter, dummy, "second reset")


def test_set_options_applies_each_envs_options():
    """Defect 2: a list of options gave every sub-env the first one's ([0.3, 0.3])."""
    adapter = TetherSB3VecEnv("tether_env/Deploy-v2", num_envs=2, seed=0)
    adapter.set_options([{"duration_orbits": 0.3}, {"duration_orbits": 0.9}])
    adapter.reset()
    assert [info["scenario"].duration_orbits for info in adapter.reset_infos] == [0.3, 0.9]
    with pytest.raises(ValueError, match="a list of options must have 2 entries .*got 3"):
        adapter.set_options([{}, {}, {}])
        adapter.reset()


class _ZeroPolicy:
    """The sine law (zero action) as SB3's PolicyPredictor."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.zeros((len(observation), 3), dtype=np.float32), state


def test_evaluate_policy_counts_the_same_episodes_without_a_warning():
    """``monitor=True``: env_is_wrapped(Monitor) holds, as for DummyVecEnv of Monitor envs, and
    evaluate_policy gives the same episode returns and lengths, without its Monitor warning."""
    env_id = "tether_env/Deploy-v1"
    adapter, dummy = _pair(env_id, monitor=True, **SHORT)
    assert adapter.env_is_wrapped(Monitor) == dummy.env_is_wrapped(Monitor) == [True] * N
    assert adapter.env_is_wrapped(gym.Wrapper) == [True] * N  # Monitor is a gym.Wrapper
    results = []
    for env in (adapter, dummy):
        env.seed(3)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            results.append(
                evaluate_policy(_ZeroPolicy(), env, n_eval_episodes=6, return_episode_rewards=True)
            )
    assert results[0] == results[1] and len(results[0][0]) == 6
    # without monitor the adapter says so (as DummyVecEnv of bare envs), and VecMonitor over it
    # is what evaluate_policy accepts
    bare = TetherSB3VecEnv(env_id, num_envs=N, seed=3, **SHORT)
    assert bare.env_is_wrapped(Monitor) == [False] * N
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rewards, lengths = evaluate_policy(
            _ZeroPolicy(), VecMonitor(bare), n_eval_episodes=6, return_episode_rewards=True
        )
    assert lengths == results[0][1]  # VecMonitor sums the float32 rewards, Monitor float64
    np.testing.assert_allclose(rewards, results[0][0], rtol=1e-5)


def test_monitor_episode_info_equals_monitors():
    adapter, dummy = _pair("tether_env/Deploy-v2", monitor=True, **SHORT)
    for env in (adapter, dummy):
        env.seed(8)
    np.testing.assert_array_equal(adapter.reset(), dummy.reset())
    episodes = 0
    for k in range(250):
        actions = np.full((N, 3), 0.3, dtype=np.float32)
        a, b = adapter.step(actions), dummy.step(actions)
        _assert_same_step(a, b, f"step {k}")
        episodes += sum("episode" in info for info in a[3])
    assert episodes >= N


def test_env_method_and_set_attr_with_indices():
    adapter, dummy = _pair("tether_env/Deploy-v2", **SHORT)
    for env in (adapter, dummy):
        env.seed(5)
        env.reset()
        env.step(np.full((N, 3), 0.5, dtype=np.float32))
    ours = adapter.env_method("formation_state", indices=[2, 0])
    theirs = dummy.env_method("formation_state", indices=[2, 0])
    for (p, s), (q, t) in zip(ours, theirs, strict=True):
        assert p == q
        for field in ("position_m", "velocity", "unstretched_lengths_m"):
            np.testing.assert_array_equal(getattr(s, field), getattr(t, field))
        assert (s.anomaly_rad, s.time) == (t.anomaly_rad, t.time)
    assert len(adapter.env_method("formation_state")) == N
    # a shared attribute or method is refused for a subset, naming what can be per env
    with pytest.raises(ValueError, match=r"set_attr\('task'\): indices=\[1\] name a subset"):
        adapter.set_attr("task", adapter.task, indices=[1])
    with pytest.raises(ValueError, match=r"per-sub-env methods: \['formation_state', 'render'\]"):
        adapter.env_method("close", indices=[0, 1])


def test_images_and_video_as_sb3_records_them(tmp_path):
    pytest.importorskip("moviepy")
    from stable_baselines3.common.vec_env import VecVideoRecorder

    adapter, dummy = _pair("tether_env/Deploy-v2", render_mode="rgb_array", **SHORT)
    for env in (adapter, dummy):
        env.seed(2)
        env.reset()
    images, expected = adapter.get_images(), dummy.get_images()
    assert len(images) == N and all(img.ndim == 3 and img.shape[2] == 3 for img in images)
    for img, ref in zip(images, expected, strict=True):
        np.testing.assert_array_equal(img, ref)
    np.testing.assert_array_equal(adapter.render(), dummy.render())  # tiled by SB3
    np.testing.assert_array_equal(
        adapter.env_method("render", indices=[1])[0], dummy.env_method("render", indices=[1])[0]
    )
    assert adapter.metadata["render_fps"] == dummy.metadata["render_fps"]
    recorder = VecVideoRecorder(
        adapter, str(tmp_path), record_video_trigger=lambda step: step == 0, video_length=3
    )
    recorder.reset()
    for _ in range(4):
        recorder.step(np.zeros((N, 3), dtype=np.float32))
    recorder.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 0
