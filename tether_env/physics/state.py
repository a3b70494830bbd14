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

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .. import _validation as check
from .frames import COORDINATES, from_paper_axes, paper_coordinates_v, to_paper_axes_v
from .orbit import anomaly_rate, tidal_factor, time_from_anomaly
from .params import FormationParams
from .topology import tether_strains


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


@njit(cache=True, error_model="numpy")
def _strains_v(pos, lengths, out):
    for n in range(pos.shape[0]):
        tether_strains(pos[n], lengths[n], out[n])


def strains(position_m: np.ndarray, lengths_m: np.ndarray) -> np.ndarray:
    """Strains (N, 3) from positions (N, 3, 3) and unstretched lengths (N, 3):
    :func:`tether_env.physics.topology.tether_strains` per sample."""
    pos = np.ascontiguousarray(position_m, dtype=np.float64)
    lengths = np.ascontiguousarray(np.broadcast_to(lengths_m, (pos.shape[0], 3)), dtype=np.float64)
    out = np.empty((pos.shape[0], 3))
    _strains_v(pos, lengths, out)
    return out


def _samples(position_m, velocity, anomaly_rad):
    pos = np.ascontiguousarray(position_m, dtype=np.float64)
    vel = np.ascontiguousarray(velocity, dtype=np.float64)
    theta = np.ascontiguousarray(np.broadcast_to(anomaly_rad, pos.shape[:1]), dtype=np.float64)
    return pos, vel, theta


def to_orbital_frame(
    position_m: np.ndarray, velocity: np.ndarray, anomaly_rad: np.ndarray, e: float
) -> tuple[np.ndarray, np.ndarray]:
    """Inertial (N, 3, 3) positions/velocities -> orbital-frame (x0, y0, z0) positions/velocities.

    The velocity returned is the rate of change seen in the rotating frame, per 1/Omega
    (:func:`tether_env.physics.frames.to_paper_axes` per sample).
    """
    pos, vel, theta = _samples(position_m, velocity, anomaly_rad)
    out_pos, out_vel = np.empty_like(pos), np.empty_like(vel)
    to_paper_axes_v(pos, vel, theta, float(e), out_pos, out_vel)
    return out_pos, out_vel


def from_orbital_frame(
    position_m: np.ndarray, velocity: np.ndarray, anomaly_rad: float, e: float
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`to_orbital_frame` for one state: (3, 3) paper-axes -> inertial."""
    pos, vel = np.empty((3, 3)), np.empty((3, 3))
    from_paper_axes(
        np.ascontiguousarray(position_m, dtype=np.float64),
        np.ascontiguousarray(velocity, dtype=np.float64),
        float(anomaly_rad),
        float(e),
        pos,
        vel,
    )
    return pos, vel


def paper_coordinates(
    position_m: np.ndarray, velocity: np.ndarray, anomaly_rad: np.ndarray, e: float
) -> dict[str, np.ndarray]:
    """The paper's r, beta, eta and their d/dtheta rates, each (N, 3), from inertial arrays
    (:func:`tether_env.physics.frames.paper_coordinates_of` per sample; beta unwrapped)."""
    pos, vel, theta = _samples(position_m, velocity, anomaly_rad)
    out = np.empty((pos.shape[0], 6, 3))
    paper_coordinates_v(pos, vel, theta, float(e), out)
    coords = {name: out[:, k, :] for k, name in enumerate(COORDINATES)}
    if coords["beta"].shape[0] > 1:
        coords["beta"] = np.unwrap(coords["beta"], axis=0)
    return coords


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
    pos, vel = np.empty((3, 3)), np.empty((3, 3))
    state_from_paper_of(params.mu, theta, params.eccentricity, r, beta, eta, rp, bp, ep, pos, vel)
    return make_state(params, pos, vel, theta, unstretched_lengths_m)


@njit(cache=True, error_model="numpy")
def state_from_paper_of(mu, theta, e, r, beta, eta, r_rate, beta_rate, eta_rate, pos, vel):
    """Inertial ``pos``, ``vel`` (3, 3) from the paper's coordinates of satellites 1 and 2 (pairs,
    rates d/dtheta) at anomaly ``theta``; satellite 3 from the centre of mass (Eqs 4-6)."""
    rate = anomaly_rate(theta, e)
    p, v = np.empty((3, 3)), np.empty((3, 3))
    for i in range(2):
        ce, se = math.cos(eta[i]), math.sin(eta[i])
        cb, sb = math.cos(beta[i]), math.sin(beta[i])
        ri, rp, ep, bp = r[i], r_rate[i], eta_rate[i], beta_rate[i]
        p[i, 0], p[i, 1], p[i, 2] = ri * se, ri * ce * cb, ri * ce * sb
        v[i, 0] = (rp * se + ri * ce * ep) * rate
        v[i, 1] = (rp * ce * cb - ri * se * ep * cb - ri * ce * sb * bp) * rate
        v[i, 2] = (rp * ce * sb - ri * se * ep * sb + ri * ce * cb * bp) * rate
    for d in range(3):
        p[2, d] = -(mu[0] * p[0, d] + mu[1] * p[1, d]) / mu[2]
        v[2, d] = -(mu[0] * v[0, d] + mu[1] * v[1, d]) / mu[2]
    from_paper_axes(p, v, theta, e, pos, vel)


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
