"""What an interrupted training loses (docs/troubleshooting.md): a run killed with SIGKILL and
resumed with ``--resume`` reaches its budget with its evaluation history, VecNormalize
statistics and seed blocks continued; up to the checkpoint it resumed from it is the
uninterrupted run of the same seed, bit for bit. A truncated or corrupted checkpoint is refused
by name and the one before it is used."""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from train.running.cli import main
from train.running.runconfig import RunSpec, resolve_run
from train.running.rundir import checkpoint_problem, latest_checkpoint

ROOT = Path(__file__).resolve().parents[3]
SAVE_FREQ = 256  # env steps between checkpoints (and evaluations): one PPO rollout
TINY = {
    "n_timesteps": 6 * SAVE_FREQ,
    "n_envs": 4,
    "n_steps": SAVE_FREQ // 4,
    "batch_size": 128,
    "n_epochs": 1,
    "policy_kwargs": {"net_arch": [16, 16]},
    "eval_freq": SAVE_FREQ,
    "n_eval_episodes": 2,
    "n_eval_envs": 2,
    "save_freq": SAVE_FREQ,
    "report_episodes": 2,
    "env_kwargs": {"duration_orbits_range": [0.2, 0.25], "settle_orbits": 0.1},
}
SEED = 3
KILL_AFTER = 3 * SAVE_FREQ  # SIGKILL once this checkpoint is complete on disk
# measured on this tiny run: 0.04-0.7 % after the resume (docs/troubleshooting.md); the bound
# leaves room for another machine's float rounding, which changes the sample after a resume
MAX_RELATIVE_RETURN_DIFFERENCE = 0.02
TIMEOUT_S = 1200  # the cores may be loaded: a generous bound on the killed run's start


def args(config: Path, out: Path) -> list[str]:
    return ["--config", str(config), "--out", str(out), "--seed", str(SEED)] + [
        "--no-report",
        "--no-progress",
        "-v",
        "0",
    ]


def complete(run_dir: Path, steps: int) -> bool:
    """Checkpoint ``steps`` is on disk in full (the model, then its statistics, are written)."""
    model = run_dir / "checkpoints" / f"model_{steps}_steps.zip"
    stats = run_dir / "checkpoints" / f"model_vecnormalize_{steps}_steps.pkl"
    return model.is_file() and stats.is_file() and checkpoint_problem(model, stats) is None


def start_and_kill(config: Path, run_dir: Path) -> None:
    """``python -m train`` in a subprocess, SIGKILLed once checkpoint ``KILL_AFTER`` is whole."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "train", *args(config, run_dir)],
        cwd=run_dir.parent,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + TIMEOUT_S
    try:
        while not complete(run_dir, KILL_AFTER):
            if proc.poll() is not None:
                pytest.fail(f"the run ended before its kill: {proc.stderr.read().decode()}")
            if time.monotonic() > deadline:
                pytest.fail(f"no checkpoint {KILL_AFTER} within {TIMEOUT_S} s")
            time.sleep(0.05)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL


def vecnormalize(path: Path):
    with open(path, "rb") as f:
        return pickle.load(f)


def truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


@pytest.mark.slow
def test_a_killed_run_resumes_to_the_uninterrupted_one(tmp_path, capsys):
    config = tmp_path / "tiny.yml"
    config.write_text(yaml.safe_dump({"default": TINY}))
    reference, run_dir = tmp_path / "reference", tmp_path / "killed"
    assert main(args(config, reference)) == 0
    start_and_kill(config, run_dir)
    assert not (run_dir / "model.zip").exists()
    newest, newest_steps, _ = latest_checkpoint(run_dir, {"normalize": True})
    truncate(newest)  # a SIGKILL during a save leaves such a file
    capsys.readouterr()
    assert main(["--resume", str(run_dir), "--no-progress", "--no-report", "-v", "0"]) == 0
    assert f"refused checkpoint {newest}" in capsys.readouterr().err

    meta = json.loads((run_dir / "run.json").read_text())
    resumed_at = meta["resumed_from"]["timesteps"]
    assert resumed_at == newest_steps - SAVE_FREQ  # the one before the truncated checkpoint
    assert meta["total_timesteps"] == TINY["n_timesteps"] and meta["resumes"] == 1
    n = TINY["n_envs"]
    assert [a["seed_children"] for a in meta["attempts"]] == [[0, n - 1], [n, 2 * n - 1]]
    assert str(newest) in meta["attempts"][1]["refused_checkpoints"][-1]

    ref, got = (np.load(d / "evaluations.npz") for d in (reference, run_dir))
    steps = list(range(SAVE_FREQ, TINY["n_timesteps"] + 1, SAVE_FREQ))
    assert ref["timesteps"].tolist() == got["timesteps"].tolist() == steps  # continued
    before = got["timesteps"] <= resumed_at
    for key in ("results", "ep_lengths", "successes"):
        np.testing.assert_array_equal(got[key][before], ref[key][before])  # bit for bit
    # VecNormalize went on from the checkpoint's statistics: the same updates, plus the
    # observations of the resumed attempt's first reset (n_envs of them)
    final, ref_final = (
        vecnormalize(run_dir / "vecnormalize.pkl"),
        vecnormalize(reference / "vecnormalize.pkl"),
    )
    assert final.obs_rms.count == ref_final.obs_rms.count + n
    assert final.ret_rms.count == ref_final.ret_rms.count

    # after the resume the run is another sample (a fresh block of seed children): measured,
    # and stated in docs/troubleshooting.md
    ref_returns, got_returns = ref["results"].mean(axis=1), got["results"].mean(axis=1)
    after = ~before
    difference = {
        "resumed_at": int(resumed_at),
        "eval_return_abs_diff_after": np.abs(got_returns - ref_returns)[after].tolist(),
        "eval_return_ref_after": ref_returns[after].tolist(),
        "obs_mean_rel_diff": float(
            np.max(np.abs(final.obs_rms.mean - ref_final.obs_rms.mean))
            / np.max(np.abs(ref_final.obs_rms.mean))
        ),
    }
    print("interruption:", json.dumps(difference))
    relative = np.abs(got_returns - ref_returns)[after] / np.abs(ref_returns[after])
    assert np.all(relative > 0) and np.all(relative < MAX_RELATIVE_RETURN_DIFFERENCE), relative


def fake_run(root: Path, steps: list[int]) -> Path:
    """A run directory with a config and real-format checkpoints (an SB3-like archive and a
    pickled statistics object) at ``steps``."""
    run = root / "run"
    (run / "checkpoints").mkdir(parents=True)
    hp = {**TINY, "normalize": True, "n_timesteps": 10 * SAVE_FREQ}
    config = {"env_id": "tether_env/Deploy-v2", "algo": "ppo", "seed": 0, "hyperparams": hp}
    (run / "config.yml").write_text(yaml.safe_dump(config))
    (run / "run.json").write_text(json.dumps({"resumes": 0}))
    for k in steps:
        with zipfile.ZipFile(run / "checkpoints" / f"model_{k}_steps.zip", "w") as archive:
            archive.writestr("data", "{}")
            archive.writestr("policy.pth", b"\0" * 64)
        with open(run / "checkpoints" / f"model_vecnormalize_{k}_steps.pkl", "wb") as f:
            pickle.dump({"steps": k}, f)
    return run


@pytest.mark.parametrize(
    "damage",
    ["truncate model", "truncate statistics", "drop statistics", "empty model", "foreign zip"],
)
def test_a_damaged_checkpoint_is_refused_by_name_and_the_one_before_used(tmp_path, damage):
    run = fake_run(tmp_path, [256, 512, 768])
    model = run / "checkpoints" / "model_768_steps.zip"
    stats = run / "checkpoints" / "model_vecnormalize_768_steps.pkl"
    if damage == "truncate model":
        truncate(model)
    elif damage == "truncate statistics":
        truncate(stats)
    elif damage == "drop statistics":
        stats.unlink()
    elif damage == "empty model":
        model.write_bytes(b"")
    else:
        with zipfile.ZipFile(model, "w") as archive:
            archive.writestr("notes.txt", "not a model")
    resumed = resolve_run(RunSpec(env_id=None, algo=None, seed=None), resume=run)
    assert resumed.resume.checkpoint.name == "model_512_steps.zip"
    assert resumed.resume.timesteps == 512 and resumed.attempt == 1
    assert resumed.first_child == TINY["n_envs"]
    (refused,) = resumed.resume.refused
    assert refused.startswith(f"refused checkpoint {model}: ")


def test_no_usable_checkpoint_is_refused_with_each_reason(tmp_path):
    run = fake_run(tmp_path, [256])
    truncate(run / "checkpoints" / "model_256_steps.zip")
    with pytest.raises(FileNotFoundError, match=r"no usable checkpoint: refused .*256_steps"):
        resolve_run(RunSpec(env_id=None, algo=None, seed=None), resume=run)
