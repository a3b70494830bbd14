"""The one Markdown table helper of ``train/`` and the tables built with it."""

from __future__ import annotations

import math

import pytest

from train.tables import markdown_table


def test_markdown_table_layout_and_escaping():
    table = markdown_table(["a", "b"], [[1, "x|y"], ["2", 3.5]])
    assert table.splitlines() == ["| a | b |", "|---|---|", "| 1 | x\\|y |", "| 2 | 3.5 |"]


def test_markdown_table_refuses_ragged_rows():
    with pytest.raises(ValueError, match="2 cells for 3 headers"):
        markdown_table(["a", "b", "c"], [[1, 2]])


def test_sweep_table_shows_failed_trials_as_dashes():
    from train.sweep import SweepSpec, results_table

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
        "error": "RuntimeError",
    }
    lines = results_table(SweepSpec(name="s"), [row]).splitlines()
    assert lines[2].startswith("| rank | trial | seed | learning_rate | success (EvalCallback)")
    assert lines[4] == "| 1 | t0 | 1 | 0.001 | - | - | - | - | - | - | RuntimeError |"
