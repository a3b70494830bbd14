"""docs/results.md's section on ARS with the tethers' weights tied, against its records: the
tied fits of the damper, the two seeds' configs, EvalCallback histories, reports and wall
times (``figures/DeployStiff-v2/ars/tied_seed<S>/``), the held-out paired record and the shipped
agent, and the README's claims."""

from __future__ import annotations

import json

import yaml

from tests.docs_claims import FIGURES, flat
from tests.test_docs_ars import TASKS, ars_dir, body, record_row, rows

TIED = "### ARS with the tethers' weights tied"
STIFF_D = "DeployStiff-v2"


def tied_body() -> str:
    return body(TIED)


def tied_rows(label: str) -> list[list[str]]:
    return rows(label, TIED)


def recipe_entry(task: str) -> dict:
    """``ars.yml``'s entry for ``task`` over its default, as a run's config.yml records it."""
    recipe = yaml.safe_load((FIGURES.parent.parent / "train/hyperparams/ars.yml").read_text())
    return {**recipe["default"], **recipe[f"tether_env/{task}"], "backend": "sb3"}


def check_seed_row(task: str, cells: list[str], picks: tuple[str, ...], commit: str):
    """A seed row's EvalCallback successes at ``picks`` (cell 1), held-out final / best (cell 3)
    and wall time (cell 4) against the run's records; the run's evaluations, index by step
    label and hyperparameters returned for the row's other cells."""
    path = ars_dir(task) / f"tied_seed{cells[0]}"
    history = json.loads((path / "evaluations.json").read_text())
    index = {f"{t / 1e6:.1f}M": i for i, t in enumerate(history["timesteps"])}
    success = [f"{100 * history['success_rate'][index[p]]:.0f} %" for p in picks]
    assert cells[1] == ", ".join(success), cells[0]
    report = (path / "results.md").read_text()
    final = record_row(report, "ars (final model)")[1].split(" [")[0]
    best = record_row(report, "ars (EvalCallback best)")[1].split(" [")[0]
    assert cells[3] == f"{final} / {best}", cells[0]
    run = json.loads((path / "run.json").read_text())
    assert cells[4] == f"{run['train_wall_s'] / 60:.0f} min", cells[0]
    assert run["git"]["commit"].startswith(commit) and run["from_scratch"], cells[0]
    assert f"run at {commit}" in flat(tied_body())
    hp = yaml.safe_load((path / "config.yml").read_text())["hyperparams"]
    return history, index, hp


def held_out(task: str, seed: str):
    """The paired record of a seed's 200 held-out episodes: (paired, summaries)."""
    path = ars_dir(task) / f"tied_seed{seed}" / "heldout"
    paired = json.loads((path / "paired.json").read_text())["paired"]
    return paired, json.loads((path / "results.json").read_text())["summaries"]


def test_the_tied_fit_table_is_its_records():
    for task in TASKS:
        (cells,) = tied_rows(task)
        record = (ars_dir(task) / "linear_fit_noise_0.02_tied.md").read_text()
        assert "--fit-damper 0.02 --tied --episodes 100" in record.splitlines()[0]
        assert record_row(record, "shaping + damper")[1] == cells[1]
        assert record_row(record, "linear fit of the damper (120 parameters)")[1] == cells[2]
        tied = "tied linear fit (22 parameters; ARS's tied_groups: tethers)"
        assert record_row(record, tied)[1] == cells[3]


def test_the_tied_seed_table_is_its_evaluations_reports_configs_and_wall_times():
    from agents.ars_directions import tether_groups
    from tether_env.envs.sb3 import TetherSB3VecEnv

    entry = recipe_entry(STIFF_D)
    assert entry.pop("tied_groups") == "tethers"
    groups = tether_groups(TetherSB3VecEnv(f"tether_env/{STIFF_D}", num_envs=1, seed=0).task)
    picks = ("5.8M", "11.5M", "17.3M", "23.1M", "28.8M", "46.1M")
    table = tied_rows("11") + tied_rows("694842")
    assert [cells[0] for cells in table] == ["11", "694842"]
    for cells in table:
        history, index, hp = check_seed_row(STIFF_D, cells, picks, "481abc3")
        returns = [f"{history['mean_return'][index[p]]:.1f}" for p in ("28.8M", "46.1M")]
        assert cells[2] == ", ".join(returns), cells[0]
        assert hp.pop("tied_groups") == groups  # the explicit list is what tethers resolves to
        assert hp == entry, cells[0]
        used = yaml.safe_load((ars_dir(STIFF_D) / f"tied_seed{cells[0]}" / "tied.yml").read_text())
        assert used["default"]["tied_groups"] == groups


def test_the_tied_prose_is_its_records():
    text = flat(tied_body())
    untied = json.loads((ars_dir(STIFF_D) / "preserved_fix_pilot" / "evaluations.json").read_text())
    assert not any(untied["success_rate"]) and len(untied["timesteps"]) == 10
    i = [f"{t / 1e6:.1f}M" for t in untied["timesteps"]].index("28.8M")
    assert (
        f"ten evaluations to {untied['timesteps'][-1] / 1e6:.1f}M, {untied['mean_return'][i]:.1f}"
        in text
    )

    def early(name):
        curve = json.loads((ars_dir(STIFF_D) / name / "training.json").read_text())
        values = [v for s, v in curve["rollout/ep_rew_mean"] if 2e6 <= s <= 4e6]
        return f"{sum(values) / len(values):.1f}"

    assert (
        f"averages {early('preserved_fix_pilot')} untied and {early('tied_seed11')} and "
        f"{early('tied_seed694842')} tied" in text
    )
    errors = []
    for seed in ("11", "694842"):
        report = (ars_dir(STIFF_D) / f"tied_seed{seed}" / "results.md").read_text()
        errors.append(record_row(report, "ars (final model)")[6])
    assert f"The final-length error falls to {errors[0]} and {errors[1]} m" in text
    damper = record_row(
        (ars_dir(STIFF_D) / "tied_seed11" / "results.md").read_text(), "shaping + damper"
    )
    assert f"the damper scores {damper[2].split(' ')[0]} on the held-out seeds" in text


def test_the_tied_held_out_paragraph_is_its_paired_record_and_the_shipped_agent():
    from tests.docs_claims import p_value

    paired, summaries = held_out(STIFF_D, "694842")
    text = flat(tied_body())
    agent, smooth = summaries[paired["a"]], summaries[paired["b"]]
    damper = summaries["shaping + damper"]
    low, high = (100 * x for x in agent["success_ci95"])
    assert f"scores {100 * agent['success_rate']:.1f} % [{low:.1f}, {high:.1f}]" in text
    assert f"the smooth law {100 * smooth['success_rate']:.1f} %" in text
    assert f"the damper {100 * damper['success_rate']:.1f} %" in text
    assert f"in {paired['only_a']} episodes and only the smooth law in {paired['only_b']}" in text
    assert f"exact McNemar p = {p_value(paired['p_value'])}" in text
    counts = agent["failure_taxonomy"]["counts"]
    assert counts["slack_early"] == agent["failure_taxonomy"]["failures"]
    assert f"Its {counts['slack_early']} failures are slack in the first 20 steps" in text
    assert (
        f"the damper's ({agent['ripple_median']:.3f}; the smooth law's "
        f"{smooth['ripple_median']:.3f})" in text
    )
    assert (
        f"mean return {agent['return_mean']:.1f} against the damper's {damper['return_mean']:.1f}"
        in text
    )
    first = ", ".join(f"{a:+.3f}" for a in agent["mean_first_actions"][0])
    assert f"Its first actions ({first}) hold back less than the damper's " in text
    held = damper["mean_first_actions"]
    assert len({f"{a:.3f}" for a in held[0]}) == 1  # the same on each tether, to 3 places
    assert f"(-{abs(held[0][0]):.3f}, the same on each tether)" in text
    step2 = agent["mean_first_actions"][2][0], held[2][0]
    assert (
        f"by step 2 its actions are at {step2[0]:+.3f} against the damper's {step2[1]:+.3f}" in text
    )
    shipped_dir = FIGURES.parent.parent / "agents/pretrained" / STIFF_D / "ars"
    shipped = json.loads((shipped_dir / "results.json").read_text())
    assert shipped["summary"]["success_rate"] == agent["success_rate"]
    assert "--seed 694842" in (shipped_dir / "command.txt").read_text()
    readme_text = (FIGURES.parent.parent / "README.md").read_text()
    readme = flat(readme_text)
    assert f"; {100 * agent['success_rate']:.1f} % (`ars`, from scratch) |" in readme_text
    assert (
        f"scores {100 * agent['success_rate']:.1f} % on 200 held-out episodes, against the smooth "
        f"law's {100 * smooth['success_rate']:.1f} % (exact McNemar p = "
        f"{p_value(paired['p_value'])}) and the damper's {100 * damper['success_rate']:.1f} %"
        in readme
    )
    seed11 = record_row(
        (ars_dir(STIFF_D) / "tied_seed11" / "results.md").read_text(), "ars (final model)"
    )
    assert f"seed 11 scores {seed11[1].split(' [')[0]} on 100" in readme


STIFF_R = "RetrieveStiff-v2"
RETRIEVE_SEEDS = ("866665", "671225")


def test_the_retrieve_stiff_tied_rows_are_their_evaluations_reports_configs_and_wall_times():
    entry = recipe_entry(STIFF_R)
    assert entry == recipe_entry(STIFF_D)  # one recipe for both stiff tasks
    picks = ("5.8M", "11.5M", "17.3M", "23.1M", "28.8M", "34.6M", "46.1M")
    table = [cells for seed in RETRIEVE_SEEDS for cells in tied_rows(seed)]
    assert [cells[0] for cells in table] == list(RETRIEVE_SEEDS)
    for cells in table:
        history, index, hp = check_seed_row(STIFF_R, cells, picks, "07a5069")
        last = index["46.1M"]
        kinds = (("early", "slack_early"), ("later", "slack_late"), ("length", "length"))
        counts = {name: history[f"fail_{key}"][last] for name, key in kinds}
        failures = ", ".join(f"{name} {n}" for name, n in counts.items() if n) or "none"
        assert cells[2] == failures, cells[0]
        assert hp == entry, cells[0]  # tied_groups: tethers, as the entry


def test_the_retrieve_stiff_held_out_paragraph_is_its_paired_record_and_the_shipped_agent():
    from tests.docs_claims import p_value

    paired, summaries = held_out(STIFF_R, "866665")
    text = flat(tied_body())
    agent, damper = summaries[paired["a"]], summaries[paired["b"]]
    assert paired["b"] == "shaping + damper" and paired["n"] == 200
    smooth = summaries["smooth open loop (1 - cos)"]
    low, high = (100 * x for x in agent["success_ci95"])
    assert (
        f"Its final model scores {100 * agent['success_rate']:.1f} % [{low:.1f}, {high:.1f}] "
        f"against the damper's {100 * damper['success_rate']:.1f} % and the smooth law's "
        f"{100 * smooth['success_rate']:.1f} %" in text
    )
    old = json.loads(
        (ars_dir(STIFF_R) / "phase_stage_seed286705" / "shipped_results.json").read_text()
    )
    assert f"(the untied `ars`: {100 * old['summary']['success_rate']:.1f} %)" in text
    assert old["summary"]["success_rate"] < agent["success_rate"]  # the rule to replace it
    assert (
        f"Only the agent succeeds in {paired['only_a']} episodes and only the damper in "
        f"{paired['only_b']}: exact McNemar p = {p_value(paired['p_value'])}" in text
    )
    taxonomy = agent["failure_taxonomy"]
    assert taxonomy["counts"]["slack_early"] == taxonomy["failures"]
    damper_early = damper["failure_taxonomy"]["counts"]["slack_early"]
    assert f"Its {taxonomy['failures']} failures are all slack" in text
    assert f"against the damper's {damper_early}" in text
    shipped_dir = FIGURES.parent.parent / "agents/pretrained" / STIFF_R / "ars"
    shipped = json.loads((shipped_dir / "results.json").read_text())
    assert shipped["summary"]["success_rate"] == agent["success_rate"]
    assert "--seed 866665" in (shipped_dir / "command.txt").read_text()
    readme_text = (FIGURES.parent.parent / "README.md").read_text()
    readme = flat(readme_text)
    assert f"| {100 * agent['success_rate']:.1f} % (`ars`, from scratch); " in readme_text
    reports = [
        record_row(
            (ars_dir(STIFF_R) / f"tied_seed{s}" / "results.md").read_text(), "ars (final model)"
        )[1].split(" [")[0]
        for s in RETRIEVE_SEEDS
    ]
    held = record_row(
        (ars_dir(STIFF_R) / "tied_seed866665" / "results.md").read_text(), "shaping + damper"
    )[1].split(" [")[0]
    assert (
        f"two random seeds score {reports[0]} and {reports[1]} on 100 held-out episodes "
        f"(the damper {held})" in readme
    )
    assert (
        f"the shipped `ars` (seed 866665) {100 * agent['success_rate']:.1f} % against the damper's "
        f"{100 * damper['success_rate']:.1f} % on 200 (exact McNemar p = "
        f"{p_value(paired['p_value'])})" in readme
    )
