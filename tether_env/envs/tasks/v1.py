"""Task version 1 (frozen): bounded per-step terms, a telescoping length term, and the first slack
substep ends the episode.

Per step: alive - capped ripple - effort - saturation - (L_k+1 - L_k), L the length potential
(:func:`common.length_potential`, paid when the offset is made and kept at any end). The first
slack substep ends the episode with - w_slack; any other failure costs - w_collapse; success adds
w_success. Observations add the breathing-mode phase plane (its rate in d/d theta units).

Why each term (the formula and the defaults: the env docstring's Rewards):

* every per-step term is bounded, so exploration noise around a good policy costs at most
  w_ripple + w_effort per degree (v0's ripple term is unbounded: slack tethers snap taut);
* the saturation term gives a parked offset a gradient back: a rate into the limit does
  nothing, so without it every action beyond the limit scores the same;
* alive >= ripple + effort + 2 saturation keeps each step's reward >= 0 before the length
  term, and slack, collapse >= final_length x offset_limit_fraction + tolerance (both checked
  by :func:`check_weights`, through ``TaskConfig``), so from any state surviving never scores
  below failing there;
* ending at the first slack makes the slack signal immediate and removes the v0 trap where
  collapsing early was cheaper than a noisy survival;
* the length term telescopes: it sums to - L_final (the offset starts at 0), so parking the
  offset at its clip costs w_final_length x offset_limit_fraction + w_tolerance = 190 plus
  the success bonus, while its gradient reaches the step at which the offset is made, not
  only the last of ~1000 steps. The tolerance ramp is the success criterion made dense: in
  PPO pilots without it the agent settled 15-60 m short (a shorter formation spins faster and
  is tauter) and succeeded in 0-22 % of training episodes; with it, 80-93 %.

The breathing-mode observations (v1 and v2: strain deviation (eps_j - eps_ss,j) / eps_bar and its
rate over omega_j, so that deviation and rate have the same size) are the signal a damping
controller needs, which the raw strain (where the tidal part is ~20x the ripple on Retrieve) and a
single end-of-interval sample (2.7-3.8 samples per breathing period) do not give. Every entry is
O(1) for a taut formation, so fixed normalisation works (the v1 training configs use no running
observation statistics). omega_j is a frequency per unit time: v2 divides the rate per unit time
by it, v1 the d/d theta rate, which is off by the factor theta' (+-4 % at e = 0.02) and stays so
because released versions are frozen.
"""

from __future__ import annotations

from numba import njit

from ..rows import END_HORIZON, END_NONE, END_NONFINITE, END_SLACK, REWARD_COL
from . import v0
from .common import BREATHING_FIELDS, bounded_per_step, length_potential, succeeded
from .weights import WEIGHT_COL, RewardWeights, refuse_shaping_gamma

VERSION = 1
# Released (frozen), every value pinned (see v0): v0's task constants with the finer-checked
# integration step (strain error 8.5e-5 of the mean strain against a 4x finer step).
TASK_CONSTANTS = {**v0.TASK_CONSTANTS, "phase_per_step_rad": 0.8}
# Per degree of true anomaly for the per-step terms. alive >= ripple + effort + 2 saturation makes
# every step's reward >= 0 before the length term, so ending an episode early never pays;
# slack, collapse >= final_length x offset_limit_fraction + tolerance makes failing worse than
# any length error still to come.
DEFAULT_WEIGHTS = {
    "alive": 0.2,
    "ripple": 0.05,
    "ripple_cap": 1.0,
    "effort": 0.02,
    "saturation": 0.05,
    "tracking": 0.0,
    "final_length": 300.0,
    "tolerance": 100.0,
    "slack": 200.0,  # a one-off penalty: the first slack substep ends the episode
    "collapse": 200.0,
    "success": 50.0,
    "slack_depth": 0.0,
    "slack_depth_scale": 1.0,
    "first_slack": 0.0,
    "shaping_gamma": None,
}
PER_STEP = ("alive", "ripple", "tracking", "effort", "saturation")
OBS_FIELDS = BREATHING_FIELDS
ENDS_AT_SLACK = True


def check_weights(w: RewardWeights, offset_limit_fraction: float) -> None:
    """The v1 reward's guarantees (surviving never scores below failing) hold for ``w``; v1's
    length term is kept on failure (not potential-based), so no ``shaping_gamma``."""
    refuse_shaping_gamma(w, VERSION)
    worst_step = w.ripple + w.effort + 2.0 * w.saturation
    if w.alive < worst_step:
        raise ValueError(
            f"reward.alive must be >= reward.ripple + reward.effort + 2 reward.saturation = "
            f"{worst_step!r} in task version 1 (every step's reward stays >= 0), got {w.alive!r}"
        )
    worst_length = w.final_length * offset_limit_fraction + w.tolerance
    for name in ("slack", "collapse"):
        if getattr(w, name) < worst_length:
            raise ValueError(
                f"reward.{name} must be >= reward.final_length x offset_limit_fraction + "
                f"reward.tolerance = "
                f"{worst_length!r} in task version 1 (failing costs more than any length error), "
                f"got {getattr(w, name)!r}"
            )


@njit(cache=True, error_model="numpy")
def reward_parts(
    wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
):
    """Signed reward terms of this step; ``before`` is L at the start of the step."""
    bounded_per_step(wts, prm, ctrl, action, ripple, parts)
    if code == END_NONFINITE:
        parts[REWARD_COL.collapse] = -wts[WEIGHT_COL.collapse]
        return
    parts[REWARD_COL.final_length] = -(length_potential(wts, prm, ctrl) - before)
    if code == END_SLACK:
        parts[REWARD_COL.slack] = -wts[WEIGHT_COL.slack]
    elif code != END_NONE and code != END_HORIZON:
        parts[REWARD_COL.collapse] = -wts[WEIGHT_COL.collapse]
    elif succeeded(prm, tally, lengths, code):
        parts[REWARD_COL.success] = wts[WEIGHT_COL.success]
