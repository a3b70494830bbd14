"""The studies behind the paper's Figs 2-10: each ``study_*(config) -> dict`` returns data only.

Conventions: equal masses mu_i = 1/3, C = 1e8 m and l_t0 = 1 km (C_t = 1e5) unless a study varies
them; beta'_0 is the spin relative to the orbital frame; runs start from the paper's initial
condition (satellite 1 on the local vertical, steady-spin strains, Eqs 35-43) unless stated. A run
is *taut* when no tether is slack at any integrator substep and nothing collapses.

Every bisection (simulated critical values, shortest taut manoeuvre) is
:func:`tether_env.physics.bisect_boundary`; a bracket without a slack/taut boundary gives NaN,
which the claims table reports as such (never as agreement).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from tether_env import analysis
from tether_env.analysis.continuous_spin import strain_from_tension
from tether_env.errors import InfeasibleConfigurationError
from tether_env.physics import (
    BoundaryNotBracketedError,
    FormationParams,
    FormationState,
    SineLaw,
    SlackStartWarning,
    Trajectory,
    bisect_boundary,
    equilibrium_state,
    simulate,
    simulated_critical_spin_rate,
    steady_spin_unstretched_l30,
)
from tether_env.physics.critical import out_of_plane_start, steady_spin_lengths

EQUAL_MASSES = (1 / 3, 1 / 3, 1 / 3)


STIFFNESS_M = 1e8  # C of Figs 6-8 (C_t = 1e5 at 1 km, Figs 2-5, 9-10)


LENGTH_M = 1000.0


TWO_PI = 2.0 * math.pi


FFT_STEP_DEG = 0.05


PERIOD_GRID_DEG = 0.25


FFT_MIN_CYCLES_PER_ORBIT = 100.0  # below this the spectrum is the tidal/spin modulation


PLUCK_STRAIN = 1e-6  # uniform radial stretch that excites the breathing mode


FREQUENCY_REL_TOL = 0.01  # frequencies read off the paper's plots: agree within 1 %


MASS_CASES = (
    (1 / 3, 1 / 3, 1 / 3),
    (1 / 5, 2 / 5, 2 / 5),
    (3 / 5, 1 / 5, 1 / 5),
    (2 / 6, 1 / 6, 3 / 6),
)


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


QUICK_CONFIG = StudyConfig(
    plot_orbits=1.0,
    stability_orbits=3.0,
    bisect_orbits=2.0,
    bisect_tol=0.01,
    ct_rel_tol=0.3,
    tau_tol_orbits=2.0,
    settle_orbits=1.0,
    tau_max_orbits=40.0,
)


def params_for(mass_ratios=EQUAL_MASSES, stiffness_m=STIFFNESS_M, eccentricity=0.0):
    """FormationParams of a study (undamped, gravity gradient on, as in the paper)."""
    return FormationParams(
        mass_ratios=mass_ratios, stiffness_m=stiffness_m, eccentricity=eccentricity
    )


def start(params, spin_rate, lengths_m=LENGTH_M, orbit_consistent=False) -> FormationState:
    """The paper's initial condition (Eqs 35-43); slack starts are allowed (Fig 2, 0.5)."""
    lengths = steady_spin_lengths(params, spin_rate, np.broadcast_to(lengths_m, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackStartWarning)
        return equilibrium_state(params, spin_rate, lengths, orbit_consistent=orbit_consistent)


def run(params, state, orbits, output_step_deg=1.0, reel=None) -> Trajectory:
    """Simulate ``orbits`` orbits from ``state``."""
    return simulate(
        params,
        state,
        state.anomaly_rad + TWO_PI * orbits,
        reel=reel,
        output_step_deg=output_step_deg,
    )


def verdict(traj: Trajectory) -> str:
    """'taut', 'slack' (some substep slack) or 'collapsed' (a tether below half its length)."""
    stats = traj.stats
    if stats.collapse_anomaly_rad is not None or stats.nonfinite:
        return "collapsed"
    return "slack" if stats.slack_fraction > 0.0 else "taut"


def _stats_text(traj: Trajectory) -> str:
    s = traj.stats
    return (
        f"slack fraction {s.slack_fraction:.3g}, min strain {s.min_strain.min():.3g}, "
        f"collapse {'none' if s.collapse_anomaly_rad is None else 'yes'}"
    )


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
    return FormationState(
        state.position_m * (1.0 + PLUCK_STRAIN),
        state.velocity,
        state.anomaly_rad,
        state.time,
        state.unstretched_lengths_m,
    )


def measured_breathing(params, state, orbits=1.0) -> float:
    """Breathing frequency [cycles/orbit] from the FFT of tether 1's strain over ``orbits``."""
    traj = run(params, state, orbits, output_step_deg=FFT_STEP_DEG)
    return dominant_frequency(traj.anomaly, traj.strain[:, 0])


def closed_form_strain(mass_ratios, spin_rate, beta1_deg, c_t) -> np.ndarray:
    """Strains (3,) from Eqs 14-30/16: eps = k l_t0 / (C - k l_t0), k from Eqs 14-30."""
    k = analysis.steady_spin_tensions(mass_ratios, spin_rate, beta1_deg)
    return strain_from_tension(k, 1.0, c_t)  # lengths in units of l_t0: C -> C_t


def plotted_case(traj: Trajectory, cfg: StudyConfig, series: tuple[str, ...] = (), **fields):
    """One case of a study: ``fields``, the verdict and stats of the whole run, and the first
    ``cfg.plot_orbits`` of anomaly, strain and satellite 1's ``series`` (Trajectory attributes
    such as "r", "beta", "eta", "beta_rate", "r_rate", stored as "r1", "beta1", ...)."""
    keep = traj.anomaly <= TWO_PI * cfg.plot_orbits + 1e-9
    case = {**fields, "verdict": verdict(traj), "stats": _stats_text(traj)}
    case["anomaly"] = traj.anomaly[keep]
    case["strain"] = traj.strain[keep]
    for name in series:
        case[f"{name}1"] = getattr(traj, name)[keep, 0]
    return case


def critical_or_nan(*args, **kwargs) -> float:
    """:func:`simulated_critical_spin_rate`, or NaN when its bracket holds no boundary."""
    try:
        return simulated_critical_spin_rate(*args, **kwargs)
    except BoundaryNotBracketedError:
        return math.nan


SPIN_RATES = (0.5, 0.6, 0.8, 1.0)


def study_spin_rate(cfg: StudyConfig) -> dict:
    """Figs 2-3: response for beta'_0 = 0.5, 0.6, 0.8, 1.0 (equal masses, C_t = 1e5)."""
    params = params_for()
    cases = []
    for spin in SPIN_RATES:
        traj = run(params, start(params, spin), cfg.stability_orbits, output_step_deg=2.0)
        cases.append(plotted_case(traj, cfg, ("r", "beta"), spin_rate=spin))
    return {"cases": cases, "orbits": cfg.stability_orbits}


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
        simulated = np.array(
            [
                [np.interp(a + 180.0 * n, beta_deg, traj.strain[:, j]) for j in range(3)]
                for a in angles
                for n in [int((beta_deg[-1] - a) // 180.0)]
            ]
        )
        closed = np.array([closed_form_strain(EQUAL_MASSES, spin, a, c_t) for a in angles])
        out.append(
            {
                "spin_rate": spin,
                "angles": angles,
                "simulated": simulated,
                "closed": closed,
                "beta_deg": beta_deg,
                "strain": traj.strain,
                "period_beta_deg": _period_in_beta(beta_deg, traj.strain[:, 0]),
                "peaks": _tension_extremes(beta_deg, traj.strain),
            }
        )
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


OUT_OF_PLANE_CASES = ((0.6, 0.01), (0.6, 0.2), (0.7, 0.2))


def study_out_of_plane(cfg: StudyConfig) -> dict:
    """Fig 4: eta'_0 = 0.01, 0.2 at beta'_0 = 0.6 and 0.2 at 0.7, plus the simulated largest
    taut eta'_0 at each spin."""
    params = params_for()
    cases = []
    for spin, eta_rate in OUT_OF_PLANE_CASES:
        state = out_of_plane_start(params, spin, (LENGTH_M,) * 3, eta_rate)
        traj = run(params, state, cfg.stability_orbits, output_step_deg=2.0)
        cases.append(
            plotted_case(
                traj,
                cfg,
                ("eta",),
                spin_rate=spin,
                eta_rate=eta_rate,
                max_eta1_deg=float(np.degrees(np.abs(traj.eta[:, 0]).max())),
            )
        )
    limits = {
        spin: critical_or_nan(
            params,
            LENGTH_M,
            orbits=cfg.bisect_orbits,
            tol=cfg.bisect_tol * 10,
            parameter="out_of_plane_rate",
            spin_rate=spin,
        )
        for spin in (0.6, 0.7)
    }
    return {"cases": cases, "max_taut_eta_rate": limits, "orbits": cfg.stability_orbits}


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
        simulated = critical_or_nan(params, LENGTH_M, orbits=cfg.bisect_orbits, tol=cfg.bisect_tol)
        cases.append(
            plotted_case(
                traj,
                cfg,
                ("r", "beta_rate"),
                mass_ratios=mu,
                eq54=eq54,
                simulated=simulated,
                spin=spin,
                l30_eq43=l30_closed,
                l30_balance=l30_balance,
                beta_rate_range=(
                    float(traj.beta_rate[:, 0].min()),
                    float(traj.beta_rate[:, 0].max()),
                ),
            )
        )
    retro = critical_or_nan(
        params_for(), LENGTH_M, orbits=cfg.bisect_orbits, tol=cfg.bisect_tol, bracket=(-4.0, -2.0)
    )
    grid = _mass_grid()
    return {
        "cases": cases,
        "retrograde_simulated": retro,
        "min_eq54_over_masses": float(min(analysis.critical_spin_rate(m) for m in grid)),
    }


def _mass_grid(step: float = 0.02) -> list[tuple[float, float, float]]:
    values = np.arange(step, 1.0, step)
    grid = [(a, b, 1.0 - a - b) for a in values for b in values if 1.0 - a - b > step / 2]
    return [EQUAL_MASSES, *grid]


TETHER_LENGTHS_M = (500.0, 1000.0, 2000.0, 5000.0, 10000.0)


def study_tether_length(cfg: StudyConfig) -> dict:
    """Fig 6: l_t0 = 500 m .. 10 km at C = 1e8 m, beta'_0 = 0.6."""
    params = params_for()
    cases = []
    for length in TETHER_LENGTHS_M:
        traj = run(params, start(params, 0.6, length), cfg.plot_orbits, output_step_deg=1.0)
        k_max = analysis.max_steady_spin_tensions(EQUAL_MASSES, 0.6)
        cases.append(
            {
                "length": length,
                "verdict": verdict(traj),
                "anomaly": traj.anomaly,
                "r1_over_l": traj.r[:, 0] / length,
                "beta1": traj.beta[:, 0],
                "strain": traj.strain,
                "max_strain": float(traj.strain.max()),
                "closed_max_strain": float(np.max(strain_from_tension(k_max, length, STIFFNESS_M))),
            }
        )
    ref = cases[1]
    for case in cases:
        case["beta1_dev_deg"] = float(np.degrees(np.abs(case["beta1"] - ref["beta1"]).max()))
        case["r1_rel_dev"] = float(np.abs(case["r1_over_l"] / ref["r1_over_l"] - 1.0).max())
    return {"cases": cases}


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

    try:
        return bisect_boundary(
            taut,
            cfg.tau_tol_orbits,
            cfg.tau_max_orbits,
            cfg.tau_tol_orbits,
            taut_side="hi",
            what="the sine-law duration tau [orbits]",
        )
    except BoundaryNotBracketedError:
        return math.nan


def _manoeuvre_case(params, initial, final, spin, tau, cfg: StudyConfig) -> dict:
    """Run one manoeuvre and measure its end state: spin vs Eq 63, breathing by FFT."""
    traj, law = _manoeuvre(params, initial, final, spin, tau, cfg.settle_orbits, 2.0)
    after = run(params, traj.state(), 1.0, output_step_deg=FFT_STEP_DEG)
    during = traj.anomaly <= law.end_anomaly_rad
    return {
        "tau": tau,
        "verdict": verdict(traj),
        "stats": _stats_text(traj),
        "anomaly": traj.anomaly,
        "r1": traj.r[:, 0],
        "beta_rate1": traj.beta_rate[:, 0],
        "strain": traj.strain,
        "length": traj.unstretched_length_m[:, 0],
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
    return {
        "tau_min": tau_min,
        "cases": cases,
        **_breathing_plucks(params),
        "eq64": analysis.deployment_critical_spin_rate(EQUAL_MASSES, d["initial"], d["final"]),
    }


def _breathing_plucks(params) -> dict:
    """FFT breathing frequency at 500 m, beta' = 10 and 1 km, beta' = Eq 63 value (plucked)."""
    spin_1km = analysis.spin_rate_after_length_change(EQUAL_MASSES, 10.0, 500.0, 1000.0)
    out = {}
    for key, length, spin in (("500", 500.0, 10.0), ("1000", 1000.0, spin_1km)):
        state = pluck(params, start(params, spin, length))
        out[f"breathing_{key}"] = {
            "measured": measured_breathing(params, state),
            "spin": spin,
            "closed": analysis.breathing_frequency(EQUAL_MASSES, STIFFNESS_M, length, spin),
        }
    return out


def study_retrieval(cfg: StudyConfig) -> dict:
    """Fig 8: 1 km -> 500 m from beta'_0 = Eq 63 after Fig 7 (1.75, ends at 10) and from 3."""
    params = params_for()
    spin0 = analysis.spin_rate_after_length_change(EQUAL_MASSES, DEPLOY["spin"], 500.0, 1000.0)
    taus = {spin: minimum_taut_duration(params, 1000.0, 500.0, spin, cfg) for spin in (spin0, 3.0)}
    base = taus[spin0] if math.isfinite(taus[spin0]) else cfg.tau_max_orbits
    cases = [
        _manoeuvre_case(params, 1000.0, 500.0, spin0, t, cfg)
        for t in (max(1.0, round(base / 4)), math.ceil(base))
    ]
    return {"spin0": spin0, "tau_min": taus, "cases": cases}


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
        case = plotted_case(traj, cfg, c_t=c_t)
        cases.append({**case, "strain_ptp": float(np.ptp(case["strain"][:, 0]))})
    simulated = critical_or_nan(
        params_for(),
        LENGTH_M,
        orbits=cfg.bisect_orbits,
        tol=cfg.ct_rel_tol,
        parameter="stiffness_ratio",
        spin_rate=0.6,
    )
    return {
        "cases": cases,
        "simulated_critical": simulated,
        "eq34": analysis.critical_stiffness_ratio(EQUAL_MASSES, 0.6),
    }


ECCENTRICITIES = (0.0, 1e-4, 1e-3, 0.2)


def study_eccentricity(cfg: StudyConfig) -> dict:
    """Fig 10: e = 0, 1e-4, 1e-3, 0.2 at beta'_0 = 0.6 from the paper's start (circular-orbit
    equilibrium at perigee) and the orbit-consistent one; plus eta'_0 = 0.6 (caption) at e = 0."""
    cases = []
    for consistent in (False, True):
        for e in ECCENTRICITIES:
            params = params_for(eccentricity=e)
            traj = run(
                params,
                start(params, 0.6, orbit_consistent=consistent),
                cfg.stability_orbits,
                output_step_deg=2.0,
            )
            first = traj.anomaly < TWO_PI
            cases.append(
                plotted_case(
                    traj,
                    cfg,
                    ("beta_rate", "r_rate"),
                    e=e,
                    orbit_consistent=consistent,
                    beta_rate_max_deg=float(
                        np.degrees(traj.anomaly[first][np.argmax(traj.beta_rate[first, 0])])
                    ),
                    beta_rate_min_deg=float(
                        np.degrees(traj.anomaly[first][np.argmin(traj.beta_rate[first, 0])])
                    ),
                )
            )
    params = params_for()
    caption = run(
        params,
        out_of_plane_start(params, 0.6, (LENGTH_M,) * 3, 0.6),
        cfg.stability_orbits,
        output_step_deg=30.0,
    )
    return {
        "cases": cases,
        "caption_eta_06": verdict(caption),
        "caption_eta_06_stats": _stats_text(caption),
    }
