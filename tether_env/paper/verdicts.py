"""Verdict rules of the claims table: each verdict is computed by one rule, and no rule lets NaN
through (a bisection with no slack/taut boundary in its bracket returns NaN).

=============================  =========================  =====================  ===================
rule                           agrees                     disagrees              ambiguous
=============================  =========================  =====================  ===================
``close(x, ref, tol)``         abs(x - ref) <= tol        abs(x - ref) > tol     x or ref not finite
``at_most(x, limit)``          x <= limit                 x > limit              x not finite
``holds(c)``                   c is True                  c is False             c is None
``none_of(cs)``                every c False              some c True            else (a None)
``decreasing(xs)``             strictly decreasing        not                    < 2 values, or NaN
``order(small, large, m)``     small < large - m          small > large + m      within m, or NaN
``unquantified(c)``            (never)                    c is False             c True or None
``holds_else_ambiguous(c)``    c is True                  (never)                c False or None
=============================  =========================  =====================  ===================

``unquantified`` is for a qualitative claim the paper gives no number for: the computation can
refute it, not confirm a value. ``holds_else_ambiguous`` is for a printed value that contradicts
another statement of the paper when the computation does not bear it out (one of the two is a
typo; the computation cannot say which). ``less`` and ``greater`` turn a comparison of numbers
into a condition for ``holds``: None when either side is not finite.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

AGREES = "agrees"
DISAGREES = "disagrees"
AMBIGUOUS = "ambiguous"
VERDICTS = (AGREES, DISAGREES, AMBIGUOUS)


def _finite(*values: float) -> bool:
    return all(math.isfinite(float(v)) for v in values)


def less(a: float, b: float) -> bool | None:
    """a < b, or None when a or b is not finite."""
    return a < b if _finite(a, b) else None


def greater(a: float, b: float) -> bool | None:
    """a > b, or None when a or b is not finite."""
    return a > b if _finite(a, b) else None


def holds(condition: bool | None) -> str:
    """agrees / disagrees for a computed condition; ambiguous when it could not be computed."""
    if condition is None:
        return AMBIGUOUS
    return AGREES if condition else DISAGREES


def close(computed: float, reference: float, tol: float) -> str:
    """agrees when |computed - reference| <= tol."""
    if not _finite(computed, reference):
        return AMBIGUOUS
    return holds(abs(computed - reference) <= tol)


def at_most(computed: float, limit: float) -> str:
    """agrees when computed <= limit."""
    return holds(None if not _finite(computed, limit) else computed <= limit)


def none_of(conditions: Iterable[bool | None]) -> str:
    """agrees when no condition holds, disagrees when one does, else ambiguous."""
    conditions = list(conditions)
    if any(c is True for c in conditions):
        return DISAGREES
    return AMBIGUOUS if any(c is None for c in conditions) else AGREES


def decreasing(values: Iterable[float]) -> str:
    """agrees when ``values`` decrease strictly (needs two or more finite values)."""
    values = [float(v) for v in values]
    if len(values) < 2 or not _finite(*values):
        return AMBIGUOUS
    return holds(all(b < a for a, b in zip(values, values[1:], strict=False)))


def order(smaller: float, larger: float, margin: float) -> str:
    """agrees when smaller < larger by more than ``margin``; within the margin: ambiguous."""
    if not _finite(smaller, larger, margin):
        return AMBIGUOUS
    if smaller < larger - margin:
        return AGREES
    return AMBIGUOUS if smaller <= larger + margin else DISAGREES


def unquantified(consistent: bool | None) -> str:
    """A claim without a number: disagrees when refuted, else ambiguous."""
    return DISAGREES if consistent is False else AMBIGUOUS


def holds_else_ambiguous(condition: bool | None) -> str:
    """agrees when the condition holds; otherwise the paper contradicts itself: ambiguous."""
    return AGREES if condition is True else AMBIGUOUS
