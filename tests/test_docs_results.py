"""The docs' numbers of training results say what the shipped data say: the main job's
distribution over training seeds (``docs/figures/Deploy-v2/summary.json`` and
``seed_table.md``), the former recipes' seeds, the shipped agents' held-out records, the
decentralised runs' reports and the off-policy throughput record, as the README,
``docs/results.md``, ``docs/training.md``, ``docs/multiagent.md`` and
``docs/troubleshooting.md`` quote them (read by ``tests/docs_claims.py``). The docs' code,
configs, links and task descriptions: ``tests/test_docs.py``.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from tests.docs_claims import (
    DOCS,
    FIGURES,
    MAIN_ENV,
    NUMBER,
    README,
    ROOT,
    TARGET,
    WORST_SEED_FLOOR,
    bare,
    check_row,
    first_table,
    flat,
    load_json,
    main_job,
    pct,
    row_data,
    section,
    seed_facts,
    shipped,
    summary,
    table_lines,
    table_with,
)
from tether_env.envs.tasks import v2


def test_the_readme_main_job_distribution_is_the_summary():
    job = main_job()
    text = section(README, "## The main job over")
    assert f"over {job['n']} random seeds" in text
    (row,) = table_with(text, "median")
    assert f"over {job['n']} seeds" in row[next(iter(row))]
    assert (row["median"], row["worst"], row["best"], row["mean"]) == (
        job["median"],
        job["worst"],
        job["best"],
        job["mean"],
    )
    assert row["IQM [95 % CI]"] == job["iqm"] and row["seeds >= 95 %"] == job["reach"]
    record = shipped(MAIN_ENV, "ppo")
    prose = flat(text)
    for claim in (
        f"on {job['n']} training seeds drawn at random",
        f"on the same {job['episodes']} held-out episodes",
        f"the sine law succeeds in {job['sine']}, the smooth law in {job['smooth']} and the "
        f"damper in {job['damper']}",
        f"every seed beats the smooth law by {job['margin']}",
        f"range from {job['returns']} (the damper's {record['damper']['return_mean']:+.1f}, the "
        f"sine law's {record['sine_law']['return_mean']:.1f})",
        f"Of the {job['failures']} failures in {job['n']} x {job['episodes']} episodes, "
        f"{job['slack_early']} are slack in the first 20 control steps, {job['length']} a final "
        f"length out of tolerance and {job['slack_late']} slack later",
    ):
        assert claim in prose, claim
    assert job["all_lose"] and "loses to the damper" in prose
    # every percentage the section states is one of those computed
    allowed = {job[k] for k in ("median", "worst", "best", "mean", "sine", "smooth", "damper")}
    allowed |= {job["iqm"].split(" [")[0], pct(TARGET, 0)}
    for value in re.findall(r"\d+(?:\.\d+)? %", prose):
        assert value in allowed, value


def test_the_results_page_on_the_main_job_is_the_data():
    job = main_job()
    text = section(DOCS["results.md"], "### Deploy-v2 from scratch: the main job's recipe")
    table = table_lines(FIGURES / MAIN_ENV / "seed_table.md")
    assert table in text  # the per-seed table is the shipped one
    prose = flat(text)
    for claim in (
        f"Over the {job['n']} seeds (final models): **median {job['median']}, worst "
        f"{job['worst']} (seed {job['worst_seed']}), best {job['best']}**, mean "
        f"{job['mean_std']}, IQM {job['iqm']}",
        f"on at least {int(job['n']) - 1} of {job['n']}: **{job['target_verdict']} "
        f"({job['reach']})**",
        f"worst seed >= {pct(WORST_SEED_FLOOR, 0)}: {job['floor_verdict']}",
        f"({job['wall']} of training)",
        f"exact McNemar p from {job['p_range']}",
        f"Of the {job['failures']} failures in {int(job['n']) * int(job['episodes'])} episodes, "
        f"{job['slack_early']} are slack in the first 20 control steps, **{job['slack_late']} "
        f"slack later** and {job['length']} a final length {job['length_range']} off "
        f"({job['length_seeds']}); the mean first actions are {job['first_actions']}",
    ):
        assert claim in prose, claim
    assert job["all_lose"] and "every seed loses" in prose


def test_the_results_page_on_the_issue17_recipe_is_its_data():
    """The former main job's section (the issue-17 recipe): its per-seed table is
    ``figures/Deploy-v2/issue17/seed_table.md``, and its distribution, verdicts and failure
    counts (the worst length seed's failures by tether included) are computed from that table
    and its ``summary.json``."""
    directory = FIGURES / MAIN_ENV / "issue17"
    job = main_job(directory)
    text = section(DOCS["results.md"], "### Deploy-v2 from scratch: the issue-17 recipe")
    table = table_lines(directory / "seed_table.md")
    assert table in text
    earlier = load_json(FIGURES / MAIN_ENV / "pilots" / "constant_lr_3seeds_summary.json")
    former = [f"{100 * x:.1f}" for x in sorted(earlier["per_seed"]["success_rate"])]
    prose = flat(text)
    for claim in (
        f"Over the {job['n']} seeds (final models): **median {job['median']}, worst "
        f"{job['worst']} (seed {job['worst_seed']}), best {job['best']}**, mean "
        f"{job['mean_std']}, IQM {job['iqm']}",
        f"on at least {int(job['n']) - 1} of {job['n']}: **{job['target_verdict']} "
        f"({job['reach']})**; worst seed >= {pct(WORST_SEED_FLOOR, 0)}: {job['floor_verdict']}",
        f"({job['wall']} of training)",
        f"every seed loses on the same {job['episodes']} episodes (exact McNemar p from "
        f"{job['p_range']};",
        f"({len(former)} seeds: {', '.join(former)} %,",
        f"Of the {job['failures']} failures in {int(job['n']) * int(job['episodes'])} episodes, "
        f"**{job['slack_early']} are slack in the first 20 control steps**, {job['length']} a "
        f"final length {job['length_range']} off ({job['length_seeds']}; {job['length_top']}) "
        f"and {job['slack_late']} slack later; the mean first actions are {job['first_actions']}",
        f"{job['early_share']} of scenarios need ({job['slack_early']} of the "
        f"{int(job['n']) * int(job['episodes'])} episodes",
    ):
        assert claim in prose, claim
    assert job["all_lose"] and job["termination"] == "0"


def test_the_shipped_main_agent_is_the_judged_run_the_results_page_names():
    """The shipped Deploy-v2 ``ppo`` is one of the main job's judged runs, its record is that
    run's held-out success, and the results page says which."""
    judged = summary(MAIN_ENV)
    agent = shipped(MAIN_ENV, "ppo")
    seed = load_json(ROOT / "agents" / "pretrained" / MAIN_ENV / "ppo" / "run.json")["seed"]
    per_seed = dict(
        zip(
            [r.rsplit("/", 1)[-1] for r in judged["runs"]],
            judged["per_seed"]["success_rate"],
            strict=True,
        )
    )
    assert agent["summary"]["success_rate"] == per_seed[str(seed)]
    text = flat(section(DOCS["results.md"], "### Deploy-v2 from scratch: the main job's recipe"))
    success = pct(agent["summary"]["success_rate"])
    assert f"The shipped `ppo` is now seed {seed}'s final model ({success}" in text


def test_the_training_page_on_the_main_job_is_the_data():
    job = main_job()
    text = flat(section(DOCS["training.md"], "## The main job"))
    for claim in (
        f"over {job['n']} training seeds drawn at random",
        f"**median {job['median']}, worst {job['worst']}, best {job['best']}** (mean "
        f"{job['mean']}, IQM {job['iqm']}) against {job['sine_round']} for the sine law, "
        f"{job['smooth_round']} for the smooth open loop and {job['damper_round']} for the "
        f"damper; {job['reach']} seeds reach 95 %",
        f"Of the {job['failures']} failures over the {job['n']} x {job['episodes']} episodes, "
        f"{job['slack_early']} are slack in the first 20 control steps, {job['length']} a final "
        f"length {job['length_range']} off (tolerance 10 m; {job['length_seeds']}) and "
        f"{job['slack_late']} slack later",
        f"Returns per seed range from {job['returns']}",
        f"Training took {job['wall']} per seed",
    ):
        assert claim in text, claim
    agents = flat(section(DOCS["training.md"], "## Trained agents"))
    for claim in (
        f"reaches {job['worst'].removesuffix(' %')}-{job['best']} over {job['n']} random training",
        f"beats the smooth open loop by {job['margin']} on every seed",
        f"a final length {job['length_range']} off {job['length_of_n']}; "
        f"{job['length_top_short']})",
    ):
        assert claim in agents, claim
    assert f"p from {job['p_range']}" in agents and job["all_lose"]


def test_the_readme_retrieve_seeds_are_the_summary():
    facts = seed_facts(FIGURES / "Retrieve-v2" / "length_weight" / "summary.json")
    prose = flat(section(README, "## Tasks"))
    worst, best, iqm = facts["worst"], facts["best"], facts["iqm"].split(" [")[0]
    assert f"({facts['n']} random seeds: {worst.removesuffix(' %')}-{best}, IQM {iqm};" in prose


def test_the_agent_tables_of_the_training_page_are_the_shipped_results():
    page = DOCS["training.md"]
    checked = 0
    for heading in ("**Task v2, from scratch**", "**Task v1, from scratch**", "**Task v0"):
        for row in first_table(page, heading):
            data = row_data(bare(row["env"]), row)
            if data is not None:
                checked += check_row(row, *data[:2], bare(row["env"]), data[2])
    assert checked >= 40
    # the distributions over training seeds
    v2_rows = first_table(page, "**Task v2, from scratch**")
    job = main_job()
    (ten,) = [r for r in v2_rows if "random training seeds, main-job defaults" in r["policy"]]
    assert f"{job['n']} random training seeds" in ten["policy"]
    assert bare(ten["success [95 % CI]"]) == (
        f"median {job['median']}, worst {job['worst']}, IQM {job['iqm']}"
    )
    assert (ten["return"], ten["median ripple"]) == (job["returns"], job["ripple"])
    # the recipe before it, over its own seeds
    former = seed_facts(FIGURES / MAIN_ENV / "issue17" / "summary.json")
    (row17,) = [r for r in v2_rows if "the issue-17 recipe" in r["policy"]]
    assert f"{former['n']} random training seeds" in row17["policy"]
    assert row17["success [95 % CI]"] == (
        f"median {former['median']}, worst {former['worst']}, IQM {former['iqm']}"
    )
    assert row17["return"] == former["returns"]
    # Retrieve-v2's seeds of ppo.yml's recipe
    judged = seed_facts(FIGURES / "Retrieve-v2" / "length_weight" / "summary.json")
    (five,) = [r for r in v2_rows if "ppo.yml's recipe" in r["policy"]]
    assert f"{judged['n']} random training seeds" in five["policy"]
    assert five["success [95 % CI]"] == f"IQM {judged['iqm']}, worst {judged['worst']}"
    assert (five["return"], five["median ripple"]) == (judged["returns"], judged["ripple"])
    earlier = load_json(FIGURES / MAIN_ENV / "pilots" / "constant_lr_3seeds_summary.json")
    (three,) = [r for r in v2_rows if "earlier defaults" in r["policy"]]
    success, returns = (np.array(earlier["per_seed"][k]) for k in ("success_rate", "return_mean"))
    assert three["success [95 % CI]"] == (
        f"mean {pct(success.mean())}, min {pct(success.min())}, max {pct(success.max())}"
    )
    assert three["return"] == f"{returns.min():.1f} to {returns.max():.1f}"
    assert f"{len(success)} seeds of the earlier defaults" in three["policy"]


def test_the_returns_the_v2_module_quotes_are_the_shipped_record():
    record = shipped(MAIN_ENV, "ppo")
    doc = flat(v2.__doc__)
    assert f"sine law {record['sine_law']['return_mean']:.0f}" in doc
    assert f"damper {record['damper']['return_mean']:+.1f}" in doc


@pytest.mark.parametrize("short", ["Deploy-v1", "Deploy-v2"])
def test_the_mean_success_the_limitations_quote_is_the_seeds_mean(short):
    s = summary(short)
    success = np.array(s["per_seed"]["success_rate"])
    limitations = flat(section(DOCS["troubleshooting.md"], "## Known limitations"))
    quotes = re.findall(rf"({NUMBER}) % over (\d+)(?: training seeds)? on {short}\b", limitations)
    assert quotes, limitations[:200]
    for value, n in quotes:
        assert (value, int(n)) == (f"{100 * success.mean():.1f}", len(success))
    if short == MAIN_ENV:
        assert f"worst seed {pct(success.min())}" in limitations


def test_the_decentralised_ppo_numbers_are_its_runs_reports():
    """The README's and multiagent page's decentralised seeds (92.0, 9.5, 94.5 %), the central
    median beside them, and the shipped agent's record, from the committed reports."""
    import json

    runs = sorted((ROOT / "docs/figures/Deploy-v2/decentralised").glob("dec_dep_*.results.json"))
    rates = [json.loads(p.read_text())["success_rate"] for p in runs]
    seeds = ", ".join(f"{100 * r:.1f}" for r in rates[:-1]) + f" and {100 * rates[-1]:.1f} %"
    # the decentralised runs used the issue-17 recipe: the central median beside them is its own
    central = json.loads((ROOT / "docs/figures/Deploy-v2/issue17/summary.json").read_text())
    median = 100 * float(np.median(central["per_seed"]["success_rate"]))
    shipped = ROOT / "agents/pretrained/Deploy-v2/decentralised_ppo/results.json"
    record = json.loads(shipped.read_text())["summary"]["success_rate"]
    readme = " ".join(README.split())
    assert f"scored {seeds}" in readme
    assert f"median: {median:.1f} %" in readme or f"median {median:.1f} %" in readme
    assert max(rates) == record
    page = " ".join((ROOT / "docs/multiagent.md").read_text().split())
    assert ", ".join(f"{100 * r:.1f} %" for r in rates) in page
    assert f"median {median:.1f} %" in page and f"{100 * record:.1f} % against" in page


def test_the_decentralised_retrieve_numbers_are_its_runs_reports():
    """The README's and multiagent page's decentralised Retrieve-v2 seeds, the central PPO and
    damper beside them, and the shipped agent's record, from the committed reports."""
    import json

    base = ROOT / "docs/figures/Retrieve-v2"
    runs = sorted((base / "decentralised").glob("dec_ret_*.results.json"))
    rates = [json.loads(p.read_text())["success_rate"] for p in runs]
    assert len(rates) >= 3
    seeds = ", ".join(f"{100 * r:.1f}" for r in rates[:-1]) + f" and {100 * rates[-1]:.1f} %"
    central = json.loads((base / "length_weight" / "summary.json").read_text())
    success = central["per_seed"]["success_rate"]
    damper = central["baselines"]["shaping + damper"]
    shipped = ROOT / "agents/pretrained/Retrieve-v2/decentralised_ppo/results.json"
    record = json.loads(shipped.read_text())["summary"]["success_rate"]
    readme = " ".join(README.split())
    assert f"{seeds}, above the central damper's {100 * damper:.1f} %" in readme
    assert f"central PPO's {100 * min(success):.1f}-{100 * max(success):.1f} %" in readme
    assert max(rates) == record and min(rates) > damper
    page = " ".join((ROOT / "docs/multiagent.md").read_text().split())
    assert " | " + ", ".join(f"{100 * r:.1f} %" for r in rates) + " | " in page
    assert f"{100 * min(success):.1f} % to {100 * max(success):.1f} %" in page
    assert f"{100 * record:.1f} % against the per-satellite sine law's 0 %" in page


def test_the_results_page_decentralised_table_is_the_runs_reports():
    """docs/results.md's decentralised rows: each seed's success and failure classes from the
    committed run reports, for both tasks."""
    import json

    text = section(DOCS["results.md"], "### Decentralised control against the central agent")
    rows = table_with(text, "training seeds")
    for short, prefix in (("Deploy-v2", "dec_dep"), ("Retrieve-v2", "dec_ret")):
        runs = sorted((FIGURES / short / "decentralised").glob(f"{prefix}_*.results.json"))
        reports = [json.loads(p.read_text()) for p in runs]
        (row,) = [r for r in rows if r["task"] == short and "decentralised PPO" in r["policy"]]
        assert row["success"] == ", ".join(pct(r["success_rate"]) for r in reports)
        counts = [r["failure_taxonomy"]["counts"] for r in reports]
        assert row["failures"] == "; ".join(
            f"{c['slack_early']} / {c['slack_late']} / {c['length']}" for c in counts
        )
        assert all(c["termination"] == 0 for c in counts)


def test_the_offpolicy_throughput_the_training_page_quotes_is_the_benchmarks_record():
    """Each row of the off-policy throughput table is its learner's repeats in the record that
    ``benchmarks/offpolicy_throughput.py --out`` wrote, the load the text describes is the
    record's, and the verdict on SBX's SAC (and the default backend) follows from it."""
    from agents.learners import default_backend

    record = load_json(FIGURES / MAIN_ENV / "offpolicy_throughput.json")
    learners = record["learners"]
    text = section(DOCS["training.md"], "## Off-policy learners (SAC, TQC, CrossQ)")
    rows = table_with(text, "learner")
    assert [bare(r["learner"]) for r in rows] == list(learners)
    columns = {
        "env steps/s": ("env_steps_per_s", ",.0f"),
        "CPU s / wall s": ("cpu_per_wall", ".2f"),
        "ratio to SB3 SAC": ("ratio_to_sb3_sac", ".2f"),
        "env steps / CPU s": ("env_steps_per_cpu_s", ",.0f"),
        "CPU ratio to SB3 SAC": ("cpu_ratio_to_sb3_sac", ".2f"),
    }
    for row in rows:
        data = learners[bare(row["learner"])]
        for column, (key, spec) in columns.items():
            assert row[column] == ", ".join(format(x, spec) for x in data[key]), (row, column)
    prose = flat(text)
    assert f"({record['date']}, `{record['command']}`)" in prose
    busy = np.array([data["cpu_per_wall"] for data in learners.values()])  # (learners, repeats)
    assert f"({busy[:, 1].min():.2f}-{busy[:, 1].max():.2f} CPU s per wall s)" in prose
    shared = busy[2:, 0]  # repeat 1 from TQC on
    assert f"from TQC on ({shared.min():.2f}-{shared.max():.2f} CPU s per wall s)" in prose
    sbx = learners["sac:sbx"]
    faster = min(sbx["ratio_to_sb3_sac"]) > 1 and min(sbx["cpu_ratio_to_sb3_sac"]) > 1
    verdict = "SBX's SAC is faster than SB3's here" if faster else "SBX's SAC is not faster"
    assert verdict in prose
    assert default_backend("sac") == "sb3" and "sb3 stays the default backend" in prose
    wide = [data for name, data in learners.items() if name.endswith("crossq_wide.yml")][0]
    cost = np.array(learners["crossq:sbx"]["env_steps_per_cpu_s"]) / wide["env_steps_per_cpu_s"]
    assert "costs about ten times CrossQ per env step" in prose and np.all(np.abs(cost - 10) < 3)


@pytest.mark.parametrize("short", ["Deploy-v2", "Retrieve-v2"])
def test_the_results_page_baseline_table_is_train_compares_record(short):
    """docs/results.md's baseline table of each task is ``python -m train.compare``'s table, whose
    learner rows follow from its ``compare.json``; the prose's budgets, wall-clock and PPO's
    EvalCallback success at the off-policy budget come from that record."""
    from train.reporting.compare import row
    from train.reporting.tables import markdown_table

    directory = FIGURES / short / "baseline_table"
    groups = load_json(directory / "compare.json")
    table = table_lines(directory / "compare.md").splitlines()
    page = section(DOCS["results.md"], "### The baseline table")
    text = section(page, f"#### {short}")
    for group in groups:
        assert markdown_table(["x"] * 10, [row(group)]).splitlines()[-1] in table
    assert all(line in text for line in table)
    assert [g["label"] for g in groups] == ["ppo", "sac (SBX)", "tqc (SBX)"]
    ppo, *offpolicy = groups
    assert all(g["from_scratch"] for g in groups) and len(ppo["seeds"]) >= 5
    assert all(len(g["seeds"]) >= 3 for g in offpolicy)
    budget = {b for g in offpolicy for b in g["budget_env_steps"]}
    (steps,) = budget
    curve = ppo["curve"]
    at = curve["success_pct"][curve["env_steps"].index(steps)]
    prose = flat(text)
    assert f"PPO's EvalCallback success at {steps:,} env steps is {at:.1f} %" in prose
    fastest = min(min(g["train_wall_s"]) for g in offpolicy) / 60
    assert f"{max(ppo['train_wall_s']) / 60:.1f} min" in prose and f"{fastest:.1f} min" in prose
    best = max(max(g["summary"]["per_seed"]["success_rate"]) for g in offpolicy)
    assert f"best off-policy seed: {pct(best)}" in prose


def test_the_retrieve_stiff_residual_claims_are_its_paired_record():
    """README's and results.md's RetrieveStiff-v2 residual numbers: the shipped agent's 200
    held-out record and the 1000 paired episodes' exact McNemar record."""
    from tests.docs_claims import p_value

    paired = load_json(FIGURES / "RetrieveStiff-v2/residual/paired_1000/paired.json")["paired"]
    record = shipped("RetrieveStiff-v2", "residual_ppo")["summary"]
    gap = 100 * (paired["success_b"] - paired["success_a"])
    assert paired["n"] == 1000 and 0 < gap < 2  # within item 4's 0.02, below the damper
    readme = flat(README)
    cell = re.escape(
        f"; {pct(record['success_rate'])} (`residual_ppo`, a correction on the damper) |"
    )
    # the cell: the from-scratch ars (the best since the twelfth session), then the residual
    assert re.search(r"\| [\d.]+ % \(`ars`, from scratch\)" + cell, README)
    assert f"{gap:.1f} points below the damper on {paired['n']} paired episodes" in readme
    assert f"(p = {p_value(paired['p_value'])})" in readme
    page = flat(DOCS["results.md"])
    assert f"**{pct(paired['success_a'])} against the damper's {pct(paired['success_b'])}**" in page
    assert (
        f"{paired['only_a']} episodes only the agent wins against {paired['only_b']} only the "
        f"damper wins, exact McNemar p = {p_value(paired['p_value'])}" in page
    )
