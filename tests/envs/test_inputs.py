"""Bad reset options and bad actions raise clear errors; valid options are honoured."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from tether_env.envs import core


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"spin": 7.0}, r"unknown reset option\(s\) \['spin'\]; valid options are"),
        ({"spin_rate": 0.3}, "spin_rate must exceed the critical spin"),
        ({"spin_rate": math.nan}, "spin_rate must be a finite"),
        ({"duration_orbits": -1.0}, "duration_orbits must be > 0"),
        ({"eccentricity": 0.95}, "eccentricity must lie in"),
        ({"tilt_deg": 45.0}, "tilt_deg must lie in"),
        ({"mass_ratios": (0.5, 0.3, 0.3)}, "mass_ratios must be > 0 and sum to 1"),
        ({"stiffness_m": 0.0}, "stiffness_m must be > 0"),
        ({"initial_lengths_m": (500.0, -1.0, 500.0)}, "initial_lengths_m must be > 0"),
        (
            {"out_of_plane_rate": (0.1, 0.2, 0.3)},
            "out_of_plane_rate must be a finite number or pair",
        ),
        ({"final_lengths_m": (500.0, 500.0, 500.0)}, "final_lengths_m must differ"),
    ],
)
def test_bad_reset_options_raise(deploy_env, options, match):
    with pytest.raises(ValueError, match=match):
        deploy_env.reset(seed=0, options=options)


def test_unequal_masses_with_equal_lengths_violate_eq43(deploy_env):
    with pytest.raises(ValueError, match="Eq 43"):
        deploy_env.reset(seed=0, options={"mass_ratios": (0.3, 0.3, 0.4)})


@pytest.mark.parametrize("action", [[np.nan, 0, 0], [0, np.inf, 0], [0, 0]])
def test_bad_actions_raise(deploy_env, action):
    deploy_env.reset(seed=0)
    with pytest.raises(ValueError, match="action must"):
        deploy_env.step(np.array(action, dtype=np.float64))


def test_options_outside_the_training_ranges_are_accepted(deploy_env):
    obs, info = deploy_env.reset(seed=0, options={"duration_orbits": 4.0, "spin_rate": 10.0})
    assert info["scenario"].duration_orbits == 4.0 and info["scenario"].spin_rate == 10.0
    assert obs[core.OBS_COL.tau] == pytest.approx(4.0 / 1.5)


def test_nominal_removes_perturbations(deploy_env):
    _, info = deploy_env.reset(seed=0, options={"nominal": True})
    sc = info["scenario"]
    assert sc.eccentricity == 0 and sc.tilt_deg == 0 and sc.spin_rate_error == (0.0, 0.0)
    assert sc.mass_ratios == pytest.approx((1 / 3,) * 3) and sc.stiffness_m == 1e6


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    spin=st.floats(0.7, 12.0),
    tau=st.floats(0.3, 4.0),
    ecc=st.floats(0.0, 0.3),
    tilt=st.floats(-20.0, 20.0),
    eta_rate=st.floats(-0.1, 0.1),
    stiff=st.floats(3e5, 1e8),
    mu1=st.floats(0.25, 0.45),
    spin_err=st.floats(-0.2, 0.2),
    data=st.data(),
)
def test_fuzzed_valid_options_give_finite_observations(
    deploy_env, spin, tau, ecc, tilt, eta_rate, stiff, mu1, spin_err, data
):
    options = {
        "spin_rate": spin,
        "duration_orbits": tau,
        "eccentricity": ecc,
        "tilt_deg": tilt,
        "out_of_plane_rate": eta_rate,
        "stiffness_m": stiff,
        "spin_rate_error": spin_err,
        "mass_ratios": (mu1, (1 - mu1) / 2, (1 - mu1) / 2),
    }
    try:
        obs, _ = deploy_env.reset(seed=1, options=options)
    except ValueError as exc:  # only the physics' own feasibility limits may refuse
        assert "critical" in str(exc)
        return
    assert np.all(np.isfinite(obs))
    space = deploy_env.action_space
    # the actions are hypothesis data too (bounds included), so a failure replays and shrinks
    actions = data.draw(
        hnp.arrays(
            space.dtype,
            (5, *space.shape),
            elements=st.floats(float(space.low.min()), float(space.high.max()), width=32),
        ),
        label="actions",
    )
    for action in actions:
        obs, reward, term, trunc, info = deploy_env.step(action)
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        if term:
            assert info["termination_reason"]
            break


@pytest.mark.parametrize("phase", [0.0, -0.1, 1.5, 6.0, 20.0, 50.0, math.nan])
def test_integration_step_beyond_what_the_integrator_resolves_is_refused(phase):
    """6-20 rad per step used to run with wrong physics, 50 rad to go non-finite."""
    import gymnasium as gym

    with pytest.raises(
        ValueError, match=r"phase_per_step_rad must (lie in \(0, 1.0\]|be a finite)"
    ):
        gym.make("tether_env/Deploy-v1", phase_per_step_rad=phase)


def test_the_step_bound_holds_in_the_physics_api_too():
    from tether_env.physics import FormationParams, default_steps_per_orbit

    params = FormationParams(mass_ratios=(1 / 3,) * 3, stiffness_m=1e6, eccentricity=0.0)
    assert default_steps_per_orbit(params, (500.0,) * 3, 7.0, 1.0) > 0
    with pytest.raises(ValueError, match="phase_per_step_rad must lie in"):
        default_steps_per_orbit(params, (500.0,) * 3, 7.0, 6.0)
