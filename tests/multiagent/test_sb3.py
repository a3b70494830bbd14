"""The SB3 adapter: agent rows of the SB3 VecEnv of formations, step for step, and a
shared-parameter PPO run through ``train.decentralised`` (a few thousand steps)."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from tether_env.envs.sb3 import TetherSB3VecEnv  # noqa: E402
from tether_env.multiagent import satellites  # noqa: E402
from tether_env.multiagent.sb3 import SharedParameterSB3VecEnv  # noqa: E402

ID = "tether_env/Retrieve-v1"  # short episodes: the terminal observations are reached


def test_agent_rows_are_the_formations_step_for_step():
    rows_env = SharedParameterSB3VecEnv.make(ID, num_formations=2, seed=5)
    ref = TetherSB3VecEnv(ID, num_envs=2, seed=5)
    task = rows_env.task
    assert rows_env.num_envs == 6
    np.testing.assert_array_equal(rows_env.reset(), satellites.agent_rows(ref.reset(), task))
    assert rows_env.reset_infos[4]["scenario"] == ref.reset_infos[1]["scenario"]
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(20):
        actions = rng.uniform(-0.5, 0.5, (6, 1)).astype(np.float32)
        rows, rewards, dones, infos = rows_env.step(actions)
        obs, ref_rewards, ref_dones, ref_infos = ref.step(
            satellites.joint_actions_of_rows(actions, task)
        )
        np.testing.assert_array_equal(rows, satellites.agent_rows(obs, task))
        np.testing.assert_array_equal(rewards, np.repeat(ref_rewards, 3))
        np.testing.assert_array_equal(dones, np.repeat(ref_dones, 3))
        for f in np.flatnonzero(ref_dones):
            ends += 1
            last = satellites.agent_rows(ref_infos[f]["terminal_observation"][None], task)
            for i in range(3):
                np.testing.assert_array_equal(infos[3 * f + i]["terminal_observation"], last[i])
                assert infos[3 * f + i]["termination_reason"] == "slack"
                assert rows_env.reset_infos[3 * f + i] == ref.reset_infos[f]  # the new episode's
    assert ends >= 2
    assert rows_env.get_attr("task", indices=[4]) == [task]
    rows_env.set_attr("task", task)
    assert rows_env.env_is_wrapped(object) == [False] * 6
    assert len(rows_env.env_method("formation_state", indices=[0, 5])) == 2


@pytest.mark.slow
def test_shared_parameter_ppo_trains_and_reports(tmp_path):
    from train.studies import decentralised

    config = decentralised.resolve("tether_env/Deploy-v2", seed=3, timesteps=1536, n_formations=2)
    config["hyperparams"].update(n_steps=256, batch_size=256, n_epochs=2, report_episodes=2)
    run_dir, summary = decentralised.train(config, tmp_path / "run", argv=["train"])
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["total_timesteps"] == 3 * 1536 and meta["formation_steps"] == 1536
    assert summary["episodes"] == 2
    assert json.loads((run_dir / "results.json").read_text()) == summary
    policy = decentralised.load_shared_policy(run_dir)
    obs = np.zeros((4, satellites.single_layout(policy.task).size), dtype=np.float32)
    assert policy.predict(obs)[0].shape == (4, 3)


def startstd_config(tmp_path):
    import yaml

    from train.studies import decentralised

    config_file = tmp_path / "startstd.yml"
    policy_kwargs = {"net_arch": [8], "log_std_init": -4.0, "start_log_std_init": -1.0}
    entry = {"policy": "StartStdPolicy", "policy_kwargs": policy_kwargs}
    config_file.write_text(yaml.safe_dump({"tether_env/Deploy-v2": entry}))
    return decentralised.resolve(
        "tether_env/Deploy-v2", seed=3, timesteps=256, n_formations=2, config_file=config_file
    )


def test_a_start_std_config_reads_the_phase_at_the_agent_rows_column(tmp_path):
    """A StartStdPolicy config (its phase_index a column of the single observation) is resolved
    for agent rows: the phase index is the row's own phase column."""
    from train.studies import decentralised

    config = startstd_config(tmp_path)
    task = decentralised.registered_task("tether_env/Deploy-v2")
    column = config["hyperparams"]["policy_kwargs"]["phase_index"]
    obs = np.zeros((1, satellites.single_layout(task).size))
    obs[0, satellites.single_layout(task)["phase"].start] = 0.5
    assert np.all(satellites.agent_rows(obs, task)[:, column] == 0.5)
    assert column != satellites.single_layout(task)["phase"].start  # a remap, not a copy


@pytest.mark.slow
def test_a_start_std_policy_trained_on_agent_rows_is_wide_at_the_rows_start(tmp_path):
    """Trained through train.decentralised, the std is wide where the row's phase is 0 and narrow
    where it is 1, whatever the other columns hold."""
    from stable_baselines3 import PPO

    from train.studies import decentralised

    config = startstd_config(tmp_path)
    task = decentralised.registered_task("tether_env/Deploy-v2")
    column = config["hyperparams"]["policy_kwargs"]["phase_index"]
    config["hyperparams"].update(n_steps=128, batch_size=128, n_epochs=1, report_episodes=1)
    run_dir, _ = decentralised.train(config, tmp_path / "run", argv=["train"], held_out=False)
    policy = PPO.load(run_dir / "model.zip", device="cpu").policy
    rows = np.full((2, satellites.agent_row_size(task)), 0.5, dtype=np.float32)
    rows[:, column] = (0.0, 1.0)
    std = policy.get_distribution(policy.obs_to_tensor(rows)[0]).distribution.stddev
    assert std[0, 0] > 10 * std[1, 0]
