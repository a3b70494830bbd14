"""Task version 0 (frozen): per-step slack and ripple penalties, the length error at the end.

Per step: - w_slack f_slack - w_ripple rho - w_tracking mean_j |o_j| / o_max - w_effort mean(a^2).
On the last step: - w_final_length min(1, max relative length error) - w_collapse [collapse or
non-finite] + w_success [success]. Episodes end on collapse, out-of-plane, length or non-finite
state, or at the horizon (not at slack).

The final-length weight makes ending 15 % short (parking the offset at its clip) cost ~45 + the
lost success bonus, far more than the slack it avoids. What version 1 changes, and why: ``v1``.
"""

from __future__ import annotations

from numba import njit

from ...physics.kernel import STAT_COL
from ..rows import CTRL_COL, END_COLLAPSE, END_NONE, END_NONFINITE, PRM_COL, REWARD_COL
from .common import effort, final_length_error, succeeded
from .weights import WEIGHT_COL, RewardWeights, refuse_shaping_gamma

VERSION = 0
# Released (frozen): every value the v0 ids read is pinned here, so no class default of
# ``TaskConfig`` or ``RewardWeights`` can change them (the golden records in the tests prove it).
# The task constants of the ids (``TaskConfig.for_version``; each id then sets its manoeuvre,
# stiffness, spin range, control interval and spin-error scale):
TASK_CONSTANTS = {
    "stiffness_m": 1e6,
    "initial_lengths_m": (500.0, 500.0, 500.0),
    "final_lengths_m": (1000.0, 1000.0, 1000.0),
    "spin_rate_range": (6.0, 8.0),
    "duration_orbits_range": (0.5, 1.5),
    "settle_orbits": 1.5,
    "control_interval_deg": 1.0,
    "spin_rate_error_scale": 1e-2,
    "out_of_plane_rate_std": 0.02,
    "tilt_std_deg": 2.0,
    "eccentricity_range": (0.0, 0.02),
    "stiffness_spread": 0.1,
    "mass_ratio_spread": 0.03,
    "action_scale_factor": 1.2,
    "offset_limit_fraction": 0.3,
    "action_mode": "hold",
    "max_out_of_plane_deg": 30.0,
    "success_length_tolerance": 0.01,
    "phase_per_step_rad": 0.5,
    "damping": 0.0,
    "manoeuvre": "transfer",
    "target_lengths_range_m": None,
}
# The weights (``RewardWeights.for_version(0)``), every field.
DEFAULT_WEIGHTS = {
    "slack": 1.0,
    "ripple": 0.05,
    "tracking": 0.02,
    "effort": 0.01,
    "final_length": 300.0,
    "collapse": 100.0,
    "success": 50.0,
    "alive": 0.0,
    "ripple_cap": 1.0,
    "saturation": 0.0,
    "tolerance": 0.0,
    "slack_depth": 0.0,
    "slack_depth_scale": 1.0,
    "first_slack": 0.0,
    "shaping_gamma": None,
}
PER_STEP = ("slack", "ripple", "tracking", "effort")
OBS_FIELDS: tuple[tuple[str, int], ...] = ()
ENDS_AT_SLACK = False


def check_weights(weights: RewardWeights, offset_limit_fraction: float) -> None:
    """v0 makes no promise beyond non-negative weights (checked by ``RewardWeights``); it has no
    potential-based shaping, so no ``shaping_gamma``."""
    refuse_shaping_gamma(weights, VERSION)


@njit(cache=True, error_model="numpy")
def reward_parts(
    wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
):
    """Signed reward terms of this step (their sum is the reward)."""
    parts[REWARD_COL.effort] = -wts[WEIGHT_COL.effort] * effort(action)
    evals = max(istats[STAT_COL.evals], 1.0)
    parts[REWARD_COL.slack] = -wts[WEIGHT_COL.slack] * istats[STAT_COL.slack_evals] / evals
    parts[REWARD_COL.ripple] = -wts[WEIGHT_COL.ripple] * ripple
    track = 0.0
    for j in range(3):
        track += abs(ctrl[CTRL_COL.offset + j]) / (3.0 * prm[PRM_COL.offset_limit])
    parts[REWARD_COL.tracking] = -wts[WEIGHT_COL.tracking] * track
    if code != END_NONE:
        _, err_rel, _ = final_length_error(prm, lengths)
        parts[REWARD_COL.final_length] = -wts[WEIGHT_COL.final_length] * min(err_rel, 1.0)
        if code == END_COLLAPSE or code == END_NONFINITE:
            parts[REWARD_COL.collapse] = -wts[WEIGHT_COL.collapse]
        if succeeded(prm, tally, lengths, code):
            parts[REWARD_COL.success] = wts[WEIGHT_COL.success]
