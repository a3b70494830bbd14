"""Formation state, frame conversions to the paper's coordinates, and the invariants.

Frames:

* inertial axes (the integration frame): X toward perigee, Y in the orbital plane 90 deg ahead,
  Z along the orbit normal; origin at the system centre of mass S.
* the paper's orbital frame S-x0y0z0: x0 along the orbit normal, y0 along the local vertical
  (outward), z0 = x0 x y0 (along-track, the direction of orbital motion). ``position_m`` outputs use
  these axes in this order: index 0 = x0 (normal), 1 = y0 (vertical), 2 = z0 (along-track).
* the paper's coordinates of satellite i: distance r_i from S, in-plane angle beta_i measured from
  the local vertical y0 toward z0, out-of-plane angle eta_i toward x0:
  rho_i = r_i (sin eta_i, cos eta_i cos beta_i, cos eta_i sin beta_i) in (x0, y0, z0).
  Rates are d/dtheta (true anomaly), as in the paper.

Energies and momenta are per unit system mass m, in m^2 Omega^2 (and m^2 Omega).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validation as check
from .kernel import TETHER_A, TETHER_B
from .orbit import anomaly_rate, anomaly_rate_v, tidal_factor, time_from_anomaly
from .params import FormationParams


@dataclass(frozen=True)
class FormationState:
    """Positions [m] and velocities [m per 1/Omega] of the three satellites relative to S.

    Attributes:
        position_m: (3, 3) inertial positions, row i = satellite i+1.
        velocity: (3, 3) inertial velocities [m Omega].
        anomaly_rad: true anomaly theta of the centre of mass [rad].
        time: Omega * (time since perigee), consistent with ``anomaly_rad`` for the orbit's e.
        unstretched_lengths_m: (3,) unstretched tether lengths at this instant [m].
    """

    position_m: np.ndarray
    velocity: np.ndarray
    anomaly_rad: float
    time: float
    unstretched_lengths_m: np.ndarray

    def __post_init__(self) -> None:
        for name in ("position_m", "velocity"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            if arr.shape != (3, 3) or not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must be a finite (3, 3) array, got {arr!r}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        lengths = check.triple("unstretched_lengths_m", self.unstretched_lengths_m)
        lengths.setflags(write=False)
        object.__setattr__(self, "unstretched_lengths_m", lengths)
        object.__setattr__(self, "anomaly_rad", check.finite_float("anomaly_rad", self.anomaly_rad))
        object.__setattr__(self, "time", check.finite_float("time", self.time))

    def strain(self) -> np.ndarray:
        """Tether strains (3,): |rho_b - rho_a| / l_j0 - 1 (negative means slack)."""
        return strains(self.position_m[None], self.unstretched_lengths_m[None])[0]


def make_state(
    params: FormationParams,
    position_m: np.ndarray,
    velocity: np.ndarray,
    anomaly_rad: float,
    unstretched_lengths_m,
) -> FormationState:
    """Build a state at anomaly ``anomaly_rad`` (the time follows from the orbit)."""
    theta = check.finite_float("anomaly_rad", anomaly_rad)
    return FormationState(
        position_m,
        velocity,
        theta,
        time_from_anomaly(theta, params.eccentricity),
        unstretched_lengths_m,
    )


def strains(position_m: np.ndarray, lengths_m: np.ndarray) -> np.ndarray:
    """Strains (N, 3) from positions (N, 3, 3) and unstretched lengths (N, 3)."""
    d = position_m[:, TETHER_B] - position_m[:, TETHER_A]
    return np.linalg.norm(d, axis=-1) / lengths_m - 1.0


def _rotation_z(theta: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    zero, one = np.zeros_like(c), np.ones_like(c)
    return np.stack(
        [np.stack([c, -s, zero], -1), np.stack([s, c, zero], -1), np.stack([zero, zero, one], -1)],
        -2,
    )


# Inertial axes of the rotated frame (R, S, Z) -> paper axes (x0, y0, z0) = (Z, R, S).
_TO_PAPER_AXES = np.array([2, 0, 1])
_FROM_PAPER_AXES = np.array([1, 2, 0])


def to_orbital_frame(
    position_m: np.ndarray, velocity: np.ndarray, anomaly_rad: np.ndarray, e: float
) -> tuple[np.ndarray, np.ndarray]:
    """Inertial (N, 3, 3) positions/velocities -> orbital-frame (x0, y0, z0) positions/velocities.

    The velocity returned is the rate of change seen in the rotating frame, per 1/Omega.
    """
    theta = np.asarray(anomaly_rad, dtype=np.float64)
    rot = _rotation_z(theta)  # columns: R-hat, S-hat, Z-hat in inertial axes
    rate = anomaly_rate_v(theta, e)
    omega_cross_r = (
        np.stack([-position_m[..., 1], position_m[..., 0], np.zeros_like(position_m[..., 0])], -1)
        * rate[:, None, None]
    )
    pos_rot = np.einsum("nki,nsk->nsi", rot, position_m)
    vel_rot = np.einsum("nki,nsk->nsi", rot, velocity - omega_cross_r)
    return pos_rot[..., _TO_PAPER_AXES], vel_rot[..., _TO_PAPER_AXES]


def from_orbital_frame(
    position_m: np.ndarray, velocity: np.ndarray, anomaly_rad: float, e: float
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`to_orbital_frame` for one state: (3, 3) paper-axes -> inertial."""
    theta = float(anomaly_rad)
    rot = _rotation_z(np.array(theta))
    pos = position_m[:, _FROM_PAPER_AXES] @ rot.T
    vel = velocity[:, _FROM_PAPER_AXES] @ rot.T
    rate = anomaly_rate(theta, e)
    vel = vel + rate * np.stack([-pos[:, 1], pos[:, 0], np.zeros(3)], -1)
    return pos, vel


def paper_coordinates(
    position_m: np.ndarray, velocity: np.ndarray, anomaly_rad: np.ndarray, e: float
) -> dict[str, np.ndarray]:
    """The paper's r, beta, eta and their d/dtheta rates, each (N, 3), from inertial arrays."""
    theta = np.asarray(anomaly_rad, dtype=np.float64)
    p, v = to_orbital_frame(position_m, velocity, theta, e)
    x0, y0, z0 = p[..., 0], p[..., 1], p[..., 2]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    r = np.linalg.norm(p, axis=-1)
    rho2 = y0 * y0 + z0 * z0
    r_dot = (x0 * vx + y0 * vy + z0 * vz) / r
    beta = np.arctan2(z0, y0)
    if beta.shape[0] > 1:
        beta = np.unwrap(beta, axis=0)
    eta = np.arcsin(np.clip(x0 / r, -1.0, 1.0))
    beta_dot = (y0 * vz - z0 * vy) / rho2
    eta_dot = (vx * r - x0 * r_dot) / (r * np.sqrt(rho2))
    rate = anomaly_rate_v(theta, e)[:, None]
    return {
        "r": r,
        "beta": beta,
        "eta": eta,
        "r_rate": r_dot / rate,
        "beta_rate": beta_dot / rate,
        "eta_rate": eta_dot / rate,
    }


def state_from_paper(
    params: FormationParams,
    r_m,
    beta_rad,
    eta_rad,
    r_rate,
    beta_rate,
    eta_rate,
    unstretched_lengths_m,
    anomaly_rad: float = 0.0,
) -> FormationState:
    """State from the paper's independent coordinates of satellites 1 and 2 (pairs, rates d/dtheta).

    Satellite 3 follows from the centre-of-mass condition (paper Eqs 4-6). Angles in rad.
    """
    names = ("r_m", "beta_rad", "eta_rad", "r_rate", "beta_rate", "eta_rate")
    vals = []
    values = (r_m, beta_rad, eta_rad, r_rate, beta_rate, eta_rate)
    for name, value in zip(names, values, strict=True):
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape != (2,) or not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be a finite pair (satellites 1 and 2), got {value!r}")
        vals.append(arr)
    r, beta, eta, rp, bp, ep = vals
    if np.any(r <= 0):
        raise ValueError(f"r_m must be > 0 (allowed range (0, inf)), got {r_m!r}")
    theta = check.finite_float("anomaly_rad", anomaly_rad)
    e = params.eccentricity
    rate = anomaly_rate(theta, e)
    ce, se, cb, sb = np.cos(eta), np.sin(eta), np.cos(beta), np.sin(beta)
    pos = np.stack([r * se, r * ce * cb, r * ce * sb], -1)
    dpos = (
        np.stack(
            [
                rp * se + r * ce * ep,
                rp * ce * cb - r * se * ep * cb - r * ce * sb * bp,
                rp * ce * sb - r * se * ep * sb + r * ce * cb * bp,
            ],
            -1,
        )
        * rate
    )
    mu = params.mu
    p3 = -(mu[0] * pos[0] + mu[1] * pos[1]) / mu[2]
    v3 = -(mu[0] * dpos[0] + mu[1] * dpos[1]) / mu[2]
    pos_in, vel_in = from_orbital_frame(np.vstack([pos, p3]), np.vstack([dpos, v3]), theta, e)
    return make_state(params, pos_in, vel_in, theta, unstretched_lengths_m)


def elastic_energy(stiffness_m: float, strain: np.ndarray, lengths_m: np.ndarray) -> np.ndarray:
    """Elastic energy sum_j C l_j0 eps_j^2 / 2 over taut tethers (per unit m, m^2 Omega^2)."""
    taut = np.where(strain > 0.0, strain, 0.0)
    return 0.5 * stiffness_m * np.sum(lengths_m * taut * taut, axis=-1)


def energy(params: FormationParams, state: FormationState) -> float:
    """Inertial-frame energy of the relative motion: kinetic + tidal + elastic (per unit m)."""
    mu = params.mu
    kinetic = 0.5 * np.sum(mu * np.sum(state.velocity**2, axis=-1))
    tidal = 0.0
    if params.gravity_gradient:
        n3 = tidal_factor(state.anomaly_rad, params.eccentricity)
        rhat = np.array([np.cos(state.anomaly_rad), np.sin(state.anomaly_rad), 0.0])
        radial = state.position_m @ rhat
        tidal = -0.5 * n3 * np.sum(mu * (3.0 * radial**2 - np.sum(state.position_m**2, -1)))
    elastic = elastic_energy(params.stiffness_m, state.strain(), state.unstretched_lengths_m)
    return float(kinetic + tidal + elastic)


def angular_momentum(params: FormationParams, state: FormationState) -> np.ndarray:
    """Spin angular momentum about S in inertial axes (3,), per unit m [m^2 Omega]."""
    return np.sum(params.mu[:, None] * np.cross(state.position_m, state.velocity), axis=0)


def jacobi_integral(params: FormationParams, state: FormationState) -> float:
    """Jacobi integral E - Omega . H (circular orbit, constant lengths: conserved exactly)."""
    if params.eccentricity != 0.0:
        raise ValueError(
            f"the Jacobi integral exists only for a circular orbit; eccentricity="
            f"{params.eccentricity!r} (allowed: 0)"
        )
    return energy(params, state) - float(angular_momentum(params, state)[2])
