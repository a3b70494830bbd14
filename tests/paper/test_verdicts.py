"""The claims table's verdict rules: NaN (a bisection without a boundary) is never 'agrees'."""

from __future__ import annotations

import math

import pytest

from tether_env.paper import verdicts as v

NAN = math.nan


@pytest.mark.parametrize(
    ("rule", "args", "expected"),
    [
        (v.close, (0.58, 0.581, 5e-3), v.AGREES),
        (v.close, (0.6, 0.581, 5e-3), v.DISAGREES),
        (v.close, (NAN, 0.581, 5e-3), v.AMBIGUOUS),
        (v.at_most, (806.0, 10.0), v.DISAGREES),
        (v.at_most, (5.0, 10.0), v.AGREES),
        (v.at_most, (NAN, 10.0), v.AMBIGUOUS),  # was 'agrees': NaN > 10 is False
        (v.holds, (True,), v.AGREES),
        (v.holds, (False,), v.DISAGREES),
        (v.holds, (None,), v.AMBIGUOUS),
        (v.none_of, ([False, False],), v.AGREES),
        (v.none_of, ([False, True, None],), v.DISAGREES),
        (v.none_of, ([False, None],), v.AMBIGUOUS),  # was 'agrees': NaN < x is False
        (v.decreasing, ([3.0, 2.0, 1.0],), v.AGREES),
        (v.decreasing, ([3.0, 3.0],), v.DISAGREES),
        (v.decreasing, ([3.0, NAN],), v.AMBIGUOUS),
        (v.decreasing, ([3.0],), v.AMBIGUOUS),
        (v.order, (9.1, 24.6, 4.0), v.AGREES),
        (v.order, (24.6, 9.1, 4.0), v.DISAGREES),
        (v.order, (9.1, 10.0, 4.0), v.AMBIGUOUS),
        (v.order, (NAN, 10.0, 4.0), v.AMBIGUOUS),
        (v.unquantified, (True,), v.AMBIGUOUS),
        (v.unquantified, (False,), v.DISAGREES),
        (v.unquantified, (None,), v.AMBIGUOUS),
        (v.holds_else_ambiguous, (True,), v.AGREES),
        (v.holds_else_ambiguous, (False,), v.AMBIGUOUS),
    ],
)
def test_rule(rule, args, expected):
    assert rule(*args) == expected


def test_comparisons_propagate_nan_as_none():
    assert v.less(1.0, 2.0) is True and v.greater(1.0, 2.0) is False
    assert v.less(NAN, 2.0) is None and v.greater(1.0, math.inf) is None
