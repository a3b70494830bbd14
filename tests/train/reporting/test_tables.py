"""The one Markdown table helper of ``train/`` and the tables built with it."""

from __future__ import annotations

import math

import pytest

from train.reporting.tables import markdown_table


def test_markdown_table_layout_and_escaping():
    table = markdown_table(["a", "b"], [[1, "x|y"], ["2", 3.5]])
    assert table.splitlines() == ["| a | b |", "|---|---|", "| 1 | x\\|y |", "| 2 | 3.5 |"]


def test_markdown_table_refuses_ragged_rows():
    with pytest.raises(ValueError, match="2 cells for 3 headers"):
        markdown_table(["a", "b", "c"], [[1, 2]])


def test_sweep_table_shows_failed_trials_as_dashes():
    from train.distributed.sweep import SweepSpec, config_rows, results_table

    row = {
        "trial_id": "t0",
        "seed": 1,
        "params": {"learning_rate": 1e-3},
        "success": math.nan,
        "return": math.nan,
        "eval_timesteps": math.nan,
        "timesteps": math.nan,
        "train_wall_s": math.nan,
        "trial_wall_s": math.nan,
        "status": "RuntimeError",
        "error": "RuntimeError",
        "history": [],
    }
    lines = results_table(SweepSpec(name="s"), config_rows([row]), [row]).splitlines()
    assert lines[2].startswith("| rank | learning_rate | success, mean [min, max] |")
    assert lines[4] == "| 1 | 0.001 | - | - | 0 of 1 | - | t0 |"  # no seed reported
    trials = lines.index(next(line for line in lines if line.startswith("| config rank")))
    assert lines[trials + 2] == "| 1 | t0 | 1 | - | - | - | - | - | - | RuntimeError |"
