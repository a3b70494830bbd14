"""Figures of the paper studies: each ``plot_*(data, path)`` draws one study's data to a PNG."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..figures import agg_figure
from .studies import MASS_MARGIN, TWO_PI


def plot_spin_rate(data: dict, path: Path) -> None:
    """Fig 2 analogue: r_1, beta_1 and strain of tether 1 vs anomaly for each beta'_0."""
    fig, axes = _figure(3, "Fig 2-3: effect of spin rate beta'_0 (C_t = 1e5, equal masses)")
    for case in data["cases"]:
        deg = np.degrees(case["anomaly"])
        label = f"beta'_0 = {case['spin_rate']} ({case['verdict']})"
        axes[0].plot(deg, case["r1"], label=label)
        axes[1].plot(deg, np.degrees(case["beta1"]), label=label)
        axes[2].plot(deg, case["strain"][:, 0], label=label)
    _label(axes, ("r_1 [m]", "beta_1 [deg]", "strain eps_1"), path)


def plot_equilibrium_strains(data: dict, path: Path) -> None:
    """Fig 3 analogue: simulated strain vs beta_1 with the closed-form points (o)."""
    fig, axes = _figure(3, "Fig 3: tether strains vs beta_1, simulation (-) and Eqs 14-30 (o)")
    for case in data["cases"]:
        phase = np.mod(case["beta_deg"], 180.0)
        order = np.argsort(phase)
        for j in range(3):
            (line,) = axes[j].plot(
                phase[order], case["strain"][order, j], ",", label=f"beta' = {case['spin_rate']}"
            )
            axes[j].plot(case["angles"], case["closed"][:, j], "o", color=line.get_color())
    for ax in axes:
        ax.set_xlabel("beta_1 mod 180 [deg]")
    _label(axes, ("eps_1", "eps_2", "eps_3"), path, xlabel=None)


def plot_out_of_plane(data: dict, path: Path) -> None:
    """Fig 4 analogue: eta_1 and strain eps_1."""
    fig, axes = _figure(2, "Fig 4: out-of-plane rate eta'_0 (C_t = 1e5, equal masses)")
    for case in data["cases"]:
        deg = np.degrees(case["anomaly"])
        label = f"beta'={case['spin_rate']}, eta'_0={case['eta_rate']} ({case['verdict']})"
        axes[0].plot(deg, np.degrees(case["eta1"]), label=label)
        axes[1].plot(deg, case["strain"][:, 0], label=label)
    _label(axes, ("eta_1 [deg]", "eps_1"), path)


def plot_mass_ratios(data: dict, path: Path) -> None:
    """Fig 5 analogue: beta'_1 and eps_1 for each mass case at Eq 54 + margin."""
    fig, axes = _figure(2, f"Fig 5: mass ratios, beta'_0 = Eq 54 + {MASS_MARGIN}")
    for case in data["cases"]:
        deg = np.degrees(case["anomaly"])
        mu = "/".join(f"{m:.3g}" for m in case["mass_ratios"])
        label = f"mu = {mu}, beta'_0 = {case['spin']:.3f} ({case['verdict']})"
        axes[0].plot(deg, case["beta_rate1"], label=label)
        axes[1].plot(deg, case["strain"][:, 0], label=label)
    _label(axes, ("beta'_1", "eps_1"), path)


def plot_tether_length(data: dict, path: Path) -> None:
    """Fig 6 analogue: r_1 / l_t0, beta_1 and eps_1 per tether length."""
    fig, axes = _figure(3, "Fig 6: tether length (C = 1e8 m, beta'_0 = 0.6)")
    for case in data["cases"]:
        deg = np.degrees(case["anomaly"])
        label = f"l_t0 = {case['length']:g} m ({case['verdict']})"
        axes[0].plot(deg, case["r1_over_l"], label=label)
        axes[1].plot(deg, np.degrees(case["beta1"]), label=label)
        axes[2].plot(deg, case["strain"][:, 0], label=label)
    _label(axes, ("r_1 / l_t0", "beta_1 [deg]", "eps_1"), path)


def plot_manoeuvre(data: dict, path: Path, title: str) -> None:
    """Figs 7-8 analogue: l_10, beta'_1 and eps_1 for each duration tau."""
    fig, axes = _figure(3, title)
    for case in data["cases"]:
        orbits = case["anomaly"] / TWO_PI
        label = f"tau = {case['tau']:g} orbits ({case['verdict']})"
        axes[0].plot(orbits, case["length"], label=label)
        axes[1].plot(orbits, case["beta_rate1"], label=label)
        axes[2].plot(orbits, case["strain"][:, 0], label=label)
    _label(axes, ("l_10 [m]", "beta'_1", "eps_1"), path, xlabel="orbits")


def plot_stiffness_ratio(data: dict, path: Path) -> None:
    """Fig 9 analogue: eps_1 for each C_t (log-scaled by C_t to share an axis)."""
    fig, axes = _figure(2, "Fig 9: stiffness ratio C_t (beta'_0 = 0.6, l_t0 = 1 km)")
    for case in data["cases"]:
        if "strain" not in case:
            continue
        deg = np.degrees(case["anomaly"])
        label = f"C_t = {case['c_t']:g} ({case['verdict']})"
        axes[0].plot(deg, case["strain"][:, 0], label=label)
        axes[1].plot(deg, case["strain"][:, 0] * case["c_t"], label=label)
    axes[0].set_yscale("symlog", linthresh=1e-5)
    _label(axes, ("eps_1", "C_t * eps_1 (= tension / (m Omega^2 l))"), path)


def plot_eccentricity(data: dict, path: Path) -> None:
    """Fig 10 analogue: beta'_1, r'_1 and eps_1; solid = paper start, dashed = orbit-consistent."""
    fig, axes = _figure(3, "Fig 10: eccentricity (beta'_0 = 0.6); dashed: orbit-consistent start")
    for case in data["cases"]:
        deg = np.degrees(case["anomaly"])
        style = "--" if case["orbit_consistent"] else "-"
        label = f"e = {case['e']:g}{' oc' if case['orbit_consistent'] else ''} ({case['verdict']})"
        axes[0].plot(deg, case["beta_rate1"], style, label=label)
        axes[1].plot(deg, case["r_rate1"], style, label=label)
        axes[2].plot(deg, case["strain"][:, 0], style, label=label)
    axes[2].set_yscale("symlog", linthresh=1e-6)
    _label(axes, ("beta'_1", "r'_1 [m/rad]", "eps_1"), path)


def _figure(rows: int, title: str):
    fig = agg_figure((9, 2.6 * rows))
    axes = fig.subplots(rows, 1, sharex=True)
    fig.suptitle(title)
    return fig, np.atleast_1d(axes)


def _label(axes, ylabels: Sequence[str], path: Path, xlabel: str | None = "true anomaly [deg]"):
    for ax, ylabel in zip(axes, ylabels, strict=False):
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    if xlabel:
        axes[-1].set_xlabel(xlabel)
    axes[0].legend(fontsize=7, loc="best")
    fig = axes[0].figure
    fig.tight_layout()
    fig.savefig(path, dpi=90)
