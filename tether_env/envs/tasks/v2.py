"""Task version 2: a reward along which a learner started at the zero action (the sine law) is
pulled towards the solution.

The return rises along the straight path from the zero action to each baseline (``python -m
train.homotopy``; v1 falls first, then stays flat on Retrieve), and returns rank sine < smooth <
damper, with constant +-1 actions or a parked offset below the smooth open loop (tested).

Per step k (per-step weights per degree of true anomaly):

    r_k = - w_ripple min(rho, rho_cap)/rho_cap - w_effort mean(a^2) - w_saturation mean_j |a_j -
          u_j/U| - w_slack f_slack - w_slack_depth d/(d + d_0) - w_first_slack [first slack]
          + F_k,

with f_slack the fraction of the interval's substeps with a slack tether, d = max(0, -min_j
min-strain over the interval) / eps_bar the depth of the slack in units of the steady-spin strain
(0 while taut), d_0 = ``slack_depth_scale``, [first slack] = 1 on the step whose interval holds
the episode's first slack substep (a one-off charge when the success is ruled out, by default
twice the success bonus: a success bonus at the horizon reaches the start of a ~900-step
episode discounted by 0.995^900 ~ 0.01), and F_k = Phi_k+1 - Phi_k the length shaping, Phi = -L
(the v1 length potential) and Phi = 0 at a failure terminal (with ``reward.shaping_gamma`` = g
set: F_k = g Phi_k+1 - Phi_k, see the last point below). A failure (collapse, out-of-plane,
length, non-finite) costs w_collapse + w_alive x the degrees left to the horizon (``reward_alive``:
the most the rest of the episode could have cost); success adds w_success at the horizon.
Episodes do not end at slack.

Why these terms:

* The depth of a slack event is the strong, graded signal: holding back Retrieve's reel-in by 0,
  0.1, ..., 0.4 makes the first slack steadily shallower. d/(d + d_0) has slope w_slack_depth/d_0
  (20) at zero depth and stays bounded.
* The ripple is the strain margin (rho ~ 0.4 leaves a tether near slack): with v1's weight 0.05
  PPO learned no damping on Retrieve-v2 (median ripple 0.37-0.43), with 1 the damper's 0.034.

Why the graded slack signal cannot be gamed by failing earlier:

* The episode runs on through a slack event, so every interval of it pays its own depth and
  duration, each measured over all of its substeps. In v1 the first slack substep ended the
  episode, so the depth reached depended on where in the interval the slack began, and slackening
  late in an interval hid most of it; here nothing is cut off.
* Every per-step term is bounded: w_alive >= w_ripple + w_effort + 2 w_saturation + w_slack +
  w_slack_depth, so each step costs at most w_alive per degree, and a failure forfeits w_alive
  for every degree it does not live, which is at least what those degrees could have cost.
* The shaping nets to zero on a failed episode (Phi = 0 at a failure terminal) and to - L_final
  >= -(w_final_length o_max/|l_f - l_i| + w_tolerance) on one that reaches the horizon, and
  w_collapse >= that bound + w_alive (the failing step's own cost at most). So from any state,
  surviving to the horizon scores more than failing at any later step: ending an episode early
  never avoids a slack penalty or a length error for less than it costs. (A failure without a
  slack substep first, e.g. out of the plane, could avoid the first-slack charge still to come,
  so that is in the bound too: w_collapse >= worst L + w_alive + w_first_slack.)
* This is v1's alive credit paid the other way round: an alive credit of w_alive per degree would
  add w_alive x the horizon, a constant of the scenario (~6,500), to every return, and change
  nothing else (undiscounted); charging the forfeit at failure removes that constant from every
  return and value, so value errors do not swamp the slack signal: a policy that survives scores
  minus its costs (held out on Deploy-v2, damper +19.7, sine law -4659).
* Potential-based shaping (Ng, Harada & Russell 1999) moves the final-length penalty to the step
  at which the offset is made; v1 kept its length term on failure, so surviving longer with an
  offset scored below failing at once. As shipped (F = Phi' - Phi) it changes no optimum of the
  undiscounted return only: the sum telescopes to Phi_K - Phi_0 on every episode. A learner that
  discounts by gamma < 1 (PPO here trains with 0.995) optimises sum_k gamma^k r_k, for which Ng
  et al.'s invariance needs F = gamma Phi' - Phi; Phi' - Phi differs from it by (1 - gamma) Phi'
  = -(1 - gamma) L', a per-step cost on carrying an offset. Small per step, it sums over the
  discount horizon to -(1 - gamma) sum_k gamma^k L_k+1, the discounted mean of L, and that moves
  the discounted optimum at the start: holding the sine law's first payout back (what the damper
  does) carries an offset for a third of the manoeuvre, and with the training configs' length
  weights the discounted return from the start is lower at the damper's hold-back than at none
  on Deploy-v2, Retrieve-v2 and DeployStiff-v2, and dips on the way on RetrieveStiff-v2
  (``python -m train.homotopy --path hold --gamma G``, docs/results.md).
  ``reward.shaping_gamma = gamma`` (a constructor option, 0 < gamma <= 1) gives F = gamma Phi' -
  Phi, for which sum_k gamma^k F_k = gamma^K Phi_K - Phi_0 on every episode (tested); the default
  (None) is the shipped F = Phi' - Phi, bit for bit.
"""

from __future__ import annotations

from numba import njit

from ...physics.kernel import STAT_COL
from ..rows import (
    END_HORIZON,
    END_NONE,
    END_NONFINITE,
    PRM_COL,
    REWARD_COL,
    ROW_WORK_COL,
    TALLY_COL,
)
from . import v1
from .common import BREATHING_FIELDS, bounded_per_step, length_potential, succeeded
from .weights import WEIGHT_COL, RewardWeights

VERSION = 2
# Released, every value pinned (see v0): v1's task constants, unchanged.
TASK_CONSTANTS = dict(v1.TASK_CONSTANTS)
DEFAULT_WEIGHTS = {
    "ripple": 1.0,  # the strain margin: rho ~ 0.4 leaves a tether near slack (v1: 0.05)
    "ripple_cap": 1.0,
    "effort": 0.02,
    "saturation": 0.05,
    "slack": 1.0,
    "slack_depth": 5.0,
    "slack_depth_scale": 0.25,
    "alive": 7.2,  # the forfeit per degree not lived (>= every per-step cost, 7.12)
    "tracking": 0.0,
    "final_length": 300.0,
    "tolerance": 100.0,
    "first_slack": 100.0,
    "collapse": 300.0,
    "success": 50.0,
    "shaping_gamma": None,  # F = Phi' - Phi (see the module docstring)
}
PER_STEP = ("alive", "ripple", "tracking", "effort", "saturation", "slack", "slack_depth")
OBS_FIELDS = BREATHING_FIELDS
ENDS_AT_SLACK = False


def worst_step_cost(w: RewardWeights) -> float:
    """The largest per-step cost before the shaping (per degree of true anomaly)."""
    return w.ripple + w.effort + 2.0 * w.saturation + w.slack + w.slack_depth


def worst_length_penalty(w: RewardWeights, offset_limit_fraction: float) -> float:
    """The largest final-length penalty L_final an episode can end with."""
    return w.final_length * offset_limit_fraction + w.tolerance


def check_weights(w: RewardWeights, offset_limit_fraction: float) -> None:
    """The v2 guarantees (see the module docstring) hold for ``w``."""
    if w.alive < worst_step_cost(w):
        raise ValueError(
            f"reward.alive must be >= reward.ripple + reward.effort + 2 reward.saturation + "
            f"reward.slack + reward.slack_depth = {worst_step_cost(w)!r} in task version 2 (a "
            f"failure forfeits at least what the degrees not lived could cost), got {w.alive!r}"
        )
    bound = worst_length_penalty(w, offset_limit_fraction) + w.alive + w.first_slack
    if w.collapse < bound:
        raise ValueError(
            f"reward.collapse must be >= reward.final_length x offset_limit_fraction + "
            f"reward.tolerance + reward.alive + reward.first_slack = {bound!r} in task version 2 "
            f"(failing costs more than any length error, step or slack still to come), got "
            f"{w.collapse!r}"
        )


@njit(cache=True, error_model="numpy")
def slack_depth(istats, work):
    """d = max(0, -min_j min-strain) / eps_bar over the interval (0 while taut or unobserved)."""
    mean_ss = work[ROW_WORK_COL.mean_steady_strain]
    lowest = min(
        istats[STAT_COL.min_strain],
        istats[STAT_COL.min_strain + 1],
        istats[STAT_COL.min_strain + 2],
    )
    if not mean_ss > 0.0 or not lowest < 0.0:
        return 0.0
    return -lowest / mean_ss


@njit(cache=True, error_model="numpy")
def reward_parts(
    wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
):
    """Signed reward terms of this step; ``before`` is L at the start of the step."""
    bounded_per_step(wts, prm, ctrl, action, ripple, parts)
    parts[REWARD_COL.alive] = (
        0.0  # no credit per step: a failure forfeits it for the degrees not lived
    )
    if code == END_NONFINITE:  # no state to measure: the step is a failure, the shaping is undone
        fail(wts, prm, theta, before, parts)
        return
    evals = max(istats[STAT_COL.evals], 1.0)
    parts[REWARD_COL.slack] = -wts[WEIGHT_COL.slack] * istats[STAT_COL.slack_evals] / evals
    if (
        istats[STAT_COL.slack_evals] > 0
        and tally[TALLY_COL.slack_evals] == istats[STAT_COL.slack_evals]
    ):
        parts[REWARD_COL.first_slack] = -wts[WEIGHT_COL.first_slack]
    depth = slack_depth(istats, work)
    parts[REWARD_COL.slack_depth] = (
        -wts[WEIGHT_COL.slack_depth] * depth / (depth + wts[WEIGHT_COL.slack_depth_scale])
    )
    if code == END_NONE or code == END_HORIZON:
        # F = g Phi' - Phi with Phi = -L; g = 1 (exactly, so bit for bit Phi' - Phi) unless
        # ``shaping_gamma`` is set
        parts[REWARD_COL.final_length] = -(
            wts[WEIGHT_COL.shaping_gamma] * length_potential(wts, prm, ctrl) - before
        )
        if succeeded(prm, tally, lengths, code):
            parts[REWARD_COL.success] = wts[WEIGHT_COL.success]
    else:
        fail(wts, prm, theta, before, parts)


@njit(cache=True, error_model="numpy")
def fail(wts, prm, theta, before, parts):
    """A failure terminal: Phi = 0, so the shaping gives back what it charged; the failure costs
    w_collapse plus w_alive for each control step left to the horizon."""
    parts[REWARD_COL.final_length] = before
    parts[REWARD_COL.collapse] = -wts[WEIGHT_COL.collapse]
    steps_left = max(0.0, (prm[PRM_COL.theta_end] - theta) / prm[PRM_COL.dtheta])
    parts[REWARD_COL.alive] = -wts[WEIGHT_COL.alive] * steps_left
