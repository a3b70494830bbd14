"""Headless rendering shows the formation, with slack tethers marked."""

import gymnasium as gym
import numpy as np

from tether_env.envs.render import SLACK_COLOR


def _red_pixels(frame):
    rgb = np.array([int(SLACK_COLOR[i : i + 2], 16) for i in (1, 3, 5)])
    return int(np.sum(np.all(np.abs(frame.astype(int) - rgb) < 12, axis=-1)))


def test_rgb_array_frame_has_content_and_marks_slack():
    env = gym.make("tether_env/Deploy-v0", render_mode="rgb_array")
    env.reset(seed=0, options={"nominal": True})
    taut = env.render()
    assert taut.shape == (360, 640, 3) and taut.dtype == np.uint8
    assert len(np.unique(taut.reshape(-1, 3), axis=0)) > 20  # real drawing, not a blank canvas
    assert _red_pixels(taut) == 0  # all taut at the start
    slack_frame = None
    for _ in range(400):  # the sine law slackens the tethers
        _, _, term, _, info = env.step(np.zeros(3))
        if info["slack_fraction_step"] == 1.0:
            frame = env.render()
            if _red_pixels(frame) > 50:
                slack_frame = frame
                break
        if term:
            break
    assert slack_frame is not None


def test_render_mode_none_returns_none_and_bad_mode_raises():
    env = gym.make("tether_env/Deploy-v0")
    env.reset(seed=0)
    assert env.render() is None
    import pytest

    from tether_env.envs import TetherFormationEnv

    with pytest.raises(ValueError, match="render_mode"):
        TetherFormationEnv(render_mode="human")


def test_record_video_writes_an_mp4(tmp_path):
    import pytest

    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(
        gym.make("tether_env/Deploy-v0", render_mode="rgb_array"),
        str(tmp_path / "v"),
        episode_trigger=lambda e: True,
        video_length=20,
    )
    env.reset(seed=0)
    for _ in range(25):
        env.step(np.zeros(3))
    env.close()
    videos = list((tmp_path / "v").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 10_000


def test_the_reconfiguration_target_is_drawn_turned_with_the_formation():
    """At the end of a damped reconfiguration the formation is its target: the drawn target
    triangle lies on the satellites (within the tethers' stretch), at the start it does not."""
    from agents import ShapingDamperPolicy
    from tether_env.envs.render import TARGET_COLOR, orbital_plane_positions, target_positions

    env = gym.make("tether_env/Reconfigure-v2", render_mode="rgb_array")
    obs, _ = env.reset(seed=2_000_001)
    batch = env.unwrapped._batch
    xy = orbital_plane_positions(batch, 0)
    size = float(np.max(np.abs(xy)))
    assert np.max(np.abs(target_positions(batch, 0, xy) - xy[:, :2])) > 0.2 * size
    grey = np.array([int(255 * float(TARGET_COLOR))] * 3)
    frame = env.render()
    assert int(np.sum(np.all(np.abs(frame.astype(int) - grey) < 8, axis=-1))) > 50
    policy, done = ShapingDamperPolicy(env), False
    while not done:
        obs, _, done, _, info = env.step(policy.predict(obs)[0])
    assert info["is_success"]
    xy = orbital_plane_positions(batch, 0)
    gap = np.max(np.abs(target_positions(batch, 0, xy) - xy[:, :2]))
    assert gap < 0.01 * float(np.max(np.abs(xy)))
