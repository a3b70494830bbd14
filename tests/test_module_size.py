"""No module of the repository is over the project's limit of 600 lines (issue 23): a module
that grows past it is split along its ideas, as ``train/`` and ``tests/test_docs.py`` were."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MAX_LINES = 600


def tracked_python_files() -> list[Path]:
    """The ``.py`` files git tracks here; skips outside a git checkout (an sdist, say)."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    listed = subprocess.run(
        ["git", "ls-files", "-z", "*.py"], cwd=ROOT, capture_output=True, text=True
    )
    if listed.returncode != 0:
        pytest.skip("not a git checkout")
    paths = [ROOT / name for name in listed.stdout.split("\0") if name]
    return [p for p in paths if p.is_file()]  # a tracked file deleted in the work tree: gone


def test_every_tracked_module_is_at_most_600_lines():
    files = tracked_python_files()
    assert len(files) > 50  # the listing found the repository's modules
    lengths = {p.relative_to(ROOT).as_posix(): len(p.read_text().splitlines()) for p in files}
    over = {name: n for name, n in lengths.items() if n > MAX_LINES}
    assert not over, f"over {MAX_LINES} lines, split them: {over}"
