"""In-plane breathing mode: closed form, elastic limit and the paper's 950 / 1375 cycles/orbit."""

import math

import numpy as np
import pytest
import scipy.linalg

from tether_env.analysis import breathing_frequency, in_plane_modes, spin_rate_after_length_change

EQUAL = (1 / 3, 1 / 3, 1 / 3)


@pytest.mark.parametrize(
    ("c", "l0", "spin_rate"),
    [(1e8, 500.0, 10.0), (1e8, 1000.0, 1.75), (50.0, 10.0, 3.0), (1e3, 100.0, -4.0)],
)
def test_equal_mass_breathing_matches_energy_closed_form(c, l0, spin_rate):
    # Effective radial potential of the symmetric mode with conserved angular momentum:
    # omega^2 = 9 C / l0 + 3 w^2 - 1/2 (centrifugal stiffening minus averaged gravity gradient).
    w = 1 + spin_rate
    expected = math.sqrt(9 * c / l0 + 3 * w * w - 0.5)
    assert breathing_frequency(EQUAL, c, l0, spin_rate) == pytest.approx(expected, rel=1e-10)


def test_elastic_limit_is_three_sqrt_ct():
    assert breathing_frequency(EQUAL, 1e10, 1.0) == pytest.approx(3 * math.sqrt(1e10), rel=1e-9)


def test_equal_mass_mode_set():
    freqs, overlap = in_plane_modes(EQUAL, 1e6, 100.0, 2.0)
    assert freqs[0] == pytest.approx(0.0, abs=1e-3)  # rigid rotation
    assert overlap[-1] == pytest.approx(1.0, abs=1e-3)  # breathing is the top mode
    # The doublet splits by Coriolis around sqrt(9 C / (2 l0)).
    assert 0.5 * (freqs[1] + freqs[2]) == pytest.approx(math.sqrt(4.5e4), rel=1e-3)


def test_paper_deployment_frequencies():
    beta_f = spin_rate_after_length_change(EQUAL, 10.0, 500.0, 1000.0)
    f_500 = breathing_frequency(EQUAL, 1e8, 500.0, 10.0)
    f_1000 = breathing_frequency(EQUAL, 1e8, 1000.0, beta_f)
    assert round(f_1000, -1) == 950.0  # paper: 950 cycles/orbit
    # Paper: 1375. Linear theory gives 1341.8 (-2.4%); documented in docs/errata.md.
    assert f_500 == pytest.approx(1341.78, abs=0.01)
    assert f_500 / f_1000 == pytest.approx(math.sqrt(2), rel=1e-4)


def _elastic_frequencies(mu, c, l0):
    """Non-spinning, unprestressed spring triangle: sqrt(eig(K, M)) with K from C / l0."""
    pos = np.array([[0.0, 0.0], [l0[0], 0.0], [0.0, 0.0]])
    cx = (l0[0] ** 2 + l0[2] ** 2 - l0[1] ** 2) / (2 * l0[0])
    pos[2] = [cx, math.sqrt(l0[2] ** 2 - cx**2)]
    stiff = np.zeros((6, 6))
    for j, (a, b) in enumerate(((0, 1), (1, 2), (2, 0))):
        e = (pos[b] - pos[a]) / np.linalg.norm(pos[b] - pos[a])
        blk = c / l0[j] * np.outer(e, e)
        for p, q, sgn in ((a, a, 1), (b, b, 1), (a, b, -1), (b, a, -1)):
            stiff[2 * p : 2 * p + 2, 2 * q : 2 * q + 2] += sgn * blk
    return np.sqrt(np.clip(scipy.linalg.eigh(stiff, np.diag(np.repeat(mu, 2)))[0], 0, None))


def test_unequal_masses_reduce_to_the_elastic_spring_triangle():
    # At C_t ~ 1e5 spin and prestress shift the modes by ~1e-5: the top mode must match an
    # independent generalised eigen-solve of the bare spring triangle.
    mu, c, l0 = (2 / 6, 1 / 6, 3 / 6), 1e8, np.array([1000.0, 1000.0, 707.1])
    f = breathing_frequency(mu, c, l0, 1.0)
    freqs, overlap = in_plane_modes(mu, c, l0, 1.0)
    assert f == freqs[np.argmax(overlap)] == freqs.max()
    assert overlap.max() > 0.8
    elastic = _elastic_frequencies(np.array(mu), c, l0)
    np.testing.assert_allclose(freqs[1:], elastic[3:], rtol=1e-4)
