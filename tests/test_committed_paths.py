"""The committed records (``agents/pretrained`` and ``docs/figures``: command lines, summaries,
reports) hold no absolute path of the machine that wrote them: the writers store paths relative
to the repository (``train.reporting.aggregate.portable_paths`` and ``portable_command``)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
RECORDS = ("agents/pretrained", "docs/figures")
SUFFIXES = (".json", ".txt", ".md")
# an absolute path under a machine's work, home or temporary directories
MACHINE_PATH = re.compile(r"(?<![\w.~-])/(?:work|home|tmp)/[\w.-]")


def committed_records() -> list[Path]:
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    listed = subprocess.run(
        ["git", "ls-files", "-z", *RECORDS], cwd=ROOT, capture_output=True, text=True
    )
    if listed.returncode != 0:
        pytest.skip("not a git checkout")
    paths = [ROOT / name for name in listed.stdout.split("\0") if name.endswith(SUFFIXES)]
    return [p for p in paths if p.is_file()]


def test_no_committed_record_holds_an_absolute_machine_path():
    records = committed_records()
    assert len(records) > 50  # the listing found the records
    found = {
        p.relative_to(ROOT).as_posix(): m.group(0)
        for p in records
        for m in [MACHINE_PATH.search(p.read_text(errors="replace"))]
        if m
    }
    assert not found, f"absolute paths in committed records (store them relative): {found}"


def test_no_shipped_archive_holds_an_absolute_machine_path():
    # the model.zip archives too (SB3 keeps the training run's tensorboard_log in ``data``;
    # train.reporting.ship.portable_archive drops it)
    import zipfile

    archives = sorted((ROOT / "agents" / "pretrained").glob("*/*/model.zip"))
    assert len(archives) >= 10
    found = {}
    for path in archives:
        with zipfile.ZipFile(path) as archive:
            for name in archive.namelist():
                text = archive.read(name).decode("latin-1")
                if match := MACHINE_PATH.search(text):
                    found[f"{path.relative_to(ROOT).as_posix()}:{name}"] = match.group(0)
    assert not found, f"absolute paths in shipped archives: {found}"
