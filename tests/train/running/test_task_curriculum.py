"""TaskCurriculum refuses, at construction, fields it cannot anneal (typos included)."""

from __future__ import annotations

import pytest

pytest.importorskip("stable_baselines3")

from train.running.callbacks import TaskCurriculum  # noqa: E402


def test_unknown_field_is_refused_at_construction_naming_it_and_the_valid_ones():
    with pytest.raises(
        ValueError,
        match=r"unknown task field\(s\) \['spin_rate_rnage'\]; valid fields are the task's "
        r"ranges \['spin_rate_range', 'duration_orbits_range', 'eccentricity_range'\]",
    ):
        TaskCurriculum({"steps": 10, "spin_rate_rnage": (6.0, 7.0)})
    with pytest.raises(ValueError, match=r"unknown task field\(s\) \['settle_orbits'\]"):
        TaskCurriculum({"steps": 10, "settle_orbits": (1.0, 2.0)})  # a field, not a range


def test_bad_pairs_and_missing_steps_are_refused():
    with pytest.raises(ValueError, match=r"curriculum.duration_orbits_range must be a \(low, "):
        TaskCurriculum({"steps": 10, "duration_orbits_range": (6.0,)})
    with pytest.raises(ValueError, match="curriculum.steps is required"):
        TaskCurriculum({"duration_orbits_range": (6.0, 8.0)})
    assert TaskCurriculum({"steps": 5, "duration_orbits_range": [6, 8]}).start == {
        "duration_orbits_range": (6.0, 8.0)
    }
