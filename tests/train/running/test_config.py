"""train.running.config parsing: zoo's dict strings and ``lin_`` schedules, without ``eval``."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest
import torch.nn as nn
import yaml

from train.running.config import load_hyperparams, parse_dict_string, schedule, to_yaml


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-4.5, ortho_init=False)",
            {
                "net_arch": [64, 64],
                "activation_fn": nn.Tanh,
                "log_std_init": -4.5,
                "ortho_init": False,
            },
        ),
        ("dict(net_arch=dict(pi=[32], vf=[64, 64]))", {"net_arch": {"pi": [32], "vf": [64, 64]}}),
        (
            "{'norm_obs': True, 'norm_reward': False, 'gamma': 0.995}",
            {"norm_obs": True, "norm_reward": False, "gamma": 0.995},
        ),
        (
            "dict(a=(1, +2.5), b=None, c='x', d=1e-3)",
            {"a": (1, 2.5), "b": None, "c": "x", "d": 1e-3},
        ),
    ],
)
def test_zoo_dict_strings_parse_to_the_python_value(text, expected):
    assert parse_dict_string(text) == expected
    # the oracle: for these (harmless) literals Python's own evaluation gives the same dict
    assert parse_dict_string(text) == eval(text, {"dict": dict, "nn": nn, "__builtins__": {}})  # noqa: S307


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("__import__('os').system('true')", "not a literal"),
        ("dict(a=open('x'))", "not a literal"),
        ("dict(a=nn.functional)", "not a torch.nn module class"),
        ("dict(a=nn.NoSuchLayer)", "nn.NoSuchLayer"),
        ("dict(a=1 + 2)", "not a literal"),
        ("dict(**x)", "keyword arguments only"),
        ("dict(net_arch=[64, 64]", "cannot parse"),
        ("[64, 64]", "expected a dict"),
    ],
)
def test_bad_dict_strings_are_refused_with_the_text(text, match):
    with pytest.raises(ValueError, match=match):
        parse_dict_string(text)


def test_lin_schedule_is_zoos_linear_schedule():
    lr = schedule("lin_3e-4", "learning_rate")
    # zoo's linear_schedule: progress_remaining * initial_value
    for progress in (1.0, 0.75, 0.5, 0.1, 0.0):
        assert lr(progress) == pytest.approx(progress * 3e-4, rel=1e-12, abs=1e-18)
    assert pickle.loads(pickle.dumps(lr))(0.5) == pytest.approx(1.5e-4)  # saved with the model
    assert schedule(3e-4) == 3e-4 and schedule(0.2, "clip_range") == 0.2


@pytest.mark.parametrize(
    "value", ["lin_", "lin_abc", "lin_-1e-3", "lin_0", "lin_nan", "3e-4x", "cos_3e-4"]
)
def test_bad_schedules_name_the_key_and_value(value):
    with pytest.raises(ValueError, match=rf"clip_range: {value!r} is not a schedule"):
        schedule(value, "clip_range")


def test_a_bad_schedule_in_a_config_file_fails_at_load(tmp_path):
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump({"default": {"learning_rate": "lin_3e4x", "n_envs": 2}}))
    with pytest.raises(ValueError, match=r"bad.yml: learning_rate: 'lin_3e4x'"):
        load_hyperparams("ppo", "tether_env/Deploy-v2", path)
    path.write_text(yaml.safe_dump({"default": {"policy_kwargs": "dict(a=exec('1'))"}}))
    with pytest.raises(ValueError, match="not a literal"):
        load_hyperparams("ppo", "tether_env/Deploy-v2", path)


def test_the_stiff_residual_entry_is_the_shipped_reconfigure_stiff_agents_config():
    """residual_ppo.yml's stiff entry resolves to the hyperparameters the shipped
    ReconfigureStiff-v2 agent was trained with (its run's config.yml), so RetrieveStiff-v2's run
    on the same entry uses that recipe."""
    shipped = Path(__file__).parents[3] / "agents/pretrained/ReconfigureStiff-v2/residual_ppo"
    recorded = yaml.safe_load((shipped / "config.yml").read_text())["hyperparams"]
    for env_id in ("tether_env/ReconfigureStiff-v2", "tether_env/RetrieveStiff-v2"):
        assert load_hyperparams("residual_ppo", env_id) == recorded


@pytest.mark.parametrize(
    "text",
    [
        "dict(net_arch=[16], activation_fn=nn.Tanh)",
        "dict(net_arch=dict(pi=[64, 64], vf=[64]), activation_fn=nn.ReLU, ortho_init=False)",
        "dict(net_arch=[], activation_fn=nn.ELU, log_std_init=-3.5, pair=(1, 'a'))",
    ],
)
def test_a_config_with_a_torch_class_is_written_as_yaml_that_loads_back(tmp_path, text):
    """A run's config.yml holds its resolved hyperparams; a policy_kwargs with a torch.nn class
    (which YAML cannot hold) is written as the zoo string, which the loader parses back."""
    resolved = {"policy": "MlpPolicy", "policy_kwargs": parse_dict_string(text), "n_envs": 4}
    env_id = "tether_env/Deploy-v2"
    table = tmp_path / "table.yml"
    table.write_text(to_yaml({"default": resolved}))
    assert load_hyperparams("ppo", env_id, table) == resolved
    run = tmp_path / "config.yml"  # a run's own config (what --resume and --config RUN read)
    run.write_text(to_yaml({"env_id": env_id, "algo": "ppo", "hyperparams": resolved}))
    assert "nn." in run.read_text()
    assert load_hyperparams("ppo", env_id, run) == resolved
