"""ARS (``--algo ars``, agents.ars) through a whole ``python -m train`` run on a tiny config:
candidate_episodes reaches ARS, env steps are counted once, the EvalCallback and checkpoints run,
run.json names ARS from scratch and records sb3-contrib, ``load_agent`` acts as the trained model
on raw observations (through the run's observation statistics), and a run resumes."""

from __future__ import annotations

import json
import pickle

import gymnasium as gym
import numpy as np
import pytest
import yaml

from agents.pretrained import load_agent
from train.running.config import load_hyperparams
from train.running.run import train
from train.running.runconfig import RunSpec

ENV_ID = "tether_env/Deploy-v2"
SHORT = {"duration_orbits_range": [0.2, 0.25], "settle_orbits": 0.1}


def tiny_config(path, **changes) -> dict:
    """ars.yml's default entry on 4 sub-envs, 2 pairs of 1 episode (one batch an update)."""
    entry = {
        **load_hyperparams("ars", ENV_ID),
        "n_timesteps": 1,
        "n_envs": 4,
        "n_delta": 2,
        "n_top": 2,
        "candidate_episodes": 1,
        "eval_freq": 200,
        "n_eval_episodes": 2,
        "n_eval_envs": 2,
        "save_freq": 200,
        "report_episodes": 2,
        "env_kwargs": SHORT,
        **changes,
    }
    path.write_text(yaml.safe_dump({"default": entry}))
    return entry


def spec(config, out) -> RunSpec:
    return RunSpec(
        ENV_ID, "ars", config_file=str(config), out=str(out), progress_bar=False, report=False
    )


def raw_observations(n: int = 6) -> np.ndarray:
    env = gym.make(ENV_ID, **SHORT)
    return np.stack([env.reset(seed=3_000_000 + i)[0] for i in range(n)]).astype(np.float32)


def test_an_ars_run_trains_counts_its_steps_and_loads_back(tmp_path):
    tiny_config(tmp_path / "tiny.yml", warmup_episodes=0, obs_stats="online")
    trained = {}
    run_dir = train(
        spec(tmp_path / "tiny.yml", tmp_path / "run"),
        on_evaluation=(lambda evaluator: trained.setdefault("model", evaluator.model),),
    )
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["algo"] == "ars" and meta["from_scratch"] and "ARS" in meta["made_by"]
    assert "sb3_contrib" in meta["versions"]
    model = trained["model"]
    assert model.n_eval_episodes == 1 and model._n_updates == 1  # a budget of 1: one update
    # one batch of 4 episodes on 4 sub-envs: 4 env steps per vector step, none counted twice
    longest = max(info["l"] for info in model.ep_info_buffer)
    assert meta["total_timesteps"] == model.num_timesteps == 4 * longest
    assert (run_dir / "evaluations.npz").is_file() and any((run_dir / "checkpoints").iterdir())
    obs = raw_observations()
    expected, _ = model.predict(model.get_vec_normalize_env().normalize_obs(obs))
    agent = load_agent(run_dir)
    assert agent.algo == "ars"
    np.testing.assert_allclose(agent.predict(obs)[0], expected, atol=1e-6)
    assert np.abs(expected).max() > 0  # one update moved the zero policy


class Interrupted(Exception):
    pass


def interrupted_run(tmp_path, **changes):
    """A tiny ARS run (``tiny_config`` with ``changes``, a budget of 3000 steps) stopped after
    its first update's evaluation, before it saved its model; returns its directory."""
    tiny_config(tmp_path / "tiny.yml", n_timesteps=3000, **changes)

    def stop(evaluator):
        if evaluator.model._n_updates >= 1:
            raise Interrupted

    with pytest.raises(Interrupted):
        train(spec(tmp_path / "tiny.yml", tmp_path / "run"), on_evaluation=(stop,))
    return tmp_path / "run"


def test_an_ars_run_resumes_to_its_budget(tmp_path):
    """The statistics options (a warm-up of 4 episodes, preserved statistics) through a resume:
    no second warm-up, the statistics still refitted, not updated online."""
    run_dir = interrupted_run(tmp_path, warmup_episodes=4, obs_stats="preserved")
    assert not (run_dir / "model.zip").exists()
    resumed = RunSpec(None, None, seed=None, progress_bar=False, report=False, verbose=0)
    train(resumed, resume=str(run_dir))
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["resumes"] == 1 and meta["resumed_from"]["timesteps"] > 0
    assert meta["total_timesteps"] >= 3000
    config = yaml.safe_load((run_dir / "config.yml").read_text())["hyperparams"]
    assert config["obs_stats"] == "preserved" and config["warmup_episodes"] == 4
    load_agent(run_dir).predict(raw_observations(2))
    # the scored moments came through the resume: they hold every scored step, the warm-up's
    # and each update's, and VecNormalize applies them (a field not varied yet in raw units)
    from agents.ars import ARS

    model = ARS.load(run_dir / "model.zip")
    with open(run_dir / "vecnormalize.pkl", "rb") as f:
        stats = pickle.load(f).obs_rms
    assert model._moments is not None and model._moments.count == stats.count
    assert model._moments.count > 4 * 10 * (model._n_updates + 1)
    np.testing.assert_array_equal(stats.mean, model._moments.mean)


def test_a_resume_trains_at_the_learning_rate_of_its_config(tmp_path):
    """SB3's load restores the archive's learning rate; a resume takes the run's config.yml's,
    so an edited config (a larger step for the rest of the run) is what the run trains at."""
    from agents.ars import ARS

    run_dir = interrupted_run(tmp_path, learning_rate=0.003)
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    config["hyperparams"]["learning_rate"] = 0.01
    (run_dir / "config.yml").write_text(yaml.safe_dump(config))
    seen = []

    def record(evaluator):
        seen.append((evaluator.model.learning_rate, evaluator.model.lr_schedule(1.0)))

    resumed = RunSpec(None, None, seed=None, progress_bar=False, report=False, verbose=0)
    train(resumed, resume=str(run_dir), on_evaluation=(record,))
    assert seen and all(rate == (0.01, 0.01) for rate in seen)
    assert ARS.load(run_dir / "model.zip").learning_rate == 0.01


def test_a_resume_searches_the_subspace_stage_of_its_config(tmp_path):
    """A stage added to an interrupted run's config.yml is what the rest of the run searches
    (the archive has none), and it goes into the saved model."""
    from agents.ars import ARS

    run_dir = interrupted_run(tmp_path, obs_stats="preserved", warmup_episodes=4)
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    stage = {"from": 0, "fields": [18], "delta_std": 0.05, "learning_rate": 0.05}
    config["hyperparams"]["subspace"] = stage
    (run_dir / "config.yml").write_text(yaml.safe_dump(config))
    seen = []
    resumed = RunSpec(None, None, seed=None, progress_bar=False, report=False, verbose=0)
    train(
        resumed,
        resume=str(run_dir),
        on_evaluation=(lambda ev: seen.append((ev.model.subspace, ev.model.subspace_active())),),
    )
    assert seen and all(got == (stage, True) for got in seen)
    assert ARS.load(run_dir / "model.zip").subspace == stage


def test_an_sbx_resume_with_another_learning_rate_is_refused_by_name():
    from types import SimpleNamespace

    from train.running.run import resume_learning_rate

    model = SimpleNamespace(learning_rate=3e-4)
    resume_learning_rate(model, {"learning_rate": 3e-4}, "sbx")  # the same: nothing to do
    with pytest.raises(ValueError, match=r"learning_rate: the run's config.yml has 0.001"):
        resume_learning_rate(model, {"learning_rate": 1e-3}, "sbx")
    with pytest.raises(ValueError, match="SBX cannot change the rate"):
        resume_learning_rate(model, {"learning_rate": "lin_3e-4"}, "sbx")  # same start, not end
    assert model.learning_rate == 3e-4


def test_run_json_records_the_code_a_run_started_with(tmp_path, monkeypatch):
    """A commit made while a run trains is not its code: run.json keeps the revision of the
    attempt's start (and each attempt records its own)."""
    import train.running.run as run_module
    import train.running.rundir as rundir

    revisions = iter(
        [{"commit": "a" * 40, "dirty": False}] + [{"commit": "b" * 40, "dirty": True}] * 9
    )
    monkeypatch.setattr(run_module, "git_revision", lambda: next(revisions))
    monkeypatch.setattr(rundir, "git_revision", lambda: next(revisions))
    tiny_config(tmp_path / "tiny.yml", n_timesteps=600)
    train(spec(tmp_path / "tiny.yml", tmp_path / "run"))
    meta = json.loads((tmp_path / "run" / "run.json").read_text())
    assert meta["git"] == {"commit": "a" * 40, "dirty": False}
    assert [a["git"]["commit"] for a in meta["attempts"]] == ["a" * 40]
