"""Argument parsing shared by the project's command lines (``python -m tether_env.paper``,
``python -m train`` and its ``train.*`` modules).

Every command line refuses bad input before it does any work: a negative budget, an output
directory that cannot be written, a file that cannot be read. The refusal is one line on stderr,
``PROG: error: MESSAGE (see PROG --help)``, and exit status 2, argparse's status for a usage
error; nothing has been written by then. :class:`ArgumentParser` gives every parse error that
form, the ``type=`` functions here refuse bad values at parse time with the flag named (argparse
prefixes ``argument --flag:``), and :func:`refusals` turns the user errors of a command's own
up-front checks into the same line.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

# The errors a command's up-front checks raise for bad input (what :func:`refusals` catches):
# ValueError covers the project's own (TetherEnvError, PretrainedAgentError, a bad YAML file);
# the OSErrors are a missing file, a run directory in the way or one that cannot be written.
USER_ERRORS = (ValueError, FileNotFoundError, FileExistsError, NotADirectoryError, PermissionError)


class DefaultsHelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` names every option's default as the code has it, ``(default: X)``; a help
    that says itself what None means (``(None: ...)``), and a required option's, is left as it
    is."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.required or (action.default is None and "(None: " in text):
            return text
        return super()._get_help_string(action)


class ArgumentParser(argparse.ArgumentParser):
    """argparse's parser with one-line refusals and every default shown in ``--help``
    (:class:`DefaultsHelpFormatter`, so a default the help names is the code's)."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", DefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        """Exit with status 2 after one line on stderr (argparse prints its usage first)."""
        flat = " ".join(str(message).split())
        self.exit(2, f"{self.prog}: error: {flat} (see {self.prog} --help)\n")


@contextlib.contextmanager
def refusals(parser: argparse.ArgumentParser) -> Iterator[None]:
    """Refuse (one line, exit 2) on a user error raised inside the block: wrap a command's
    up-front checks in it, never its work, so a bug in the work still shows its traceback."""
    try:
        yield
    except USER_ERRORS as exc:
        parser.error(str(exc) or type(exc).__name__)


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def positive_int(text: str) -> int:
    """An integer >= 1 (budgets, episode counts, env counts)."""
    value = _integer(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def nonnegative_int(text: str) -> int:
    """An integer >= 0 (seeds, counts where 0 means none)."""
    value = _integer(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}")
    return value


def finite_float(text: str) -> float:
    """A finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0 (learning rates, clips)."""
    value = finite_float(text)
    if value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}")
    return value


def check_writable(path: str | Path) -> Path:
    """``path`` if it is a directory that can be written, or one that can be created: its
    nearest existing ancestor is a directory in which a probe directory can be made (and is
    removed again at once). Nothing is left behind, whatever the answer; the probe sees what
    ``os.access`` does not (a read-only mount, a root user's ACLs). Raises
    ``NotADirectoryError`` or ``PermissionError`` naming the path."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise NotADirectoryError(f"{str(path)!r} is a file, not a directory")
    ancestor = path
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise NotADirectoryError(f"{str(path)!r} cannot be created: {str(ancestor)!r} is a file")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".write-probe-", dir=ancestor))
    except OSError as exc:
        raise PermissionError(
            f"{str(path)!r} cannot be written: no directory can be made in {str(ancestor)!r} "
            f"({exc.strerror or exc})"
        ) from None
    return path


def writable_dir(text: str) -> Path:
    """``type=`` of an output directory: :func:`check_writable` at parse time."""
    try:
        return check_writable(text)
    except OSError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
