"""StiffnessCurriculum: the geometric schedule in C, the episodes it draws, the log-std caps, and
the bad entries it refuses by name (at construction and in a config check)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.callbacks import CallbackList  # noqa: E402

from agents.policies import StartStdPolicy  # noqa: E402
from train.running.config import ConfigError  # noqa: E402
from train.running.envs import make_train_env  # noqa: E402
from train.running.runconfig import _check_entries  # noqa: E402
from train.running.stiffness import ScaledSchedule, StiffnessCurriculum  # noqa: E402

ENV_ID = "tether_env/DeployStiff-v2"
SPEC = {"start": 1.0e6, "begin": 100, "end": 300, "log_std_caps": {"log_std": -3.5}}


def drawn_stiffness(env) -> np.ndarray:
    """C [m] of the episodes a reset of every sub-env draws."""
    env.reset()
    return np.array([info["scenario"].stiffness_m for info in env.unwrapped.reset_infos])


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({**SPEC, "strat": 1e6}, r"unknown key\(s\) \['strat'\]; valid: \['start', 'begin'"),
        ({k: v for k, v in SPEC.items() if k != "end"}, r"stiffness_curriculum.end is required"),
        ({**SPEC, "start": 0.0}, r"start must be a stiffness C > 0 \[m\], got 0.0"),
        ({**SPEC, "start": float("nan")}, r"start must be a stiffness C > 0 \[m\], got nan"),
        ({**SPEC, "start": "stiff"}, r"start must be a stiffness C > 0 \[m\], got 'stiff'"),
        ({**SPEC, "begin": "2M"}, r"begin must be a whole number of env steps, got '2M'"),
        ({**SPEC, "end": 300.5}, r"end must be a whole number of env steps, got 300.5"),
        ({**SPEC, "begin": 300}, r"need 0 <= begin < end \(env steps\), got begin=300, end=300"),
        ({**SPEC, "begin": -1}, r"got begin=-1, end=300"),
        ({**SPEC, "log_std_caps": [-3.5]}, r"log_std_caps must be a mapping, got \[-3.5\]"),
        ({**SPEC, "log_std_caps": {"log_std": "low"}}, r"log_std_caps.log_std must be a finite"),
        ({**SPEC, "std_exponent": -0.5}, r"std_exponent must be a number in \[0, 2\], got -0.5"),
        ({**SPEC, "std_exponent": "1"}, r"std_exponent must be a number in \[0, 2\], got '1'"),
        ({**SPEC, "lr_exponent": 3}, r"lr_exponent must be a number in \[0, 2\], got 3"),
        ({**SPEC, "lr_exponent": True}, r"lr_exponent must be a number in \[0, 2\], got True"),
    ],
)
def test_bad_entries_are_refused_at_construction_by_name(spec, message):
    with pytest.raises(ValueError, match=message):
        StiffnessCurriculum(spec)


def test_a_config_check_refuses_a_bad_entry_naming_the_file_and_key():
    hp = {"stiffness_curriculum": {**SPEC, "begin": 500}}
    with pytest.raises(ConfigError, match=r"my.yml: stiffness_curriculum: .*begin=500, end=300"):
        _check_entries(ENV_ID, hp, "my.yml")
    _check_entries(ENV_ID, {"stiffness_curriculum": SPEC}, "my.yml")  # a good one passes


def test_yaml_reads_1_0e6_as_text_and_the_curriculum_takes_it():
    import yaml

    spec = yaml.safe_load("{start: 1.0e6, begin: 100, end: 3.0e2}")
    assert spec["start"] == "1.0e6"  # YAML 1.1: no sign in the exponent, not a float
    curriculum = StiffnessCurriculum({**spec, "end": 300})
    assert curriculum.start == 1.0e6


def test_the_schedule_is_geometric_from_start_to_the_task_and_the_caps_follow_1_over_c():
    env = make_train_env(ENV_ID, 2, 0, {"normalize": False}, None)
    curriculum = StiffnessCurriculum(SPEC)
    with pytest.raises(RuntimeError, match="apply"):
        curriculum.stiffness(0)
    assert curriculum.apply(env, 0) == 1.0e6
    nominal = 1.0e8  # DeployStiff-v2's C
    for steps, expected in ((100, 1.0e6), (200, 1.0e7), (250, 10**7.5), (300, nominal)):
        assert curriculum.stiffness(steps) == pytest.approx(expected, rel=1e-12)
        cap = curriculum.log_std_caps(steps)["log_std"]
        assert cap == pytest.approx(-3.5 - math.log(expected / 1.0e6), rel=1e-12)
    assert curriculum.stiffness(10**9) == nominal
    assert curriculum.log_std_caps(10**9) == {"log_std": pytest.approx(-3.5 - math.log(100.0))}
    half = StiffnessCurriculum({**SPEC, "std_exponent": 0.5})  # std as 1 / sqrt(C)
    half.apply(make_train_env(ENV_ID, 2, 0, {"normalize": False}, None), 0)
    assert half.log_std_caps(10**9) == {"log_std": pytest.approx(-3.5 - math.log(10.0))}


def test_the_episodes_draw_the_scheduled_stiffness_with_the_tasks_spread():
    env = make_train_env(ENV_ID, 64, 0, {"normalize": False}, None)
    spread = env.get_attr("task")[0].stiffness_spread
    curriculum = StiffnessCurriculum(SPEC)
    for steps in (0, 200, 300):
        stiffness = curriculum.apply(env, steps)
        drawn = drawn_stiffness(env)
        assert np.all(np.abs(drawn / stiffness - 1.0) <= spread), (steps, drawn)
        assert np.ptp(drawn) > spread * stiffness  # the spread is still drawn
    assert env.get_attr("task")[0].stiffness_m == 1.0e8  # from end on: the task


def test_the_caps_clamp_named_log_stds_only_and_an_unknown_name_is_refused():
    env = make_train_env(ENV_ID, 2, 0, {"normalize": False}, None)
    model = PPO(
        StartStdPolicy,
        env,
        n_steps=8,
        batch_size=16,
        policy_kwargs={"log_std_init": -3.5, "start_log_std_init": -1.0},
        device="cpu",
    )
    curriculum = StiffnessCurriculum(SPEC)
    curriculum.apply(env, 0)
    curriculum.cap_policy(model.policy, 0)  # at the start C the caps equal the inits: no change
    assert model.policy.log_std.detach().numpy() == pytest.approx(-3.5)
    curriculum.cap_policy(model.policy, 200)  # C = 1e7
    assert model.policy.log_std.detach().numpy() == pytest.approx(-3.5 - math.log(10.0))
    assert model.policy.start_log_std.detach().numpy() == pytest.approx(-1.0)  # not capped
    wrong = StiffnessCurriculum({**SPEC, "log_std_caps": {"logstd": -3.0}})
    wrong.apply(env, 0)
    with pytest.raises(ValueError, match=r"no parameter 'logstd'; its log-std parameters: "):
        wrong.cap_policy(model.policy, 0)


def test_a_run_trains_on_the_scheduled_tether_and_ends_with_the_std_capped(tmp_path):
    """Through the run's callbacks: applied before learn() draws the first episodes, moved at
    every rollout start, the policy's std clamped before each rollout."""
    from train.running.callbacks import callbacks
    from train.running.run import build_model

    hp = {
        "n_timesteps": 96,
        "n_envs": 2,
        "policy": "StartStdPolicy",
        "policy_kwargs": {"net_arch": [8], "log_std_init": -3.5, "start_log_std_init": -1.0},
        "n_steps": 16,
        "batch_size": 32,
        "n_epochs": 1,
        "eval_freq": 10**9,
        "n_eval_episodes": 1,
        "n_eval_envs": 1,
        "save_freq": 10**9,
        "stiffness_curriculum": {
            "start": 1.0e6,
            "begin": 32,
            "end": 64,
            "log_std_caps": {"log_std": -3.5, "start_log_std": -1.0},
            "lr_exponent": 1.0,
        },
    }
    config = {"env_id": ENV_ID, "algo": "ppo", "seed": 0, "hyperparams": hp}
    env = make_train_env(ENV_ID, 2, 0, {}, None)
    model = build_model(config, env, tmp_path)
    run_callbacks = callbacks(config, env, tmp_path)
    assert env.get_attr("task")[0].stiffness_m == 1.0e6
    first = drawn_stiffness(env)  # what learn()'s first reset draws, after callbacks() applied
    assert np.all(np.abs(first / 1.0e6 - 1.0) <= 0.1)
    model.learn(96, callback=CallbackList([run_callbacks]))
    assert env.get_attr("task")[0].stiffness_m == 1.0e8  # the last rollout started past end
    # clamped at the last rollout start to -3.5 - ln(100); one update of one epoch moves it by
    # at most Adam's step (the learning rate) per gradient step
    assert np.all(model.policy.log_std.detach().numpy() < -3.5 - math.log(100.0) + 0.01)
    assert np.all(model.policy.start_log_std.detach().numpy() < -1.0 - math.log(100.0) + 0.01)
    # the last update ran at a hundredth of the configured learning rate
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(3e-6)


def test_the_learning_rate_scales_as_a_power_of_start_over_c_and_survives_a_pickle():
    import pickle

    from stable_baselines3.common.utils import LinearSchedule

    env = make_train_env(ENV_ID, 2, 0, {"normalize": False}, None)
    model = PPO("MlpPolicy", env, n_steps=8, batch_size=16, learning_rate=3e-4, device="cpu")
    base = model.lr_schedule
    curriculum = StiffnessCurriculum({**SPEC, "lr_exponent": 1.0})
    curriculum.apply(env, 0)
    curriculum.scale_learning_rate(model, 200)  # C = 1e7: a tenth
    assert model.lr_schedule(1.0) == pytest.approx(3e-5)
    curriculum.scale_learning_rate(model, 300)  # C = 1e8: a hundredth of the base, not of 3e-5
    assert model.lr_schedule(0.5) == pytest.approx(3e-6) and model.lr_schedule.base is base
    restored = pickle.loads(pickle.dumps(model.lr_schedule))
    assert restored(1.0) == pytest.approx(3e-6)
    linear = ScaledSchedule(LinearSchedule(3e-4, 0.0, 1.0), 0.5)
    assert linear(0.5) == pytest.approx(0.5 * 1.5e-4)
    untouched = StiffnessCurriculum(SPEC)  # lr_exponent 0: the schedule is left as it is
    untouched.apply(env, 0)
    model.lr_schedule = base
    untouched.scale_learning_rate(model, 300)
    assert model.lr_schedule is base
