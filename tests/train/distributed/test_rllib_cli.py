"""``python -m train.rllib`` options that need no RLlib: ``--evaluate`` scores a checkpoint on the
env it was trained on, read from its run's metadata, unless ``--env`` says otherwise."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("ray")

from train.distributed import rllib  # noqa: E402
from train.distributed.rllib import checkpoint_env_id  # noqa: E402


@pytest.fixture
def rllib_run_dir(tmp_path):
    run = tmp_path / "run"
    (run / "checkpoint").mkdir(parents=True)
    (run / "checkpoints" / "iter_00002").mkdir(parents=True)
    (run / "run.json").write_text(json.dumps({"env_id": "tether_env/Retrieve-v1"}))
    return run


def test_checkpoint_env_id_reads_the_run_metadata(rllib_run_dir, tmp_path):
    assert checkpoint_env_id(rllib_run_dir / "checkpoint") == "tether_env/Retrieve-v1"
    periodic = rllib_run_dir / "checkpoints" / "iter_00002"
    assert checkpoint_env_id(periodic) == "tether_env/Retrieve-v1"
    (rllib_run_dir / "run.json").unlink()  # an older run: config.json's options
    (rllib_run_dir / "config.json").write_text(json.dumps({"options": {"env": "tether_env/X-v0"}}))
    assert checkpoint_env_id(rllib_run_dir / "checkpoint") == "tether_env/X-v0"
    with pytest.raises(FileNotFoundError, match="pass --env"):
        checkpoint_env_id(tmp_path / "elsewhere" / "checkpoint")


def test_evaluate_scores_on_the_checkpoint_env_unless_env_is_given(rllib_run_dir, monkeypatch):
    calls = []
    monkeypatch.setattr(rllib, "report", lambda ckpt, env_id, *a: calls.append(env_id))
    checkpoint = str(rllib_run_dir / "checkpoint")
    assert rllib.main(["--evaluate", checkpoint, "-v", "0"]) == 0
    assert rllib.main(["--evaluate", checkpoint, "--env", "tether_env/Deploy-v1"]) == 0
    assert calls == ["tether_env/Retrieve-v1", "tether_env/Deploy-v1"]


def test_training_defaults_to_the_package_default_env(monkeypatch, tmp_path):
    from tether_env import DEFAULT_ENV_ID

    seen = []

    class Stopped:
        def stop(self):
            pass

    monkeypatch.setattr(rllib, "report", lambda *a: None)
    monkeypatch.setattr("train.distributed.sweep.init_ray", lambda *a: "none")
    monkeypatch.setattr(
        rllib, "train_rllib", lambda args: (seen.append(args.env), (Stopped(), tmp_path))[1]
    )
    assert rllib.main(["--episodes", "0", "-v", "0"]) == 0
    assert seen == [DEFAULT_ENV_ID]
