"""The paper's simulation verdicts (Figs 2, 7b) reproduced with the kernel."""

import numpy as np
import pytest

from tether_env.physics import equilibrium_state, simulate

TWO_PI = 2 * np.pi


@pytest.mark.filterwarnings("ignore::tether_env.physics.SlackStartWarning")
def test_fig2_half_orbital_rate_goes_slack_and_collapses(paper_params):
    state = equilibrium_state(paper_params, 0.5, (1000.0,) * 3)
    traj = simulate(paper_params, state, 5 * TWO_PI, output_step_deg=10)
    assert traj.stats.slack_fraction > 0.05
    assert traj.stats.collapse_anomaly_rad is not None


def test_fig2_point_six_stays_taut_for_five_orbits(paper_params):
    state = equilibrium_state(paper_params, 0.6, (1000.0,) * 3)
    traj = simulate(paper_params, state, 5 * TWO_PI, output_step_deg=10)
    assert traj.stats.slack_fraction == 0.0
    assert np.all(traj.stats.min_strain > 0)


def test_breathing_frequency_matches_paper_950_cycles_per_orbit(paper_params):
    """Fig 7b: ~950 longitudinal cycles per orbit at 1 km, C = 1e8 m (C_t = 1e5)."""
    state = equilibrium_state(paper_params, 0.6, (1000.0,) * 3)
    # a small symmetric stretch excites the breathing mode
    from dataclasses import replace

    state = replace(state, position_m=state.position_m * (1 + 2e-8))
    step_deg = 0.02
    traj = simulate(paper_params, state, TWO_PI, output_step_deg=step_deg)
    signal = traj.strain.sum(axis=1)
    signal = (signal - signal.mean()) * np.hanning(signal.size)
    spectrum = np.abs(np.fft.rfft(signal, n=8 * signal.size))
    cycles_per_orbit = np.fft.rfftfreq(8 * signal.size, d=step_deg / 360.0)
    low = cycles_per_orbit > 300  # above the spin harmonics (2 (1 + beta') per orbit)
    peak = cycles_per_orbit[low][np.argmax(spectrum[low])]
    assert peak == pytest.approx(950.0, rel=0.01)
