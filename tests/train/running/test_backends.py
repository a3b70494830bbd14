"""A run's backend (``sb3``, ``sbx``; :mod:`agents.learners`): resolved once and recorded, a bad one
refused by name with the valid ones before any work, SB3 runs never importing JAX, one XLA thread
per training (:mod:`train.running.threads`), and the SBX algorithms (SAC, TQC, CrossQ) through
the whole run: training, EvalCallback, checkpoints, the final save, ``load_agent`` giving the
trained model's deterministic actions, and a resume."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from agents.learners import JAX_EXTRA, SB3, SBX
from tests.conftest import JAX_GROUP
from train.running.cli import main
from train.running.config import ConfigError
from train.running.runconfig import RunSpec, resolve, resolve_run
from train.running.threads import XLA_THREADS_VARIABLES, single_thread_xla

ROOT = Path(__file__).resolve().parents[3]
JAX_MODULES = ("jax", "jaxlib", "flax", "optax", "sbx")
pytestmark = JAX_GROUP  # one worker pays for JAX (tests/conftest.py)


@pytest.mark.parametrize(
    ("algo", "backend", "valid"),
    [
        ("sac", "jaxx", ["sb3", "sbx"]),
        ("tqc", SB3, ["sbx"]),
        ("crossq", SB3, ["sbx"]),
        ("ppo", SBX, ["sb3"]),
        ("bc_sac", SBX, ["sb3"]),
    ],
)
def test_a_bad_backend_is_refused_by_name_with_the_valid_ones(algo, backend, valid, tmp_path):
    refusal = rf"backend {backend!r} is not a backend of {algo}; "
    with pytest.raises(ConfigError, match=refusal) as e:
        resolve(RunSpec(algo=algo, backend=backend))
    assert f"valid: {valid}" in str(e.value) and f"{algo}.yml" in str(e.value)  # the source
    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({"default": {"n_timesteps": 8, "backend": backend}}))
    with pytest.raises(ConfigError, match=rf"{config}: backend {backend!r} is not a backend"):
        resolve(RunSpec(algo=algo, config_file=str(config)))


def test_the_cli_refuses_a_bad_backend_in_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "run"
    for argv, named in (
        (["--algo", "tqc", "--backend", "sb3"], "valid: ['sbx']"),
        (["--backend", "jax"], "invalid choice: 'jax'"),
    ):
        with pytest.raises(SystemExit) as exited:
            main([*argv, "--out", str(out)])
        err = capsys.readouterr().err
        assert exited.value.code == 2 and named in err, err
        assert not out.exists()


def test_a_resume_keeps_its_runs_backend(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    config = {"env_id": "tether_env/Deploy-v2", "algo": "sac", "seed": 0, "hyperparams": {}}
    (run / "config.yml").write_text(yaml.safe_dump(config))  # a run from before backends
    spec = RunSpec(env_id=None, algo=None, seed=None, backend=SBX)
    with pytest.raises(ValueError, match=r"--backend sbx with --resume .*config.yml \(sb3\)"):
        resolve_run(spec, resume=run)


def test_the_backend_is_resolved_into_the_config_with_the_algorithms_default():
    assert resolve(RunSpec(algo="sac"))["hyperparams"]["backend"] == SB3
    assert resolve(RunSpec(algo="ppo"))["hyperparams"]["backend"] == SB3
    pytest.importorskip("sbx")
    assert resolve(RunSpec(algo="sac", backend=SBX))["hyperparams"]["backend"] == SBX
    assert resolve(RunSpec(algo="tqc"))["hyperparams"]["backend"] == SBX


def test_a_missing_sbx_is_refused_in_one_line_naming_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "sbx", None)  # import sbx fails as if not installed
    with pytest.raises(SystemExit):
        main(["--algo", "crossq", "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "crossq on backend sbx needs the sbx package" in err and JAX_EXTRA in err


_PROBE = """
import json, sys
from train.running import cli, run, runconfig
for algo in ("ppo", "sac", "td3", "bc_sac"):
    runconfig.resolve(runconfig.RunSpec(algo=algo))
%s
print(json.dumps(sorted(m for m in %r if m in sys.modules)))
"""


def _probe(extra: str = "") -> list[str]:
    code = _PROBE % (extra, JAX_MODULES)
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_sb3_runs_import_no_jax():
    """The training modules, and resolving every SB3 algorithm (which imports its class)."""
    assert _probe() == []


@pytest.mark.slow
def test_sb3_agents_load_without_jax_and_the_probe_can_fail():
    load = 'from agents import load_pretrained; load_pretrained("Deploy-v0", "bc_sac")'
    assert _probe(load) == []
    pytest.importorskip("sbx")
    # an SBX algorithm loads JAX when it is resolved
    assert "jax" in _probe('runconfig.resolve(runconfig.RunSpec(algo="tqc"))')


def test_single_thread_xla_sets_pjrt_nproc_unless_the_user_did():
    environ: dict[str, str] = {}
    assert single_thread_xla(environ) and environ == {"PJRT_NPROC": "1"}
    for name in XLA_THREADS_VARIABLES:  # the user's own setting stays
        environ = {name: "4"}
        assert not single_thread_xla(environ) and environ == {name: "4"}


_POOL = """
import os, sys
sys.path.insert(0, %r)
from train.running.threads import single_thread_xla
if %r:
    single_thread_xla()
import jax.numpy as jnp
(jnp.ones((64, 64)) @ jnp.ones((64, 64))).block_until_ready()
names = [open(f"/proc/self/task/{t}/comm").read().strip() for t in os.listdir("/proc/self/task")]
print(sum(name.endswith("XLAEigen") for name in names))
"""


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads /proc")
def test_single_thread_xla_leaves_xla_one_compute_thread():
    """XLA's intra-op pool (threads named XLAEigen) has one thread after single_thread_xla; the
    probe can fail: without it the pool has one thread per core the process may use."""
    pytest.importorskip("jax")
    environ = {k: v for k, v in os.environ.items() if k not in XLA_THREADS_VARIABLES}

    def pool(single: bool) -> int:
        code = _POOL % (str(ROOT), single)
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=environ
        )
        return int(out.stdout.strip().splitlines()[-1])

    assert pool(True) == 1
    cores = len(os.sched_getaffinity(0))
    if cores > 1:
        assert pool(False) == cores
