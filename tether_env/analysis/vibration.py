"""Small in-plane oscillations of the spinning formation about its steady spin: the symmetric
"breathing" (longitudinal) tether mode the paper reports in Figs 7b/8b.

Model: body frame co-rotating at the inertial spin w = 1 + beta' (units of the orbital rate
Omega; time in 1/Omega, so an angular frequency in these units is also cycles per orbit). The
gravity-gradient tensor diag(2, -1) rotates at beta' relative to this frame; it is replaced by its
average over a turn, (1/2) I, which is valid when the mode is much faster than the spin relative
to the orbit (here ~1000 vs ~2-20). In this isotropic field every triangle is an equilibrium with
k_ij = mu_i mu_j (w^2 + 1/2) (the orbit-average of Eqs 14-30, e.g. (w^2 + 1/2)/9 for equal
masses). Linearising, with q the displacement from equilibrium (mass centre removed),

    M q'' + 2 w M J q' + [K_t - (w^2 + 1/2) M] q = 0,
    K_t (per tether) = (C / l_j0) e e^T + k_j (I - e e^T),

whose oscillatory eigenvalues give the in-plane modes. For equal masses and lengths the breathing
mode is exactly omega^2 = 9 C / l_0 + 3 w^2 - 1/2, i.e. ~3 sqrt(C_t) when C_t >> w^2.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg

from tether_env import _validation as check
from tether_env.errors import InfeasibleConfigurationError
from tether_env.physics.topology import TETHER_ENDS

ORBIT_AVERAGED_TIDAL_COEFF = 0.5  # mean of the in-plane gravity-gradient eigenvalues (2, -1)
_J = np.array([[0.0, -1.0], [1.0, 0.0]])


def _triangle(mu: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Positions (3, 2) about the mass centre with side lengths (l_12, l_23, l_31)."""
    l1, l2, l3 = lengths
    cx = (l1**2 + l3**2 - l2**2) / (2.0 * l1)
    pos = np.array([[0.0, 0.0], [l1, 0.0], [cx, np.sqrt(max(l3**2 - cx**2, 0.0))]])
    return pos - mu @ pos


def _equilibrium(mu, l0, c, w):
    """Tensions k (3,), stretched lengths (3,) and positions (3, 2) in the averaged field."""
    field = w * w + ORBIT_AVERAGED_TIDAL_COEFF
    k = np.array([mu[a] * mu[b] * field for a, b in TETHER_ENDS])
    factor = 1.0 - k * l0 / c
    if np.any(factor <= 0.0):
        raise InfeasibleConfigurationError(
            f"stiffness_m={c!r} too small: tethers need C > k_j l_j0 = {(k * l0).tolist()} m"
        )
    lengths = l0 / factor
    if 2.0 * lengths.max() >= lengths.sum():
        raise InfeasibleConfigurationError(
            f"stretched lengths {lengths.tolist()} m violate the triangle inequality"
        )
    return k, lengths, _triangle(mu, lengths)


def _stiffness(k, l0, c, pos) -> np.ndarray:
    """Tangent stiffness (6, 6) of the three tethers, normalised by m Omega^2."""
    stiff = np.zeros((6, 6))
    for j, (a, b) in enumerate(TETHER_ENDS):
        d = pos[b] - pos[a]
        e = d / np.linalg.norm(d)
        block = (c / l0[j]) * np.outer(e, e) + k[j] * (np.eye(2) - np.outer(e, e))
        for p, q, sign in ((a, a, 1), (b, b, 1), (a, b, -1), (b, a, -1)):
            stiff[2 * p : 2 * p + 2, 2 * q : 2 * q + 2] += sign * block
    return stiff


def in_plane_modes(
    mass_ratios: Sequence[float],
    stiffness_m: float,
    unstretched_lengths_m: float | Sequence[float],
    spin_rate: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (cycles per orbit) of the in-plane relative modes, ascending, and for each the
    overlap in [0, 1] of its displacement with uniform radial scaling (1 = pure breathing).

    Four relative degrees of freedom (6 minus the mass-centre translation); see the module
    docstring for the model. The rigid rotation appears as a (near-)zero frequency.
    """
    mu = check.mass_ratios(mass_ratios)
    c = check.positive_float("stiffness_m", stiffness_m)
    l0 = check.triple("unstretched_lengths_m", unstretched_lengths_m)
    w = 1.0 + check.finite_float("spin_rate", spin_rate)
    k, _, pos = _equilibrium(mu, l0, c, w)
    mass = np.repeat(mu, 2)
    # Mass-orthonormal basis of {q : sum_i mu_i q_i = 0}; the equations keep this subspace.
    translations = np.tile(np.eye(2), (3, 1))
    basis = scipy.linalg.null_space((translations * mass[:, None]).T)
    basis = basis @ np.linalg.inv(np.linalg.cholesky(basis.T @ (mass[:, None] * basis))).T
    k_t = _stiffness(k, l0, c, pos) - (w * w + ORBIT_AVERAGED_TIDAL_COEFF) * np.diag(mass)
    gyro = 2.0 * w * np.diag(mass) @ np.kron(np.eye(3), _J)
    k_r, g_r = basis.T @ k_t @ basis, basis.T @ gyro @ basis
    n = basis.shape[1]
    state = np.block([[np.zeros((n, n)), np.eye(n)], [-k_r, -g_r]])
    eigval, eigvec = np.linalg.eig(state)
    keep = np.argsort(-eigval.imag)[:n]  # one of each +-i omega pair (and the rotation's 0)
    freqs, vecs = np.abs(eigval.imag[keep]), basis @ eigvec[:n, keep]
    radial = pos.ravel() * mass
    overlap = np.abs(radial @ vecs) / (
        np.sqrt(np.real(np.einsum("ij,i,ij->j", vecs.conj(), mass, vecs)))
        * np.sqrt(radial @ pos.ravel())
    )
    order = np.argsort(freqs)
    return freqs[order], overlap[order]


def breathing_frequency(
    mass_ratios: Sequence[float],
    stiffness_m: float,
    unstretched_lengths_m: float | Sequence[float],
    spin_rate: float = 0.0,
) -> float:
    """Frequency of the in-plane breathing (longitudinal) tether mode, cycles per orbit.

    The mode of ``in_plane_modes`` closest to uniform radial scaling. Equal masses and lengths:
    omega = sqrt(9 C / l_0 + 3 (1 + beta')^2 - 1/2) ~ 3 sqrt(C_t). With C = 1e8 m this is 948.7 at
    l_0 = 1 km (paper, Figs 7b/8b: 950) and 1341.8 at 500 m, beta' = 10 (paper: 1375; see
    docs/errata.md).

    Args:
        mass_ratios: (mu_1, mu_2, mu_3).
        stiffness_m: C = EA/(m Omega^2) in m.
        unstretched_lengths_m: l_j0 in m, scalar or 3 values (tethers 1-2, 2-3, 3-1).
        spin_rate: beta', relative to the orbital frame.

    Assumptions: circular orbit, in-plane, small oscillations about a rigid spin, gravity gradient
    averaged over the spin (see module docstring).
    """
    freqs, overlap = in_plane_modes(mass_ratios, stiffness_m, unstretched_lengths_m, spin_rate)
    return float(freqs[int(np.argmax(overlap))])
