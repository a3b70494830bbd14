"""``python -m train.sweep``: a trial reports every evaluation with a checkpoint and goes on from
it after a failure (no Ray start-up, default suite); configurations ranked by their mean over
seeds at the budget all of them reached; tiny sweeps in a local Ray (results table, resume,
ASHA; slow: each starts Ray)."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from tether_env import DEFAULT_ENV_ID

pytest.importorskip("ray.tune")

from tests.train.running.test_cli import TINY  # noqa: E402 - after the importorskip
from train.distributed.sweep import (  # noqa: E402 - after the importorskip
    CHECKPOINT_META,
    SWEEPS_DIR,
    SweepSpec,
    config_rows,
    load_sweep,
    main,
    make_scheduler,
    rank,
    restore_checkpoint,
    result_rows,
    set_dotted,
    thread_env,
    trial,
    trial_hyperparams,
)
from train.running.rundir import checkpoint_stats  # noqa: E402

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
        assert f"python -m train --env {DEFAULT_ENV_ID}" in (run / "command.txt").read_text()


def check_results_table(sweep_dir):
    results = json.loads((sweep_dir / "results.json").read_text())
    trials = results["trials"]
    assert len(trials) == 2 and sorted(t["seed"] for t in trials) == [3, 4]
    for row in trials:
        assert row["error"] is None
        for key in ("success", "return", "train_wall_s", "trial_wall_s"):
            assert math.isfinite(row[key]), key
        assert 0.0 <= row["success"] <= 1.0
        assert row["timesteps"] == 2048 and row["eval_timesteps"] == 2048
        assert row["status"] == "ok"
    (config,) = results["configs"]  # one configuration over two seeds
    assert results["best"] == config and config["seeds"] == [3, 4] and config["n_reported"] == 2
    successes = [t["success"] for t in trials]
    assert config["success"]["mean"] == pytest.approx(sum(successes) / 2)
    assert (config["success"]["min"], config["success"]["max"]) == (min(successes), max(successes))
    table = (sweep_dir / "results.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ") and "---" not in line]
    assert len(rows) == 2 + 3 and "success, mean [min, max]" in rows[0] and "nan" not in table


@pytest.mark.slow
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


def test_sweep_refuses_to_overwrite(tmp_path, capsys):
    (tmp_path / "sweep.yml").write_text("name: earlier\n")
    with pytest.raises(SystemExit):
        main(["ppo_deploy", "--out", str(tmp_path), "-v", "0"])
    assert f"use --resume {tmp_path}" in capsys.readouterr().err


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


@pytest.mark.slow
def test_sweep_resume_reruns_failed_trials(tmp_path):
    # the base config is read inside each trial: at first its policy_kwargs hold a keyword the
    # policy does not take, which only building the model finds (the sweep's up-front checks
    # pass), so both trials fail
    hyperparams = tmp_path / "tiny.yml"
    broken = {"default": {**TINY_HYPERPARAMS["default"], "policy_kwargs": {"no_such_kwarg": 1}}}
    hyperparams.write_text(yaml.safe_dump(broken))
    sweep = tmp_path / "late_config.yml"
    sweep.write_text(
        yaml.safe_dump({"config": str(hyperparams), "seeds": [1, 2], "max_failures": 0})
    )
    out = tmp_path / "out"
    assert main([str(sweep), "--out", str(out), "--num-cpus", "2", "-v", "0"]) == 0
    failed = json.loads((out / "results.json").read_text())
    assert [t["error"] is not None for t in failed["trials"]] == [True, True]
    assert failed["best"] is None and [t["status"] for t in failed["trials"]] != ["ok", "ok"]
    hyperparams.write_text(yaml.safe_dump(TINY_HYPERPARAMS))
    assert main(["--resume", str(out), "--num-cpus", "2", "-v", "0"]) == 0
    resumed = json.loads((out / "results.json").read_text())
    assert [t["error"] for t in resumed["trials"]] == [None, None]
    assert all(math.isfinite(t["return"]) for t in resumed["trials"])
    assert {t["trial_id"] for t in resumed["trials"]} == {t["trial_id"] for t in failed["trials"]}


def test_configs_are_ranked_by_their_mean_over_seeds_not_by_their_luckiest_trial():
    def row(trial_id, lr, seed, success, ret):
        reported = [{"eval_timesteps": 100, "success": success, "return": ret}]
        return {
            "trial_id": trial_id,
            "params": {"learning_rate": lr},
            "seed": seed,
            "success": success,
            "return": ret,
            "eval_timesteps": 100,
            "history": reported if math.isfinite(success) else [],
        }

    rows = [
        row("a0", 1e-3, 0, 1.0, 50.0),  # the best single trial: seed luck
        row("a1", 1e-3, 1, 0.0, -50.0),
        row("b0", 3e-4, 0, 0.75, 10.0),
        row("b1", 3e-4, 1, 0.625, 5.0),
        row("c0", 1e-4, 0, math.nan, math.nan),  # failed
        row("c1", 1e-4, 1, 0.55, 0.0),
    ]
    assert rank(rows)[0]["trial_id"] == "a0"  # what the former per-trial ranking picked
    configs = config_rows(rows)
    assert [c["params"]["learning_rate"] for c in configs] == [3e-4, 1e-4, 1e-3]
    best = configs[0]
    assert best["success"] == {"mean": 0.6875, "min": 0.625, "max": 0.75}
    assert best["return"]["mean"] == 7.5 and best["trials"] == ["b0", "b1"]
    assert configs[1]["n_reported"] == 1 and configs[1]["seeds"] == [0, 1]  # c0 failed


class FakeResult:
    """What ``result_rows`` reads of a Tune ``Result``: config, last metrics, error, path and
    every report (``metrics_dataframe``)."""

    def __init__(self, trial_id, lr, seed, reports, stopped=True):
        import pandas as pd

        self.config = {"seed": seed, "params": {"learning_rate": lr}}
        self.metrics_dataframe = pd.DataFrame(
            [{"eval_timesteps": t, "success": s, "return": r} for t, s, r in reports]
        )
        last = dict(self.metrics_dataframe.iloc[-1])
        self.metrics = {**last, "trial_id": trial_id, "final": not stopped}
        self.error, self.path = None, f"/sweep/{trial_id}"


def test_configurations_are_ranked_at_the_budget_every_seed_reached():
    """ASHA stops each seed's trial on its own. Configuration a's seed 0 survived to 400k steps
    (0.9) while its seed 1 was stopped at 200k (0.4): the mean of their last reports (0.65) mixes
    budgets. At 200k, the last step both reached, a scores 0.3 and b 0.5."""
    results = [
        FakeResult("a0", 1e-3, 0, [(200_000, 0.2, -9.0), (400_000, 0.9, 5.0)], stopped=False),
        FakeResult("a1", 1e-3, 1, [(200_000, 0.4, -7.0)]),
        FakeResult("b0", 3e-4, 0, [(200_000, 0.5, -4.0)]),
        # restarted from its checkpoint: 200k reported again, and the last report counts
        FakeResult("b1", 3e-4, 1, [(200_000, 0.1, -9.0), (200_000, 0.5, -6.0)]),
    ]
    rows = result_rows(results)
    assert {r["trial_id"]: r["success"] for r in rows}["a0"] == 0.9  # trials: their last report
    configs = config_rows(rows)
    assert [c["params"]["learning_rate"] for c in configs] == [3e-4, 1e-3]
    assert [c["at_step"] for c in configs] == [200_000, 200_000]
    assert configs[0]["success"] == {"mean": 0.5, "min": 0.5, "max": 0.5}
    assert configs[1]["success"]["mean"] == pytest.approx(0.3)
    assert configs[1]["return"] == {"mean": -8.0, "min": -9.0, "max": -7.0}
    # a configuration whose seeds all passed the next rung ranks above those stopped before it
    results.append(FakeResult("c0", 1e-4, 0, [(200_000, 0.0, -20.0), (400_000, 0.1, -15.0)]))
    results.append(FakeResult("c1", 1e-4, 1, [(200_000, 0.0, -20.0), (400_000, 0.2, -12.0)]))
    configs = config_rows(result_rows(results))
    assert [(c["params"]["learning_rate"], c["at_step"]) for c in configs] == [
        (1e-4, 400_000),
        (3e-4, 200_000),
        (1e-3, 200_000),
    ]


def test_a_restored_tune_checkpoint_is_what_the_run_resumes_from(tmp_path):
    """The failed attempt saved a CheckpointCallback file after Tune's last report: the run must
    go on from Tune's checkpoint (with it, Tune's state and the evaluation history), not the
    later file with more steps."""
    run_dir = tmp_path / "run"
    checkpoints = run_dir / "checkpoints"
    checkpoints.mkdir(parents=True)
    for steps in (1024, 3072):
        (checkpoints / f"model_{steps}_steps.zip").write_text(f"attempt {steps}")
        (checkpoints / f"model_vecnormalize_{steps}_steps.pkl").write_text(f"stats {steps}")
    tune_checkpoint = tmp_path / "tune"
    tune_checkpoint.mkdir()
    (tune_checkpoint / CHECKPOINT_META).write_text(json.dumps({"timesteps": 2048}))
    (tune_checkpoint / "model.zip").write_text("tune's model")
    (tune_checkpoint / "vecnormalize.pkl").write_text("tune's stats")
    assert restore_checkpoint(tune_checkpoint, run_dir) == 2048
    # the newest checkpoint file left is Tune's (latest_checkpoint would also validate the zip)
    left = sorted(checkpoints.glob("model_*_steps.zip"), key=lambda p: int(p.stem.split("_")[1]))
    model = left[-1]
    assert (model.name, model.read_text()) == ("model_2048_steps.zip", "tune's model")
    assert checkpoint_stats(model, {"normalize": True}) == str(
        checkpoints / "model_vecnormalize_2048_steps.pkl"
    )
    assert (checkpoints / "model_vecnormalize_2048_steps.pkl").read_text() == "tune's stats"
    # the later file is set aside, not lost; the earlier one stays
    assert (checkpoints / "failed1" / "model_3072_steps.zip").read_text() == "attempt 3072"
    assert (checkpoints / "failed1" / "model_vecnormalize_3072_steps.pkl").is_file()
    assert (checkpoints / "model_1024_steps.zip").is_file()


def tiny_trial_config(root, n_timesteps=2048):
    hyperparams = root / "tiny.yml"
    hyperparams.write_text(
        yaml.safe_dump({"default": {**TINY_HYPERPARAMS["default"], "n_timesteps": n_timesteps}})
    )
    spec = SweepSpec(name="tiny", config=str(hyperparams), seeds=[3])
    sweep = {**spec.__dict__, "run_root": str(root / "runs")}
    return {"sweep": sweep, "seed": 3, "params": {"policy_kwargs.net_arch": [8, 8]}}


class Reports:
    """Collects a trial's reports (Tune's role), keeping a copy of each checkpoint directory."""

    def __init__(self, root, fail_at=None):
        self.root, self.fail_at, self.metrics, self.checkpoints = root, fail_at, [], []

    def __call__(self, metrics, checkpoint_dir=None):
        self.metrics.append(dict(metrics))
        if checkpoint_dir is not None:
            (checkpoint_dir / CHECKPOINT_META).write_text(json.dumps(metrics))
            kept = self.root / f"checkpoint_{len(self.checkpoints)}"
            shutil.copytree(checkpoint_dir, kept)
            self.checkpoints.append(kept)
        if self.fail_at is not None and metrics.get("eval_timesteps") == self.fail_at:
            raise RuntimeError("the trial dies after its report")


def test_a_trial_reports_every_evaluation_with_a_checkpoint_of_that_step(tmp_path):
    from stable_baselines3 import PPO

    reports = Reports(tmp_path)
    run_dir = trial(tiny_trial_config(tmp_path), "t0", None, reports)
    evals = np.load(run_dir / "evaluations.npz")
    assert [m["eval_timesteps"] for m in reports.metrics] == [1024, 2048, 2048]
    assert [m["final"] for m in reports.metrics] == [False, False, True]
    for i, metrics in enumerate(reports.metrics[:2]):
        assert metrics["return"] == pytest.approx(evals["results"][i].mean())
        assert metrics["success"] == pytest.approx(evals["successes"][i].mean())
    # the checkpoint is the model evaluated at that step: the run's own checkpoint of that step
    # (CheckpointCallback, save_freq 2048), not the final model (one update later)
    final = PPO.load(run_dir / "checkpoints" / "model_2048_steps.zip", device="cpu")
    final = final.policy.state_dict()
    saved = PPO.load(reports.checkpoints[-1] / "model.zip", device="cpu").policy.state_dict()
    assert all(np.array_equal(final[k].numpy(), saved[k].numpy()) for k in final)
    assert (reports.checkpoints[0] / "vecnormalize.pkl").is_file()


def test_a_failed_trial_goes_on_from_its_last_checkpoint(tmp_path):
    config = tiny_trial_config(tmp_path)
    first = Reports(tmp_path / "first", fail_at=1024)
    (tmp_path / "first").mkdir()
    with pytest.raises(RuntimeError, match="dies"):
        trial(config, "t1", None, first)
    (checkpoint,) = first.checkpoints
    again = Reports(tmp_path / "again")
    (tmp_path / "again").mkdir()
    run_dir = trial(config, "t1", checkpoint, again)
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["resumed_from"]["timesteps"] == 1024 and meta["total_timesteps"] == 2048
    assert [m["eval_timesteps"] for m in again.metrics] == [2048, 2048]  # 1024 not again
    assert list(np.load(run_dir / "evaluations.npz")["timesteps"]) == [1024, 2048]
    assert "--resume" in (run_dir / "command.txt").read_text()


def test_a_trial_that_failed_before_its_first_evaluation_starts_afresh(tmp_path):
    config = tiny_trial_config(tmp_path, n_timesteps=1024)
    stale = tmp_path / "runs" / "t2_s3"
    stale.mkdir(parents=True)
    (stale / "config.yml").write_text("the failed attempt's\n")
    run_dir = trial(config, "t2", None, Reports(tmp_path))
    assert (run_dir / "model.zip").is_file()
    assert (
        tmp_path / "runs" / "t2_s3.failed1" / "config.yml"
    ).read_text() == "the failed attempt's\n"


def test_scheduler_entries_are_validated_naming_the_key():
    for scheduler, match in (
        ({"name": "pbt"}, "name one of"),
        ({"name": "asha", "grace_period": 0}, "grace_period"),
        ({"name": "asha", "grace_period": 10, "metric": "loss"}, "metric"),
        ({"name": "asha", "grace_period": 10, "reduction_factor": 1}, "reduction_factor"),
        ({"name": "asha", "grace_period": 10, "brackets": 2}, "unknown keys"),
    ):
        with pytest.raises(ValueError, match=match):
            SweepSpec(name="s", scheduler=scheduler)
    with pytest.raises(ValueError, match="max_failures"):
        SweepSpec(name="s", max_failures=-1)
    spec = SweepSpec(name="s", scheduler={"name": "asha", "grace_period": 4096})
    with pytest.raises(ValueError, match="exceeds the trials' budget of 2048"):
        make_scheduler(spec, 2048)
    asha = make_scheduler(
        SweepSpec(name="s", scheduler={"name": "asha", "grace_period": 512}), 2048
    )
    assert (asha._time_attr, asha._metric, asha._mode) == ("eval_timesteps", "return", "max")


@pytest.mark.slow
def test_asha_stops_a_trial_that_evaluates_below_the_others(tmp_path):
    """Two configurations, one trial at a time (one CPU): the second, whose learning rate of 1
    throws its policy into saturation, evaluates below the first at the first rung (1024 steps)
    and ASHA (reduction factor 2) stops it there; the first runs its budget."""
    hyperparams = tmp_path / "tiny.yml"
    hyperparams.write_text(
        yaml.safe_dump({"default": {**TINY_HYPERPARAMS["default"], "n_timesteps": 3072}})
    )
    sweep = tmp_path / "asha.yml"
    sweep.write_text(
        yaml.safe_dump(
            {
                "config": str(hyperparams),
                "seeds": [3],
                "space": {"learning_rate": {"grid": [1.0e-4, 1.0]}},
                "scheduler": {"name": "asha", "grace_period": 1024, "reduction_factor": 2},
            }
        )
    )
    out = tmp_path / "out"
    assert main([str(sweep), "--out", str(out), "--num-cpus", "1", "-v", "0"]) == 0
    results = json.loads((out / "results.json").read_text())
    by_lr = {t["params"]["learning_rate"]: t for t in results["trials"]}
    assert by_lr[1.0e-4]["status"] == "ok" and by_lr[1.0e-4]["eval_timesteps"] == 3072
    stopped = by_lr[1.0]
    assert stopped["status"] == "stopped" and stopped["eval_timesteps"] == 1024, stopped
    assert not (Path(stopped["run_dir"]) / "model.zip").is_file()  # stopped mid-run
