"""Reproduce the studies behind the paper's Figs 2-10 and check every quantitative claim.

Run ``python -m tether_env.paper --out DIR [--quick]``. It writes one PNG per study and
``DIR/claims.md`` / ``DIR/claims.json``: each of the paper's quantitative claims with the value
computed here (closed form from ``tether_env.analysis`` and/or full simulation with
``tether_env.physics``) and a verdict (agrees / disagrees / ambiguous) with its evidence.

Conventions: equal masses mu_i = 1/3, C = 1e8 m and l_t0 = 1 km (C_t = 1e5) unless a study varies
them; beta'_0 is the spin relative to the orbital frame; runs start from the paper's initial
condition (satellite 1 on the local vertical, steady-spin strains, Eqs 35-43) unless stated. A run
is *taut* when no tether is slack at any integrator substep and nothing collapses.

Each study is a function ``study_*(config) -> dict`` (data only) with a ``plot_*(data, path)``;
``claims(results)`` turns the data into table rows. Imports physics and analysis only.
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from tether_env import analysis
from tether_env.analysis.simulated_critical import (
    out_of_plane_start,
    simulated_critical_spin_rate,
    steady_spin_lengths,
)
from tether_env.errors import InfeasibleConfigurationError
from tether_env.physics import (
    FormationParams,
    FormationState,
    SineLaw,
    SlackStartWarning,
    Trajectory,
    equilibrium_state,
    simulate,
    steady_spin_unstretched_l30,
)

EQUAL_MASSES = (1 / 3, 1 / 3, 1 / 3)
STIFFNESS_M = 1e8  # C of Figs 6-8 (C_t = 1e5 at 1 km, Figs 2-5, 9-10)
LENGTH_M = 1000.0
TWO_PI = 2.0 * math.pi
# FFT sampling for the breathing mode (~1000 cycles/orbit): 7200 samples per orbit.
FFT_STEP_DEG = 0.05
PERIOD_GRID_DEG = 0.25
FFT_MIN_CYCLES_PER_ORBIT = 100.0  # below this the spectrum is the tidal/spin modulation
PLUCK_STRAIN = 1e-6  # uniform radial stretch that excites the breathing mode
FREQUENCY_REL_TOL = 0.01  # frequencies read off the paper's plots: agree within 1 %
MASS_CASES = ((1 / 3, 1 / 3, 1 / 3), (1 / 5, 2 / 5, 2 / 5), (3 / 5, 1 / 5, 1 / 5),
              (2 / 6, 1 / 6, 3 / 6))
PAPER_MASS_CRITICAL = (0.581, 0.73, 1.35, 1.0)
MASS_MARGIN = 0.1  # Fig 5 runs at Eq 54 + this margin ("above the critical value")


@dataclass(frozen=True)
class StudyConfig:
    """Run lengths: ``plot_orbits`` shown in figures, ``stability_orbits`` for taut verdicts,
    ``bisect_orbits``/``bisect_tol`` for the simulated critical values, ``tau_tol_orbits`` for
    the deployment-duration bisection, ``settle_orbits`` simulated after a manoeuvre."""

    plot_orbits: float = 3.0
    stability_orbits: float = 100.0
    bisect_orbits: float = 40.0
    bisect_tol: float = 1e-3
    ct_rel_tol: float = 0.02
    tau_tol_orbits: float = 0.25
    settle_orbits: float = 5.0
    tau_max_orbits: float = 64.0


DEFAULT_CONFIG = StudyConfig()
QUICK_CONFIG = StudyConfig(plot_orbits=1.0, stability_orbits=3.0, bisect_orbits=2.0,
                           bisect_tol=0.01, ct_rel_tol=0.3, tau_tol_orbits=2.0,
                           settle_orbits=1.0, tau_max_orbits=40.0)


# ----------------------------------------------------------------------------- helpers
def params_for(mass_ratios=EQUAL_MASSES, stiffness_m=STIFFNESS_M, eccentricity=0.0):
    """FormationParams of a study (undamped, gravity gradient on, as in the paper)."""
    return FormationParams(mass_ratios=mass_ratios, stiffness_m=stiffness_m,
                           eccentricity=eccentricity)


def start(params, spin_rate, lengths_m=LENGTH_M, orbit_consistent=False) -> FormationState:
    """The paper's initial condition (Eqs 35-43); slack starts are allowed (Fig 2, 0.5)."""
    lengths = steady_spin_lengths(params, spin_rate, np.broadcast_to(lengths_m, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackStartWarning)
        return equilibrium_state(params, spin_rate, lengths, orbit_consistent=orbit_consistent)


def run(params, state, orbits, output_step_deg=1.0, reel=None) -> Trajectory:
    """Simulate ``orbits`` orbits from ``state``."""
    return simulate(params, state, state.anomaly_rad + TWO_PI * orbits, reel=reel,
                    output_step_deg=output_step_deg)


def verdict(traj: Trajectory) -> str:
    """'taut', 'slack' (some substep slack) or 'collapsed' (a tether below half its length)."""
    stats = traj.stats
    if stats.collapse_anomaly_rad is not None or stats.nonfinite:
        return "collapsed"
    return "slack" if stats.slack_fraction > 0.0 else "taut"


def _stats_text(traj: Trajectory) -> str:
    s = traj.stats
    return (f"slack fraction {s.slack_fraction:.3g}, min strain {s.min_strain.min():.3g}, "
            f"collapse {'none' if s.collapse_anomaly_rad is None else 'yes'}")


def dominant_frequency(anomaly, signal, min_cycles=FFT_MIN_CYCLES_PER_ORBIT) -> float:
    """Strongest spectral line above ``min_cycles`` [cycles per orbit of anomaly] of ``signal``.

    Hann window, mean and linear trend removed, parabolic interpolation of the log peak.
    """
    x = np.asarray(signal, dtype=float)
    t = np.asarray(anomaly, dtype=float) / TWO_PI
    x = x - np.polyval(np.polyfit(t, x, 1), t)
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    freqs = np.fft.rfftfreq(x.size, d=(t[1] - t[0]))
    spectrum[freqs < min_cycles] = 0.0
    k = int(np.argmax(spectrum))
    a, b, c = np.log(spectrum[k - 1 : k + 2] + 1e-300)
    shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
    return float(freqs[k] + shift * (freqs[1] - freqs[0]))


def pluck(params: FormationParams, state: FormationState) -> FormationState:
    """``state`` with every satellite pushed out radially by PLUCK_STRAIN (excites breathing)."""
    return FormationState(state.position_m * (1.0 + PLUCK_STRAIN), state.velocity,
                          state.anomaly_rad, state.time, state.unstretched_lengths_m)


def measured_breathing(params, state, orbits=1.0) -> float:
    """Breathing frequency [cycles/orbit] from the FFT of tether 1's strain over ``orbits``."""
    traj = run(params, state, orbits, output_step_deg=FFT_STEP_DEG)
    return dominant_frequency(traj.anomaly, traj.strain[:, 0])


def closed_form_strain(mass_ratios, spin_rate, beta1_deg, c_t) -> np.ndarray:
    """Strains (3,) from Eqs 14-30/16: eps = k l_t0 / (C - k l_t0), k from Eqs 14-30."""
    k = analysis.steady_spin_tensions(mass_ratios, spin_rate, beta1_deg)
    return k / (c_t - k)


def _bisect(is_ok: Callable[[float], bool], lo: float, hi: float, tol: float) -> float:
    """Smallest x in [lo, hi] with is_ok(x) (is_ok(lo) False, is_ok(hi) True), within tol."""
    if is_ok(lo) or not is_ok(hi):
        return math.nan
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if is_ok(mid) else (mid, hi)
    return hi


# ----------------------------------------------------------------------------- Figs 2-3
SPIN_RATES = (0.5, 0.6, 0.8, 1.0)


def study_spin_rate(cfg: StudyConfig) -> dict:
    """Figs 2-3: response for beta'_0 = 0.5, 0.6, 0.8, 1.0 (equal masses, C_t = 1e5)."""
    params = params_for()
    cases = []
    for spin in SPIN_RATES:
        traj = run(params, start(params, spin), cfg.stability_orbits, output_step_deg=2.0)
        keep = traj.anomaly <= TWO_PI * cfg.plot_orbits + 1e-9
        cases.append({
            "spin_rate": spin, "verdict": verdict(traj), "stats": _stats_text(traj),
            "anomaly": traj.anomaly[keep], "r1": traj.r[keep, 0], "beta1": traj.beta[keep, 0],
            "strain": traj.strain[keep],
        })
    return {"cases": cases, "orbits": cfg.stability_orbits}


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


def study_equilibrium_strains(cfg: StudyConfig) -> dict:
    """Fig 3 / Eqs 14-30: simulated strains when beta_1 = 0, 30, ..., 150 deg vs closed form,
    the 180 deg period and where each tether's tension peaks."""
    params = params_for()
    c_t = STIFFNESS_M / LENGTH_M
    angles = np.arange(0.0, 180.0, 30.0)
    out = []
    for spin in (0.6, 0.8, 1.0):
        orbits = max(cfg.plot_orbits, 2.0 / spin)  # two turns of beta_1
        traj = run(params, start(params, spin), orbits, output_step_deg=0.25)
        beta_deg = np.degrees(traj.beta[:, 0])
        simulated = np.array([[np.interp(a + 180.0 * n, beta_deg, traj.strain[:, j])
                               for j in range(3)] for a in angles
                              for n in [int((beta_deg[-1] - a) // 180.0)]])
        closed = np.array([closed_form_strain(EQUAL_MASSES, spin, a, c_t) for a in angles])
        out.append({"spin_rate": spin, "angles": angles, "simulated": simulated,
                    "closed": closed, "beta_deg": beta_deg, "strain": traj.strain,
                    "period_beta_deg": _period_in_beta(beta_deg, traj.strain[:, 0]),
                    "peaks": _tension_extremes(beta_deg, traj.strain)})
    return {"cases": out}


def _period_in_beta(beta_deg, strain) -> float:
    """Period [deg of beta_1] of a strain signal: the shift P in [30, 270] deg minimising the
    RMS of s(beta + P) - s(beta) (0.25 deg grid)."""
    grid = np.arange(beta_deg[0], beta_deg[-1], PERIOD_GRID_DEG)
    x = np.interp(grid, beta_deg, strain)
    shifts = np.arange(int(30 / PERIOD_GRID_DEG), int(270 / PERIOD_GRID_DEG))
    mismatch = [np.sqrt(np.mean((x[n:] - x[:-n]) ** 2)) for n in shifts]
    return float(shifts[int(np.argmin(mismatch))] * PERIOD_GRID_DEG)


def _tension_extremes(beta_deg, strain) -> dict:
    """beta_1 (mod 180, nearest 30 deg) of each tether's maximum and minimum strain."""
    phase = np.mod(beta_deg, 180.0)
    result = {}
    for j in range(3):
        result[f"tether{j + 1}"] = (
            float(np.round(phase[np.argmax(strain[:, j])] / 30.0) * 30.0 % 180.0),
            float(np.round(phase[np.argmin(strain[:, j])] / 30.0) * 30.0 % 180.0),
        )
    return result


def plot_equilibrium_strains(data: dict, path: Path) -> None:
    """Fig 3 analogue: simulated strain vs beta_1 with the closed-form points (o)."""
    fig, axes = _figure(3, "Fig 3: tether strains vs beta_1, simulation (-) and Eqs 14-30 (o)")
    for case in data["cases"]:
        phase = np.mod(case["beta_deg"], 180.0)
        order = np.argsort(phase)
        for j in range(3):
            line, = axes[j].plot(phase[order], case["strain"][order, j], ",",
                                 label=f"beta' = {case['spin_rate']}")
            axes[j].plot(case["angles"], case["closed"][:, j], "o", color=line.get_color())
    for ax in axes:
        ax.set_xlabel("beta_1 mod 180 [deg]")
    _label(axes, ("eps_1", "eps_2", "eps_3"), path, xlabel=None)


# ----------------------------------------------------------------------------- Fig 4
OUT_OF_PLANE_CASES = ((0.6, 0.01), (0.6, 0.2), (0.7, 0.2))


def study_out_of_plane(cfg: StudyConfig) -> dict:
    """Fig 4: eta'_0 = 0.01, 0.2 at beta'_0 = 0.6 and 0.2 at 0.7, plus the simulated largest
    taut eta'_0 at each spin."""
    params = params_for()
    cases = []
    for spin, eta_rate in OUT_OF_PLANE_CASES:
        state = out_of_plane_start(params, spin, (LENGTH_M,) * 3, eta_rate)
        traj = run(params, state, cfg.stability_orbits, output_step_deg=2.0)
        keep = traj.anomaly <= TWO_PI * cfg.plot_orbits + 1e-9
        cases.append({"spin_rate": spin, "eta_rate": eta_rate, "verdict": verdict(traj),
                      "stats": _stats_text(traj), "anomaly": traj.anomaly[keep],
                      "eta1": traj.eta[keep, 0], "strain": traj.strain[keep],
                      "max_eta1_deg": float(np.degrees(np.abs(traj.eta[:, 0]).max()))})
    limits = {spin: simulated_critical_spin_rate(
        params, LENGTH_M, orbits=cfg.bisect_orbits, tol=cfg.bisect_tol * 10,
        parameter="out_of_plane_rate", spin_rate=spin) for spin in (0.6, 0.7)}
    return {"cases": cases, "max_taut_eta_rate": limits, "orbits": cfg.stability_orbits}


def plot_out_of_plane(data: dict, path: Path) -> None:
    """Fig 4 analogue: eta_1 and strain eps_1."""
    fig, axes = _figure(2, "Fig 4: out-of-plane rate eta'_0 (C_t = 1e5, equal masses)")
    for case in data["cases"]:
        deg = np.degrees(case["anomaly"])
        label = f"beta'={case['spin_rate']}, eta'_0={case['eta_rate']} ({case['verdict']})"
        axes[0].plot(deg, np.degrees(case["eta1"]), label=label)
        axes[1].plot(deg, case["strain"][:, 0], label=label)
    _label(axes, ("eta_1 [deg]", "eps_1"), path)


# ----------------------------------------------------------------------------- Fig 5
def study_mass_ratios(cfg: StudyConfig) -> dict:
    """Fig 5: Eq 54 vs simulated critical spin for each mass case; responses at Eq 54 + margin."""
    cases = []
    for mu in MASS_CASES:
        params = params_for(mass_ratios=mu)
        eq54 = analysis.critical_spin_rate(mu)
        spin = eq54 + MASS_MARGIN
        l30_closed = analysis.third_tether_length(mu, spin, LENGTH_M, LENGTH_M, STIFFNESS_M)
        l30_balance = steady_spin_unstretched_l30(params, spin, LENGTH_M, LENGTH_M)
        traj = run(params, start(params, spin), cfg.stability_orbits, output_step_deg=2.0)
        keep = traj.anomaly <= TWO_PI * cfg.plot_orbits + 1e-9
        simulated = simulated_critical_spin_rate(params, LENGTH_M, orbits=cfg.bisect_orbits,
                                                 tol=cfg.bisect_tol)
        cases.append({"mass_ratios": mu, "eq54": eq54, "simulated": simulated, "spin": spin,
                      "verdict": verdict(traj), "stats": _stats_text(traj),
                      "l30_eq43": l30_closed, "l30_balance": l30_balance,
                      "anomaly": traj.anomaly[keep], "r1": traj.r[keep, 0],
                      "beta_rate1": traj.beta_rate[keep, 0], "strain": traj.strain[keep],
                      "beta_rate_range": (float(traj.beta_rate[:, 0].min()),
                                          float(traj.beta_rate[:, 0].max()))})
    retro = simulated_critical_spin_rate(params_for(), LENGTH_M, orbits=cfg.bisect_orbits,
                                         tol=cfg.bisect_tol, bracket=(-4.0, -2.0))
    grid = _mass_grid()
    return {"cases": cases, "retrograde_simulated": retro,
            "min_eq54_over_masses": float(min(analysis.critical_spin_rate(m) for m in grid))}


def _mass_grid(step: float = 0.02) -> list[tuple[float, float, float]]:
    values = np.arange(step, 1.0, step)
    grid = [(a, b, 1.0 - a - b) for a in values for b in values if 1.0 - a - b > step / 2]
    return [EQUAL_MASSES, *grid]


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


# ----------------------------------------------------------------------------- Fig 6
TETHER_LENGTHS_M = (500.0, 1000.0, 2000.0, 5000.0, 10000.0)


def study_tether_length(cfg: StudyConfig) -> dict:
    """Fig 6: l_t0 = 500 m .. 10 km at C = 1e8 m, beta'_0 = 0.6."""
    params = params_for()
    cases = []
    for length in TETHER_LENGTHS_M:
        traj = run(params, start(params, 0.6, length), cfg.plot_orbits, output_step_deg=1.0)
        k_max = analysis.max_steady_spin_tensions(EQUAL_MASSES, 0.6)
        cases.append({"length": length, "verdict": verdict(traj), "anomaly": traj.anomaly,
                      "r1_over_l": traj.r[:, 0] / length, "beta1": traj.beta[:, 0],
                      "strain": traj.strain, "max_strain": float(traj.strain.max()),
                      "closed_max_strain": float(np.max(k_max * length / (STIFFNESS_M
                                                                         - k_max * length)))})
    ref = cases[1]
    for case in cases:
        case["beta1_dev_deg"] = float(np.degrees(np.abs(case["beta1"] - ref["beta1"]).max()))
        case["r1_rel_dev"] = float(np.abs(case["r1_over_l"] / ref["r1_over_l"] - 1.0).max())
    return {"cases": cases}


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


# ----------------------------------------------------------------------------- Figs 7-8
DEPLOY = {"initial": 500.0, "final": 1000.0, "spin": 10.0}


def _manoeuvre(params, initial, final, spin, tau, settle, output_step_deg=30.0):
    """Sine-law length change (Eq 57) over tau orbits from the steady spin at ``initial``;
    returns (trajectory through the end of the law + settle orbits, law)."""
    law = SineLaw((initial,) * 3, (final,) * 3, tau)
    traj = run(params, start(params, spin, initial), tau + settle, output_step_deg, reel=law)
    return traj, law


def minimum_taut_duration(params, initial, final, spin, cfg: StudyConfig) -> float:
    """Shortest sine-law duration tau [orbits] keeping every tether taut through the change and
    ``settle_orbits`` after it (bisection; nan if not bracketed by [tol, tau_max])."""
    def taut(tau: float) -> bool:
        traj, _ = _manoeuvre(params, initial, final, spin, tau, cfg.settle_orbits)
        return verdict(traj) == "taut"

    return _bisect(taut, cfg.tau_tol_orbits, cfg.tau_max_orbits, cfg.tau_tol_orbits)


def _manoeuvre_case(params, initial, final, spin, tau, cfg: StudyConfig) -> dict:
    """Run one manoeuvre and measure its end state: spin vs Eq 63, breathing by FFT."""
    traj, law = _manoeuvre(params, initial, final, spin, tau, cfg.settle_orbits, 2.0)
    after = run(params, traj.state(), 1.0, output_step_deg=FFT_STEP_DEG)
    during = traj.anomaly <= law.end_anomaly_rad
    return {
        "tau": tau, "verdict": verdict(traj), "stats": _stats_text(traj),
        "anomaly": traj.anomaly, "r1": traj.r[:, 0], "beta_rate1": traj.beta_rate[:, 0],
        "strain": traj.strain, "length": traj.unstretched_length_m[:, 0],
        "final_spin": float(np.mean(after.beta_rate[:, 0])),
        "eq63_spin": analysis.spin_rate_after_length_change(EQUAL_MASSES, spin, initial, final),
        "final_breathing": dominant_frequency(after.anomaly, after.strain[:, 0]),
        "post_strain_ptp": float(np.ptp(after.strain[:, 0])),
        "mean_strain_start": float(traj.strain[: max(2, during.sum() // 20), 0].mean()),
        "mean_strain_end": float(after.strain[:, 0].mean()),
    }


def study_deployment(cfg: StudyConfig) -> dict:
    """Fig 7: 500 m -> 1 km at beta'_0 = 10, C = 1e8 m, sine law; minimum taut tau; Eq 64."""
    params = params_for()
    d = DEPLOY
    tau_min = minimum_taut_duration(params, d["initial"], d["final"], d["spin"], cfg)
    base = tau_min if math.isfinite(tau_min) else cfg.tau_max_orbits
    taus = (max(1.0, round(base / 4)), math.ceil(base), 2 * math.ceil(base))
    cases = [_manoeuvre_case(params, d["initial"], d["final"], d["spin"], t, cfg) for t in taus]
    return {"tau_min": tau_min, "cases": cases, **_breathing_plucks(params),
            "eq64": analysis.deployment_critical_spin_rate(EQUAL_MASSES, d["initial"],
                                                           d["final"])}


def _breathing_plucks(params) -> dict:
    """FFT breathing frequency at 500 m, beta' = 10 and 1 km, beta' = Eq 63 value (plucked)."""
    spin_1km = analysis.spin_rate_after_length_change(EQUAL_MASSES, 10.0, 500.0, 1000.0)
    out = {}
    for key, length, spin in (("500", 500.0, 10.0), ("1000", 1000.0, spin_1km)):
        state = pluck(params, start(params, spin, length))
        out[f"breathing_{key}"] = {
            "measured": measured_breathing(params, state), "spin": spin,
            "closed": analysis.breathing_frequency(EQUAL_MASSES, STIFFNESS_M, length, spin)}
    return out


def study_retrieval(cfg: StudyConfig) -> dict:
    """Fig 8: 1 km -> 500 m from beta'_0 = Eq 63 after Fig 7 (1.75, ends at 10) and from 3."""
    params = params_for()
    spin0 = analysis.spin_rate_after_length_change(EQUAL_MASSES, DEPLOY["spin"], 500.0, 1000.0)
    taus = {spin: minimum_taut_duration(params, 1000.0, 500.0, spin, cfg)
            for spin in (spin0, 3.0)}
    base = taus[spin0] if math.isfinite(taus[spin0]) else cfg.tau_max_orbits
    cases = [_manoeuvre_case(params, 1000.0, 500.0, spin0, t, cfg)
             for t in (max(1.0, round(base / 4)), math.ceil(base))]
    return {"spin0": spin0, "tau_min": taus, "cases": cases}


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


# ----------------------------------------------------------------------------- Fig 9
STIFFNESS_RATIOS = (0.6, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 1e3, 1e4, 1e5)


def study_stiffness_ratio(cfg: StudyConfig) -> dict:
    """Fig 9: C_t sweep at beta'_0 = 0.6, l = 1 km; Eq 34 and the simulated critical C_t."""
    cases = []
    for c_t in STIFFNESS_RATIOS:
        params = params_for(stiffness_m=c_t * LENGTH_M)
        try:
            traj = run(params, start(params, 0.6), cfg.stability_orbits, output_step_deg=2.0)
        except InfeasibleConfigurationError as exc:
            cases.append({"c_t": c_t, "verdict": "no equilibrium", "stats": str(exc)})
            continue
        keep = traj.anomaly <= TWO_PI * cfg.plot_orbits + 1e-9
        cases.append({"c_t": c_t, "verdict": verdict(traj), "stats": _stats_text(traj),
                      "anomaly": traj.anomaly[keep], "strain": traj.strain[keep],
                      "strain_ptp": float(np.ptp(traj.strain[keep, 0]))})
    simulated = simulated_critical_spin_rate(
        params_for(), LENGTH_M, orbits=cfg.bisect_orbits, tol=cfg.ct_rel_tol,
        parameter="stiffness_ratio", spin_rate=0.6)
    return {"cases": cases, "simulated_critical": simulated,
            "eq34": analysis.critical_stiffness_ratio(EQUAL_MASSES, 0.6)}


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


# ----------------------------------------------------------------------------- Fig 10
ECCENTRICITIES = (0.0, 1e-4, 1e-3, 0.2)


def study_eccentricity(cfg: StudyConfig) -> dict:
    """Fig 10: e = 0, 1e-4, 1e-3, 0.2 at beta'_0 = 0.6 from the paper's start (circular-orbit
    equilibrium at perigee) and the orbit-consistent one; plus eta'_0 = 0.6 (caption) at e = 0."""
    cases = []
    for consistent in (False, True):
        for e in ECCENTRICITIES:
            params = params_for(eccentricity=e)
            traj = run(params, start(params, 0.6, orbit_consistent=consistent),
                       cfg.stability_orbits, output_step_deg=2.0)
            keep = traj.anomaly <= TWO_PI * cfg.plot_orbits + 1e-9
            first = traj.anomaly < TWO_PI
            cases.append({
                "e": e, "orbit_consistent": consistent, "verdict": verdict(traj),
                "stats": _stats_text(traj), "anomaly": traj.anomaly[keep],
                "beta_rate1": traj.beta_rate[keep, 0], "r_rate1": traj.r_rate[keep, 0],
                "strain": traj.strain[keep],
                "beta_rate_max_deg": float(np.degrees(traj.anomaly[first][
                    np.argmax(traj.beta_rate[first, 0])])),
                "beta_rate_min_deg": float(np.degrees(traj.anomaly[first][
                    np.argmin(traj.beta_rate[first, 0])]))})
    params = params_for()
    caption = run(params, out_of_plane_start(params, 0.6, (LENGTH_M,) * 3, 0.6),
                  cfg.stability_orbits, output_step_deg=30.0)
    return {"cases": cases, "caption_eta_06": verdict(caption),
            "caption_eta_06_stats": _stats_text(caption)}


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


# ----------------------------------------------------------------------------- plotting
def _figure(rows: int, title: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.6 * rows), sharex=True)
    fig.suptitle(title)
    return fig, np.atleast_1d(axes)


def _label(axes, ylabels: Sequence[str], path: Path, xlabel: str | None = "true anomaly [deg]"):
    import matplotlib.pyplot as plt

    for ax, ylabel in zip(axes, ylabels, strict=False):
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    if xlabel:
        axes[-1].set_xlabel(xlabel)
    axes[0].legend(fontsize=7, loc="best")
    fig = axes[0].figure
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


# ----------------------------------------------------------------------------- claims
SPIN_AGREE_TOL = 0.01  # simulated vs closed-form critical spin: the rigid start's breathing
STRAIN_MATCH_TOL = 0.01  # Fig 3 'match very well': within 1 % of the peak strain
TAU_ORDER_MIN = 2  # a stated duration ordering must hold by this many bisection steps


def _row(claim: str, paper, computed, verdict: str, evidence: str) -> dict:
    return {"claim": claim, "paper": str(paper), "computed": str(computed),
            "verdict": verdict, "evidence": evidence}


def _close(computed: float, paper: float, tol: float) -> str:
    return "agrees" if abs(computed - paper) <= tol else "disagrees"


def _by(cases, **match):
    return next(c for c in cases if all(c[k] == v for k, v in match.items()))


def claims_critical(res: dict, cfg: StudyConfig) -> list[dict]:
    """Eqs 33, 54, 56 and Fig 5: closed form and simulation."""
    mass = res["mass_ratios"]
    tol = max(SPIN_AGREE_TOL, 2 * cfg.bisect_tol)
    eq33 = analysis.critical_spin_rate(EQUAL_MASSES)
    retro = analysis.critical_spin_rate(EQUAL_MASSES, retrograde=True)
    sim_eq = mass["cases"][0]["simulated"]
    note = (f"bisection over {cfg.bisect_orbits:g} orbits, tol {cfg.bisect_tol:g}; taut = no "
            "slack substep")
    rows = [
        _row("Critical spin, equal masses, Eq 33 (closed form)", 0.581, f"{eq33:.4f}",
             _close(eq33, 0.581, 5e-4), "sqrt(5/2) - 1"),
        _row("Critical spin, equal masses (simulated)", 0.581, f"{sim_eq:.4f}",
             _close(sim_eq, eq33, tol), note + "; excess over Eq 33 ~ beta'/(3 sqrt(C_t)) from "
             "the breathing oscillation the rigid-rotation start excites"),
        _row("Retrograde critical spin, Eq 33 (closed form)", -2.581, f"{retro:.4f}",
             _close(retro, -2.581, 5e-4), "-sqrt(5/2) - 1"),
        _row("Retrograde critical spin (simulated)", -2.581,
             f"{mass['retrograde_simulated']:.4f}",
             _close(mass["retrograde_simulated"], retro, tol), note + ", bracket (-4, -2)"),
    ]
    for case, paper in zip(mass["cases"][1:], PAPER_MASS_CRITICAL[1:], strict=True):
        mu = "/".join(f"{m:.3g}" for m in case["mass_ratios"])
        rows.append(_row(f"Critical spin mu = ({mu}), Eq 54 (closed form)", paper,
                         f"{case['eq54']:.4f}", _close(case["eq54"], paper, 5e-3),
                         "max_i sqrt(1 + 3 mu_i/(1 - mu_i)) - 1"))
        lo, hi = case["beta_rate_range"]
        rows.append(_row(
            f"Critical spin mu = ({mu}) (simulated, paper's start)", paper,
            f"{case['simulated']:.4f}", _close(case["simulated"], case["eq54"], tol),
            f"{note}; the gravity-gradient torque on the non-isotropic triangle makes the spin "
            f"non-uniform (beta'_1 from {lo:.3f} to {hi:.3f} at beta'_0 = {case['spin']:.3f}): "
            "Eq 54 assumes the same spin in every orientation; it is exact only when the "
            "binding orientation is the start (heaviest satellite on the vertical). l_30: "
            f"Eq 43 {case['l30_eq43']:.4f} m, force balance {case['l30_balance']:.4f} m"))
    verdicts = [c["verdict"] for c in mass["cases"]]
    rows.append(_row("Fig 5: every mass case stable above its critical spin", "stable",
                     ", ".join(verdicts), "agrees" if set(verdicts) == {"taut"} else
                     "disagrees", f"beta'_0 = Eq 54 + {MASS_MARGIN}, "
                     f"{cfg.stability_orbits:g} orbits"))
    below = [c for c in mass["cases"] if c["simulated"] < eq33 - tol]
    rows.append(_row("0.581 is the minimum critical spin for any mass ratios (Eqs 54-56)",
                     0.581, f"min of Eq 54 over a 0.02 grid: {mass['min_eq54_over_masses']:.4f}",
                     _close(mass["min_eq54_over_masses"], eq33, 5e-3), "closed form"))
    rows.append(_row(
        "0.581 minimum for any mass ratios, checked by simulation", 0.581,
        "; ".join(f"{c['mass_ratios'][0]:.3g}/..: {c['simulated']:.3f}" for c in mass["cases"]),
        "disagrees" if below else "agrees",
        "from the paper's start (satellite 1 on the vertical) a formation with a light "
        "satellite 1 stays taut below 0.581" if below else "no mass case below 0.581"))
    return rows


def claims_spin(res: dict, cfg: StudyConfig) -> list[dict]:
    """Figs 2-3 and Eqs 14-30."""
    spin = res["spin_rate"]["cases"]
    strains = res["equilibrium_strains"]["cases"]
    rows = []
    for value, expected in ((0.5, "slack"), (0.6, "taut"), (0.8, "taut"), (1.0, "taut")):
        case = _by(spin, spin_rate=value)
        ok = (case["verdict"] == "taut") == (expected == "taut")
        word = "stable" if expected == "taut" else "unstable (slack)"
        rows.append(_row(f"Fig 2: beta'_0 = {value} is {word}",
                         expected, case["verdict"], "agrees" if ok else "disagrees",
                         f"{cfg.stability_orbits:g} orbits: {case['stats']}"))
    rel = [float(np.ptp(c["strain"][:, 0]) / np.mean(c["strain"][:, 0])) for c in spin[1:]]
    rows.append(_row("Fig 3: higher beta'_0 reduces tether oscillations", "decreasing",
                     ", ".join(f"{r:.3f}" for r in rel),
                     "agrees" if np.all(np.diff(rel) < 0) else "disagrees",
                     "peak-to-peak / mean of eps_1 at beta'_0 = 0.6, 0.8, 1.0"))
    err = max(float(np.max(np.abs(c["simulated"] - c["closed"]) / np.max(c["closed"])))
              for c in strains)
    rows.append(_row("Fig 3: analytic tensions (Eqs 14-30) match the simulation", "match",
                     f"max error {err:.2e} of the peak strain",
                     "agrees" if err < STRAIN_MATCH_TOL else "disagrees",
                     "strains at beta_1 = 0, 30, ..., 150 deg, beta'_0 = 0.6, 0.8, 1.0; the "
                     "residual is the breathing oscillation excited by the rigid start"))
    period = [c["period_beta_deg"] for c in strains]
    rows.append(_row("Period of tether oscillation", "180 deg",
                     ", ".join(f"{p:.1f}" for p in period) + " deg of beta_1",
                     "agrees" if all(abs(p - 180.0) < 2.0 for p in period) else "disagrees",
                     "self-similarity shift of eps_1 vs beta_1; in true anomaly the period is "
                     "180/beta'_0 deg "
                     "(300 deg at 0.6), so the claim holds as a phase of beta_1 (Eqs 21-30)"))
    expected = {"tether1": (30.0, 120.0), "tether2": (90.0, 0.0), "tether3": (150.0, 60.0)}
    found = strains[0]["peaks"]
    rows.append(_row("Eqs 21-30: (max, min) tension at beta_1 = tether 1 (30, 120), "
                     "2 (90, 0), 3 (150, 60) deg", expected, found,
                     "agrees" if found == expected else "disagrees",
                     "beta_1 mod 180 of each strain's extreme, beta'_0 = 0.6"))
    taut_below_1 = all(_by(spin, spin_rate=v)["verdict"] == "taut" for v in (0.6, 0.8, 1.0))
    rows.append(_row("Tragesser (quoted): spin below 1.375 unstable in long simulations",
                     "unstable", "taut at 0.6, 0.8, 1.0" if taut_below_1 else "not all taut",
                     "disagrees" if taut_below_1 else "agrees",
                     f"{cfg.stability_orbits:g} orbits; the paper itself contradicts it"))
    rows.append(_row("A spin above the orbital rate is not required", "beta'_cr < 1",
                     f"Eq 33 {analysis.critical_spin_rate(EQUAL_MASSES):.3f}; 0.6 "
                     f"{_by(spin, spin_rate=0.6)['verdict']}",
                     "agrees" if _by(spin, spin_rate=0.6)["verdict"] == "taut" else "disagrees",
                     "simulation at beta'_0 = 0.6"))
    return rows


def claims_out_of_plane(res: dict, cfg: StudyConfig) -> list[dict]:
    """Fig 4."""
    data = res["out_of_plane"]
    rows = []
    expectations = ("taut", "slack", "taut")
    for (spin, eta_rate), expected in zip(OUT_OF_PLANE_CASES, expectations, strict=True):
        case = _by(data["cases"], spin_rate=spin, eta_rate=eta_rate)
        ok = (case["verdict"] == "taut") == (expected == "taut")
        rows.append(_row(f"Fig 4: eta'_0 = {eta_rate} at beta'_0 = {spin} is "
                         f"{'stable' if expected == 'taut' else 'slack'}", expected,
                         case["verdict"], "agrees" if ok else "disagrees",
                         f"{cfg.stability_orbits:g} orbits: {case['stats']}; "
                         f"max |eta_1| {case['max_eta1_deg']:.2f} deg; simulated largest taut "
                         f"eta'_0 at {spin}: {data['max_taut_eta_rate'][spin]:.3f}"))
    return rows


def claims_length_and_stiffness(res: dict, cfg: StudyConfig) -> list[dict]:
    """Figs 6 and 9."""
    cases = res["tether_length"]["cases"]
    shape_dev = max(c["r1_rel_dev"] for c in cases)
    beta_dev = max(c["beta1_dev_deg"] for c in cases)
    strain_err = max(abs(c["max_strain"] / c["closed_max_strain"] - 1) for c in cases)
    ok = shape_dev < 1e-3 and beta_dev < 1.0 and strain_err < 0.01
    rows = [_row("Fig 6: 500 m - 10 km, response unaffected except strain growing with length",
                 "unaffected; strain ~ l", f"max |r1/l - ref| {shape_dev:.1e}, max |dbeta_1| "
                 f"{beta_dev:.2e} deg, max strain vs (Eq 21) off by {strain_err:.1e}",
                 "agrees" if ok else "disagrees",
                 "max strains " + ", ".join(f"{c['max_strain']:.2e}" for c in cases))]
    st = res["stiffness_ratio"]
    rows.append(_row("(C_t)_cr at beta'_0 = 0.6, Eq 34", 0.67, f"{st['eq34']:.4f}",
                     _close(st["eq34"], 0.67, 5e-3), "((1 + beta')^2 + 7/2)/9; at C_t = 0.6 "
                     f"the simulation has: {st['cases'][0]['verdict']}"))
    low = [c for c in st["cases"] if c["c_t"] < 5]
    unstable = all(c["verdict"] != "taut" for c in low)
    summary = ", ".join(f"{c['c_t']:g}: {c['verdict']}" for c in st["cases"])
    rows.append(_row("Fig 9: C_t < 5 ends unstable", "unstable", summary,
                     "agrees" if unstable else "disagrees", f"{cfg.stability_orbits:g} orbits"))
    rows.append(_row("Fig 9: smallest C_t that stays taut at beta'_0 = 0.6 (paper: ~5)", "~5",
                     f"{st['simulated_critical']:.3g}",
                     "disagrees" if st["simulated_critical"] > 10 else "agrees",
                     f"bisection in C_t over {cfg.bisect_orbits:g} orbits (rel tol "
                     f"{cfg.ct_rel_tol:g}); slack-but-bounded runs persist well above 5; "
                     "not monotone at low C_t (see sweep)"))
    ptp = [c["strain_ptp"] for c in st["cases"] if "strain_ptp" in c and c["c_t"] >= 100]
    rows.append(_row("Fig 9: tether oscillation amplitude decreases with C_t", "decreasing",
                     ", ".join(f"{p:.2e}" for p in ptp),
                     "agrees" if np.all(np.diff(ptp) < 0) else "disagrees",
                     "peak-to-peak eps_1 for C_t >= 100"))
    return rows


def claims_manoeuvres(res: dict, cfg: StudyConfig) -> list[dict]:
    """Figs 7-8, Eqs 63-64, breathing frequencies."""
    dep, ret = res["deployment"], res["retrieval"]
    rows = [_row("Deployment critical spin 500 m -> 1 km, Eq 64", 5.32, f"{dep['eq64']:.4f}",
                 _close(dep["eq64"], 5.32, 5e-3), "4 sqrt(5/2) - 1")]
    short, mid, long_ = dep["cases"]
    rows.append(_row("Fig 7: sine-law duration tau needed for a taut deployment (not stated)",
                     "'slow' (tau not given)", f"{dep['tau_min']:.2f} orbits", "ambiguous",
                     f"bisection, tol {cfg.tau_tol_orbits:g} orbits, taut through the law and "
                     f"{cfg.settle_orbits:g} orbits after; tau = {short['tau']:g}: "
                     f"{short['verdict']}, {mid['tau']:g}: {mid['verdict']}"))
    rows.append(_row("Fig 7: fast deployment slackens a tether", "slack", short["verdict"],
                     "agrees" if short["verdict"] != "taut" else "disagrees",
                     f"tau = {short['tau']:g} orbits: {short['stats']}"))
    rows.append(_row("Fig 7: tensions decrease as deployment proceeds", "decrease",
                     f"mean eps_1 {mid['mean_strain_start']:.2e} -> {mid['mean_strain_end']:.2e}",
                     "agrees" if mid["mean_strain_end"] < mid["mean_strain_start"] else
                     "disagrees", f"tau = {mid['tau']:g}"))
    rows.append(_row("Spin after deployment, Eq 63", f"{mid['eq63_spin']:.4f}",
                     f"{mid['final_spin']:.4f}",
                     _close(mid["final_spin"], mid["eq63_spin"], 0.01 * (1 + mid["eq63_spin"])),
                     "mean beta'_1 over the orbit after the law ends"))
    rows.append(_row("Fig 7: higher tau, smaller post-deployment oscillation", "decrease",
                     f"ptp eps_1 tau={mid['tau']:g}: {mid['post_strain_ptp']:.2e}; "
                     f"tau={long_['tau']:g}: {long_['post_strain_ptp']:.2e}",
                     "agrees" if long_["post_strain_ptp"] < mid["post_strain_ptp"] else
                     "disagrees", "orbit after the law ends"))
    rows += _breathing_rows(dep, ret)
    rows += _retrieval_rows(dep, ret, cfg)
    return rows


def _breathing_rows(dep: dict, ret: dict) -> list[dict]:
    rows = []
    for key, paper, post in (("500", 1375.0, ret["cases"][-1]), ("1000", 950.0,
                                                                  dep["cases"][1])):
        b = dep[f"breathing_{key}"]
        rel = abs(b["measured"] / paper - 1.0)
        rows.append(_row(
            f"Breathing frequency at {key} m (beta' = {b['spin']:.2f}), cycles/orbit", paper,
            f"{b['measured']:.1f}", "agrees" if rel <= FREQUENCY_REL_TOL else "disagrees",
            f"FFT of eps_1 over 1 orbit after a {PLUCK_STRAIN:g} radial pluck ({rel:.1%} off); "
            f"closed form {b['closed']:.1f}; FFT after the "
            f"{'retrieval' if key == '500' else 'deployment'} (tau = {post['tau']:g}): "
            f"{post['final_breathing']:.1f}"))
    return rows


def _retrieval_rows(dep: dict, ret: dict, cfg: StudyConfig) -> list[dict]:
    spin0 = ret["spin0"]
    tau_ret, tau_fast = ret["tau_min"][spin0], ret["tau_min"][3.0]
    case = ret["cases"][-1]
    margin = TAU_ORDER_MIN * cfg.tau_tol_orbits
    rows = [
        _row("Fig 8: tensions increase during retrieval", "increase",
             f"mean eps_1 {case['mean_strain_start']:.2e} -> {case['mean_strain_end']:.2e}",
             "agrees" if case["mean_strain_end"] > case["mean_strain_start"] else "disagrees",
             f"1 km -> 500 m from beta'_0 = {spin0:.2f}, tau = {case['tau']:g}"),
        _row("Fig 8: retrieval slackens only if fast", "taut unless fast",
             f"tau_min {tau_ret:.2f} orbits; tau = {ret['cases'][0]['tau']:g}: "
             f"{ret['cases'][0]['verdict']}", "agrees" if ret["cases"][0]["verdict"] != "taut"
             and case["verdict"] == "taut" else "disagrees", case["stats"]),
        _row("Retrieval can be done in shorter duration, with a slower spin, than deployment",
             "tau_ret < tau_dep", f"tau_min retrieval {tau_fast:.2f} from beta'_0 = 3 and "
             f"{tau_ret:.2f} from {spin0:.2f} vs deployment {dep['tau_min']:.2f} (from 10)",
             _order(tau_fast, dep["tau_min"], margin),
             "the paper gives neither tau nor the retrieval spin; true from beta'_0 = 3 (< 10), "
             f"but the mirror of Fig 7 (from {spin0:.2f}) "
             + ("needs longer" if tau_ret > dep["tau_min"] else "is also shorter")),
        _row("Higher beta'_0 allows a shorter retrieval", "shorter",
             f"tau_min {tau_ret:.2f} at beta'_0 {spin0:.2f}; {tau_fast:.2f} at 3.0",
             _order(tau_fast, tau_ret, margin), "bisection of tau"),
        _row("Spin after retrieval, Eq 63", f"{case['eq63_spin']:.3f}",
             f"{case['final_spin']:.3f}",
             _close(case["final_spin"], case["eq63_spin"], 0.01 * (1 + case["eq63_spin"])),
             "mean beta'_1 over the orbit after the law ends"),
    ]
    return rows


def _order(smaller: float, larger: float, margin: float) -> str:
    if not (math.isfinite(smaller) and math.isfinite(larger)):
        return "ambiguous"
    if smaller < larger - margin:
        return "agrees"
    return "ambiguous" if smaller <= larger + margin else "disagrees"


def claims_eccentricity(res: dict, cfg: StudyConfig) -> list[dict]:
    """Fig 10 and its caption."""
    cases = res["eccentricity"]["cases"]
    paper = {e: _by(cases, e=e, orbit_consistent=False) for e in ECCENTRICITIES}
    oc = {e: _by(cases, e=e, orbit_consistent=True) for e in ECCENTRICITIES}
    n = f"{cfg.stability_orbits:g} orbits"
    rows = [
        _row("Fig 10: e = 0.001 stable", "stable", f"paper start {paper[1e-3]['verdict']}, "
             f"orbit-consistent {oc[1e-3]['verdict']}",
             "agrees" if paper[1e-3]["verdict"] == "taut" else "disagrees", n),
        _row("Fig 10: e = 1e-4, beta' highest at apogee and lowest at perigee",
             "max 180 deg, min 0/360 deg", f"max {paper[1e-4]['beta_rate_max_deg']:.0f}, min "
             f"{paper[1e-4]['beta_rate_min_deg']:.0f} deg",
             "agrees" if abs(paper[1e-4]["beta_rate_max_deg"] - 180) < 10 and
             min(paper[1e-4]["beta_rate_min_deg"], 360 - paper[1e-4]["beta_rate_min_deg"]) < 10
             else "disagrees", "first orbit, paper start"),
        _row("Fig 10: e = 0.2 slackens the tethers", "slack",
             f"paper start {paper[0.2]['verdict']}, orbit-consistent {oc[0.2]['verdict']}",
             "agrees" if paper[0.2]["verdict"] != "taut" else "disagrees",
             f"{n}; paper start: {paper[0.2]['stats']}; orbit-consistent: {oc[0.2]['stats']}. "
             "The paper's start (circular-orbit equilibrium placed at perigee) is what goes "
             "slack" + (" - started in the instantaneous equilibrium the formation stays taut"
                        if oc[0.2]["verdict"] == "taut" else "")),
        _row("Fig 10 caption: eta'_0 = 0.6", "eta'_0 = 0.6",
             f"eta'_0 = 0.6 at e = 0: {res['eccentricity']['caption_eta_06']}", "ambiguous",
             "with eta'_0 = 0.6 even the e = 0 case is slack (eta'_0 = 0.2 already is, Fig 4), "
             "contradicting the text (e = 0 to 0.001 'almost unaffected'): a typo for "
             "beta'_0 = 0.6 with eta'_0 = 0; runs here use eta'_0 = 0 and the paper's start"),
    ]
    return rows


def claims(res: dict, cfg: StudyConfig) -> list[dict]:
    """Every quantitative claim of the paper, with computed values and verdicts."""
    return (claims_critical(res, cfg) + claims_spin(res, cfg) + claims_out_of_plane(res, cfg)
            + claims_length_and_stiffness(res, cfg) + claims_manoeuvres(res, cfg)
            + claims_eccentricity(res, cfg))


def claims_markdown(rows: list[dict], cfg: StudyConfig) -> str:
    """The claims table in Markdown."""
    def cell(text: str) -> str:
        return str(text).replace("|", "\\|").replace("\n", " ")

    lines = ["# Paper claims vs this simulator", "",
             f"Run configuration: {cfg}", "",
             "| Claim | Paper | Computed | Verdict |", "|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {cell(r['claim'])} | {cell(r['paper'])} | {cell(r['computed'])} | "
                     f"**{r['verdict']}**: {cell(r['evidence'])} |")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- driver
STUDIES = {
    "spin_rate": (study_spin_rate, plot_spin_rate, "fig02_03_spin_rate.png"),
    "equilibrium_strains": (study_equilibrium_strains, plot_equilibrium_strains,
                            "fig03_equilibrium_strains.png"),
    "out_of_plane": (study_out_of_plane, plot_out_of_plane, "fig04_out_of_plane.png"),
    "mass_ratios": (study_mass_ratios, plot_mass_ratios, "fig05_mass_ratios.png"),
    "tether_length": (study_tether_length, plot_tether_length, "fig06_tether_length.png"),
    "deployment": (study_deployment, lambda d, p: plot_manoeuvre(
        d, p, "Fig 7: deployment 500 m -> 1 km, beta'_0 = 10, sine law"), "fig07_deployment.png"),
    "retrieval": (study_retrieval, lambda d, p: plot_manoeuvre(
        d, p, "Fig 8: retrieval 1 km -> 500 m, sine law"), "fig08_retrieval.png"),
    "stiffness_ratio": (study_stiffness_ratio, plot_stiffness_ratio, "fig09_stiffness_ratio.png"),
    "eccentricity": (study_eccentricity, plot_eccentricity, "fig10_eccentricity.png"),
}


def run_all(out: Path, cfg: StudyConfig) -> list[dict]:
    """Run every study, write its figure, then claims.md and claims.json; return the rows."""
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for name, (study, plot, filename) in (bar := tqdm(STUDIES.items(), desc="paper studies")):
        bar.set_postfix_str(name)
        results[name] = study(cfg)
        plot(results[name], out / filename)
    rows = claims(results, cfg)
    (out / "claims.md").write_text(claims_markdown(rows, cfg))
    (out / "claims.json").write_text(json.dumps(rows, indent=2))
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``python -m tether_env.paper --out DIR [--quick]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument("--quick", action="store_true", help="short runs (~1 minute, for CI)")
    args = parser.parse_args(argv)
    cfg = QUICK_CONFIG if args.quick else DEFAULT_CONFIG
    rows = run_all(args.out, cfg)
    counts = {v: sum(r["verdict"] == v for r in rows) for v in ("agrees", "disagrees",
                                                                "ambiguous")}
    print(f"wrote {len(STUDIES)} figures and {len(rows)} claims to {args.out}: {counts}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
