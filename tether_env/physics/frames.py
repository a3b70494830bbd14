"""Frame conversions: inertial integration axes <-> the paper's orbital frame and coordinates.

Frames (see :mod:`tether_env.physics.state`): inertial X toward perigee, Y in the orbital plane,
Z along the orbit normal; the paper's orbital frame (x0 normal, y0 local vertical, z0 along-track)
rotates with the true anomaly theta. The paper's coordinates of satellite i are r_i, the in-plane
angle beta_i from the local vertical and the out-of-plane angle eta_i, with rates d/dtheta.

Each conversion is one compiled function of one state; the numpy wrappers in ``state`` loop it
over samples, and the env core calls it directly, so the env observes exactly what
``paper_coordinates`` returns.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import Layout
from .orbit import anomaly_rate, tidal_factor

# Output of :func:`formation_kinematics`.
KINEMATICS = Layout(
    "Kinematics",
    [
        ("beta1", 1),  # beta_1 [rad]
        ("beta1_rate", 1),  # beta'_1 (d/dtheta)
        ("eta", 3),  # eta_i [rad]
        ("eta_rate", 3),  # eta'_i (d/dtheta)
        ("spin", 1),  # inertial spin H_z / I_z [Omega]
        ("tidal", 1),  # tidal factor n3 = (a/R)^3
    ],
)
KINEMATICS_COL = KINEMATICS.index
N_KINEMATICS = KINEMATICS.size
# Rows of the (6, 3) output of :func:`paper_coordinates_of`.
COORDINATES = ("r", "beta", "eta", "r_rate", "beta_rate", "eta_rate")


@njit(cache=True, error_model="numpy")
def out_of_plane_angle(p):
    """eta of a satellite at ``p`` (3,) relative to the centre of mass: its elevation above the
    orbital plane [rad]."""
    r = math.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
    return math.asin(min(1.0, max(-1.0, p[2] / r)))


@njit(cache=True, error_model="numpy", inline="always")
def satellite_coordinates(pos, vel, i, c, s, rate):
    """(r, beta, eta, r', beta', eta') of satellite ``i`` (rates d/dtheta) from inertial ``pos``,
    ``vel`` (3, 3), with c, s = cos, sin theta and ``rate`` = d theta/dt."""
    x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
    vx, vy, vz = vel[i, 0] + rate * y, vel[i, 1] - rate * x, vel[i, 2]  # rotating-frame rate
    vert, along = x * c + y * s, -x * s + y * c
    dvert, dalong = vx * c + vy * s, -vx * s + vy * c
    rho2 = vert * vert + along * along
    r = math.sqrt(rho2 + z * z)
    r_dot = (vert * dvert + along * dalong + z * vz) / r
    beta = math.atan2(along, vert)
    beta_rate = (vert * dalong - along * dvert) / rho2 / rate
    eta = out_of_plane_angle(pos[i])
    eta_rate = (vz * r - z * r_dot) / (r * math.sqrt(rho2)) / rate
    return r, beta, eta, r_dot / rate, beta_rate, eta_rate


@njit(cache=True, error_model="numpy")
def paper_coordinates_of(pos, vel, theta, e, out):
    """The paper's coordinates of one state into ``out`` (6, 3): rows ``COORDINATES``."""
    c, s = math.cos(theta), math.sin(theta)
    rate = anomaly_rate(theta, e)
    for i in range(3):
        coords = satellite_coordinates(pos, vel, i, c, s, rate)
        for k in range(6):
            out[k, i] = coords[k]


@njit(cache=True, error_model="numpy")
def paper_coordinates_v(pos, vel, theta, e, out):
    """:func:`paper_coordinates_of` for N states: pos, vel (N, 3, 3), theta (N,), out (N, 6, 3)."""
    for n in range(theta.shape[0]):
        paper_coordinates_of(pos[n], vel[n], theta[n], e, out[n])


@njit(cache=True, error_model="numpy")
def formation_kinematics(pos, vel, theta, e, mu, out):
    """Orbital-frame angles of the formation into ``out`` (N_KINEMATICS,), see ``KINEMATICS``:
    beta_1, beta'_1, eta_1..3, eta'_1..3 (rates d/dtheta), inertial spin H_z / I_z [Omega] and
    the tidal factor n3."""
    c, s = math.cos(theta), math.sin(theta)
    rate = anomaly_rate(theta, e)
    h = 0.0
    inertia = 0.0
    for i in range(3):
        _, beta, eta, _, beta_rate, eta_rate = satellite_coordinates(pos, vel, i, c, s, rate)
        if i == 0:
            out[KINEMATICS_COL.beta1] = beta
            out[KINEMATICS_COL.beta1_rate] = beta_rate
        out[KINEMATICS_COL.eta + i] = eta
        out[KINEMATICS_COL.eta_rate + i] = eta_rate
        x, y = pos[i, 0], pos[i, 1]
        h += mu[i] * (x * vel[i, 1] - y * vel[i, 0])
        inertia += mu[i] * (x * x + y * y)
    out[KINEMATICS_COL.spin] = h / inertia
    out[KINEMATICS_COL.tidal] = tidal_factor(theta, e)


@njit(cache=True, error_model="numpy")
def rotation_about_normal(theta):
    """(3, 3) rotation by ``theta`` about inertial Z (columns: local vertical, along-track, Z)."""
    c, s = math.cos(theta), math.sin(theta)
    rot = np.zeros((3, 3))
    rot[0, 0], rot[0, 1], rot[1, 0], rot[1, 1], rot[2, 2] = c, -s, s, c, 1.0
    return rot


@njit(cache=True, error_model="numpy")
def to_paper_axes(pos, vel, theta, e, out_pos, out_vel):
    """Inertial (3, 3) positions/velocities -> orbital-frame axes (x0, y0, z0) into ``out_*``; the
    velocity is the rate of change seen in the rotating frame, per 1/Omega."""
    c, s = math.cos(theta), math.sin(theta)
    rate = anomaly_rate(theta, e)
    for i in range(3):
        x, y = pos[i, 0], pos[i, 1]
        vx, vy = vel[i, 0] + rate * y, vel[i, 1] - rate * x
        out_pos[i, 0], out_pos[i, 1], out_pos[i, 2] = pos[i, 2], x * c + y * s, -x * s + y * c
        out_vel[i, 0], out_vel[i, 1], out_vel[i, 2] = vel[i, 2], vx * c + vy * s, -vx * s + vy * c


@njit(cache=True, error_model="numpy")
def from_paper_axes(pos, vel, theta, e, out_pos, out_vel):
    """Inverse of :func:`to_paper_axes`: (3, 3) orbital-frame axes -> inertial, into ``out_*``."""
    rot_t = rotation_about_normal(theta).T
    p = np.empty((3, 3))
    v = np.empty((3, 3))
    for i in range(3):  # paper axes (x0, y0, z0) -> rotated inertial (R, S, Z)
        p[i, 0], p[i, 1], p[i, 2] = pos[i, 1], pos[i, 2], pos[i, 0]
        v[i, 0], v[i, 1], v[i, 2] = vel[i, 1], vel[i, 2], vel[i, 0]
    p_in = p @ rot_t
    v_in = v @ rot_t
    rate = anomaly_rate(theta, e)
    for i in range(3):
        out_pos[i, 0], out_pos[i, 1], out_pos[i, 2] = p_in[i, 0], p_in[i, 1], p_in[i, 2]
        out_vel[i, 0] = v_in[i, 0] + rate * -p_in[i, 1]
        out_vel[i, 1] = v_in[i, 1] + rate * p_in[i, 0]
        out_vel[i, 2] = v_in[i, 2] + rate * 0.0


@njit(cache=True, error_model="numpy")
def to_paper_axes_v(pos, vel, theta, e, out_pos, out_vel):
    """:func:`to_paper_axes` for N states (N, 3, 3)."""
    for n in range(theta.shape[0]):
        to_paper_axes(pos[n], vel[n], theta[n], e, out_pos[n], out_vel[n])
