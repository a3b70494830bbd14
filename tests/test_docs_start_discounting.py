"""docs/results.md's section on the start under discounting, against its committed records: the
hold-path tables (``figures/<task>/hold_path/``: the task's weights, the training weights, the
training weights with ``shaping_gamma``) and each pilot's config, held-out report, EvalCallback
history and training curve."""

from __future__ import annotations

import json
import re

import yaml

from tests.docs_claims import DOCS, FIGURES, flat, section

HEADING = "### The start under discounting"
# task, the recipes' discount, the training configs' (final_length, collapse) weights
TASKS = (
    ("Deploy-v2", "0.995", (1500.0, 700.0)),
    ("Retrieve-v2", "0.995", (3000.0, 1200.0)),
    ("DeployStiff-v2", "0.9995", (1500.0, 700.0)),
    ("RetrieveStiff-v2", "0.9995", (3000.0, 1200.0)),
)
RECORDS = (("task", "the task's weights"), ("training", "training weights {w}"))
RECORDS += (("training_shaping_gamma", "training weights {w}, shaping_gamma = γ"),)
ALPHAS = ("0", "0.2", "0.4", "0.6", "0.8", "0.9", "1")
# (task, directory) of each pilot, in the page's order
PILOTS = (
    ("Deploy-v2", "shaping_gamma_pilot"),
    ("Retrieve-v2", "shaping_gamma_pilot"),
    ("DeployStiff-v2", "startstd_wide_shaping_gamma_pilot"),
    ("DeployStiff-v2", "stiffness_curriculum_slow_shaping_gamma_pilot"),
    ("DeployStiff-v2", "stiffness_curriculum_slow_shaping_gamma_widestart_pilot"),
    ("DeployStiff-v2", "stiffness_curriculum_slow_shaping_gamma_common_pilot"),
    ("RetrieveStiff-v2", "stiffness_curriculum_slow_shaping_gamma_widestart_pilot"),
)
# the soft pilots' training seeds: a judged seed of each task's recipe, and that run's row
JUDGED = {
    "Deploy-v2": (700747, FIGURES / "Deploy-v2" / "seed_table.md"),
    "Retrieve-v2": (88314, FIGURES / "Retrieve-v2" / "length_weight" / "seed_table.md"),
}


def body() -> str:
    page = DOCS["results.md"]
    heading = next(line for line in page.splitlines() if line.startswith(HEADING))
    return section(page, heading)


def hold_record(task: str, name: str) -> str:
    return FIGURES.joinpath(task, "hold_path", f"{name}.md").read_text()


def table_row(text: str, label: str) -> list[str]:
    line = next(row for row in text.splitlines() if row.startswith(f"| {label} |"))
    return [cell.strip() for cell in line.strip().strip("|").split("|")[1:]]


def discounted(task: str, gamma: str, name: str) -> tuple[list[float], list[str]]:
    """The γ row of a hold-path record: the discounted returns and the success cells."""
    cells = table_row(hold_record(task, name), f"hold, γ = {gamma}")
    returns = [float(cell.split(" (")[0]) for cell in cells]
    success = [cell.split("(")[1].rstrip(")").replace("%", " %") for cell in cells]
    return returns, success


def test_the_hold_records_are_the_commands_they_name():
    for task, gamma, (length, collapse) in TASKS:
        for name, _ in RECORDS:
            text = hold_record(task, name)
            command = text.splitlines()[0]
            assert f"--env tether_env/{task} --path hold --episodes 24 --gamma {gamma}" in command
            assert ("--reward final_length" in command) == name.startswith("training")
            if name.startswith("training"):
                assert f"--reward final_length={length:g} --reward collapse={collapse:g}" in command
                assert f"reward weights: final_length = {length}, collapse = {collapse}" in text
            assert (f"--reward shaping_gamma={gamma}" in command) == name.endswith("shaping_gamma")
            alphas = table_row(text, f"tether_env/{task}, path")
            assert alphas == [f"α = {a}" for a in ALPHAS]


def test_the_hold_table_is_the_records():
    text = body()
    for task, gamma, (length, collapse) in TASKS:
        _, success = discounted(task, gamma, "task")
        assert f"| {task} ({gamma}) | success | " + " | ".join(success) + " |" in text
        for name, label in RECORDS:
            returns, rec_success = discounted(task, gamma, name)
            assert rec_success == success  # the policy does not depend on the reward
            label = label.format(w=f"{length:g}, {collapse:g}")
            cells = " | ".join(f"{r:.1f}" for r in returns)
            assert f"| {task} ({gamma}) | {label} | {cells} |" in text, (task, name)


def test_the_claims_about_the_discounted_objective_hold():
    text = flat(body())
    deploy, success = discounted("Deploy-v2", "0.995", "training")
    assert deploy[-1] < deploy[0] and all(b <= a for a, b in zip(deploy, deploy[1:], strict=False))
    assert (
        f"on Deploy-v2 the discounted return falls from {deploy[0]:.1f} at α = 0 "
        f"({success[0]} success) to {deploy[-1]:.1f} at the damper ({success[-1]})" in text
    )
    retrieve, success = discounted("Retrieve-v2", "0.995", "training")
    assert retrieve[-1] < retrieve[0]
    assert (
        f"on Retrieve-v2 from {retrieve[0]:.1f} ({success[0]}) to {retrieve[-1]:.1f} "
        f"({success[-1]})" in text
    )
    task, _ = discounted("Deploy-v2", "0.995", "task")
    assert task[-1] < task[0]
    assert f"(Deploy-v2: {task[0]:.1f} to {task[-1]:.1f})" in text
    for name in ("DeployStiff-v2", "RetrieveStiff-v2"):  # the task's weights: a dip first
        own, _ = discounted(name, "0.9995", "task")
        assert own[1] < own[0] < own[-1]
    # lower at the damper than at none: Deploy-v2, Retrieve-v2, DeployStiff-v2; a dip on
    # RetrieveStiff-v2 (the docstring of task v2 and docs/tasks.md say so)
    stiff, _ = discounted("DeployStiff-v2", "0.9995", "training")
    assert stiff[-1] < stiff[0]
    rstiff, _ = discounted("RetrieveStiff-v2", "0.9995", "training")
    assert min(rstiff) < rstiff[0] < rstiff[-1]
    # shaping_gamma = γ: non-decreasing on three; Deploy-v2 flat (within 0.5) from α = 0.6
    for name, gamma, _ in TASKS:
        fixed, _ = discounted(name, gamma, "training_shaping_gamma")
        steps = [b - a for a, b in zip(fixed, fixed[1:], strict=False)]
        if name == "Deploy-v2":
            assert all(s >= 0 for s in steps[:3]) and max(fixed[3:]) - min(fixed[3:]) < 0.5
            flat_end = ", ".join(f"{r:.1f}" for r in fixed[4:])
            assert f"reaches {fixed[3]:.1f} at α = 0.6 and is flat from there: {flat_end})" in text
        else:
            assert all(s >= 0 for s in steps), name
    assert "rises along the hold path on all four tasks" in text
    # the undiscounted return rises along every hold path, with every reward: graded on
    # [0, 0.6]; non-decreasing, or (Deploy-v2) flat within 0.1 from alpha = 0.8
    assert "graded on [0, 0.6] in each; on Deploy-v2 flat within 0.1 from α = 0.8" in text
    for name, _, _ in TASKS:
        for record, _ in RECORDS:
            text_record = hold_record(name, record)
            rises = table_row(text_record, "hold: rises")[0]
            assert "graded on [0, 0.6] True" in rises, (name, record)
            returns = [float(c.split(" (")[0]) for c in table_row(text_record, "hold")]
            drops = [a - b for a, b in zip(returns, returns[1:], strict=False) if b < a]
            assert not drops or (name == "Deploy-v2" and max(drops) <= 0.1 + 1e-9), (name, record)
            assert not drops or max(returns[4:]) - min(returns[4:]) <= 0.1 + 1e-9


def report_rows(path) -> dict[str, list[str]]:
    """The policy rows of a report's success table and of its first-action table."""
    text = path.read_text()
    success = {}
    for line in text.split("| policy | success")[1].split("\n\n")[0].splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        success[cells[0]] = cells
    actions = {}
    for line in text.split("| policy | step 0 |")[1].strip().splitlines()[1:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        actions[cells[0]] = cells
    return {"success": success, "actions": actions}


def pilot_cells(task: str, directory: str) -> list[str]:
    """The budget, held-out, first-action, length-error and training-success cells of a pilot."""
    root = FIGURES / task / directory
    budget = yaml.safe_load(root.joinpath("hyperparams.yml").read_text())["default"]["n_timesteps"]
    curve = json.loads(root.joinpath("training.json").read_text())
    stopped = curve.get("stopped_at_timesteps")
    cells = [
        f"stopped at {stopped / 1e6:.2f}M of {budget / 1e6:g}M" if stopped else f"{budget / 1e6:g}M"
    ]
    if stopped:
        evals = json.loads(root.joinpath("evaluations.json").read_text())
        returns = evals["mean_return"]
        cells += [
            f"- (EvalCallback return {returns[0]:.0f} at 0.5M, {returns[-1]:.0f} at 2M)",
            "-",
            "-",
        ]
    else:
        rows = report_rows(root / "results.md")
        final, best = (
            rows["success"]["ppo (final model)"],
            rows["success"]["ppo (EvalCallback best)"],
        )
        cells.append(f"{final[1].split(' [')[0]} / {best[1].split(' [')[0]}")
        cells.append(rows["actions"]["ppo (final model)"][1])
        cells.append(final[-1])
    rate = curve["rollout/success_rate"]
    step, best_rate = max(rate, key=lambda point: (point[1], -point[0]))
    if best_rate == 0:
        cells.append("none")
    else:
        stiffness = dict(map(tuple, curve.get("train/stiffness_m", [])))
        text = f"{100 * best_rate:.0f} % at {step / 1e6:.1f}M"
        if stiffness:
            nearest = min(stiffness, key=lambda s: abs(s - step))
            text += f" (C = {stiffness[nearest]:.1e})".replace("e+0", "e")
        cells.append(text)
    return cells


def test_the_pilot_table_is_the_records():
    text = body()
    for task, directory in PILOTS:
        line = next(
            (row for row in text.splitlines() if row.startswith(f"| {task} | `{directory}/` |")),
            None,
        )
        assert line is not None, directory
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        assert cells[3:] == pilot_cells(task, directory), directory


def test_the_pilots_train_on_shaping_gamma_at_their_discount():
    text = flat(body())
    for task, directory in PILOTS:
        config = yaml.safe_load(FIGURES.joinpath(task, directory, "config.yml").read_text())
        hyper = config["hyperparams"]
        assert hyper["env_kwargs"]["reward"]["shaping_gamma"] == hyper["gamma"], directory
        seed, table = JUDGED.get(task, (1, None))
        assert config["seed"] == seed
        if table is None:
            continue
        judged = next(
            row for row in table.read_text().splitlines() if row.startswith(f"| {seed} |")
        )
        cells = [c.strip() for c in judged.strip().strip("|").split("|")]
        success, failures, first = cells[1].split(" [")[0], cells[3], cells[-2]
        assert (
            f"{task}, the judged run of the same seed: {success}, failures {failures}, "
            f"first action {first}" in text
        ), task
        report = FIGURES.joinpath(task, directory, "results.md").read_text()
        row = next(
            r
            for r in report.split("| policy | failures")[1].splitlines()
            if r.startswith("| ppo (final")
        )
        counts = [c.strip().split(" ")[0] for c in row.strip().strip("|").split("|")[2:6]]
        own = report_rows(FIGURES / task / directory / "results.md")["success"]["ppo (final model)"]
        assert (
            f"{task}, this pilot: {own[1].split(' [')[0]}, failures {' / '.join(counts)}" in text
        ), task


def test_the_prose_numbers_are_the_records():
    """The numbers the section's text quotes outside its tables: the weights' ratio to v2's, the
    offset limit, the Retrieve-v2 pilot's length failures, the stiff pilots' length errors and
    the shared start's first action, and the start std cap at C = 1e7."""
    import gymnasium as gym
    import numpy as np

    text = flat(body())
    task = gym.make("tether_env/DeployStiff-v2").unwrapped.task
    ratios = [weights[0] / task.reward.final_length for _, _, weights in TASKS]
    assert f"make that offset cost {min(ratios):.0f}-{max(ratios):.0f} times v2's" in text
    delta = np.abs(np.array(task.final_lengths_m) - np.array(task.initial_lengths_m))
    assert f"(the offset limit is {task.offset_limit_fraction * delta.max():.0f} m)" in text
    report = FIGURES.joinpath("Retrieve-v2", "shaping_gamma_pilot", "results.md").read_text()
    row = next(r for r in report.split("| policy | failures")[1].splitlines() if "(final" in r)
    count, low, high = re.search(r"tether 2: (\d+) x, \S+ m \[-(\S+), -(\S+)\]", row).groups()
    assert f"{count} episodes end with tether 2 {float(high):.0f}-{float(low):.0f} m short" in text
    stiff = [(t, d) for t, d in PILOTS if "curriculum" in d]
    errors = [float(pilot_cells(t, d)[3]) for t, d in stiff]
    assert f"({min(errors):.0f}-{max(errors):.0f} m off)" in text
    common = pilot_cells("DeployStiff-v2", "stiffness_curriculum_slow_shaping_gamma_common_pilot")
    assert f"the three reels apart instead, to {common[2]}." in text
    spec = yaml.safe_load(
        FIGURES.joinpath(
            "DeployStiff-v2",
            "stiffness_curriculum_slow_shaping_gamma_widestart_pilot",
            "hyperparams.yml",
        ).read_text()
    )["default"]["stiffness_curriculum"]
    cap = np.exp(spec["log_std_caps"]["start_log_std"]) * float(spec["start"]) / 1e7
    assert (
        f"capped at e^{spec['log_std_caps']['start_log_std']:g} x 1e6 / C ({cap:.2f} at C = 1e7)"
        in text
    )
