"""The SBX algorithms (SAC on ``backend: sbx``, TQC, CrossQ) through a whole ``python -m train``
run on a tiny config: training, EvalCallback, checkpoints (SBX's archive, which SB3's member
check would refuse), the final save and run metadata, ``load_agent`` and ``train.ship`` (its
acting copy) giving the trained model's own deterministic actions on raw observations, and a
resume from a checkpoint."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
import yaml

from agents.learners import SBX, backend_installed
from agents.pretrained import load_agent
from tests.conftest import JAX_GROUP
from train.reporting import ship as ship_module
from train.running.config import load_hyperparams
from train.running.run import train
from train.running.runconfig import RunSpec
from train.running.rundir import checkpoint_problem

pytestmark = [
    pytest.mark.skipif(not backend_installed(SBX), reason="needs the jax extra (SBX)"),
    JAX_GROUP,
]

ENV_ID = "tether_env/Deploy-v2"
STEPS = 1024  # env steps between checkpoints and evaluations
TINY = {
    "n_timesteps": 2 * STEPS,
    "n_envs": 4,
    "learning_starts": 256,
    "batch_size": 64,
    "buffer_size": 4 * STEPS,
    "gradient_steps": 1,
    "eval_freq": STEPS,
    "n_eval_episodes": 2,
    "n_eval_envs": 2,
    "save_freq": STEPS,
    "report_episodes": 2,
    "env_kwargs": {"duration_orbits_range": [0.2, 0.25], "settle_orbits": 0.1},
}
ALGOS = ("sac", "tqc", "crossq")


def tiny_config(algo: str, path, **changes) -> dict:
    """The algo's YAML default entry on SBX with small networks and TINY's budget, written to
    ``path``; returns the entry."""
    hp = load_hyperparams(algo, ENV_ID)
    policy_kwargs = {**(hp.get("policy_kwargs") or {}), "net_arch": [32, 32]}
    if algo == "tqc":
        policy_kwargs["n_quantiles"] = 5
    entry = {**hp, **TINY, "backend": SBX, "policy_kwargs": policy_kwargs, **changes}
    path.write_text(yaml.safe_dump({"default": entry}))
    return entry


def spec(algo: str, config, out) -> RunSpec:
    return RunSpec(
        ENV_ID,
        algo,
        config_file=str(config),
        out=str(out),
        progress_bar=False,
        report=False,
        verbose=0,
    )


def raw_observations(n: int = 6) -> np.ndarray:
    env = gym.make(ENV_ID)
    return np.stack([env.reset(seed=3_000_000 + i)[0] for i in range(n)]).astype(np.float32)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ALGOS)
def test_an_sbx_run_trains_evaluates_checkpoints_and_loads_back(algo, tmp_path, monkeypatch):
    monkeypatch.setenv("PJRT_NPROC", "1")  # what train() would set, restored after the test
    entry = tiny_config(algo, tmp_path / "tiny.yml")
    trained = {}
    run_dir = train(
        spec(algo, tmp_path / "tiny.yml", tmp_path / "run"),
        on_evaluation=(lambda evaluator: trained.setdefault("model", evaluator.model),),
    )
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["algo"] == algo and meta["backend"] == SBX and meta["from_scratch"]
    assert meta["total_timesteps"] == TINY["n_timesteps"] and "jax" in meta["versions"]
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    assert config["hyperparams"]["policy_kwargs"] == entry["policy_kwargs"]  # not the model's
    history = np.load(run_dir / "evaluations.npz")
    assert history["timesteps"].tolist() == [STEPS, 2 * STEPS]
    for steps in (STEPS, 2 * STEPS):
        model = run_dir / "checkpoints" / f"model_{steps}_steps.zip"
        stats = run_dir / "checkpoints" / f"model_vecnormalize_{steps}_steps.pkl"
        assert checkpoint_problem(model, stats, SBX) is None
        assert "policy.pth" in checkpoint_problem(model, stats)  # SB3's members: not SBX's
    # the trained model itself (the object saved as model.zip) against its loaded agent
    obs = raw_observations()
    assert entry["normalize"]["norm_obs"] is False  # the model acts on raw observations
    expected, _ = trained["model"].predict(obs, deterministic=True)
    agent = load_agent(run_dir)
    assert agent.backend == SBX and agent.algo == algo
    np.testing.assert_array_equal(agent.predict(obs)[0], expected)
    one, _ = trained["model"].predict(obs[0], deterministic=True)  # a batch of 1 rounds apart
    np.testing.assert_array_equal(agent.predict(obs[0])[0], one)
    best = load_agent(run_dir / "best_model.zip")
    assert best.predict(obs)[0].shape == expected.shape
    # shipped: the acting copy, small, acting as the trained model
    monkeypatch.setattr(ship_module, "PRETRAINED_DIR", tmp_path / "pretrained")
    shipped = ship_module.ship(run_dir, episodes=2, verbose=0)
    assert (shipped / "model.zip").stat().st_size < (run_dir / "model.zip").stat().st_size
    np.testing.assert_array_equal(load_agent(shipped).predict(obs)[0], expected)
    assert json.loads((shipped / "results.json").read_text())["backend"] == SBX


class Interrupted(Exception):
    pass


@pytest.mark.slow
def test_an_sbx_run_resumes_from_its_checkpoint(tmp_path, monkeypatch):
    """CrossQ (batch-norm statistics in its saved states), stopped by its evaluation at
    2 x STEPS before that step's checkpoint, goes on from the one at STEPS to its budget."""
    monkeypatch.setenv("PJRT_NPROC", "1")
    tiny_config("crossq", tmp_path / "tiny.yml", n_timesteps=3 * STEPS, eval_freq=2 * STEPS)

    def stop(evaluator):
        raise Interrupted

    with pytest.raises(Interrupted):
        train(spec("crossq", tmp_path / "tiny.yml", tmp_path / "run"), on_evaluation=(stop,))
    run_dir = tmp_path / "run"
    assert not (run_dir / "model.zip").exists()
    resumed = RunSpec(None, None, seed=None, progress_bar=False, report=False, verbose=0)
    train(resumed, resume=str(run_dir))
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["resumes"] == 1 and meta["resumed_from"]["timesteps"] == STEPS
    assert meta["total_timesteps"] == 3 * STEPS and meta["backend"] == SBX
    history = np.load(run_dir / "evaluations.npz")["timesteps"].tolist()
    assert history and history[-1] == 3 * STEPS and min(history) > STEPS
    load_agent(run_dir).predict(raw_observations(2))
