"""A sweep's results: ``results.md`` (configurations, then trials) and ``results.json``."""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ...reporting.tables import markdown_table
from .grid import SweepSpec
from .ranking import config_rows

RESULTS_MD, RESULTS_JSON = "results.md", "results.json"


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return json.dumps(value) if isinstance(value, (list, dict)) else str(value)


def _number(value: float, fmt: str) -> str:
    """A table cell: ``fmt`` of a finite number, "-" for a failed trial's NaN."""
    return fmt.format(value) if math.isfinite(value) else "-"


def _mean_range(spread: dict, fmt: str, scale: float = 1.0) -> str:
    if not math.isfinite(spread["mean"]):
        return "-"
    mean, low, high = (scale * spread[k] for k in ("mean", "min", "max"))
    return f"{fmt.format(mean)} [{fmt.format(low)}, {fmt.format(high)}]"


def results_table(spec: SweepSpec, configs: list[dict], rows: list[dict]) -> str:
    """``results.md``: the configurations (:func:`~.ranking.config_rows`), then every trial."""
    keys = sorted({k for row in rows for k in row["params"]})
    header = ["rank", *keys, "success, mean [min, max]", "return, mean [min, max]"]
    header += ["seeds reported", "at step", "trials"]
    config_cells = []
    for i, config in enumerate(configs, 1):
        cells = [str(i), *(_fmt(config["params"].get(k, "")) for k in keys)]
        cells += [_mean_range(config["success"], "{:.1f} %", 100.0)]
        cells += [_mean_range(config["return"], "{:.1f}")]
        cells += [f"{config['n_reported']} of {len(config['seeds'])}"]
        at_step = "-" if config["at_step"] is None else str(config["at_step"])
        cells += [at_step, ", ".join(config["trials"])]
        config_cells.append(cells)
    rank_of = {t: i for i, c in enumerate(configs, 1) for t in c["trials"]}
    ordered = sorted(rows, key=lambda r: (rank_of[r["trial_id"]], r["seed"]))
    trial_header = ["config rank", "trial", "seed", "success (EvalCallback)", "return"]
    trial_header += ["at step", "steps", "train wall [s]", "trial wall [s]", "status"]
    trial_cells = []
    for row in ordered:
        cells = [str(rank_of[row["trial_id"]]), row["trial_id"], str(row["seed"])]
        cells += [_number(100 * row["success"], "{:.1f} %"), _number(row["return"], "{:.1f}")]
        cells += [_number(row["eval_timesteps"], "{}"), _number(row["timesteps"], "{}")]
        cells += [_number(row["train_wall_s"], "{:.0f}"), _number(row["trial_wall_s"], "{:.0f}")]
        cells.append(row["status"])
        trial_cells.append(cells)
    scheduler = spec.scheduler["name"] if spec.scheduler else "none (every trial runs its budget)"
    lines = [
        f"### Sweep {spec.name}: {spec.algo} on {spec.env_id}, {len(configs)} configurations x "
        f"{len(spec.seeds)} seeds, scheduler {scheduler}",
        "",
        markdown_table(header, config_cells),
        "",
        "Configurations compared at equal budgets: each at the last evaluation step that all "
        "its seeds that reported reached (at step; a scheduler stops each trial on its own), "
        "those whose seeds all went further first, then by mean success over the seeds at that "
        "step, then mean return; [min, max] over those seeds. Trials: each one's last "
        "EvalCallback evaluation (deterministic policy, the run's fixed EvalCallback seeds, see "
        "train/running/seeds.py), at the step shown (earlier for a trial the scheduler stopped).",
        "",
        markdown_table(trial_header, trial_cells),
        "",
        "Run directories: results.json.",
        "",
    ]
    return "\n".join(lines)


def write_results(out: Path, spec: SweepSpec, rows: list[dict]) -> dict:
    """Write ``results.json`` and ``results.md`` of trial ``rows`` into ``out``; returns the
    summary (the best configuration, every configuration, every trial)."""
    configs = config_rows(rows)
    best = configs[0] if configs and math.isfinite(configs[0]["success"]["mean"]) else None
    summary = {"sweep": asdict(spec), "best": best, "configs": configs, "trials": rows}
    (out / RESULTS_JSON).write_text(json.dumps(summary, indent=1, default=str))
    (out / RESULTS_MD).write_text(results_table(spec, configs, rows))
    return summary
