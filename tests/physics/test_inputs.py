"""Bad input fails clearly: the error names the parameter and the allowed range."""

import math

import numpy as np
import pytest

from tether_env.errors import InfeasibleConfigurationError
from tether_env.physics import (
    ConstantLengths,
    FormationParams,
    SineLaw,
    equilibrium_state,
    simulate,
    state_from_paper,
)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mass_ratios": (0.5, 0.5, 0.5)}, "mass_ratios must be > 0 and sum to 1"),
        ({"mass_ratios": (1.2, -0.1, -0.1)}, "mass_ratios must be > 0"),
        ({"mass_ratios": (0.5, 0.5)}, "mass_ratios must have 3 entries"),
        ({"mass_ratios": (math.nan, 0.5, 0.5)}, "mass_ratios must be finite"),
        ({"eccentricity": 1.0}, r"eccentricity must lie in \[0.0, 1.0\)"),
        ({"eccentricity": -0.1}, "eccentricity"),
        ({"eccentricity": math.inf}, "eccentricity must be a finite"),
        ({"stiffness_m": 0.0}, r"stiffness_m must be > 0"),
        ({"stiffness_m": -1e8}, r"stiffness_m must be > 0"),
        ({"stiffness_m": math.nan}, "stiffness_m must be a finite"),
        ({"damping": -1.0}, "damping must be >= 0"),
    ],
)
def test_bad_params_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        FormationParams(**kwargs)


def test_params_are_frozen():
    params = FormationParams()
    with pytest.raises(AttributeError):
        params.stiffness_m = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("lengths", [(0.0, 1000.0, 1000.0), (-5.0, 1.0, 1.0), (math.nan, 1.0, 1.0)])
def test_bad_lengths_raise(lengths):
    with pytest.raises(ValueError, match="unstretched_lengths_m"):
        equilibrium_state(FormationParams(), 0.6, lengths)
    with pytest.raises(ValueError, match="lengths_m"):
        ConstantLengths(lengths)
    with pytest.raises(ValueError, match="initial_lengths_m"):
        SineLaw(lengths, 1000.0, 1.0)


def test_bad_law_and_simulation_arguments_raise():
    with pytest.raises(ValueError, match="duration_orbits must be > 0"):
        SineLaw(500.0, 1000.0, 0.0)
    with pytest.raises(ValueError, match="spin_rate must be a finite"):
        equilibrium_state(FormationParams(), math.inf, (1000.0,) * 3)
    state = equilibrium_state(FormationParams(), 0.6, (1000.0,) * 3)
    with pytest.raises(ValueError, match="anomaly_end_rad must be >"):
        simulate(FormationParams(), state, -1.0)
    with pytest.raises(ValueError, match="output_step_deg must be > 0"):
        simulate(FormationParams(), state, 1.0, output_step_deg=0.0)
    for bad in (0, 2.5, math.nan):
        with pytest.raises(ValueError, match="steps_per_orbit"):
            simulate(FormationParams(), state, 1.0, steps_per_orbit=bad)
    with pytest.raises(ValueError, match="r_m must be a finite pair"):
        state_from_paper(
            FormationParams(),
            [1.0, math.nan],
            [0, 1],
            [0, 0],
            [0, 0],
            [0, 0],
            [0, 0],
            (1000.0,) * 3,
        )


def test_unequal_masses_violating_eq43_raise():
    params = FormationParams(mass_ratios=(0.2, 0.3, 0.5))
    with pytest.raises(InfeasibleConfigurationError, match="Eq 43"):
        equilibrium_state(params, 1.5, (1000.0, 1000.0, 1000.0))


def test_simulation_never_returns_nan_for_a_collapsing_formation():
    params = FormationParams(stiffness_m=1e8)
    with pytest.warns(UserWarning):
        state = equilibrium_state(params, 0.3, (1000.0,) * 3)
    traj = simulate(params, state, 6 * 2 * np.pi, output_step_deg=5)
    assert np.all(np.isfinite(traj.strain))
    assert traj.stats.collapse_anomaly_rad is not None
