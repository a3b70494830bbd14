"""Task version 0 (frozen): per-step slack and ripple penalties, the length error at the end.

Per step: - w_slack f_slack - w_ripple rho - w_tracking mean_j |o_j| / o_max - w_effort mean(a^2).
On the last step: - w_final_length min(1, max relative length error) - w_collapse [collapse or
non-finite] + w_success [success]. Episodes end on collapse, out-of-plane, length or non-finite
state, or at the horizon (not at slack).
"""

from __future__ import annotations

from numba import njit

from ...physics.kernel import S
from ..rows import END_COLLAPSE, END_NONE, END_NONFINITE, C, P, R
from .common import effort, final_length_error, succeeded
from .weights import RewardWeights, W

VERSION = 0
DEFAULT_WEIGHTS: dict[str, float] = {}  # the RewardWeights field defaults
PER_STEP = ("slack", "ripple", "tracking", "effort")
OBS_FIELDS: tuple[tuple[str, int], ...] = ()
ENDS_AT_SLACK = False


def check_weights(weights: RewardWeights, offset_limit_fraction: float) -> None:
    """v0 makes no promise beyond non-negative weights (checked by ``RewardWeights``)."""


@njit(cache=True, error_model="numpy")
def reward_parts(
    wts, prm, ctrl, tally, istats, action, ripple, lengths, code, before, work, parts, theta
):
    """Signed reward terms of this step (their sum is the reward)."""
    parts[R.effort] = -wts[W.effort] * effort(action)
    evals = max(istats[S.evals], 1.0)
    parts[R.slack] = -wts[W.slack] * istats[S.slack_evals] / evals
    parts[R.ripple] = -wts[W.ripple] * ripple
    track = 0.0
    for j in range(3):
        track += abs(ctrl[C.offset + j]) / (3.0 * prm[P.offset_limit])
    parts[R.tracking] = -wts[W.tracking] * track
    if code != END_NONE:
        _, err_rel, _ = final_length_error(prm, lengths)
        parts[R.final_length] = -wts[W.final_length] * min(err_rel, 1.0)
        if code == END_COLLAPSE or code == END_NONFINITE:
            parts[R.collapse] = -wts[W.collapse]
        if succeeded(prm, tally, lengths, code):
            parts[R.success] = wts[W.success]
