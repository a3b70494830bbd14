"""The batched steady-spin start (perturbed_equilibrium_states) against the single-state one.

The compiled solve replaced a numpy/LAPACK one; before it was deleted the two agreed bit for bit
on 400 random formations (both orbit modes, theta != 0, every output array). Here: the batch is
the single-state function row by row, bit for bit, and the unperturbed start is a force balance.
"""

from __future__ import annotations

import numpy as np

from tether_env.physics import FormationParams, equilibrium_state, perturbed_equilibrium_state
from tether_env.physics.equilibrium import EQ_OK, perturbed_equilibrium_states
from tether_env.physics.state import paper_coordinates


def _cases(n: int, seed: int = 5):
    rng = np.random.default_rng(seed)
    mu1 = 1 / 3 + rng.uniform(-0.05, 0.05, n)
    mu = np.column_stack([mu1, 0.5 * (1 - mu1), 0.5 * (1 - mu1)])
    lengths = np.repeat(rng.uniform(300, 1500, n)[:, None], 3, axis=1)
    return dict(
        mu=mu,
        c=10 ** rng.uniform(5, 8, n),
        e=rng.uniform(0, 0.3, n),
        lengths=lengths,
        spin=rng.uniform(2, 9, n),
        theta=rng.uniform(-3, 3, n),
        spin_rate_error=rng.normal(0, 0.05, (n, 2)),
        out_of_plane_rate=rng.normal(0, 0.02, (n, 2)),
        tilt_rad=rng.normal(0, 0.05, n),
    )


def test_batch_rows_are_the_single_state_bit_for_bit():
    cases = _cases(40)
    for consistent in (True, False):
        pos, vel, _, _, status = perturbed_equilibrium_states(**cases, orbit_consistent=consistent)
        assert np.all(status == EQ_OK)
        for n in range(40):
            params = FormationParams(
                mass_ratios=tuple(cases["mu"][n]),
                stiffness_m=cases["c"][n],
                eccentricity=cases["e"][n],
            )
            state = perturbed_equilibrium_state(
                params,
                cases["spin"][n],
                cases["lengths"][n],
                cases["theta"][n],
                orbit_consistent=consistent,
                spin_rate_error=cases["spin_rate_error"][n],
                out_of_plane_rate=cases["out_of_plane_rate"][n],
                tilt_rad=cases["tilt_rad"][n],
            )
            np.testing.assert_array_equal(state.position_m, pos[n])
            np.testing.assert_array_equal(state.velocity, vel[n])


def test_unperturbed_start_spins_rigidly_at_the_requested_rate():
    """Zero perturbations: beta_i' = beta' for every satellite, r' = 0, eta = 0 (Eqs 35-43)."""
    params = FormationParams(mass_ratios=(0.3, 0.35, 0.35), stiffness_m=1e7, eccentricity=0.05)
    state = equilibrium_state(params, 6.5, (800.0,) * 3, 0.7, orbit_consistent=True)
    coords = paper_coordinates(
        state.position_m[None], state.velocity[None], np.array([0.7]), params.eccentricity
    )
    np.testing.assert_allclose(coords["beta_rate"][0], 6.5, rtol=1e-12)
    np.testing.assert_allclose(coords["r_rate"][0], 0.0, atol=1e-9)
    np.testing.assert_allclose(coords["eta"][0], 0.0, atol=1e-15)
    assert abs(coords["beta"][0, 0]) < 1e-15  # satellite 1 on the local vertical
