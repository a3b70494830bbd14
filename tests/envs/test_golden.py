"""Golden records: the released task versions v0, v1 and v2 stay bit-identical.

Every case of :mod:`tests.envs.golden.record` (single env and native vector env in both autoreset
modes, soft and stiff, hold and value_slope, seeded actions with zero, noisy and saturating
blocks, episodes ending in failure and at the horizon, reset options) is replayed and compared
with the records made at commit 9554f03: observations, rewards, terminations, truncations and
every info key, bit for bit (numbers as float64 bit patterns, so -0.0 != 0.0 and NaN == NaN).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from tests.envs.golden import record as golden

CASES = golden.cases()
FAMILY_CASES = golden.family_cases()


@functools.cache
def load_records(path=golden.RECORDS) -> dict[str, dict[str, dict[str, np.ndarray]]]:
    """case name -> key -> {"steps", "values"} of the golden records in ``path``."""
    with np.load(path) as data:
        out: dict[str, dict[str, dict[str, np.ndarray]]] = {}
        for name in data.files:
            case, key, part = name.split(golden.SEP)
            value = data[name]
            if part == "steps":  # stored as differences
                value = np.cumsum(value, dtype=np.int64)
            out.setdefault(case, {}).setdefault(key, {})[part] = value
    return out


@pytest.fixture(scope="module")
def records():
    return load_records()


def _bits(values: np.ndarray) -> np.ndarray:
    values = golden.canonical(np.asarray(values))
    return values if values.dtype.kind == "U" else values.view(np.uint64)


def _first_drift(recorded: np.ndarray, now: np.ndarray) -> int | None:
    """Index (along steps) of the first entry that differs bit for bit, None if none."""
    if recorded.shape != now.shape:
        return 0
    a, b = _bits(recorded), _bits(now)
    if a.dtype != b.dtype:
        return 0
    differs = (a != b).reshape(a.shape[0], -1).any(axis=1)
    return int(np.argmax(differs)) if differs.any() else None


def check_case(case: golden.Case, recorded: dict) -> None:
    now = golden.collect(case)
    missing, extra = sorted(set(recorded) - set(now)), sorted(set(now) - set(recorded))
    assert not missing and not extra, (
        f"{case.name}: keys differ from the golden record: missing {missing}, new {extra}"
    )
    for key in sorted(recorded):
        steps, values = now[key]
        rec = recorded[key]
        if not np.array_equal(steps, rec["steps"]):
            bad = _first_drift(rec["steps"], steps)
            step = rec["steps"][min(bad or 0, rec["steps"].size - 1)]
            pytest.fail(f"{case.name}: key {key!r} drifted at step {step}: present at other steps")
        if golden.hashed(case, values):
            block = golden.block_steps(case, values)
            bad = _first_drift(rec["values"], golden.digests(values, block))
            if bad is not None:
                first = steps[min(bad * block, steps.size - 1)]
                last = steps[min((bad + 1) * block, steps.size) - 1]
                where = f"step {first}" if block == 1 else f"steps {first}..{last}"
                pytest.fail(
                    f"{case.name}: key {key!r} drifted at {where} (digest differs; now "
                    f"{values[min(bad * block, len(values) - 1)]!r})"
                )
            continue
        bad = _first_drift(rec["values"], values)
        if bad is not None:
            if rec["values"].shape != values.shape:
                pytest.fail(
                    f"{case.name}: key {key!r} changed shape or type: recorded "
                    f"{rec['values'].shape} {rec['values'].dtype}, now {values.shape} "
                    f"{values.dtype}"
                )
            pytest.fail(
                f"{case.name}: key {key!r} drifted at step {steps[bad]}: recorded "
                f"{rec['values'][bad]!r}, now {values[bad]!r}"
            )


@pytest.mark.parametrize(
    "case",
    [pytest.param(c, id=c.name, marks=[pytest.mark.slow] if c.slow else []) for c in CASES],
)
def test_golden_record(case, records):
    assert case.name in records, f"{case.name}: no golden record (re-record deliberately)"
    check_case(case, records[case.name])


def test_every_record_has_a_case(records):
    """A record without a case (a renamed or dropped case) would silently stop being checked."""
    assert sorted(records) == sorted(c.name for c in CASES)
    family = load_records(golden.FAMILY_RECORDS)
    assert sorted(family) == sorted(c.name for c in FAMILY_CASES)


@pytest.mark.parametrize(
    "case",
    [pytest.param(c, id=c.name, marks=[pytest.mark.slow] if c.slow else []) for c in FAMILY_CASES],
)
def test_family_golden_record(case):
    """The task family's ids stay as released (records made with ``--family``)."""
    records = load_records(golden.FAMILY_RECORDS)
    assert case.name in records, f"{case.name}: no golden record (re-record deliberately)"
    check_case(case, records[case.name])


def test_records_cover_the_ends():
    """The default-suite records hold failures and horizons in every version, and both
    autoreset modes with ended rows (so the end-of-episode infos are checked)."""
    default = {c.name for c in CASES if not c.slow}
    assert 0 < len(default) < len(CASES)  # the slow cases are left out
    with np.load(golden.RECORDS) as data:
        reasons: dict[int, set] = {0: set(), 1: set(), 2: set()}
        ended_modes = set()
        for name in data.files:
            case, key, part = name.split(golden.SEP)
            if "termination_reason" in key and part == "values" and case in default:
                if data[name].dtype.kind == "U":
                    values = set(data[name].ravel().tolist())
                    reasons[int(case.split(":")[0][-1])].update(values)
                    if values - {""}:
                        ended_modes.add(case.split(":")[1])
    assert {"horizon", "collapse"} <= reasons[0]
    assert {"horizon", "collapse"} <= reasons[2]
    assert "slack" in reasons[1]
    assert {"next_step", "same_step"} <= ended_modes
