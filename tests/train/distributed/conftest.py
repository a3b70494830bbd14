"""The RLlib tests (``test_rllib.py``) run in their own venv, by the README's RLlib test command,
which names the file: ``ray[rllib]`` pins Gymnasium 1.2.2, so ``.ci/run`` gives them
``.venv-rllib``. The main venv's ``ray`` (the ``tune`` extra) imports ``ray.rllib`` too, so
without this the default suite ran them a second time there (33 s of 2 workers' time, and a 6 s
``ray.rllib`` import in each worker's collection). They are collected only when a command-line
argument names the file."""

from __future__ import annotations

from pathlib import Path

RLLIB_TESTS = Path(__file__).with_name("test_rllib.py")


def named_on_the_command_line(path: Path, config) -> bool:
    """Whether one of pytest's arguments (a path, maybe with ``::test``) is ``path``."""
    for arg in config.args:
        named = Path(str(arg).split("::")[0])
        if not named.is_absolute():
            named = Path(config.invocation_params.dir) / named
        if named.resolve() == path.resolve():
            return True
    return False


def pytest_ignore_collect(collection_path: Path, config):
    if collection_path == RLLIB_TESTS and not named_on_the_command_line(RLLIB_TESTS, config):
        return True
    return None
