"""Training callbacks: the EvalCallback history (evaluations.npz, resumed from the file), the
failure taxonomy of every evaluation in the logger, against EvalCallback's own success rate, and
its length errors against each episode's own targets."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.logger import KVWriter, Logger

from agents import SineLawPolicy
from tether_env.evaluation import FAILURE_CLASSES
from train.running.callbacks import EvalHistory, RunEvaluator, callbacks
from train.running.config import split
from train.running.envs import make_eval_env, make_train_env
from train.running.run import DEFAULTS, build_model


class Capture(KVWriter):
    """Every logger dump, as (step, {key: value})."""

    def __init__(self) -> None:
        self.dumps: list[tuple[int, dict]] = []

    def write(self, key_values, key_excluded, step=0) -> None:
        self.dumps.append((step, dict(key_values)))


def test_restore_keeps_the_evaluations_up_to_the_checkpoint(tmp_path):
    path = tmp_path / "evaluations.npz"
    results = [[1.0, 3.0], [5.0, 7.0], [9.0, 11.0]]
    np.savez(
        path,
        timesteps=[512, 1024, 1536],
        results=results,
        ep_lengths=[[10, 10]] * 3,
        successes=[[True, False]] * 3,
        wall_s=[1.0, 2.0, 3.0],
        **{f"fail_{c}": [1, 0, 0] for c in FAILURE_CLASSES},
    )
    history = EvalHistory(path)
    assert history.restore(1024) == 6.0  # the best mean return up to step 1024, not 10
    assert history.columns["timesteps"] == [512, 1024]
    assert history.columns["results"] == results[:2]
    assert history.columns["successes"] == [[True, False]] * 2
    assert history.columns["fail_slack_early"] == [1, 0]
    assert EvalHistory(tmp_path / "none.npz").restore(1024) == -np.inf


def test_every_evaluation_logs_its_failure_taxonomy(tmp_path):
    hp = {
        **DEFAULTS,
        "n_timesteps": 256,
        "n_envs": 2,
        "n_steps": 64,
        "batch_size": 128,
        "n_epochs": 1,
        "policy_kwargs": {"net_arch": [8]},
        "eval_freq": 128,
        "n_eval_episodes": 3,
        "n_eval_envs": 2,  # 2 + 1 episodes: evaluate_policy's uneven split is followed
        "save_freq": 128,
        "env_kwargs": {"duration_orbits_range": [0.2, 0.25], "settle_orbits": 0.1},
    }
    config = {"env_id": "tether_env/Deploy-v2", "algo": "ppo", "seed": 3, "hyperparams": hp}
    run, _ = split(hp)
    env = make_train_env(config["env_id"], hp["n_envs"], 3, run, None, None, 0)
    model = build_model(config, env, tmp_path)
    capture = Capture()
    model.set_logger(Logger(None, [capture]))
    seen = []  # what a hook (the sweep's Tune report) is handed after each evaluation
    run_callbacks = callbacks(config, env, tmp_path, on_evaluation=[seen.append])
    model.learn(hp["n_timesteps"], callback=run_callbacks)
    evaluator = run_callbacks.callbacks[0]
    assert isinstance(evaluator, RunEvaluator) and seen == [evaluator, evaluator]
    evals = np.load(tmp_path / "evaluations.npz")
    # the episodes recorded are those evaluate_policy scored: its mean return, SB3's own lists
    assert np.mean(evals["results"][-1]) == pytest.approx(evaluator.last_mean_reward, rel=1e-6)
    assert evaluator.evaluations_timesteps == [128, 256]
    assert evaluator.evaluations_successes == evals["successes"].tolist()
    assert evals["timesteps"].tolist() == [128, 256]
    assert np.asarray(evals["successes"]).shape == (2, 3)
    assert list((tmp_path / "checkpoints").glob("model_vecnormalize_*_steps.pkl"))
    logged = {}
    for step, values in capture.dumps:
        logged.setdefault(step, {}).update(values)
    for k, step in enumerate([128, 256]):
        counts = [logged[step][f"eval/fail_{c}"] for c in FAILURE_CLASSES]
        assert counts == [int(evals[f"fail_{c}"][k]) for c in FAILURE_CLASSES]
        # SB3's success rate (from info["is_success"]) and the taxonomy count the same episodes
        assert logged[step]["eval/success_rate"] == pytest.approx(1 - sum(counts) / 3)
        assert sum(counts) == 3 - int(np.sum(evals["successes"][k]))


@pytest.mark.parametrize("env_id", ["tether_env/Reconfigure-v2", "tether_env/Deploy-v2"])
def test_the_length_errors_are_against_each_episode_s_own_targets(tmp_path, env_id):
    """Each scored episode's length errors are its final lengths less its own targets: their
    largest is the env's ``final_length_error_m`` (from the episode's row), and a length counts
    as out of tolerance exactly when the env's success says so (Reconfigure draws the targets
    per reset; the task's ``final_lengths_m`` is a placeholder there)."""
    short = {"duration_orbits_range": [0.2, 0.25], "settle_orbits": 0.1}
    env = make_eval_env(env_id, 2, 5, {"env_kwargs": short}, None)
    evaluator = RunEvaluator(env, tmp_path / "evaluations.npz")
    ends = []

    def callback(locals_, globals_):
        evaluator._log_success_callback(locals_, globals_)
        if locals_["done"]:
            ends.append(locals_["info"])

    task = env.get_attr("task")[0]
    for _ in range(2):  # a second evaluation starts from a new reset
        evaluator.episodes, ends = [], []
        evaluate_policy(SineLawPolicy(task), env, n_eval_episodes=5, callback=callback)
        evaluator._targets = None  # as _on_step does after each evaluation
        assert len(evaluator.episodes) == len(ends) == 5
        for episode, info in zip(evaluator.episodes, ends, strict=True):
            errors = np.abs(episode["length_error_m"])
            assert errors.max() == pytest.approx(info["final_length_error_m"], rel=1e-9, abs=1e-9)
            if info["termination_reason"] == "horizon" and episode["first_slack_step"] is None:
                assert info["is_success"] == (not any(episode["length_out_of_tolerance"]))
        targets = [
            np.asarray(info["final_lengths_m"]) - e["length_error_m"]
            for e, info in zip(evaluator.episodes, ends, strict=True)
        ]
        distinct = len({tuple(np.round(t, 6)) for t in targets})
        assert distinct == (5 if env_id.startswith("tether_env/Reconfigure") else 1)
