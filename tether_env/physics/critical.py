"""Critical parameters found by simulation: the numerical counterpart of Eqs 33-34 and 54-55.

This module runs the full model, so it lives in ``physics`` and not with the closed forms in
``tether_env.analysis``; :func:`bisect_boundary` is the one slack/taut bisection of the package
(``tether_env.paper`` uses it for the deployment durations too).

The closed forms (``critical_spin_rate``, ``critical_stiffness_ratio``) are conditions for a *rigid*
steady spin to have taut tethers. Here the full nonlinear model (``tether_env.physics.simulate``)
is started from the paper's initial condition (satellite 1 on the local vertical, steady-spin
strains, Eqs 35-43) and a run counts as *taut* when no tether is slack at any integrator substep
(``stats.slack_fraction == 0``) and the formation never collapses for ``orbits`` orbits. The
boundary between slack and taut runs is then bisected in one of three parameters:

==========================  =========================================================  ==========
``parameter``               paper symbol                                               result
==========================  =========================================================  ==========
``"spin_rate"``             beta'_0 (relative to the orbital frame)                    smallest
                                                                                       taut value
``"stiffness_ratio"``       C_t = C / l_10 at ``spin_rate`` (C = C_t l_10 is varied)    smallest
``"out_of_plane_rate"``     eta'_10 = eta'_20 = eta'_0 at ``spin_rate``                 largest
==========================  =========================================================  ==========

For mu_2 != mu_3 the third unstretched length l_30 is re-derived from l_10, l_20 by Eq 43 at every
trial (the steady spin exists only then; l_30 depends weakly on the spin and on C); the given
l_30 is ignored in that case. Bisection assumes a single slack/taut crossing inside ``bracket``;
both ends are simulated first and must disagree.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from .. import _validation as check
from ..errors import InfeasibleConfigurationError, TetherEnvError
from .equilibrium import (
    SlackStartWarning,
    equilibrium_state,
    perturbed_equilibrium_state,
    steady_spin_unstretched_l30,
)
from .params import FormationParams
from .simulate import simulate
from .state import FormationState

PARAMETERS = ("spin_rate", "stiffness_ratio", "out_of_plane_rate")
# Search ranges used when no bracket is given (they contain every case of the paper).
DEFAULT_BRACKETS = {
    "spin_rate": (0.0, 3.0),
    "stiffness_ratio": (1.0, 1e6),
    "out_of_plane_rate": (0.0, 1.0),
}
# Output sampling only matters for the returned trajectory, not for the slack test (the kernel
# checks every substep), so it is coarse for speed.
SEARCH_OUTPUT_STEP_DEG = 30.0
MAX_BISECTIONS = 200
_EQUAL_MASS_TOL = 1e-12


def run_stays_taut(params: FormationParams, state: FormationState, orbits: float) -> bool:
    """True if no tether goes slack at any substep and nothing collapses within ``orbits`` orbits.

    Slack means strain <= 0 (the u_j unit function of Eq 8 switches the tether off).
    """
    end = state.anomaly_rad + 2.0 * math.pi * orbits
    traj = simulate(params, state, end, output_step_deg=SEARCH_OUTPUT_STEP_DEG)
    stats = traj.stats
    return (
        stats.slack_fraction == 0.0 and stats.collapse_anomaly_rad is None and not stats.nonfinite
    )


def steady_spin_lengths(
    params: FormationParams, spin_rate: float, unstretched_lengths_m: Sequence[float]
) -> np.ndarray:
    """Unstretched lengths (3,) [m] of the beta_1e = 0 spin (l_30 by Eq 43 if mu_2 != mu_3)."""
    lengths = np.array(unstretched_lengths_m, dtype=np.float64)
    mu = params.mu
    if abs(mu[1] - mu[2]) > _EQUAL_MASS_TOL:
        lengths[2] = steady_spin_unstretched_l30(params, spin_rate, lengths[0], lengths[1])
    return lengths


def out_of_plane_start(
    params: FormationParams, spin_rate: float, unstretched_lengths_m, out_of_plane_rate: float
) -> FormationState:
    """Equilibrium start (Eqs 35-43) with eta'_10 = eta'_20 = ``out_of_plane_rate`` (Fig 4).

    See :func:`~tether_env.physics.perturbed_equilibrium_state`: satellite 3 follows from the
    mass-centre condition (Eqs 4-6), so the kick is a rigid tilt rate.
    """
    return perturbed_equilibrium_state(
        params, spin_rate, unstretched_lengths_m, out_of_plane_rate=out_of_plane_rate
    )


class BoundaryNotBracketedError(TetherEnvError, ValueError):
    """Both ends of a bisection bracket give the same slack/taut verdict (or the wrong way round).

    Attributes ``taut_lo`` and ``taut_hi`` hold the verdicts of the two ends.
    """

    def __init__(self, message: str, taut_lo: bool, taut_hi: bool) -> None:
        super().__init__(message)
        self.taut_lo = taut_lo
        self.taut_hi = taut_hi


def bisect_boundary(
    is_taut: Callable[[float], bool],
    lo: float,
    hi: float,
    tol: float,
    *,
    geometric: bool = False,
    taut_side: str | None = None,
    what: str = "the parameter",
) -> float:
    """The slack/taut boundary of ``is_taut`` in [lo, hi], by bisection.

    Both ends are evaluated first and must disagree (a single crossing is assumed in between);
    ``taut_side`` ("lo" or "hi") additionally requires the taut end to be that one. The midpoint
    is arithmetic, or geometric when ``geometric`` (for a parameter spanning decades, 0 < lo).
    Stops when hi - lo <= tol (hi / lo - 1 <= tol if geometric), or after MAX_BISECTIONS halvings.

    Returns:
        The end of the final bracket on the taut side.

    Raises:
        BoundaryNotBracketedError: the ends agree or the taut end is not ``taut_side``; the
            message names ``what``.
    """
    if taut_side not in (None, "lo", "hi"):
        raise ValueError(f"taut_side must be None, 'lo' or 'hi', got {taut_side!r}")
    taut_lo, taut_hi = bool(is_taut(lo)), bool(is_taut(hi))
    if taut_lo == taut_hi:
        verdict = "taut" if taut_lo else "slack"
        raise BoundaryNotBracketedError(
            f"bracket={(lo, hi)!r} does not contain the slack/taut boundary of {what}: both "
            f"ends are {verdict}; widen or move the bracket",
            taut_lo,
            taut_hi,
        )
    if taut_side is not None and taut_lo != (taut_side == "lo"):
        raise BoundaryNotBracketedError(
            f"bracket={(lo, hi)!r} for {what}: the taut end is {'lo' if taut_lo else 'hi'}, "
            f"expected taut_side={taut_side!r}",
            taut_lo,
            taut_hi,
        )
    for _ in range(MAX_BISECTIONS):
        if (hi / lo - 1.0 if geometric else hi - lo) <= tol:
            break
        mid = math.sqrt(lo * hi) if geometric else 0.5 * (lo + hi)
        if is_taut(mid) == taut_lo:
            lo = mid
        else:
            hi = mid
    return lo if taut_lo else hi


def _trial_is_taut(params, lengths, parameter, value, spin_rate, orbits) -> bool:
    """Simulate one trial; an infeasible start (C below Eq 34/55) counts as not taut."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SlackStartWarning)
            if parameter == "spin_rate":
                trial_lengths = steady_spin_lengths(params, value, lengths)
                state = equilibrium_state(params, value, trial_lengths)
            elif parameter == "stiffness_ratio":
                params = replace(params, stiffness_m=value * lengths[0])
                state = equilibrium_state(
                    params, spin_rate, steady_spin_lengths(params, spin_rate, lengths)
                )
            else:
                state = out_of_plane_start(
                    params, spin_rate, steady_spin_lengths(params, spin_rate, lengths), value
                )
    except InfeasibleConfigurationError:
        return False
    return run_stays_taut(params, state, orbits)


def _validated_bracket(parameter: str, bracket) -> tuple[float, float]:
    lo, hi = DEFAULT_BRACKETS[parameter] if bracket is None else _pair(bracket)
    if not lo < hi:
        raise ValueError(f"bracket must be increasing (lo < hi), got {bracket!r}")
    if parameter == "stiffness_ratio" and lo <= 0.0:
        raise ValueError(f"bracket for stiffness_ratio must be > 0 (C_t > 0), got {bracket!r}")
    return lo, hi


def _pair(bracket) -> tuple[float, float]:
    try:
        lo, hi = bracket
    except (TypeError, ValueError) as exc:
        raise ValueError(f"bracket must be a pair (lo, hi), got {bracket!r}") from exc
    return check.finite_float("bracket[0]", lo), check.finite_float("bracket[1]", hi)


def _spin_kwarg(parameter: str, kwargs: dict) -> float | None:
    unknown = set(kwargs) - {"spin_rate"}
    if unknown:
        raise ValueError(f"unknown keyword argument(s) {sorted(unknown)}; allowed: ['spin_rate']")
    if parameter == "spin_rate":
        if "spin_rate" in kwargs:
            raise ValueError("spin_rate is the searched parameter; do not pass it as a keyword")
        return None
    if "spin_rate" not in kwargs:
        raise ValueError(f"parameter={parameter!r} needs the keyword spin_rate (beta'_0)")
    return check.finite_float("spin_rate", kwargs["spin_rate"])


def simulated_critical_spin_rate(
    params: FormationParams,
    unstretched_lengths_m: float | Sequence[float],
    orbits: float = 20,
    tol: float = 1e-3,
    parameter: str = "spin_rate",
    bracket: tuple[float, float] | None = None,
    **kwargs: float,
) -> float:
    """Simulated critical value of ``parameter`` for a taut formation over ``orbits`` orbits.

    Counterpart of Eq 54 (``spin_rate``: smallest taut beta'_0), Eq 34/55 (``stiffness_ratio``:
    smallest taut C_t = C/l_10 at the keyword ``spin_rate``) and of the Fig 4 study
    (``out_of_plane_rate``: largest taut eta'_0 at the keyword ``spin_rate``). See the module
    docstring for the taut test and the start state.

    Args:
        params: formation parameters (``stiffness_m`` is replaced by C_t l_10 for
            ``stiffness_ratio``).
        unstretched_lengths_m: l_j0 [m], scalar or 3 values (l_30 re-derived by Eq 43 if
            mu_2 != mu_3).
        orbits: simulated duration per trial [orbits], > 0.
        tol: absolute tolerance on beta'_0 or eta'_0; relative tolerance on C_t.
        parameter: one of ``PARAMETERS``.
        bracket: (lo, hi) search range; default ``DEFAULT_BRACKETS[parameter]``. The two ends
            must give different verdicts.
        spin_rate: (keyword) beta'_0 for ``stiffness_ratio`` and ``out_of_plane_rate``.

    Returns:
        The end of the final bracket on the taut side (dimensionless), within ``tol`` of the
        slack/taut boundary.
    """
    if parameter not in PARAMETERS:
        raise ValueError(f"parameter must be one of {PARAMETERS}, got {parameter!r}")
    if not isinstance(params, FormationParams):
        raise ValueError(f"params must be a FormationParams, got {type(params).__name__}")
    lengths = check.triple("unstretched_lengths_m", unstretched_lengths_m)
    orbits = check.positive_float("orbits", orbits)
    tol = check.positive_float("tol", tol)
    spin = _spin_kwarg(parameter, kwargs)
    lo, hi = _validated_bracket(parameter, bracket)

    def taut(value: float) -> bool:
        return _trial_is_taut(params, lengths, parameter, value, spin, orbits)

    # C_t spans decades and the strains scale as 1/C_t: bisect it geometrically.
    return bisect_boundary(
        taut,
        lo,
        hi,
        tol,
        geometric=parameter == "stiffness_ratio",
        what=f"{parameter} over {orbits!r} orbits",
    )
