"""numba's cache is keyed by the package source, so an edit to a called module recompiles."""

import os
import subprocess
import sys

from tether_env._numba_cache import PACKAGE_ROOT, cache_dir, source_digest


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

    from tether_env._numba_cache import GROUPS, kernels_cached

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    assert not kernels_cached()  # a fresh clone's cache: tests/conftest.py compiles ahead
    folder = tmp_path / "envs_0123"
    folder.mkdir()
    for name in ("core.step_batch_parallel-1", "core.step_batch_serial-2"):
        (folder / f"{name}.py311.nbi").touch()
    assert not kernels_cached()  # the resets are missing
    (folder / "reset.load_rows-3.py311.nbi").touch()
    assert kernels_cached()
    assert [sorted(group) for group in GROUPS] == [["resets", "steps"], ["episodes"]]
