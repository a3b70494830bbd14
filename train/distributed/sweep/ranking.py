"""Ranking a sweep's trials and configurations from Tune's ``ResultGrid``.

A configuration runs once per seed, and a scheduler (ASHA) stops each of those trials on its
own, so their last reports can lie at different budgets. Configurations are therefore compared
at equal budgets: each at the last evaluation step that every one of its seeds reached
(:func:`shared_budget`), configurations whose seeds all went further first (they passed more of
the scheduler's rungs), then by mean success and mean return over the seeds at that step.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .schedulers import TIME_ATTR

METRICS = ("success", "return", "eval_timesteps", "timesteps", "train_wall_s", "trial_wall_s")


def _finite(value: Any) -> float:
    """A sort key part: the value if it is a finite number, else -inf (failed trials last)."""
    return value if isinstance(value, (int, float)) and math.isfinite(value) else -math.inf


def rank(rows: list[dict]) -> list[dict]:
    """Rows best first: success, then return; failed trials (NaN) last."""
    return sorted(rows, key=lambda r: (-_finite(r.get("success")), -_finite(r.get("return"))))


def trial_status(result) -> str:
    """The trial's status: ok (it ran its budget), stopped (by the scheduler) or its error type."""
    if result.error is not None:
        return type(result.error).__name__
    return "ok" if (result.metrics or {}).get("final") else "stopped"


def report_history(result) -> list[dict]:
    """Every evaluation a trial reported (Tune's ``Result.metrics_dataframe``), in step order:
    ``{TIME_ATTR, "success", "return"}`` per env step. A restarted trial reports the steps after
    its checkpoint again; the last report of a step wins."""
    frame = result.metrics_dataframe
    if frame is None or TIME_ATTR not in frame:
        return []
    by_step = {}
    for report in frame.to_dict("records"):
        step = report.get(TIME_ATTR)
        if isinstance(step, (int, float)) and math.isfinite(step):
            by_step[int(step)] = {
                TIME_ATTR: int(step),
                "success": float(report.get("success", math.nan)),
                "return": float(report.get("return", math.nan)),
            }
    return [by_step[step] for step in sorted(by_step)]


def result_rows(results) -> list[dict]:
    """One row per trial of a Tune ``ResultGrid``: its parameters, seed, last report, status and
    every evaluation it reported (``history``, :func:`report_history`)."""
    rows = []
    for result in results:
        metrics = result.metrics or {}
        row = {
            "trial_id": metrics.get("trial_id") or Path(result.path).name,
            "seed": result.config["seed"],
            "params": result.config["params"],
            **{m: metrics.get(m, math.nan) for m in METRICS},
            "run_dir": metrics.get("run_dir"),
            "status": trial_status(result),
            "error": None if result.error is None else type(result.error).__name__,
            "history": report_history(result),
        }
        rows.append(row)
    return rank(rows)


def _spread(values: list[float]) -> dict:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return {"mean": math.nan, "min": math.nan, "max": math.nan}
    return {"mean": float(np.mean(finite)), "min": min(finite), "max": max(finite)}


def shared_budget(trials: list[dict]) -> int | None:
    """The last evaluation step in the ``history`` of every one of ``trials`` (None if there is
    none): the largest budget at which a configuration's seeds can all be compared."""
    steps = [{h[TIME_ATTR] for h in t["history"]} for t in trials]
    shared = set.intersection(*steps) if steps else set()
    return max(shared) if shared else None


def config_rows(trials: list[dict]) -> list[dict]:
    """One row per configuration (its trials over the seeds), best first (see the module
    docstring): each at ``at_step``, the :func:`shared_budget` of the seeds that reported, with
    the mean, min and max over them of success and return there, and how many seeds reported."""
    groups: dict[str, list[dict]] = {}
    for row in trials:
        groups.setdefault(json.dumps(row["params"], sort_keys=True, default=str), []).append(row)
    configs = []
    for rows in groups.values():
        reported = [r for r in rows if r["history"]]
        step = shared_budget(reported)
        at = [h for r in reported for h in r["history"] if h[TIME_ATTR] == step]
        configs.append(
            {
                "params": rows[0]["params"],
                "success": _spread([h["success"] for h in at]),
                "return": _spread([h["return"] for h in at]),
                "seeds": sorted(r["seed"] for r in rows),
                "n_reported": len(reported),
                "at_step": step,
                "trials": [r["trial_id"] for r in sorted(rows, key=lambda r: r["seed"])],
            }
        )
    return sorted(
        configs,
        key=lambda c: (
            -_finite(c["at_step"]),
            -_finite(c["success"]["mean"]),
            -_finite(c["return"]["mean"]),
        ),
    )
