"""The Python examples of the README and the docs pages run as written and print what their
comments say.

A comment after ``print(...)`` that starts with numbers is checked: with one number every printed
value must match it, with several they match the printed values in order. ``~x`` means within
``APPROX_REL`` of x; a plain ``x`` means x to the digits shown (half a unit in the last one).
"""

import re
import sys
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
# docs/upstream_*.md hold reproductions of other projects' defects, which fail by design (their
# own tests run them: tests/envs/test_checker_defect.py)
PAGES = [
    README,
    *(
        p
        for p in sorted((README.parent / "docs").glob("*.md"))
        if not p.name.startswith("upstream_")
    ),
]
BLOCKS = [
    (f"{page.name} block {k}", block)
    for page in PAGES
    for k, block in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), re.S))
]
APPROX_REL = 0.02
_NUMBER = re.compile(r"(~?)(-?\d+(?:\.\d+)?(?:e-?\d+)?)")
_PRINT_WITH_COMMENT = re.compile(r"^\s*print\(.*\)\s*#\s*(.*)$")


def expected_values(comment: str) -> list[tuple[float, float]]:
    """(value, tolerance) for each leading number of a comment ('0.0: taut', '~1.75', '0.5811')."""
    out = []
    for token in re.split(r"[,;:(\s]+", comment.strip()):
        match = _NUMBER.fullmatch(token)
        if match is None:
            break
        approx, text = match.groups()
        value = float(text)
        if approx:
            tol = APPROX_REL * abs(value)
        else:
            decimals = len(text.split(".")[1]) if "." in text and "e" not in text else 0
            tol = 0.5 * 10.0**-decimals
        out.append((value, tol))
    return out


def run_block(source: str, name: str) -> list[tuple[int, list[float]]]:
    """Run a block, returning (line number, printed numbers) for each print call."""
    printed = []

    def record(*args, **kwargs):
        line = sys._getframe(1).f_lineno
        values = []
        for a in args:
            if isinstance(a, bool | np.bool_):
                continue
            arr = np.asarray(a)
            if arr.dtype.kind in "fiu":
                values.extend(arr.ravel().astype(float).tolist())
        printed.append((line, values))

    exec(compile(source, name, "exec"), {"print": record})
    return printed


def test_the_readme_and_the_pages_it_moved_to_hold_the_examples():
    names = [name for name, _ in BLOCKS]
    assert "README.md block 0" in names
    assert any(n.startswith("physics.md") for n in names)  # the physics API
    assert any(n.startswith("tasks.md") for n in names)  # an env and a vector env


@pytest.mark.parametrize(("name", "source"), BLOCKS, ids=[name for name, _ in BLOCKS])
def test_example_prints_what_its_comments_say(name, source):
    comments = {
        k: m.group(1)
        for k, line in enumerate(source.splitlines(), start=1)
        if (m := _PRINT_WITH_COMMENT.match(line))
    }
    printed = run_block(source, name)
    checked = 0
    for line, values in printed:
        expected = expected_values(comments.get(line, ""))
        if not expected:
            continue
        targets = expected * len(values) if len(expected) == 1 else expected
        assert len(values) >= len(expected), (line, values, comments[line])
        for got, (want, tol) in zip(values, targets, strict=False):
            assert abs(got - want) <= tol, f"{name} line {line}: {got} vs {want}"
            checked += 1
    numbered = [k for k, c in comments.items() if expected_values(c)]
    assert checked >= len(numbered)  # every numeric comment was checked


@pytest.mark.parametrize(
    ("comment", "expected"),
    [
        ("0.0: taut with tau = 25 orbits", [(0.0, 0.05)]),
        ("~1.75", [(1.75, 0.035)]),
        ("0.5811 (Eq 33)", [(0.5811, 0.00005)]),
        ("1, 2.5", [(1.0, 0.5), (2.5, 0.05)]),
        ("or options=...", []),
    ],
)
def test_comment_parsing(comment, expected):
    got = expected_values(comment)
    assert len(got) == len(expected)
    for (v, t), (ev, et) in zip(got, expected, strict=True):
        assert v == ev and t == pytest.approx(et)


def test_readme_has_the_two_setup_commands_and_ci_runs_the_test_one():
    text = README.read_text()
    ci = (README.parent / ".ci" / "run").read_text()
    commands = re.findall(r"```bash\n(python3 -m venv .*?)\n```", text)
    assert len(commands) >= 2 and commands[0].endswith("python -m train")
    assert commands[1] in ci
