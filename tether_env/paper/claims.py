"""The claims table: every quantitative claim of the paper, the paper's value, the computed value
and a verdict with its evidence.

Each ``claims_*(results, config)`` turns study data (``tether_env.paper.studies``) into rows;
every verdict comes from a rule of :mod:`tether_env.paper.verdicts`, which maps a value that could
not be computed (NaN) to "ambiguous", never to "agrees".
"""

from __future__ import annotations

import math

import numpy as np

from tether_env import analysis

from .studies import (
    ECCENTRICITIES,
    EQUAL_MASSES,
    FREQUENCY_REL_TOL,
    MASS_MARGIN,
    OUT_OF_PLANE_CASES,
    PAPER_MASS_CRITICAL,
    PLUCK_STRAIN,
    StudyConfig,
)
from .verdicts import (
    at_most,
    close,
    decreasing,
    greater,
    holds,
    holds_else_ambiguous,
    less,
    none_of,
    order,
    unquantified,
)

SPIN_AGREE_TOL = 0.01  # simulated vs closed-form critical spin: the rigid start's breathing


STRAIN_MATCH_TOL = 0.01  # Fig 3 'match very well': within 1 % of the peak strain


TAU_ORDER_MIN = 2  # a stated duration ordering must hold by this many bisection steps
PERIOD_TOL_DEG = 2.0  # the 180 deg period of Eqs 21-30, read off the self-similarity shift
PEAK_ANGLE_TOL_DEG = 10.0  # Fig 10: beta' extremes at apogee / perigee, first orbit
CT_CRITICAL_AGREE_MAX = 10.0  # Fig 9 '~5': a simulated critical C_t up to 10 counts as ~5


def _row(claim: str, paper, computed, verdict: str, evidence: str) -> dict:
    return {
        "claim": claim,
        "paper": str(paper),
        "computed": str(computed),
        "verdict": verdict,
        "evidence": evidence,
    }


def _by(cases, **match):
    return next(c for c in cases if all(c[k] == v for k, v in match.items()))


def claims_critical(res: dict, cfg: StudyConfig) -> list[dict]:
    """Eqs 33, 54, 56 and Fig 5: closed form and simulation."""
    mass = res["mass_ratios"]
    tol = max(SPIN_AGREE_TOL, 2 * cfg.bisect_tol)
    eq33 = analysis.critical_spin_rate(EQUAL_MASSES)
    retro = analysis.critical_spin_rate(EQUAL_MASSES, retrograde=True)
    sim_eq = mass["cases"][0]["simulated"]
    note = (
        f"bisection over {cfg.bisect_orbits:g} orbits, tol {cfg.bisect_tol:g}; taut = no "
        "slack substep"
    )
    rows = [
        _row(
            "Critical spin, equal masses, Eq 33 (closed form)",
            0.581,
            f"{eq33:.4f}",
            close(eq33, 0.581, 5e-4),
            "sqrt(5/2) - 1",
        ),
        _row(
            "Critical spin, equal masses (simulated)",
            0.581,
            f"{sim_eq:.4f}",
            close(sim_eq, eq33, tol),
            note + "; excess over Eq 33 ~ beta'/(3 sqrt(C_t)) from "
            "the breathing oscillation the rigid-rotation start excites",
        ),
        _row(
            "Retrograde critical spin, Eq 33 (closed form)",
            -2.581,
            f"{retro:.4f}",
            close(retro, -2.581, 5e-4),
            "-sqrt(5/2) - 1",
        ),
        _row(
            "Retrograde critical spin (simulated)",
            -2.581,
            f"{mass['retrograde_simulated']:.4f}",
            close(mass["retrograde_simulated"], retro, tol),
            note + ", bracket (-4, -2)",
        ),
    ]
    for case, paper in zip(mass["cases"][1:], PAPER_MASS_CRITICAL[1:], strict=True):
        mu = "/".join(f"{m:.3g}" for m in case["mass_ratios"])
        rows.append(
            _row(
                f"Critical spin mu = ({mu}), Eq 54 (closed form)",
                paper,
                f"{case['eq54']:.4f}",
                close(case["eq54"], paper, 5e-3),
                "max_i sqrt(1 + 3 mu_i/(1 - mu_i)) - 1",
            )
        )
        lo, hi = case["beta_rate_range"]
        rows.append(
            _row(
                f"Critical spin mu = ({mu}) (simulated, paper's start)",
                paper,
                f"{case['simulated']:.4f}",
                close(case["simulated"], case["eq54"], tol),
                f"{note}; the gravity-gradient torque on the non-isotropic triangle makes the spin "
                f"non-uniform (beta'_1 from {lo:.3f} to {hi:.3f} at beta'_0 = {case['spin']:.3f}): "
                "Eq 54 assumes the same spin in every orientation; it is exact only when the "
                "binding orientation is the start (heaviest satellite on the vertical). l_30: "
                f"Eq 43 {case['l30_eq43']:.4f} m, force balance {case['l30_balance']:.4f} m",
            )
        )
    verdicts = [c["verdict"] for c in mass["cases"]]
    rows.append(
        _row(
            "Fig 5: every mass case stable above its critical spin",
            "stable",
            ", ".join(verdicts),
            holds(set(verdicts) == {"taut"}),
            f"beta'_0 = Eq 54 + {MASS_MARGIN}, {cfg.stability_orbits:g} orbits",
        )
    )
    below = [less(c["simulated"], eq33 - tol) for c in mass["cases"]]
    rows.append(
        _row(
            "0.581 is the minimum critical spin for any mass ratios (Eqs 54-56)",
            0.581,
            f"min of Eq 54 over a 0.02 grid: {mass['min_eq54_over_masses']:.4f}",
            close(mass["min_eq54_over_masses"], eq33, 5e-3),
            "closed form",
        )
    )
    rows.append(
        _row(
            "0.581 minimum for any mass ratios, checked by simulation",
            0.581,
            "; ".join(f"{c['mass_ratios'][0]:.3g}/..: {c['simulated']:.3f}" for c in mass["cases"]),
            none_of(below),
            "from the paper's start (satellite 1 on the vertical) a formation with a light "
            "satellite 1 stays taut below 0.581"
            if any(below)
            else "no mass case below 0.581"
            + ("" if all(b is not None for b in below) else " (a bisection found no boundary)"),
        )
    )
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
        rows.append(
            _row(
                f"Fig 2: beta'_0 = {value} is {word}",
                expected,
                case["verdict"],
                holds(ok),
                f"{cfg.stability_orbits:g} orbits: {case['stats']}",
            )
        )
    rel = [float(np.ptp(c["strain"][:, 0]) / np.mean(c["strain"][:, 0])) for c in spin[1:]]
    rows.append(
        _row(
            "Fig 3: higher beta'_0 reduces tether oscillations",
            "decreasing",
            ", ".join(f"{r:.3f}" for r in rel),
            decreasing(rel),
            "peak-to-peak / mean of eps_1 at beta'_0 = 0.6, 0.8, 1.0",
        )
    )
    err = max(
        float(np.max(np.abs(c["simulated"] - c["closed"]) / np.max(c["closed"]))) for c in strains
    )
    rows.append(
        _row(
            "Fig 3: analytic tensions (Eqs 14-30) match the simulation",
            "match",
            f"max error {err:.2e} of the peak strain",
            holds(less(err, STRAIN_MATCH_TOL)),
            "strains at beta_1 = 0, 30, ..., 150 deg, beta'_0 = 0.6, 0.8, 1.0; the "
            "residual is the breathing oscillation excited by the rigid start",
        )
    )
    period = [c["period_beta_deg"] for c in strains]
    rows.append(
        _row(
            "Period of tether oscillation",
            "180 deg",
            ", ".join(f"{p:.1f}" for p in period) + " deg of beta_1",
            holds(all(abs(p - 180.0) < PERIOD_TOL_DEG for p in period)),
            "self-similarity shift of eps_1 vs beta_1; in true anomaly the period is "
            "180/beta'_0 deg "
            "(300 deg at 0.6), so the claim holds as a phase of beta_1 (Eqs 21-30)",
        )
    )
    expected = {"tether1": (30.0, 120.0), "tether2": (90.0, 0.0), "tether3": (150.0, 60.0)}
    found = strains[0]["peaks"]
    rows.append(
        _row(
            "Eqs 21-30: (max, min) tension at beta_1 = tether 1 (30, 120), "
            "2 (90, 0), 3 (150, 60) deg",
            expected,
            found,
            holds(found == expected),
            "beta_1 mod 180 of each strain's extreme, beta'_0 = 0.6",
        )
    )
    taut_below_1 = all(_by(spin, spin_rate=v)["verdict"] == "taut" for v in (0.6, 0.8, 1.0))
    rows.append(
        _row(
            "Tragesser (quoted): spin below 1.375 unstable in long simulations",
            "unstable",
            "taut at 0.6, 0.8, 1.0" if taut_below_1 else "not all taut",
            holds(not taut_below_1),
            f"{cfg.stability_orbits:g} orbits; the paper itself contradicts it",
        )
    )
    rows.append(
        _row(
            "A spin above the orbital rate is not required",
            "beta'_cr < 1",
            f"Eq 33 {analysis.critical_spin_rate(EQUAL_MASSES):.3f}; 0.6 "
            f"{_by(spin, spin_rate=0.6)['verdict']}",
            holds(_by(spin, spin_rate=0.6)["verdict"] == "taut"),
            "simulation at beta'_0 = 0.6",
        )
    )
    return rows


def claims_out_of_plane(res: dict, cfg: StudyConfig) -> list[dict]:
    """Fig 4."""
    data = res["out_of_plane"]
    rows = []
    expectations = ("taut", "slack", "taut")
    for (spin, eta_rate), expected in zip(OUT_OF_PLANE_CASES, expectations, strict=True):
        case = _by(data["cases"], spin_rate=spin, eta_rate=eta_rate)
        ok = (case["verdict"] == "taut") == (expected == "taut")
        rows.append(
            _row(
                f"Fig 4: eta'_0 = {eta_rate} at beta'_0 = {spin} is "
                f"{'stable' if expected == 'taut' else 'slack'}",
                expected,
                case["verdict"],
                holds(ok),
                f"{cfg.stability_orbits:g} orbits: {case['stats']}; "
                f"max |eta_1| {case['max_eta1_deg']:.2f} deg; simulated largest taut "
                f"eta'_0 at {spin}: {data['max_taut_eta_rate'][spin]:.3f}",
            )
        )
    return rows


def claims_length_and_stiffness(res: dict, cfg: StudyConfig) -> list[dict]:
    """Figs 6 and 9."""
    cases = res["tether_length"]["cases"]
    shape_dev = max(c["r1_rel_dev"] for c in cases)
    beta_dev = max(c["beta1_dev_deg"] for c in cases)
    strain_err = max(abs(c["max_strain"] / c["closed_max_strain"] - 1) for c in cases)
    ok = shape_dev < 1e-3 and beta_dev < 1.0 and strain_err < 0.01
    rows = [
        _row(
            "Fig 6: 500 m - 10 km, response unaffected except strain growing with length",
            "unaffected; strain ~ l",
            f"max |r1/l - ref| {shape_dev:.1e}, max |dbeta_1| "
            f"{beta_dev:.2e} deg, max strain vs (Eq 21) off by {strain_err:.1e}",
            holds(ok),
            "max strains " + ", ".join(f"{c['max_strain']:.2e}" for c in cases),
        )
    ]
    st = res["stiffness_ratio"]
    rows.append(
        _row(
            "(C_t)_cr at beta'_0 = 0.6, Eq 34",
            0.67,
            f"{st['eq34']:.4f}",
            close(st["eq34"], 0.67, 5e-3),
            "((1 + beta')^2 + 7/2)/9; at C_t = 0.6 "
            f"the simulation has: {st['cases'][0]['verdict']}",
        )
    )
    low = [c for c in st["cases"] if c["c_t"] < 5]
    unstable = all(c["verdict"] != "taut" for c in low)
    summary = ", ".join(f"{c['c_t']:g}: {c['verdict']}" for c in st["cases"])
    rows.append(
        _row(
            "Fig 9: C_t < 5 ends unstable",
            "unstable",
            summary,
            holds(unstable),
            f"{cfg.stability_orbits:g} orbits",
        )
    )
    rows.append(
        _row(
            "Fig 9: smallest C_t that stays taut at beta'_0 = 0.6 (paper: ~5)",
            "~5",
            f"{st['simulated_critical']:.3g}",
            at_most(st["simulated_critical"], CT_CRITICAL_AGREE_MAX),
            f"bisection in C_t over {cfg.bisect_orbits:g} orbits (rel tol "
            f"{cfg.ct_rel_tol:g}); slack-but-bounded runs persist well above 5; "
            "not monotone at low C_t (see sweep)",
        )
    )
    ptp = [c["strain_ptp"] for c in st["cases"] if "strain_ptp" in c and c["c_t"] >= 100]
    rows.append(
        _row(
            "Fig 9: tether oscillation amplitude decreases with C_t",
            "decreasing",
            ", ".join(f"{p:.2e}" for p in ptp),
            decreasing(ptp),
            "peak-to-peak eps_1 for C_t >= 100",
        )
    )
    return rows


def claims_manoeuvres(res: dict, cfg: StudyConfig) -> list[dict]:
    """Figs 7-8, Eqs 63-64, breathing frequencies."""
    dep, ret = res["deployment"], res["retrieval"]
    rows = [
        _row(
            "Deployment critical spin 500 m -> 1 km, Eq 64",
            5.32,
            f"{dep['eq64']:.4f}",
            close(dep["eq64"], 5.32, 5e-3),
            "4 sqrt(5/2) - 1",
        )
    ]
    short, mid, long_ = dep["cases"]
    # 'slow' is needed: the fastest case slackens and some finite duration keeps it taut
    slow_needed = None if math.isnan(dep["tau_min"]) else short["verdict"] != "taut"
    rows.append(
        _row(
            "Fig 7: sine-law duration tau needed for a taut deployment (not stated)",
            "'slow' (tau not given)",
            f"{dep['tau_min']:.2f} orbits",
            unquantified(slow_needed),
            f"bisection, tol {cfg.tau_tol_orbits:g} orbits, taut through the law and "
            f"{cfg.settle_orbits:g} orbits after; tau = {short['tau']:g}: "
            f"{short['verdict']}, {mid['tau']:g}: {mid['verdict']}",
        )
    )
    rows.append(
        _row(
            "Fig 7: fast deployment slackens a tether",
            "slack",
            short["verdict"],
            holds(short["verdict"] != "taut"),
            f"tau = {short['tau']:g} orbits: {short['stats']}",
        )
    )
    rows.append(
        _row(
            "Fig 7: tensions decrease as deployment proceeds",
            "decrease",
            f"mean eps_1 {mid['mean_strain_start']:.2e} -> {mid['mean_strain_end']:.2e}",
            holds(less(mid["mean_strain_end"], mid["mean_strain_start"])),
            f"tau = {mid['tau']:g}",
        )
    )
    rows.append(
        _row(
            "Spin after deployment, Eq 63",
            f"{mid['eq63_spin']:.4f}",
            f"{mid['final_spin']:.4f}",
            close(mid["final_spin"], mid["eq63_spin"], 0.01 * (1 + mid["eq63_spin"])),
            "mean beta'_1 over the orbit after the law ends",
        )
    )
    rows.append(
        _row(
            "Fig 7: higher tau, smaller post-deployment oscillation",
            "decrease",
            f"ptp eps_1 tau={mid['tau']:g}: {mid['post_strain_ptp']:.2e}; "
            f"tau={long_['tau']:g}: {long_['post_strain_ptp']:.2e}",
            holds(less(long_["post_strain_ptp"], mid["post_strain_ptp"])),
            "orbit after the law ends",
        )
    )
    rows += _breathing_rows(dep, ret)
    rows += _retrieval_rows(dep, ret, cfg)
    return rows


def _breathing_rows(dep: dict, ret: dict) -> list[dict]:
    rows = []
    for key, paper, post in (("500", 1375.0, ret["cases"][-1]), ("1000", 950.0, dep["cases"][1])):
        b = dep[f"breathing_{key}"]
        rel = abs(b["measured"] / paper - 1.0)
        rows.append(
            _row(
                f"Breathing frequency at {key} m (beta' = {b['spin']:.2f}), cycles/orbit",
                paper,
                f"{b['measured']:.1f}",
                holds(None if math.isnan(rel) else rel <= FREQUENCY_REL_TOL),
                f"FFT of eps_1 over 1 orbit after a {PLUCK_STRAIN:g} radial pluck ({rel:.1%} off); "
                f"closed form {b['closed']:.1f}; FFT after the "
                f"{'retrieval' if key == '500' else 'deployment'} (tau = {post['tau']:g}): "
                f"{post['final_breathing']:.1f}",
            )
        )
    return rows


def _retrieval_rows(dep: dict, ret: dict, cfg: StudyConfig) -> list[dict]:
    spin0 = ret["spin0"]
    tau_ret, tau_fast = ret["tau_min"][spin0], ret["tau_min"][3.0]
    case = ret["cases"][-1]
    margin = TAU_ORDER_MIN * cfg.tau_tol_orbits
    rows = [
        _row(
            "Fig 8: tensions increase during retrieval",
            "increase",
            f"mean eps_1 {case['mean_strain_start']:.2e} -> {case['mean_strain_end']:.2e}",
            holds(greater(case["mean_strain_end"], case["mean_strain_start"])),
            f"1 km -> 500 m from beta'_0 = {spin0:.2f}, tau = {case['tau']:g}",
        ),
        _row(
            "Fig 8: retrieval slackens only if fast",
            "taut unless fast",
            f"tau_min {tau_ret:.2f} orbits; tau = {ret['cases'][0]['tau']:g}: "
            f"{ret['cases'][0]['verdict']}",
            holds(ret["cases"][0]["verdict"] != "taut" and case["verdict"] == "taut"),
            case["stats"],
        ),
        _row(
            "Retrieval can be done in shorter duration, with a slower spin, than deployment",
            "tau_ret < tau_dep",
            f"tau_min retrieval {tau_fast:.2f} from beta'_0 = 3 and "
            f"{tau_ret:.2f} from {spin0:.2f} vs deployment {dep['tau_min']:.2f} (from 10)",
            order(tau_fast, dep["tau_min"], margin),
            "the paper gives neither tau nor the retrieval spin; true from beta'_0 = 3 (< 10), "
            f"but the mirror of Fig 7 (from {spin0:.2f}) "
            + ("needs longer" if tau_ret > dep["tau_min"] else "is also shorter"),
        ),
        _row(
            "Higher beta'_0 allows a shorter retrieval",
            "shorter",
            f"tau_min {tau_ret:.2f} at beta'_0 {spin0:.2f}; {tau_fast:.2f} at 3.0",
            order(tau_fast, tau_ret, margin),
            "bisection of tau",
        ),
        _row(
            "Spin after retrieval, Eq 63",
            f"{case['eq63_spin']:.3f}",
            f"{case['final_spin']:.3f}",
            close(case["final_spin"], case["eq63_spin"], 0.01 * (1 + case["eq63_spin"])),
            "mean beta'_1 over the orbit after the law ends",
        ),
    ]
    return rows


def claims_eccentricity(res: dict, cfg: StudyConfig) -> list[dict]:
    """Fig 10 and its caption."""
    cases = res["eccentricity"]["cases"]
    paper = {e: _by(cases, e=e, orbit_consistent=False) for e in ECCENTRICITIES}
    oc = {e: _by(cases, e=e, orbit_consistent=True) for e in ECCENTRICITIES}
    n = f"{cfg.stability_orbits:g} orbits"
    caption = res["eccentricity"]["caption_eta_06"]
    rows = [
        _row(
            "Fig 10: e = 0.001 stable",
            "stable",
            f"paper start {paper[1e-3]['verdict']}, orbit-consistent {oc[1e-3]['verdict']}",
            holds(paper[1e-3]["verdict"] == "taut"),
            n,
        ),
        _row(
            "Fig 10: e = 1e-4, beta' highest at apogee and lowest at perigee",
            "max 180 deg, min 0/360 deg",
            f"max {paper[1e-4]['beta_rate_max_deg']:.0f}, min "
            f"{paper[1e-4]['beta_rate_min_deg']:.0f} deg",
            holds(
                abs(paper[1e-4]["beta_rate_max_deg"] - 180) < PEAK_ANGLE_TOL_DEG
                and min(paper[1e-4]["beta_rate_min_deg"], 360 - paper[1e-4]["beta_rate_min_deg"])
                < PEAK_ANGLE_TOL_DEG
            ),
            "first orbit, paper start",
        ),
        _row(
            "Fig 10: e = 0.2 slackens the tethers",
            "slack",
            f"paper start {paper[0.2]['verdict']}, orbit-consistent {oc[0.2]['verdict']}",
            holds(paper[0.2]["verdict"] != "taut"),
            f"{n}; paper start: {paper[0.2]['stats']}; orbit-consistent: {oc[0.2]['stats']}. "
            "The paper's start (circular-orbit equilibrium placed at perigee) is what goes "
            "slack"
            + (
                " - started in the instantaneous equilibrium the formation stays taut"
                if oc[0.2]["verdict"] == "taut"
                else ""
            ),
        ),
        _row(
            "Fig 10 caption: eta'_0 = 0.6",
            "eta'_0 = 0.6",
            f"eta'_0 = 0.6 at e = 0: {caption}",
            holds_else_ambiguous(caption == "taut"),
            "the text says e = 0 to 0.001 is 'almost unaffected' (taut); "
            + (
                "with eta'_0 = 0.6 the e = 0 case stays taut, as the caption says"
                if caption == "taut"
                else f"with eta'_0 = 0.6 even the e = 0 case is {caption} (eta'_0 = 0.2 "
                "already is, Fig 4), contradicting the text: a typo for beta'_0 = 0.6 with "
                "eta'_0 = 0; runs here use eta'_0 = 0 and the paper's start"
            ),
        ),
    ]
    return rows


def claims(res: dict, cfg: StudyConfig) -> list[dict]:
    """Every quantitative claim of the paper, with computed values and verdicts."""
    return (
        claims_critical(res, cfg)
        + claims_spin(res, cfg)
        + claims_out_of_plane(res, cfg)
        + claims_length_and_stiffness(res, cfg)
        + claims_manoeuvres(res, cfg)
        + claims_eccentricity(res, cfg)
    )


def claims_markdown(rows: list[dict], cfg: StudyConfig) -> str:
    """The claims table in Markdown."""

    def cell(text: str) -> str:
        return str(text).replace("|", "\\|").replace("\n", " ")

    lines = [
        "# Paper claims vs this simulator",
        "",
        f"Run configuration: {cfg}",
        "",
        "| Claim | Paper | Computed | Verdict |",
        "|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {cell(r['claim'])} | {cell(r['paper'])} | {cell(r['computed'])} | "
            f"**{r['verdict']}**: {cell(r['evidence'])} |"
        )
    return "\n".join(lines) + "\n"
