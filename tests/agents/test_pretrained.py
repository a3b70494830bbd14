"""Shipped agents: they load through ``agents.load_pretrained`` and beat the sine law on fixed
seeds (measured, not shape checks); bad names and corrupt files give errors listing valid ones."""

from __future__ import annotations

import functools
import shutil

import numpy as np
import pytest

from agents import (
    PretrainedAgentError,
    SineLawPolicy,
    available_pretrained,
    load_agent,
    load_pretrained,
)
from agents.pretrained import SHARED_PARAMETER_AGENTS, SharedParameterAgent, pretrained_path
from tether_env.evaluation import TEST_SEED, run_episodes, summarize

SHIPPED = available_pretrained()


REQUIRED = {
    # the main job's agent; at the damper; the decentralised one (issue 25)
    "tether_env/Deploy-v2": {"ppo", "residual_ppo", "decentralised_ppo"},
    "tether_env/Retrieve-v2": {"residual_ppo"},  # at the damper (issue 22 item 4)
    "tether_env/DeployStiff-v2": {"residual_ppo"},
    "tether_env/Reconfigure-v2": {"ppo"},  # from scratch, one seed each (issue 24)
    "tether_env/StationKeep-v2": {"ppo"},
    "tether_env/Deploy-v1": {"ppo"},
    "tether_env/Deploy-v0": {"bc_ppo", "bc_sac", "residual_ppo"},
    "tether_env/Retrieve-v0": {"bc_ppo", "bc_sac", "residual_ppo"},
}


def test_required_agents_are_shipped():
    for env_id, required in REQUIRED.items():
        algos = {algo for env, algo in SHIPPED if env == env_id}
        assert required <= algos, (env_id, algos)


@pytest.mark.parametrize(("env_id", "algo"), SHIPPED)
def test_every_agent_says_how_it_was_made(env_id, algo):
    """Plain algorithm names learned from scratch; bc_/residual_ agents say so in their files."""
    agent = load_pretrained(env_id, algo)
    base = algo.removeprefix("decentralised_")  # a policy shared by the satellites, same algo
    scratch = not base.startswith(("bc_", "residual_"))
    assert agent.run_info["from_scratch"] is scratch
    assert agent.run_info["algo"] == agent.config["algo"] == base
    shared = agent.config.get("agents") == SHARED_PARAMETER_AGENTS
    assert shared is algo.startswith("decentralised_") is isinstance(agent, SharedParameterAgent)
    hp = agent.config["hyperparams"]
    assert bool(hp.get("bc_warmstart")) is algo.startswith("bc_")
    assert bool(hp.get("residual")) is algo.startswith("residual_")
    assert agent.run_info["made_by"]


def test_an_agent_refuses_an_env_of_another_task_version():
    import gymnasium as gym

    agent = load_pretrained("tether_env/Deploy-v0", "bc_ppo")
    env = gym.make("tether_env/Deploy-v1")
    with pytest.raises(PretrainedAgentError, match=r"Deploy-v0.*\(33,\).*Deploy-v1.*\(39,\)"):
        agent.check_env(env)
    obs, _ = env.reset(seed=TEST_SEED)
    with pytest.raises(PretrainedAgentError, match=r"trained on tether_env/Deploy-v0.*\(39,\)"):
        agent.predict(obs)


def test_an_agent_refuses_another_task_of_the_same_shapes():
    import gymnasium as gym

    from tether_env._registration import ENV_KWARGS
    from tether_env.envs.vector_env import TetherFormationVectorEnv

    agent = load_pretrained("tether_env/Deploy-v1", "ppo")
    agent.check_env(gym.make("tether_env/Deploy-v1"))
    retrieve = gym.make("tether_env/Retrieve-v1")  # same spaces as Deploy-v1
    with pytest.raises(PretrainedAgentError, match="not on tether_env/Retrieve-v1.*allow_other"):
        agent.check_env(retrieve)
    agent.check_env(retrieve, allow_other_task=True)
    vector = gym.make_vec("tether_env/Retrieve-v1", 2, vectorization_mode="vector_entry_point")
    with pytest.raises(PretrainedAgentError, match="not on tether_env/Retrieve-v1"):
        agent.check_env(vector)
    # no spec: the TaskConfig tells the tasks apart (lengths, stiffness, version)
    raw = TetherFormationVectorEnv(num_envs=2, **ENV_KWARGS["tether_env/Retrieve-v1"])
    with pytest.raises(PretrainedAgentError, match="initial_lengths_m.*final_lengths_m"):
        agent.check_env(raw)
    agent.check_env(TetherFormationVectorEnv(num_envs=2, **ENV_KWARGS["tether_env/Deploy-v1"]))
    stiff = TetherFormationVectorEnv(num_envs=2, **ENV_KWARGS["tether_env/DeployStiff-v1"])
    with pytest.raises(PretrainedAgentError, match=r"\['stiffness_m'\]"):
        agent.check_env(stiff)


# The agents are scored on fresh scenarios (TEST_SEED + i, never seen in training or in their
# held-out record) and must succeed as often as their shipped record (200 held-out episodes,
# results.json) says, within binomial noise: at least the RECORD_QUANTILE quantile of
# Binomial(n, p), p = (successes + 1/2) / (episodes + 1) of the record (so a 200/200 record
# still allows a rare failure). Measured on 100 episodes, 2026-12-18: Deploy-v2 ppo 93 (bound
# 83), Deploy-v1 ppo 92 (80), Retrieve-v0 bc_ppo 89 / bc_sac 87 (77), residual_ppo 93 (88),
# Deploy-v0 agents 100 (97). The former check (within 0.25 of the damper on 20 episodes) passed
# an agent that lost 5 of 20 episodes to the damper.
RECORD_QUANTILE = 1e-3
EPISODES = 100  # every shipped agent (slow suite)
FAST_EPISODES = 30  # the main job's agent (default suite)
MAIN_AGENT = ("tether_env/Deploy-v2", "ppo")


@functools.cache
def baseline_episodes(env_id: str, n: int) -> dict:
    """Sine law and damper episodes on the agents' test seeds (computed once per env and n)."""
    import gymnasium as gym

    from agents import ShapingDamperPolicy

    env = gym.make(env_id).unwrapped
    return {
        name: run_episodes(env_id, cls(env), n, TEST_SEED, trace=False)[0]
        for name, cls in (("sine", SineLawPolicy), ("damper", ShapingDamperPolicy))
    }


def _slack_episodes(episodes) -> float:
    """Fraction of episodes that end at a slack substep (task v1)."""
    return float(np.mean([e["termination_reason"] == "slack" for e in episodes]))


def least_successes(record: dict, n: int) -> int:
    """The fewest successes in ``n`` fresh episodes that the agent's record allows."""
    from scipy.stats import binom

    k, m = record["success_rate"] * record["episodes"], record["episodes"]
    return int(binom.ppf(RECORD_QUANTILE, n, (k + 0.5) / (m + 1)))


def check_agent(env_id: str, algo: str, n: int) -> None:
    agent = load_pretrained(env_id, algo)
    assert agent.env_id == env_id
    episodes, _ = run_episodes(env_id, agent, n, TEST_SEED, trace=False)
    ours = summarize(episodes)
    base = baseline_episodes(env_id, n)
    sine = summarize(base["sine"])
    # it closes more than half the gap the sine law leaves to 100 % (the sine law is at 0 % on
    # Deploy and Retrieve, but succeeds in about half of StationKeep-v2's episodes)
    assert ours["success_rate"] > sine["success_rate"] + 0.5 * (1.0 - sine["success_rate"]), (
        ours,
        sine,
    )
    assert ours["return_mean"] > sine["return_mean"], (ours, sine)
    if not env_id.endswith("-v1"):  # v0 and v2 run on through slack
        assert ours["slack_fraction_mean"] < sine["slack_fraction_mean"]
    else:  # v1 stops at the first slack substep, so the slack fraction of the steps run is
        # ~0.04 for the sine law however early it fails: compare how many episodes go slack
        assert _slack_episodes(episodes) < _slack_episodes(base["sine"]) - 0.5
    assert ours["ripple_median"] < sine["ripple_median"]
    successes = sum(bool(e["is_success"]) for e in episodes)
    record = agent.results["summary"]
    bound = least_successes(record, n)
    paired = [
        (bool(a["is_success"]), bool(d["is_success"]))
        for a, d in zip(episodes, base["damper"], strict=True)
    ]
    lost = sum(d and not a for a, d in paired)
    won = sum(a and not d for a, d in paired)
    assert successes >= bound, (
        f"{env_id} {algo}: {successes}/{n} successes, below the {bound} its record "
        f"({record['success_rate']:.3f} on {record['episodes']} held-out episodes) "
        f"allows; against the damper on the same seeds it lost {lost} and won {won}"
    )


@pytest.mark.slow
@pytest.mark.parametrize(("env_id", "algo"), SHIPPED)
def test_every_shipped_agent_beats_the_sine_law_and_matches_its_record(env_id, algo):
    check_agent(env_id, algo, EPISODES)


def test_the_main_agent_beats_the_sine_law_and_matches_its_record():
    """The fast representative: the main job's shipped agent on fewer fresh episodes."""
    assert MAIN_AGENT in SHIPPED
    check_agent(*MAIN_AGENT, FAST_EPISODES)


def test_the_record_bound_rejects_an_agent_that_loses_a_quarter():
    """What the bound buys: the former 0.25 margin let a 75 % agent pass against a 100 % damper;
    a record of 91.5 % on 200 episodes does not."""
    record = {"success_rate": 0.915, "episodes": 200}
    assert least_successes(record, EPISODES) > 0.75 * EPISODES
    assert least_successes(record, FAST_EPISODES) > 0.7 * FAST_EPISODES
    assert least_successes({"success_rate": 1.0, "episodes": 200}, EPISODES) >= 97


def test_predict_takes_raw_observations_single_and_batched():
    import gymnasium as gym

    env_id, algo = SHIPPED[0]
    agent = load_pretrained(env_id, algo)
    env = gym.make(env_id)
    obs, _ = env.reset(seed=TEST_SEED)
    single, _ = agent.predict(obs, deterministic=True)
    batch, _ = agent.predict(np.stack([obs, obs]), deterministic=True)
    assert single.shape == env.action_space.shape and np.all(np.abs(single) <= 1.0)
    np.testing.assert_allclose(batch[0], single, rtol=1e-6)
    # normalisation is applied inside: the model itself sees clipped standardised inputs
    assert np.all(np.abs(agent.normalize(obs)) <= 10.0)
    assert not np.allclose(agent.normalize(obs), obs)


def test_short_env_names_are_accepted():
    env_id, algo = SHIPPED[0]
    assert load_pretrained(env_id.removeprefix("tether_env/"), algo).algo == algo


def test_unknown_env_lists_the_envs_with_agents():
    with pytest.raises(PretrainedAgentError, match="Deploy-v0") as err:
        load_pretrained("tether_env/Nope-v0", "ppo")
    assert "Retrieve-v0" in str(err.value)


def test_unknown_algo_lists_the_valid_algos():
    with pytest.raises(PretrainedAgentError, match="valid algos") as err:
        load_pretrained("tether_env/Deploy-v0", "dqn")
    assert "'bc_ppo'" in str(err.value) and "'residual_ppo'" in str(err.value)


def test_corrupt_model_file_gives_a_clear_error(tmp_path):
    env_id, algo = SHIPPED[0]
    copy = tmp_path / "agent"
    shutil.copytree(pretrained_path(env_id, algo), copy)
    (copy / "model.zip").write_bytes(b"this is not a zip file")
    with pytest.raises(PretrainedAgentError, match="corrupt") as err:
        load_agent(copy)
    assert "Shipped agents" in str(err.value) and "'residual_ppo'" in str(err.value)


def test_missing_normalisation_stats_are_an_error(tmp_path):
    env_id, algo = SHIPPED[0]
    copy = tmp_path / "agent"
    shutil.copytree(pretrained_path(env_id, algo), copy)
    (copy / "vecnormalize.json").unlink()
    with pytest.raises(PretrainedAgentError, match="vecnormalize.json is missing"):
        load_agent(copy)


def _third(data: bytes) -> bytes:
    return data[: len(data) // 3]


CORRUPTIONS = [
    ("vecnormalize.json", _third, "invalid JSON"),
    ("vecnormalize.json", lambda d: b"\xff\xfe\x00garbage", "UnicodeDecodeError"),
    ("vecnormalize.json", lambda d: b"[1, 2, 3]", "expected a JSON object"),
    ("vecnormalize.json", lambda d: b'{"obs_mean": [0.0], "obs_var": [1.0]}', "missing key"),
    (
        "vecnormalize.json",
        lambda d: b'{"obs_mean": [0.0, 1.0], "obs_var": [1.0], "epsilon": 1e-8, "clip_obs": 10}',
        "equal-length finite vectors",
    ),
    ("config.yml", lambda d: d[:12], "missing key"),
    ("config.yml", lambda d: b"env_id: [unclosed\n  algo: {", "invalid YAML"),
    ("config.yml", lambda d: b"- just\n- a list\n", "expected a YAML mapping"),
    ("run.json", _third, "invalid JSON"),
    ("results.json", _third, "invalid JSON"),
    ("command.txt", lambda d: b"python -m train \xff\xfe", "UnicodeDecodeError"),
]


@pytest.mark.parametrize(("filename", "corrupt", "match"), CORRUPTIONS)
def test_every_corrupt_agent_file_gives_a_clear_error(tmp_path, filename, corrupt, match):
    env_id, algo = SHIPPED[0]
    copy = tmp_path / "agent"
    shutil.copytree(pretrained_path(env_id, algo), copy)
    target = copy / filename
    target.write_bytes(corrupt(target.read_bytes()))
    with pytest.raises(PretrainedAgentError, match=match) as err:
        load_agent(copy)
    message = str(err.value)
    assert str(target) in message and "corrupt" in message


def test_metadata_files_are_loaded():
    env_id, algo = SHIPPED[0]
    agent = load_agent(pretrained_path(env_id, algo))
    assert isinstance(agent.run_info, dict) and "seed" in agent.run_info
    assert isinstance(agent.results, dict)


def test_the_decentralised_agent_acts_as_its_training_side_policy():
    """``load_pretrained`` gives the shared-parameter agent the joint action that
    ``train.studies.decentralised.load_shared_policy`` (the runs' own held-out report) gives."""
    import gymnasium as gym

    from train.studies.decentralised import load_shared_policy

    agent = load_pretrained("tether_env/Deploy-v2", "decentralised_ppo")
    assert isinstance(agent, SharedParameterAgent)
    reference = load_shared_policy(pretrained_path("tether_env/Deploy-v2", "decentralised_ppo"))
    env = gym.make("tether_env/Deploy-v2")
    agent.check_env(env)
    obs, _ = env.reset(seed=TEST_SEED)
    for _ in range(20):
        action, _ = agent.predict(obs)
        assert np.array_equal(action, reference.predict(obs)[0])
        obs, *_ = env.step(action)
