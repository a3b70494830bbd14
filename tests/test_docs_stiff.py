"""docs/results.md's section on the stiff tasks from scratch, against its committed records:
the control-precision study (``figures/<task>/control_precision/results.json``), the path tables
(``figures/<task>/path/results.md``) and each PPO pilot's held-out report and EvalCallback
history (``figures/<task>/<pilot>/``)."""

from __future__ import annotations

import json
import re

import pytest
import yaml

from tests.docs_claims import DOCS, FIGURES, NUMBER, section

HEADING = "### The stiff tasks from scratch"
STIFF = ("DeployStiff-v2", "RetrieveStiff-v2")
HOLDS, NOISES = (1, 2, 5, 10), (1e-4, 3e-4, 1e-3, 3e-3, 1e-2)


def text() -> str:
    page = DOCS["results.md"]
    heading = next(line for line in page.splitlines() if line.startswith(HEADING))
    return " ".join(section(page, heading).split())


def precision(task: str) -> dict:
    """{(law, hold, noise): success rate} of the committed study."""
    rec = json.loads((FIGURES / task / "control_precision" / "results.json").read_text())
    return {(r["law"], r["hold"], r["noise"]): r["success_rate"] for r in rec["rows"]}


def pct0(rate: float) -> str:
    return f"{100 * rate:.0f} %"


def test_the_control_precision_table_is_the_studys_record():
    page = DOCS["results.md"]
    for task in STIFF:
        rates = precision(task)
        for law in ("smooth", "damper"):
            cells = [pct0(rates[(law, k, 0.0)]) for k in HOLDS]
            cells += [pct0(rates[(law, 1, s)]) for s in NOISES]
            assert f"| {task} | {law} | " + " | ".join(cells) + " |" in page, (task, law)


def test_the_control_precision_sentences_are_the_studys_record():
    body = text()
    deploy, retrieve = precision("DeployStiff-v2"), precision("RetrieveStiff-v2")
    assert deploy[("damper", 2, 0.0)] == retrieve[("damper", 2, 0.0)] == 0.0
    assert "for 2 steps (0.2 deg) already takes it to 0 % on both tasks" in body
    noisy = f"leaves {pct0(deploy[('damper', 1, 1e-3)])} on DeployStiff-v2 and "
    noisy += f"{pct0(retrieve[('damper', 1, 1e-3)])} on RetrieveStiff-v2"
    assert noisy in body
    survives = f"({pct0(deploy[('damper', 1, 3e-4)])}, {pct0(retrieve[('damper', 1, 3e-4)])})"
    assert survives in body
    assert deploy[("smooth", 1, 1e-4)] == 0.0 and "even the smooth law fails at std 1e-4" in body


def path_return(task: str, path: str, alpha: str) -> tuple[float, float]:
    """(mean return, mean slack fraction) at ``alpha`` on ``path`` of the committed path table."""
    lines = (FIGURES / task / "path" / "results.md").read_text().splitlines()
    header = next(line for line in lines if "α = 0 |" in line)
    column = [c.strip() for c in header.strip("|").split("|")].index(f"α = {alpha}")
    row = next(line for line in lines if line.startswith(f"| {path} |"))
    cell = [c.strip() for c in row.strip("|").split("|")][column]
    ret, slack = re.match(rf"({NUMBER}) \(\d+; ({NUMBER})\)", cell).groups()
    return float(ret), float(slack)


def test_the_path_numbers_are_the_path_tables():
    body = text()
    r0, s0 = path_return("DeployStiff-v2", "damper", "0")
    r2, s2 = path_return("DeployStiff-v2", "damper", "0.2")
    assert f"goes from {r0:.0f} (α = 0) to {r2:.0f} at α = 0.2" in body
    assert f"slack fraction from {s0:.3f} to {s2:.3f}" in body
    q0, _ = path_return("RetrieveStiff-v2", "damper", "0")
    q2, _ = path_return("RetrieveStiff-v2", "damper", "0.2")
    assert f"On RetrieveStiff-v2 it goes from {q0:.0f} to {q2:.0f}" in body


def final_model(task: str, pilot: str) -> dict:
    """The final model's held-out success, return, slack fraction and step-0 actions."""
    lines = (FIGURES / task / pilot / "results.md").read_text().splitlines()
    rows = [line for line in lines if line.startswith("| ppo (final model) |")]
    cells = [c.strip() for c in rows[0].strip("|").split("|")]
    first = re.findall(NUMBER, rows[2].split("|")[2])
    return {
        "success": cells[1].split(" [")[0],
        "return": float(cells[2].split(" ± ")[0]),
        "slack": float(cells[3]),
        "first": [float(x) for x in first],
    }


PILOT_ROW = re.compile(r"^\| (\S+-v2) \| .*\(`(\w+)/`\) \| (\d+)M \| (.+?) \|$", re.M)


def test_every_pilot_row_is_its_report_and_config():
    rows = PILOT_ROW.findall(DOCS["results.md"])
    assert len(rows) == 6
    for task, pilot, millions, rest in rows:
        directory = FIGURES / task / pilot
        config = yaml.safe_load((directory / "config.yml").read_text())
        assert config["hyperparams"]["n_timesteps"] == int(millions) * 1_000_000, pilot
        success, ret, slack, first, _ = [c.strip() for c in rest.split(" | ")]
        report = final_model(task, pilot)
        assert success == report["success"], (task, pilot)
        assert float(ret) == pytest.approx(report["return"], abs=0.5), (task, pilot)
        assert float(slack) == pytest.approx(report["slack"], abs=5e-4), (task, pilot)
        shown = [float(x) for x in re.findall(NUMBER, first)]
        # the page rounds the report's 3 decimals to 2: within half a unit of the 2nd decimal
        assert shown == pytest.approx(report["first"], abs=0.0051), (task, pilot)


def test_the_six_million_step_paragraph_is_its_two_reports():
    body = text()
    one = final_model("RetrieveStiff-v2", "startstd_wide_6m_seed1")
    two = final_model("RetrieveStiff-v2", "startstd_wide_6m_seed2")
    assert one["success"] == two["success"] == "0.0 %" and "0.0 % on both" in body
    first = ", ".join(f"{a:+.2f}" for a in one["first"])
    assert (
        f"final model {one['return']:.0f}, slack fraction {one['slack']:.3f}, first actions {first}"
        in body
    )
    assert f"seed 2 learns nothing ({two['return']:.0f}, slack fraction {two['slack']:.3f})" in body
