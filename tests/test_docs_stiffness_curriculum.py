"""docs/results.md's section on the stiffness curriculum, against its committed records: the
control-precision studies at C = 1e6, 1e7 and 1e8 (``figures/<task>/control_precision*/``), each
pilot's config, held-out report, EvalCallback history and training curve, and the checkpoint
ladder (``figures/<task>/stiffness_curriculum*/``)."""

from __future__ import annotations

import json
import math

import yaml

from tests.docs_claims import DOCS, FIGURES, README, flat, section

HEADING = "### The stiff tasks with a curriculum in stiffness"
STIFF = ("DeployStiff-v2", "RetrieveStiff-v2")
NOISES = (0.0, 1e-3, 3e-3, 1e-2, 3e-2)
STUDIES = (("control_precision_c1e6", "1e6"), ("control_precision_c1e7", "1e7"))
STUDIES += (("control_precision", "1e8"),)
# (task, directory) of each pilot, in the page's order
PILOTS = (
    ("DeployStiff-v2", "stiffness_curriculum_pilot"),
    ("DeployStiff-v2", "stiffness_curriculum_sqrt_pilot"),
    ("DeployStiff-v2", "stiffness_curriculum_slow_pilot"),
    ("DeployStiff-v2", "stiffness_curriculum_slow_lr_pilot"),
    ("DeployStiff-v2", "stiffness_curriculum_slow_lr_freestart_pilot"),
    ("DeployStiff-v2", "stiffness_curriculum_slow_freestart_pilot"),
    ("RetrieveStiff-v2", "stiffness_curriculum_pilot"),
    ("RetrieveStiff-v2", "stiffness_curriculum_1e7_pilot"),
)


def body() -> str:
    page = DOCS["results.md"]
    heading = next(line for line in page.splitlines() if line.startswith(HEADING))
    return section(page, heading)


def record(task: str, *parts: str):
    return json.loads(FIGURES.joinpath(task, *parts).read_text())


def tolerance_rows() -> list[str]:
    rows = []
    for task in STIFF:
        for law in ("smooth", "damper"):
            for directory, label in STUDIES:
                rec = record(task, directory, "results.json")
                assert rec.get("stiffness_m", 1e8) == float(label)
                # the action held for one step (k = 1): the hold rows carry sigma 0 too
                rates = {
                    (r["law"], r["noise"]): r["success_rate"] for r in rec["rows"] if r["hold"] == 1
                }
                cells = [
                    f"{100 * rates[(law, s)]:.0f} %" if (law, s) in rates else "-" for s in NOISES
                ]
                rows.append(f"| {task} | {law} | {label} | " + " | ".join(cells) + " |")
    return rows


def sci(value: float) -> str:
    """1e6 -> '1e6', 5805220 -> '5.8e6'."""
    exponent = math.floor(math.log10(value))
    mantissa = value / 10**exponent
    return (
        f"{mantissa:.0f}e{exponent}"
        if round(mantissa, 1) == round(mantissa)
        else (f"{mantissa:.1f}e{exponent}")
    )


def curriculum_text(spec: dict) -> str:
    caps = ", ".join(f"{name} {cap:g}" for name, cap in spec.get("log_std_caps", {}).items())
    start, begin, end = sci(float(spec["start"])), spec["begin"] / 1e6, spec["end"] / 1e6
    text = (
        f"C {start} to {begin:g}M, to 1e8 by {end:g}M; "
        f"caps {caps}, p = {spec.get('std_exponent', 1.0):g}"
    )
    q = spec.get("lr_exponent", 0.0)
    return text + (f"; learning rate x (start / C)^{q:g}" if q else "")


def final_report(task: str, pilot: str) -> tuple[str, str, str] | None:
    """(final success, best success, final return) of the pilot's held-out report, if it ran."""
    path = FIGURES / task / pilot / "results.md"
    if not path.is_file():
        return None
    lines = path.read_text().splitlines()

    def cells(label: str) -> list[str]:
        row = next(line for line in lines if line.startswith(f"| ppo ({label}) |"))
        return [c.strip() for c in row.strip("|").split("|")]

    final, best = cells("final model"), cells("EvalCallback best")
    return final[1].split(" [")[0], best[1].split(" [")[0], f"{float(final[2].split(' ± ')[0]):.0f}"


def training_text(task: str, pilot: str) -> str:
    curve = record(task, pilot, "training.json")
    returns, stiffness = curve["rollout/ep_rew_mean"], curve["train/stiffness_m"]

    def c_at(step: int) -> float:
        return max((s for s in stiffness if s[0] <= step), key=lambda s: s[0])[1]

    first, last = returns[0], returns[-1]
    best = max(returns, key=lambda r: r[1])
    parts = [f"{first[1]:.0f} at {first[0] / 1e6:.2f}M"]
    if best not in (first, last):
        parts.append(f"best {best[1]:.0f} at {best[0] / 1e6:.2f}M (C = {sci(c_at(best[0]))})")
    parts.append(f"{last[1]:.0f} at {last[0] / 1e6:.2f}M (C = {sci(c_at(last[0]))})")
    wins = max(curve["rollout/success_rate"], key=lambda r: r[1])
    won = (
        "none"
        if wins[1] == 0
        else (f"{100 * wins[1]:.0f} % at {wins[0] / 1e6:.2f}M (C = {sci(c_at(wins[0]))})")
    )
    return ", ".join(parts) + f" | {won}"


def pilot_rows() -> list[str]:
    rows = []
    for task, pilot in PILOTS:
        config = yaml.safe_load((FIGURES / task / pilot / "config.yml").read_text())
        hp = config["hyperparams"]
        report = final_report(task, pilot)
        if report is None:
            stopped = record(task, pilot, "training.json")["stopped_at_timesteps"]
            budget = f"stopped at {stopped / 1e6:.2f}M of {hp['n_timesteps'] / 1e6:g}M"
            outcome = "- | -"
        else:
            budget = f"{hp['n_timesteps'] / 1e6:g}M"
            outcome = f"{report[0]} / {report[1]} | {report[2]}"
        rows.append(
            f"| {task} | `{pilot}/` | {curriculum_text(hp['stiffness_curriculum'])} | {budget} "
            f"| {outcome} | {training_text(task, pilot)} |"
        )
    return rows


def ladder_rows() -> list[str]:
    rows = []
    for task, pilot in PILOTS:
        path = FIGURES / task / pilot / "checkpoint_ladder.json"
        if not path.is_file():
            continue
        for r in json.loads(path.read_text()):
            failures = ", ".join(f"{k} {v}" for k, v in r["failures"].items() if v)
            rows.append(
                f"| {task} | `{pilot}/` | {r['steps'] / 1e6:g}M | {sci(r['stiffness_m'])} | "
                f"{100 * r['success_rate']:.0f} % | {r['slack_fraction_mean']:.4f} | {failures} |"
            )
    return rows


def test_the_tolerance_table_is_the_three_studies():
    text = body()
    for row in tolerance_rows():
        assert row in text, row


def test_every_pilot_row_is_its_config_report_and_training_curve():
    text = body()
    for row in pilot_rows():
        assert row in text, row


def test_the_checkpoint_ladder_table_is_its_records():
    rows = ladder_rows()
    assert len(rows) >= 8
    text = body()
    for row in rows:
        assert row in text, row


def test_the_sentences_are_the_records():
    text = flat(body())
    deploy = {
        label: {
            (r["law"], r["noise"]): r["success_rate"]
            for r in record("DeployStiff-v2", d, "results.json")["rows"]
            if r["hold"] == 1
        }
        for d, label in STUDIES
    }
    survives = (
        f"the damper survives σ = 3e-2 at C = 1e6 ({100 * deploy['1e6'][('damper', 3e-2)]:.0f} %), "
        f"3e-3 at 1e7 ({100 * deploy['1e7'][('damper', 3e-3)]:.0f} %) and 3e-4 at 1e8 "
        f"({100 * deploy['1e8'][('damper', 3e-4)]:.0f} %"
    )
    assert survives in text
    slow = record("DeployStiff-v2", "stiffness_curriculum_slow_pilot", "checkpoint_ladder.json")
    soft = next(r for r in slow if r["steps"] == 2_000_000 and r["stiffness_m"] == 1e6)
    assert sum(soft["failures"].values()) == soft["failures"]["length"]  # length misses only
    assert (
        f"2M checkpoint has slack fraction {soft['slack_fraction_mean']:.4f} and misses the final "
        f"lengths in {soft['failures']['length']} of 50 episodes "
        f"({100 * soft['success_rate']:.0f} % succeed)"
    ) in text
    curve = record("DeployStiff-v2", "stiffness_curriculum_slow_pilot", "training.json")
    step, won = max(curve["rollout/success_rate"], key=lambda r: r[1])
    c_then = max((c for c in curve["train/stiffness_m"] if c[0] <= step), key=lambda c: c[0])[1]
    assert f"{100 * won:.0f} % of its training episodes succeed at C = {sci(c_then)}" in text
    ten = next(r for r in slow if r["steps"] == 6_000_000 and r["stiffness_m"] < 1e8)
    assert sci(ten["stiffness_m"]) == "1e7"
    early = ten["failures"]["slack_early"]
    assert f"({early} of 50 in the first 20 steps)" in text
    first = record("DeployStiff-v2", "stiffness_curriculum_pilot", "checkpoint_ladder.json")
    lost = next(r for r in first if r["steps"] == 4_000_000 and r["stiffness_m"] < 1e8)
    assert lost["failures"]["slack_early"] == 50
    assert f"by C = {sci(lost['stiffness_m'])} every episode is slack in its first 20 steps" in text
    for task, pilot in PILOTS:  # every final model that ran to its budget: 0 % on the task
        report = final_report(task, pilot)
        assert report is None or report[0] == "0.0 %", (task, pilot)
    retrieve = record("RetrieveStiff-v2", "stiffness_curriculum_pilot", "training.json")
    returns = retrieve["rollout/ep_rew_mean"]
    best = max(returns, key=lambda r: r[1])
    assert f"fell from {best[1]:.0f} to {returns[-1][1]:.0f} over 2M steps" in text
    rungs = record("RetrieveStiff-v2", "stiffness_curriculum_pilot", "checkpoint_ladder.json")
    soft_slack = sorted(r["slack_fraction_mean"] for r in rungs if r["stiffness_m"] == 1e6)
    assert f"slacken in {100 * soft_slack[0]:.0f}-{100 * soft_slack[-1]:.0f} % of substeps" in text


def test_the_start_paragraph_is_the_reports_and_the_physics():
    """The final models' first actions, and the stretch and payout numbers, computed."""
    import re

    import gymnasium as gym
    import numpy as np

    from tether_env.physics.steady_strain import mean_equal_mass_tension

    text = flat(body())
    step0, step1 = [], []
    for task, pilot in PILOTS:
        path = FIGURES / task / pilot / "results.md"
        if task != "DeployStiff-v2" or not path.is_file():
            continue
        row = next(
            line
            for line in path.read_text().splitlines()
            if line.startswith("| ppo (final model) | (")
        )
        cells = [[float(x) for x in re.findall(r"[-+]\d+\.\d+", c)] for c in row.split("|")[2:4]]
        step0 += cells[0]
        step1 += cells[1]
    assert max(abs(a) for a in step0) <= 0.08 and "within 0.08 of 0" in text
    assert f"(-{-max(step1):.2f} to -{-min(step1):.2f})" in text
    env = gym.make("tether_env/DeployStiff-v2")
    scenario = env.reset(seed=2_000_000)[1]["scenario"]
    kbar = mean_equal_mass_tension(np.array([scenario.spin_rate]), np.array([1.0]))[0]
    stretch = {c: kbar * 500.0**2 / c for c in (1e6, 1e8)}  # eps_bar l at l = 500 m
    payout = 500.0 * (math.pi / 2) / (2 * math.pi * scenario.duration_orbits) * math.radians(0.1)
    assert f"spin {scenario.spin_rate:.1f}" in text
    assert f"pays out ~{100 * payout:.0f} cm, within a stretch of ~{stretch[1e6]:.1f} m" in text
    assert f"at 1e8 the stretch is ~{100 * stretch[1e8]:.1f} cm, a twentieth" in text
    assert 15 < payout / stretch[1e8] < 25


def test_the_readme_sentence_is_the_slow_pilots_curve():
    curve = record("DeployStiff-v2", "stiffness_curriculum_slow_pilot", "training.json")
    step, won = max(curve["rollout/success_rate"], key=lambda r: r[1])
    c_then = max((c for c in curve["train/stiffness_m"] if c[0] <= step), key=lambda c: c[0])[1]
    readme = flat(README)
    assert f"({100 * won:.0f} % of its training episodes succeed at C = {sci(c_then)} m)" in readme


TRANSFER = ("1e6", "3e6", "1e7", "3e7", "1e8")


def transfer_rates() -> str:
    """'22 % at C = 1e6, 25 % at 3e6, ... and 0 % at 3e7 and 1e8' from the five reports."""
    rates = []
    for c in TRANSFER:
        rec = record("DeployStiff-v2", "deploy_v2_ppo_transfer", f"c{c}", "results.json")
        assert rec["env_kwargs"] == {"stiffness_m": float(c)} and rec["episodes"] == 32
        agent = next(k for k in rec["summaries"] if k.startswith("ppo (from scratch"))
        rates.append(f"{100 * rec['summaries'][agent]['success_rate']:.0f} %")
    # runs of equal rates at the end are written once: "0 % at 3e7 and 1e8"
    tail = len(rates) - 1
    while tail > 0 and rates[tail - 1] == rates[-1]:
        tail -= 1
    pairs = list(zip(rates, TRANSFER, strict=True))[:tail]
    head = [f"{r} at {'C = ' if i == 0 else ''}{c}" for i, (r, c) in enumerate(pairs)]
    last = f"{rates[-1]} at " + " and ".join(TRANSFER[tail:])
    return ", ".join(head) + " and " + last if head else last


def test_the_transfer_sentence_is_the_five_reports():
    assert f"acting every 0.1 deg scores {transfer_rates()} (32 held-out" in flat(body())


def test_the_soft_stage_alone_is_its_record():
    directory = "soft_only_1e6_pilot"
    config = yaml.safe_load((FIGURES / "DeployStiff-v2" / directory / "config.yml").read_text())
    hp = config["hyperparams"]
    assert hp["env_kwargs"]["stiffness_m"] == 1e6 and "stiffness_curriculum" not in hp
    assert hp["n_timesteps"] == 10_000_000
    history = record("DeployStiff-v2", directory, "evaluations.json")
    assert history["timesteps"][-1] == 10_000_000
    best, last = max(history["success_rate"]), history["success_rate"][-1]
    text = flat(body())
    assert (
        f"reaches an EvalCallback success of {100 * best:.0f} % of 16 episodes at best "
        f"({100 * last:.0f} % at 10M)"
    ) in text
    soft = record("DeployStiff-v2", "control_precision_c1e6", "results.json")["rows"]
    rates = {(r["law"], r["noise"]): r["success_rate"] for r in soft if r["hold"] == 1}
    assert (
        f"the smooth law scores {100 * rates[('smooth', 0.0)]:.0f} % and the damper "
        f"{100 * rates[('damper', 0.0)]:.0f} % on that tether"
    ) in text


def test_the_slow_pilot_and_its_learning_rate_variant_are_one_run_until_the_ramp():
    """Determinism across runs: the same settings up to 3M steps, the same training returns."""

    def curve(pilot: str) -> dict:
        returns = record("DeployStiff-v2", pilot, "training.json")["rollout/ep_rew_mean"]
        return {step: value for step, value in returns}

    slow = curve("stiffness_curriculum_slow_pilot")
    lr = curve("stiffness_curriculum_slow_lr_pilot")
    before = [step for step in slow if step in lr and step <= 3_000_000]
    assert len(before) > 100 and all(slow[s] == lr[s] for s in before)
    assert any(slow[s] != lr[s] for s in slow if s in lr and s > 3_000_000)
    assert "learning-rate variant agree to the digit until 3M steps" in flat(body())
