"""The layout of ``train`` its package docstring describes: the top level holds only the
commands, each an entry module that calls its group's ``main`` and nothing else; every command
the docs run is one of them and runs; the groups import in one direction; and ``tether_env`` and
``agents`` never import ``train``."""

from __future__ import annotations

import ast
import importlib
import re
import runpy
import sys
from pathlib import Path

import pytest

import train

ROOT = Path(__file__).resolve().parents[2]
TRAIN = ROOT / "train"
# group -> the groups it may import: reporting at the bottom, distributed and studies on top
MAY_IMPORT = {
    "reporting": set(),
    "running": {"reporting"},
    "distributed": {"reporting", "running"},
    "studies": {"reporting", "running"},
}
DATA = {"hyperparams"}
ENTRY_MODULE = """
"doc"
from .x import main

if __name__ == "__main__":
    raise SystemExit(main())
"""
ENTRY_TEMPLATE = ast.dump(ast.parse(ENTRY_MODULE))


def entry_modules() -> dict[str, Path]:
    """Command module -> its file: ``train`` (``__main__.py``) and every top-level module."""
    files = {p.stem: p for p in TRAIN.glob("*.py") if p.stem != "__init__"}
    return {"train" if stem == "__main__" else f"train.{stem}": p for stem, p in files.items()}


def entry_target(path: Path) -> str:
    """The module whose ``main`` an entry module runs; fails if the module holds anything more
    than its docstring, that one import and the ``__main__`` guard."""
    tree = ast.parse(path.read_text())
    (imported,) = [node for node in tree.body if isinstance(node, ast.ImportFrom)]
    target = imported.module
    imported.module = "x"
    tree.body[0].value.value = "doc"
    assert ast.dump(tree) == ENTRY_TEMPLATE, f"{path}: more than an entry module"
    return f"train.{target}"


def documented_commands() -> set[str]:
    texts = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    return {m for p in texts for m in re.findall(r"python3? -m (train(?:\.\w+)*)", p.read_text())}


def test_the_top_level_holds_only_the_groups_the_data_and_entry_modules():
    groups = {p.name for p in TRAIN.iterdir() if p.is_dir() and (p / "__init__.py").is_file()}
    assert groups == set(MAY_IMPORT)
    assert {p.name for p in TRAIN.iterdir() if p.is_dir()} - {"__pycache__"} == groups | DATA
    for command, path in entry_modules().items():
        target = entry_target(path)
        assert target.split(".")[1] in MAY_IMPORT, (command, target)
    for group in MAY_IMPORT:
        assert f"``{group}``" in train.__doc__ or f"    {group} " in train.__doc__, group


def test_every_command_the_docs_run_is_an_entry_module_and_every_entry_module_is_documented():
    commands = documented_commands()
    assert {"train", "train.evaluate", "train.sweep", "train.rllib"} <= commands
    assert commands == set(entry_modules())
    for command, path in entry_modules().items():
        target = entry_target(path).removeprefix("train.")
        assert f"python -m {command} " in train.__doc__ and target in train.__doc__, command


@pytest.mark.parametrize("command", sorted(entry_modules()))
def test_each_command_runs_the_main_of_its_group(command, monkeypatch, capsys):
    path = entry_modules()[command]
    try:
        implementation = importlib.import_module(entry_target(path))
    except ModuleNotFoundError as exc:  # the sweep without the tune extra
        pytest.skip(f"{command}: {exc}")
    entry = importlib.import_module(f"{command}.__main__" if command == "train" else command)
    assert entry.main is implementation.main
    # as python -m runs it: the entry module as __main__, its guard calling main
    monkeypatch.delitem(sys.modules, entry.__name__)
    monkeypatch.setattr(sys, "argv", [str(path), "--help"])
    with pytest.raises(SystemExit) as exited:
        runpy.run_module(command, run_name="__main__", alter_sys=False)
    assert exited.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: python -m {command} ")


def imported_modules(path: Path) -> set[str]:
    """Every module ``path`` imports, at the top or inside a function, as an absolute name."""
    module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1]
            absolute = ".".join(base + [node.module] if node.module else base)
            if node.level == 0:
                absolute = node.module
            names.add(absolute)
            names |= {f"{absolute}.{alias.name}" for alias in node.names}
    return names


def test_the_groups_import_in_one_direction():
    checked = 0
    for group, allowed in MAY_IMPORT.items():
        for path in sorted((TRAIN / group).rglob("*.py")):
            for name in imported_modules(path):
                parts = name.split(".")
                if parts[0] != "train":
                    continue
                checked += 1
                assert len(parts) > 1 and parts[1] in {group, *allowed}, (path, name)
    assert checked >= 50


def test_tether_env_and_agents_never_import_train():
    for top in ("tether_env", "agents"):
        for path in sorted((ROOT / top).rglob("*.py")):
            assert not {n for n in imported_modules(path) if n.split(".")[0] == "train"}, path
