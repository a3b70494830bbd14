"""numba's cache is keyed by the package source, so an edit to a called module recompiles."""

import os
import subprocess
import sys

import pytest

from tether_env._numba_cache import PACKAGE_ROOT, cache_dir, compile_in_parallel, source_digest


def test_the_digest_changes_with_any_source_file(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.py").write_text("y = 2\n")
    before = source_digest(tmp_path)
    assert source_digest(tmp_path) == before
    (tmp_path / "sub" / "b.py").write_text("y = 3\n")
    assert source_digest(tmp_path) != before


def test_the_package_compiles_into_its_source_keyed_cache():
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    code = "import numba, tether_env; print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == str(cache_dir(PACKAGE_ROOT))
    assert out.stdout.strip().endswith(source_digest(PACKAGE_ROOT))
    env["NUMBA_CACHE_DIR"] = "/tmp/user-choice"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "/tmp/user-choice"  # the user's choice wins


def test_the_suite_compiles_ahead_only_into_a_cache_without_the_kernels(tmp_path, monkeypatch):
    import numba

    from tether_env._numba_cache import kernels_cached

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    assert not kernels_cached()  # a fresh clone's cache: tests/conftest.py compiles ahead
    folder = tmp_path / "envs_0123"
    folder.mkdir()
    for name in ("core.step_batch_parallel-1", "core.step_batch_serial-2"):
        (folder / f"{name}.py311.nbi").touch()
    assert not kernels_cached()  # the resets are missing
    (folder / "reset.load_rows-3.py311.nbi").touch()
    assert not kernels_cached()  # the episode metrics are missing
    (folder / "metrics.metrics_rows-4.py311.nbi").touch()
    assert kernels_cached()


@pytest.mark.slow
def test_after_the_ahead_compile_an_episode_compiles_nothing(tmp_path):
    """The parts of ``GROUPS``, compiled side by side into a cold cache, hold every kernel that
    a single-env episode to its end and a vector-env step need: running those afterwards, in a
    fresh process, adds no compiled file to the cache."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    compile_in_parallel(env)
    compiled = set(tmp_path.rglob("*.nbc"))
    assert compiled and kernels_in(tmp_path) >= {"metrics_rows", "step_batch_serial", "load_rows"}
    code = (
        "import gymnasium as gym, tether_env\n"
        "env = gym.make(tether_env.DEFAULT_ENV_ID)\n"
        "env.reset(seed=0)\n"
        "while not any(env.step(env.action_space.sample())[2:4]):\n"
        "    pass\n"
        "venv = gym.make_vec(tether_env.DEFAULT_ENV_ID, num_envs=2,"
        " vectorization_mode='vector_entry_point')\n"
        "venv.reset(seed=0)\n"
        "venv.step(venv.action_space.sample())\n"
    )
    subprocess.run([sys.executable, "-c", code], env=env, check=True)
    assert set(tmp_path.rglob("*.nbc")) == compiled


def kernels_in(root) -> set[str]:
    """Names of the compiled functions whose index is in the cache under ``root``."""
    return {path.name.split("-")[0].split(".")[-1] for path in root.rglob("*.nbi")}
