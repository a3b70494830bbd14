"""Per-reset target triangles of the reconfiguration task (``manoeuvre="reconfigure"``).

The distribution (documented in docs/tasks.md and the env docstring): each target length is
drawn i.i.d. from U(``target_lengths_range_m``) and the triple is drawn again until it is

1. a triangle that is not flat: every side shorter than (1 - :data:`FLATNESS_MARGIN`) x the
   sum of the other two (a satellite nearly on the opposite tether has almost no lever to hold
   the spin);
2. a reconfiguration: some side changes by more than the success tolerance (else there is
   nothing to do and the action scale, |l_f - l_i| / 4 tau, would vanish);
3. taut at the end for every scenario the task can draw: at the slowest spin of
   ``spin_rate_range`` and each of the extreme and nominal mass ratios, the final triangle's
   rigid spin at the Eq 63 spin divided by 1 + :data:`SPIN_MARGIN` keeps every tether taut
   through a whole turn, the gravity gradient's speed-up and slow-down along the turn included
   (:func:`tether_env.analysis.triangle_spin.reconfiguration_is_taut`).

So the distribution is the uniform one on the cube restricted to those triples (rejection),
drawn from the episode's generator after the scenario's other numbers, the same on the Python
and the compiled reset path. A target given through ``reset(options={"final_lengths_m": ...})``
is refused, naming the option, when it breaks 1, 2, a length outside the range, or 3 for the
episode's own spin and masses (without the margin).
"""

from __future__ import annotations

import numpy as np

from ..analysis.triangle_spin import reconfiguration_is_taut, triangle_is_valid
from ..errors import InfeasibleConfigurationError
from .tasks.common import outside_tolerance

FLATNESS_MARGIN = 0.05
# Spin to spare at the end, as a fraction of the final inertial spin: the drawn targets hold for
# three mass ratios of the range, and the rigid spin is the mean of a breathing formation.
# Deploy-v2's own target at its slowest spin and worst mass ratio has 6 % to spare.
SPIN_MARGIN = 0.05
# Rejection draws before a target range is refused as (almost) never feasible.
MAX_TARGET_DRAWS = 1000


def _mass_ratios(mu1: float) -> tuple[float, float, float]:
    return (mu1, 0.5 * (1.0 - mu1), 0.5 * (1.0 - mu1))


def worst_case_mass_ratios(task) -> tuple[tuple[float, float, float], ...]:
    """The mass ratios a target must stay taut for: the nominal and the two extremes."""
    spread = task.mass_ratio_spread
    return tuple(_mass_ratios(1.0 / 3.0 + d) for d in (-spread, 0.0, spread))


def is_drawable(lengths: np.ndarray, task) -> bool:
    """Conditions 1-3 of the module docstring for the target ``lengths`` (3,) of ``task``."""
    if not triangle_is_valid(lengths, FLATNESS_MARGIN) or not changes_beyond_tolerance(
        lengths, task.initial_lengths_m, task
    ):
        return False
    spin = task.spin_rate_range[0]
    return all(
        reconfiguration_is_taut(mu, spin, task.initial_lengths_m, lengths, SPIN_MARGIN)
        for mu in worst_case_mass_ratios(task)
    )


def changes_beyond_tolerance(lengths, initial, task) -> bool:
    """Condition 2: the ``initial`` lengths fail the success test of the target ``lengths``
    in some tether (the env's own test, :func:`.tasks.common.outside_tolerance`)."""
    tolerance = float(task.success_length_tolerance)
    return any(
        bool(outside_tolerance(float(i), float(t), tolerance))
        for i, t in zip(initial, lengths, strict=True)
    )


def draw_target_lengths(rng: np.random.Generator, task) -> tuple[float, float, float]:
    """One target triangle [m] of ``task``'s distribution, drawn from ``rng`` (rejection)."""
    low, high = task.target_lengths_range_m
    for _ in range(MAX_TARGET_DRAWS):
        lengths = rng.uniform(low, high, 3)
        if is_drawable(lengths, task):
            return tuple(float(x) for x in lengths)
    raise InfeasibleConfigurationError(
        f"target_lengths_range_m={task.target_lengths_range_m!r}: no target among "
        f"{MAX_TARGET_DRAWS} draws is a taut reconfiguration from initial_lengths_m="
        f"{task.initial_lengths_m!r} at spin_rate_range={task.spin_rate_range!r}"
    )


def check_target_lengths(lengths: np.ndarray, initial: np.ndarray, spin: float, mu, task) -> None:
    """Refuse a target ``lengths`` (3,) [m] of a reconfiguration episode, naming
    ``final_lengths_m``, the value and the rule it breaks."""
    low, high = task.target_lengths_range_m
    shown = tuple(float(x) for x in lengths)
    if np.any(lengths < low) or np.any(lengths > high):
        raise ValueError(
            f"final_lengths_m must lie in target_lengths_range_m=[{low}, {high}] m, got {shown!r}"
        )
    if not triangle_is_valid(lengths, FLATNESS_MARGIN):
        raise InfeasibleConfigurationError(
            f"final_lengths_m must form a triangle that is not flat (every side < "
            f"{1.0 - FLATNESS_MARGIN} x the sum of the other two), got {shown!r}"
        )
    if not changes_beyond_tolerance(lengths, initial, task):
        raise ValueError(
            f"final_lengths_m must differ from initial_lengths_m={tuple(initial.tolist())!r} by "
            f"more than the success tolerance in some tether, got {shown!r}"
        )
    if not reconfiguration_is_taut(mu, spin, initial, lengths):
        raise InfeasibleConfigurationError(
            f"final_lengths_m={shown!r} cannot spin taut: at the Eq 63 final spin from "
            f"spin_rate={spin!r} (mass_ratios={tuple(mu)!r}) a tether goes slack within a turn "
            f"(tether_env.analysis.triangle_spin.reconfiguration_is_taut)"
        )
