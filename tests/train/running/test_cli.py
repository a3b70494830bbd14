"""End-to-end smoke test of ``python -m train`` with a tiny budget, including ``--resume`` of an
interrupted run."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList

from tether_env import DEFAULT_ENV_ID
from train.running.cli import main, parser
from train.running.config import ALGOS, HYPERPARAMS_DIR, load_hyperparams, split
from train.running.run import RunSpec, resolve
from train.running.runconfig import resolve_run

TINY = {
    "default": {
        "n_timesteps": 1024,
        "n_envs": 4,
        "n_steps": 128,
        "batch_size": 256,
        "n_epochs": 1,
        "policy_kwargs": {"net_arch": [16, 16]},
        "bc_warmstart": {"expert": "damper", "rounds": 1, "noise": 0.1, "epochs": 1},
        "freeze_actor_steps": 512,
        "eval_freq": 512,
        "n_eval_episodes": 2,
        "n_eval_envs": 2,
        "save_freq": 512,
        "report_episodes": 2,
        # short manoeuvres keep the smoke test fast (the report still uses the registered task)
        "env_kwargs": {"duration_orbits_range": [0.2, 0.25], "settle_orbits": 0.1},
    }
}


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("train")
    config = root / "tiny.yml"
    config.write_text(yaml.safe_dump(TINY))
    run_dir = root / "run"
    assert (
        main(
            [
                "--algo",
                "bc_ppo",  # the tiny config exercises the opt-in behaviour-cloning warm start
                "--config",
                str(config),
                "--out",
                str(run_dir),
                "--seed",
                "7",
                "--no-progress",
                "-v",
                "0",
            ]
        )
        == 0
    )
    return run_dir, config


def test_run_directory_has_its_files(tiny_run):
    run_dir, _ = tiny_run
    for name in (
        "model.zip",
        "vecnormalize.pkl",
        "vecnormalize.json",
        "config.yml",
        "command.txt",
        "run.json",
        "evaluations.npz",
        "best_model.zip",
        "best_vecnormalize.json",
        "report/results.md",
        "report/results.json",
        "report/strain_length.png",
        "report/formation_path.png",
        "report/success_rate.png",
    ):
        assert (run_dir / name).is_file(), name
    assert list((run_dir / "checkpoints").glob("model_*_steps.zip"))
    assert list((run_dir / "tb").rglob("events.out.tfevents*"))
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["seed"] == 7 and meta["total_timesteps"] == 1024
    assert meta["git"]["commit"] is None or len(meta["git"]["commit"]) == 40
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    assert config["env_id"] == DEFAULT_ENV_ID and config["hyperparams"]["n_envs"] == 4
    assert config["from_scratch"] is False and meta["from_scratch"] is False
    assert "--seed 7" in (run_dir / "command.txt").read_text()
    evals = np.load(run_dir / "evaluations.npz")
    assert evals["timesteps"].tolist() == [512, 1024]
    report = (run_dir / "report/results.md").read_text()
    assert "open-loop sine law" in report and "bc_ppo (final model)" in report


class Interrupt(BaseCallback):
    """Stop a run the way Ctrl-C does, once it has passed ``steps`` env steps."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = steps

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.steps:
            raise KeyboardInterrupt
        return True


def test_resume_continues_an_interrupted_run_to_its_budget(tmp_path, monkeypatch, capsys):
    import pickle

    import train.running.run

    config = tmp_path / "tiny.yml"
    plain = {
        k: v for k, v in TINY["default"].items() if k not in ("bc_warmstart", "freeze_actor_steps")
    }
    config.write_text(yaml.safe_dump({"default": {**plain, "save_freq": 256}}))
    run_dir = tmp_path / "run"
    original = train.running.run.callbacks
    monkeypatch.setattr(
        train.running.run,
        "callbacks",
        lambda *a, **k: CallbackList([original(*a, **k), Interrupt(640)]),
    )
    args = ["--config", str(config), "--out", str(run_dir), "--no-progress", "-v", "0"]
    with pytest.raises(KeyboardInterrupt):
        main([*args, "--no-report"])
    monkeypatch.setattr(train.running.run, "callbacks", original)
    assert not (run_dir / "model.zip").exists()
    config_text = (run_dir / "config.yml").read_text()
    with open(run_dir / "checkpoints" / "model_vecnormalize_512_steps.pkl", "rb") as f:
        saved = pickle.load(f)
    # a checkpoint loads as an agent with the statistics CheckpointCallback pickled beside it
    from agents.pretrained import load_agent, stats_dict

    agent = load_agent(run_dir / "checkpoints" / "model_512_steps.zip")
    assert agent._stats == stats_dict(saved)
    resume = ["--resume", str(run_dir), "--no-progress", "--no-report", "-v", "0"]
    with pytest.raises(SystemExit):
        main([*resume, "--timesteps", "512"])
    assert "budget of its config.yml" in capsys.readouterr().err
    assert main(resume) == 0
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["total_timesteps"] == 1024 and meta["resumes"] == 1  # the budget, not 1024 more
    assert meta["resumed_from"]["timesteps"] == 512
    assert meta["resumed_from"]["model"].endswith("model_512_steps.zip")
    assert (run_dir / "config.yml").read_text() == config_text
    assert np.load(run_dir / "evaluations.npz")["timesteps"].tolist() == [512, 1024]
    with open(run_dir / "vecnormalize.pkl", "rb") as f:
        final = pickle.load(f)
    # the statistics went on from the checkpoint's: 512 more observations on top of its count
    assert final.obs_rms.count >= saved.obs_rms.count + 512
    assert final.ret_rms.count >= saved.ret_rms.count + 512
    with pytest.raises(SystemExit):
        main(resume)
    assert "is finished" in capsys.readouterr().err


def test_existing_run_is_not_overwritten(tiny_run, capsys):
    run_dir, config = tiny_run
    with pytest.raises(SystemExit):
        main(
            ["--algo", "bc_ppo", "--config", str(config), "--out", str(run_dir), "-v", "0"]
            + ["--no-progress"]
        )
    assert f"use --resume {run_dir}" in capsys.readouterr().err


def test_the_held_out_table_is_printed_once(tmp_path, capsys):
    config = tmp_path / "tiny.yml"
    plain = {k: v for k, v in TINY["default"].items() if "bc_" not in k and "freeze" not in k}
    config.write_text(yaml.safe_dump({"default": {**plain, "n_timesteps": 512}}))
    assert main(["--config", str(config), "--out", str(tmp_path / "run"), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert out.count("held-out episodes (seeds") == 1
    # once: every mention of a policy is a row of the report's tables (success, failure taxonomy,
    # first actions), no text summary before them
    mentions = [line for line in out.splitlines() if "open-loop sine law" in line]
    assert len(mentions) == 3 and all(m.startswith("| open-loop sine law |") for m in mentions)
    assert out.rstrip().endswith(f"run directory: {tmp_path / 'run'}")


def test_every_option_has_help():
    for action in parser()._actions:
        assert action.help, action.dest


def test_unknown_env_and_algo_list_the_valid_ones(capsys):
    with pytest.raises(SystemExit):
        main(["--env", "tether_env/Nope-v0"])
    assert "tether_env/Deploy-v1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--algo", "dqn"])
    assert "ppo" in capsys.readouterr().err
    with pytest.raises(ValueError, match="valid algos"):
        load_hyperparams("dqn", "tether_env/Deploy-v0")


def test_training_seeds_stay_below_the_evaluation_ranges():
    with pytest.raises(ValueError, match="1000000"):
        resolve(RunSpec(seed=1_000_000))


def test_the_main_job_learns_from_scratch():
    """``python -m train`` with no arguments: PPO from scratch on the default env (no behaviour
    cloning, no residual base, no loaded weights), recorded as such in the resolved config."""
    args = parser().parse_args([])
    assert (args.env, args.algo, args.seed, args.resume) == (None, None, None, None)
    run = resolve_run(RunSpec(env_id=args.env, algo=args.algo, seed=args.seed))
    assert (run.env_id, run.algo, run.seed) == (DEFAULT_ENV_ID, "ppo", 0)
    assert run.from_scratch is True
    hp = run.hyperparams
    assert (
        not hp.get("bc_warmstart") and not hp.get("residual") and not hp.get("freeze_actor_steps")
    )


def test_names_that_contradict_the_config_are_refused(tmp_path):
    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump(TINY))
    with pytest.raises(ValueError, match="use 'bc_ppo'"):
        resolve(RunSpec(algo="ppo", config_file=str(config)))
    plain = tmp_path / "plain.yml"
    plain.write_text(yaml.safe_dump({"default": {"n_timesteps": 8}}))
    with pytest.raises(ValueError, match="needs a bc_warmstart"):
        resolve(RunSpec(algo="bc_ppo", config_file=str(plain)))


def test_progress_lines_when_stdout_is_not_a_terminal():
    import io

    from train.running.callbacks import ProgressLines

    class Evaluator:
        evaluations_successes = [[1.0, 0.0, 1.0, 1.0]]

    stream = io.StringIO()
    cb = ProgressLines(1000, interval_s=0.0, evaluator=Evaluator(), stream=stream)
    cb.num_timesteps = 0
    cb._on_training_start()
    cb.num_timesteps = 250
    cb._on_step()
    line = stream.getvalue()
    assert "250/1,000 steps (25 %)" in line and "steps/s" in line and "75.0 %" in line


def yaml_entries() -> list[tuple[str, str, str]]:
    """(file, algo, env id) of every env entry of every hyperparameter YAML, the algo named from
    the file and what the entry does (``ppo_sde.yml``, a behaviour-cloned start: bc_ppo)."""
    entries = []
    for path in sorted(HYPERPARAMS_DIR.glob("*.yml")):
        table = yaml.safe_load(path.read_text())
        algo = path.stem if path.stem in ALGOS else path.stem.split("_")[0]
        if (table.get("default") or {}).get("bc_warmstart") and algo in ("ppo", "sac"):
            algo = "bc_" + algo
        env_ids = [k for k in table if k != "default"]
        # a default entry on its own is a full config in a file without env entries, and in
        # ppo.yml, whose default is the main job's (elsewhere it is only merged under them)
        if "default" in table and (not env_ids or path.stem == "ppo"):
            env_ids.append(DEFAULT_ENV_ID)
        entries += [(path.name, algo, env_id) for env_id in env_ids]
    return entries


def entry_backend(name: str, algo: str) -> str:
    """The backend of a YAML file's entries: its ``default``'s, else the algo's default."""
    from agents.learners import default_backend

    table = yaml.safe_load((HYPERPARAMS_DIR / name).read_text())
    return (table.get("default") or {}).get("backend") or default_backend(algo)


def entry_params() -> list:
    """:func:`yaml_entries` as test parameters, the SBX entries in the suite's JAX group."""
    from agents.learners import SBX
    from tests.conftest import JAX_GROUP

    return [
        pytest.param(
            name, algo, env_id, marks=[JAX_GROUP] if entry_backend(name, algo) == SBX else []
        )
        for name, algo, env_id in yaml_entries()
    ]


def entry_installed(name: str, algo: str) -> bool:
    """Whether the backend of a YAML file's entries is installed: SBX's need the jax extra."""
    from agents.learners import backend_installed

    return backend_installed(entry_backend(name, algo))


def build_entry(name: str, algo: str, env_id: str, run_dir):
    """The entry's model, training env and callbacks as ``train`` builds them (on 2 sub-envs;
    a bc_ entry without its warm start); skipped when its backend is not installed."""
    if not entry_installed(name, algo):
        pytest.skip(f"{name}: its backend is not installed (the jax extra)")
    from train.running.callbacks import callbacks
    from train.running.envs import make_train_env
    from train.running.run import build_model

    config = resolve(RunSpec(env_id, algo, config_file=str(HYPERPARAMS_DIR / name), n_envs=2))
    hp = config["hyperparams"]
    run, _ = split(hp)
    env = make_train_env(env_id, 2, 0, run, hp.get("gamma"))
    model = build_model(config, env, run_dir)
    net_arch = (run.get("policy_kwargs") or {}).get("net_arch")
    if net_arch and hasattr(model.policy, "mlp_extractor"):
        layers = model.policy.mlp_extractor.policy_net
        assert [m.out_features for m in layers if hasattr(m, "out_features")] == list(net_arch)
    return model, env, callbacks(config, env, run_dir)


@pytest.mark.parametrize(("name", "algo", "env_id"), entry_params())
def test_every_yaml_entry_builds_its_model_envs_and_callbacks(name, algo, env_id, tmp_path):
    model, env, _ = build_entry(name, algo, env_id, tmp_path)
    assert model.env is not None and model.n_envs == 2
    env.close()


@pytest.mark.slow
@pytest.mark.parametrize(("name", "algo", "env_id"), entry_params())
def test_every_yaml_entry_takes_a_learn_step(name, algo, env_id, tmp_path):
    """One update of each entry's model (off-policy ones learning from the first step)."""
    model, env, cbs = build_entry(name, algo, env_id, tmp_path)
    if hasattr(model, "learning_starts"):
        model.learning_starts = 0
    model.learn(1, callback=cbs)
    if model._n_updates == 0 and getattr(model, "warmup_episodes", 0):
        # an ARS warm-up's steps count in the budget (docs/training.md): one step more
        model.learn(1, callback=cbs, reset_num_timesteps=False)
    assert model.num_timesteps >= 1 and model._n_updates >= 1
    env.close()


def first_taus(env) -> np.ndarray:
    """Manoeuvre durations [orbits] of the episodes a reset of ``env`` draws, from the raw
    observations (tau is part of every version's observation)."""
    from agents.baselines import OBS_TAU, TAU_SCALE

    return env.reset()[:, OBS_TAU] * TAU_SCALE


def test_task_curriculum_ranges_show_in_the_drawn_scenarios():
    from train.running.callbacks import TaskCurriculum
    from train.running.envs import make_train_env

    env = make_train_env("tether_env/Retrieve-v1", 64, 0, {"normalize": False}, None)
    nominal = env.get_attr("task")[0].duration_orbits_range
    cb = TaskCurriculum({"duration_orbits_range": [6.0, 8.0], "steps": 1000})
    for steps, (low, high) in ((0, (6.0, 8.0)), (500, (3.25, 4.75)), (5000, nominal)):
        cb.apply(env, steps)
        taus = first_taus(env)
        span = high - low
        assert low <= taus.min() < low + 0.2 * span and high - 0.2 * span < taus.max() <= high
    with pytest.raises(ValueError, match="unknown task field"):
        TaskCurriculum({"duration_range": [1, 2], "steps": 10}).apply(env, 0)


def test_the_first_episodes_of_a_run_follow_the_curriculum(tmp_path):
    """learn() draws the first episodes before any callback runs: the curriculum must already be
    applied by then."""
    from train.running.callbacks import callbacks
    from train.running.envs import make_train_env
    from train.running.run import build_model

    class Record(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.taus: list = []  # per instance: a class-level list would outlive the test

        def _on_training_start(self) -> None:
            from agents.baselines import OBS_TAU, TAU_SCALE

            self.taus.append(self.model._last_obs[:, OBS_TAU] * TAU_SCALE)

        def _on_step(self) -> bool:
            return True

    hp = {**TINY["default"], "n_steps": 32, "env_kwargs": {}, "normalize": False}
    hp = {k: v for k, v in hp.items() if k not in ("bc_warmstart", "freeze_actor_steps")}
    hp["curriculum"] = {"duration_orbits_range": [6.0, 8.0], "steps": 10**9}
    config = {"env_id": "tether_env/Retrieve-v1", "algo": "ppo", "seed": 0, "hyperparams": hp}
    env = make_train_env(config["env_id"], 4, 0, split(hp)[0], None)
    model = build_model(config, env, tmp_path)
    record = Record()
    model.learn(128, callback=CallbackList([callbacks(config, env, tmp_path), record]))
    assert len(record.taus) == 1
    taus = record.taus[0]
    assert taus.shape == (4,) and np.all((taus >= 6.0) & (taus <= 8.0)), taus
