"""Headless ``rgb_array`` rendering of a formation (a matplotlib ``Figure`` on its own Agg canvas:
no ``pyplot``, the user's backend is left alone).

Left: the triangle in the orbital plane (along-track horizontal, local vertical up, with an arrow
for the local vertical), tethers coloured by strain, slack tethers drawn dashed in red; for a
reconfiguration the target triangle (station keeping: the held one) is drawn dotted in grey,
turned with the formation (same mass centre, satellite 1 in the same direction). Right: strain
bars per tether (red when slack) with the true anomaly and the schedule phase.
"""

from __future__ import annotations

import math

import matplotlib
import numpy as np

from ..figures import agg_figure
from ..physics.rigid_spin import triangle_positions
from ..physics.state import to_orbital_frame
from ..physics.topology import TETHER_ENDS, tether_strains
from . import core

FRAME_SIZE_IN = (6.4, 3.6)
FRAME_DPI = 100
SLACK_COLOR = "#d62728"
TARGET_COLOR = "0.55"
STRAIN_CMAP = "viridis"


# paper axes (x0 normal, y0 vertical, z0 along-track) -> drawing (along-track, vertical, normal)
_DRAWING_AXES = [2, 1, 0]


def orbital_plane_positions(batch, i: int) -> np.ndarray:
    """(3, 3) positions of row ``i`` in (along-track, vertical, normal) coordinates [m]."""
    pos, _ = to_orbital_frame(
        batch.pos[i][None],
        batch.vel[i][None],
        batch.theta[i : i + 1],
        float(batch.prm[i, core.PRM_COL.e]),
    )
    return pos[0][:, _DRAWING_AXES]


def render_frame(batch, i: int) -> np.ndarray:
    """RGB frame (H, W, 3) uint8 of row ``i`` of an ``EpisodeBatch``."""
    theta = float(batch.theta[i])
    xy = orbital_plane_positions(batch, i)
    lengths, rates = np.empty(3), np.empty(3)
    core.unstretched_lengths(batch.prm[i], batch.ctrl[i], theta, lengths, rates)
    strain = np.empty(3)
    tether_strains(batch.pos[i], lengths, strain)
    fig = agg_figure(FRAME_SIZE_IN, FRAME_DPI)
    ax, bars = fig.add_axes((0.02, 0.05, 0.55, 0.88)), fig.add_axes((0.68, 0.15, 0.28, 0.7))
    _draw_formation(ax, xy, strain)
    if int(batch.prm[i, core.PRM_COL.family]) != core.FAMILY_TRANSFER:
        _draw_target(ax, target_positions(batch, i, xy))
    _draw_bars(bars, strain)
    phase = float(batch.obs[i, core.OBS_COL.phase])
    fig.suptitle(f"theta = {math.degrees(theta):7.1f} deg   phase = {phase:4.2f}", fontsize=10)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def _signed_area(p: np.ndarray) -> float:
    return 0.5 * float(
        (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1])
    )


def target_positions(batch, i: int, xy: np.ndarray) -> np.ndarray:
    """(3, 2) drawing positions [m] of row ``i``'s target triangle about the mass centre, turned
    so that satellite 1 lies in the direction it has now and with the formation's handedness."""
    prm = batch.prm[i]
    mu = prm[core.PRM["mu"]]
    target = np.empty((3, 3))
    triangle_positions(mu, prm[core.PRM["lf"]].copy(), 0.0, target)
    target = target[:, :2]
    now = xy[:, :2] - mu @ xy[:, :2]
    if _signed_area(now) * _signed_area(target) < 0.0:
        target[:, 1] = -target[:, 1]
    turn = math.atan2(now[0, 1], now[0, 0]) - math.atan2(target[0, 1], target[0, 0])
    c, s = math.cos(turn), math.sin(turn)
    return target @ np.array([[c, s], [-s, c]]) + mu @ xy[:, :2]


def _draw_target(ax, target: np.ndarray) -> None:
    closed = np.vstack([target, target[:1]])
    ax.plot(closed[:, 0], closed[:, 1], ":", color=TARGET_COLOR, lw=1.5, label="target")
    ax.legend(loc="lower right", fontsize=7, frameon=False)


def _draw_formation(ax, xy: np.ndarray, strain: np.ndarray) -> None:
    cmap = matplotlib.colormaps[STRAIN_CMAP]
    top = max(float(np.max(strain)), 1e-12)
    for j, (a, b) in enumerate(TETHER_ENDS):
        if strain[j] <= 0.0:
            ax.plot(xy[[a, b], 0], xy[[a, b], 1], "--", color=SLACK_COLOR, lw=2.5)
        else:
            ax.plot(
                xy[[a, b], 0], xy[[a, b], 1], "-", color=cmap(0.2 + 0.8 * strain[j] / top), lw=3
            )
    ax.plot(xy[:, 0], xy[:, 1], "o", color="black", ms=7)
    for k in range(3):
        ax.annotate(str(k + 1), xy[k, :2], textcoords="offset points", xytext=(5, 5), fontsize=9)
    span = 1.2 * float(np.max(np.abs(xy[:, :2]))) + 1.0
    ax.arrow(0.0, 0.0, 0.0, 0.5 * span, width=0.01 * span, color="0.6", length_includes_head=True)
    ax.text(0.02 * span, 0.52 * span, "local vertical", fontsize=8, color="0.4")
    ax.set_xlim(-span, span)
    ax.set_ylim(-span, span)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _draw_bars(ax, strain: np.ndarray) -> None:
    colors = [SLACK_COLOR if s <= 0 else "#1f77b4" for s in strain]
    ax.bar([1, 2, 3], strain * 1e3, color=colors)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.set_xticks([1, 2, 3], ["tether 1", "2", "3"], fontsize=8)
    ax.set_ylabel("strain x 1e3", fontsize=8)
    ax.tick_params(labelsize=7)
