"""train.feasibility: the corrected damper with zero correction is the damper, the corner search
counts what the env says, and bad search settings are refused by name."""

from __future__ import annotations

import numpy as np
import pytest

from train.studies.feasibility import (
    damper_failures,
    rollout,
    scenario_options,
    study,
    taut_corner_sequences,
)

ENV = "tether_env/Retrieve-v1"
SEED = 2_000_012  # a held-out seed on which the damper fails (docs/results.md)


def test_zero_correction_reproduces_the_damper_and_corners_are_counted():
    failed, success = damper_failures(ENV, 16, 2_000_000)
    assert SEED in failed and 0.0 < success < 1.0
    options = scenario_options(ENV, SEED)
    ok, ret = rollout(ENV, options, np.zeros((2, 5, 3)))
    assert not ok.any() and ret[0] == ret[1]  # identical copies of the failing scenario
    counts = taut_corner_sequences(ENV, options, 1)
    assert len(counts) == 1 and 0 < counts[0] < 27  # some corners fail, some survive


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"horizon": 0}, "--horizon"), ({"sigma": -1.0}, "--sigma"), ({"corner_depth": 0}, "depth")],
)
def test_bad_search_settings_are_refused(kwargs, match):
    settings = dict(horizon=20, population=8, iterations=2, sigma=0.3, corner_depth=1)
    settings.update(kwargs)
    with pytest.raises(ValueError, match=match):
        study(ENV, 4, 2_000_000, **settings)
