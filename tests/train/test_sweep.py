"""``python -m train.sweep``: two tiny trials in a local Ray, results table, resume; sweep files."""

from __future__ import annotations

import json
import math

import pytest
import yaml

pytest.importorskip("ray.tune")

from tests.train.test_cli import TINY  # noqa: E402 - after the importorskip
from train.sweep import (  # noqa: E402 - after the importorskip
    SWEEPS_DIR,
    load_sweep,
    main,
    rank,
    set_dotted,
    thread_env,
    trial_hyperparams,
)

# Two trials of 2048 steps each (the CLI smoke test's tiny config without the warm start): one
# grid value x two seeds.
TINY_HYPERPARAMS = {
    "default": {
        **{
            k: v
            for k, v in TINY["default"].items()
            if k not in ("bc_warmstart", "freeze_actor_steps")
        },
        "n_timesteps": 2048,
        "eval_freq": 1024,
        "save_freq": 2048,
    }
}


def run_tiny_sweep(root):
    """Two trials (seeds 3 and 4) of the tiny config in a local Ray; returns the sweep dir."""
    hyperparams = root / "tiny.yml"
    hyperparams.write_text(yaml.safe_dump(TINY_HYPERPARAMS))
    sweep = root / "tiny_sweep.yml"
    sweep.write_text(
        yaml.safe_dump(
            {
                "env_id": "tether_env/Deploy-v1",
                "algo": "ppo",
                "config": str(hyperparams),
                "seeds": [3, 4],
                "space": {"learning_rate": {"grid": [1.0e-3]}, "policy_kwargs.net_arch": [8, 8]},
            }
        )
    )
    out = root / "out"
    assert main([str(sweep), "--out", str(out), "--num-cpus", "2", "-v", "0"]) == 0
    return out


def check_run_directories(sweep_dir):
    runs = sorted((sweep_dir / "runs").iterdir())
    assert len(runs) == 2 and {r.name[-3:] for r in runs} == {"_s3", "_s4"}
    for run in runs:
        for name in ("model.zip", "config.yml", "run.json", "evaluations.npz", "command.txt"):
            assert (run / name).is_file(), (run, name)
        config = yaml.safe_load((run / "config.yml").read_text())
        assert config["hyperparams"]["learning_rate"] == 1.0e-3
        assert config["hyperparams"]["policy_kwargs"]["net_arch"] == [8, 8]
        assert "python -m train --env tether_env/Deploy-v1" in (run / "command.txt").read_text()


def check_results_table(sweep_dir):
    results = json.loads((sweep_dir / "results.json").read_text())
    trials = results["trials"]
    assert len(trials) == 2 and sorted(t["seed"] for t in trials) == [3, 4]
    for trial in trials:
        assert trial["error"] is None
        for key in ("success", "return", "train_wall_s", "trial_wall_s"):
            assert math.isfinite(trial[key]), key
        assert 0.0 <= trial["success"] <= 1.0
        assert trial["timesteps"] == 2048 and trial["eval_timesteps"] == 2048
    assert results["best"] == trials[0]
    table = (sweep_dir / "results.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ") and "---" not in line]
    assert len(rows) == 3 and "success (EvalCallback)" in rows[0] and "nan" not in table


def test_sweep_two_trials_then_resume_keeps_them(tmp_path):
    # one test, so that xdist does not run the sweep once per worker
    sweep_dir = run_tiny_sweep(tmp_path)
    check_run_directories(sweep_dir)
    check_results_table(sweep_dir)
    before = {p.name: (p / "run.json").read_text() for p in (sweep_dir / "runs").iterdir()}
    assert main(["--resume", str(sweep_dir), "--num-cpus", "2", "-v", "0"]) == 0
    after = {p.name: (p / "run.json").read_text() for p in (sweep_dir / "runs").iterdir()}
    assert after == before  # nothing retrained
    check_results_table(sweep_dir)


def test_sweep_refuses_to_overwrite(tmp_path):
    (tmp_path / "sweep.yml").write_text("name: earlier\n")
    with pytest.raises(FileExistsError, match="--resume"):
        main(["ppo_deploy", "--out", str(tmp_path), "-v", "0"])


def test_sweep_rank_orders_by_success_then_return():
    rows = [
        {"success": 0.5, "return": 10.0},
        {"success": math.nan, "return": math.nan},
        {"success": 1.0, "return": -5.0},
        {"success": 1.0, "return": 3.0},
    ]
    assert [(r["success"], r["return"]) for r in rank(rows)[:3]] == [
        (1.0, 3.0),
        (1.0, -5.0),
        (0.5, 10.0),
    ]


def test_sweep_shipped_files_load_and_resolve():
    files = sorted(SWEEPS_DIR.glob("*.yml"))
    assert files
    for path in files:
        spec = load_sweep(path.stem)
        hp = trial_hyperparams(
            {"algo": spec.algo, "env_id": spec.env_id, "config": spec.config}, {}
        )
        assert hp["n_envs"] >= 1


def test_sweep_bad_files_name_the_problem(tmp_path):
    bad = tmp_path / "bad.yml"
    bad.write_text(yaml.safe_dump({"space": {"learning_rate": {"loguniform": [1.0]}}}))
    with pytest.raises(ValueError, match="learning_rate"):
        load_sweep(str(bad))
    bad.write_text(yaml.safe_dump({"seed": [1]}))
    with pytest.raises(ValueError, match="unknown keys"):
        load_sweep(str(bad))
    with pytest.raises(FileNotFoundError, match="ppo_deploy"):
        load_sweep("nope")


def test_sweep_dotted_keys_and_thread_env():
    tree = {"policy_kwargs": {"net_arch": [64], "log_std_init": -1.0}}
    set_dotted(tree, "policy_kwargs.net_arch", [8])
    set_dotted(tree, "bc_warmstart.epochs", 3)
    assert tree == {
        "policy_kwargs": {"net_arch": [8], "log_std_init": -1.0},
        "bc_warmstart": {"epochs": 3},
    }
    env = thread_env(1)
    assert env["NUMBA_NUM_THREADS"] == env["OMP_NUM_THREADS"] == "1"
    assert env["OMP_WAIT_POLICY"] == "PASSIVE"


def test_sweep_resume_reruns_failed_trials(tmp_path):
    # the base config is read inside each trial: missing at first, so both trials fail
    hyperparams = tmp_path / "tiny.yml"
    sweep = tmp_path / "late_config.yml"
    sweep.write_text(
        yaml.safe_dump(
            {"env_id": "tether_env/Deploy-v1", "config": str(hyperparams), "seeds": [1, 2]}
        )
    )
    out = tmp_path / "out"
    assert main([str(sweep), "--out", str(out), "--num-cpus", "2", "-v", "0"]) == 0
    failed = json.loads((out / "results.json").read_text())
    assert [t["error"] is not None for t in failed["trials"]] == [True, True]
    assert failed["best"] is None
    hyperparams.write_text(yaml.safe_dump(TINY_HYPERPARAMS))
    assert main(["--resume", str(out), "--num-cpus", "2", "-v", "0"]) == 0
    resumed = json.loads((out / "results.json").read_text())
    assert [t["error"] for t in resumed["trials"]] == [None, None]
    assert all(math.isfinite(t["return"]) for t in resumed["trials"])
    assert {t["trial_id"] for t in resumed["trials"]} == {t["trial_id"] for t in failed["trials"]}
