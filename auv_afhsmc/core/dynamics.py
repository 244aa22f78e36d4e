"""4-DOF AUV dynamics as pure functions (paper eq. 1; Fossen 2011, ch. 6-8).

    eta_dot = J(eta) nu                                                     (eq. 1)
    M nu_dot + C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta)
        = B a + tau_wave + M_A nu_c_dot,   nu_r = nu - nu_c                 (eq. 1 with current)
    a_dot = (sat(a_cmd) - a) / T                                            (actuator lag)

The state vector is x = [x, y, z, psi, u, v, w, r, a_1 .. a_n]: position [m] in ``odom`` (z up),
yaw [rad], body velocities [m/s, rad/s], actuator outputs [N or N m]. The input vector is
u = [a_cmd_1 .. a_cmd_n, Vc_x, Vc_y, Vc_z, tau_wave (4)]: actuator commands [N, N m], the ocean
current in the world frame [m/s] (constant and irrotational over a step) and the wave force in
the body frame [N, N m]. Nothing here mutates its arguments.
"""
from __future__ import annotations

import math

import numpy as np

from .vehicle import VehicleParams

N_ETA = 4
N_NU = 4


def wrap_angle(a):
    """Wrap an angle (or array of angles) to (-pi, pi] [rad]."""
    if isinstance(a, float):                     # the hot path of the control loop
        w = math.fmod(a + math.pi, 2.0 * math.pi)
        w = (w + 2.0 * math.pi if w < 0.0 else w) - math.pi
        return math.pi if w == -math.pi else w
    w = np.mod(np.asarray(a, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    w = np.where(w == -np.pi, np.pi, w)
    return float(w) if np.ndim(w) == 0 else w


def J(psi: float) -> np.ndarray:
    """Kinematic transform J(eta) = blockdiag(R(psi), 1, 1) (paper eq. 1)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


def kinematics(eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """eta_dot = J(eta) nu [m/s, rad/s]."""
    c, s = math.cos(eta[3]), math.sin(eta[3])
    return np.array([c * nu[0] - s * nu[1], s * nu[0] + c * nu[1], nu[2], nu[3]])


def coriolis_matrix(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """C(nu) of a symmetric mass matrix M, Fossen's skew-symmetric form (Thm. 3.2).

    The 6-DOF form with p = q = 0 reduced to (u, v, w, r): with a = M[:3] nu,
    C = [[0, 0, 0, -a_v], [0, 0, 0, a_u], [0, 0, 0, 0], [a_v, -a_u, 0, 0]].
    """
    a = M[:3] @ nu
    return np.array([[0.0, 0.0, 0.0, -a[1]], [0.0, 0.0, 0.0, a[0]], [0.0, 0.0, 0.0, 0.0],
                     [a[1], -a[0], 0.0, 0.0]])


def coriolis(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """C(nu) nu [N, N m] without forming the matrix."""
    a = M[:3] @ nu
    r = nu[3]
    return np.array([-r * a[1], r * a[0], 0.0, nu[0] * a[1] - nu[1] * a[0]])


def damping_matrix(nu: np.ndarray, p: VehicleParams) -> np.ndarray:
    """D(nu): linear plus quadratic diagonal damping and the sway-yaw term D[v, r] = -Y_r."""
    D = np.diag(p.d_lin + p.d_quad * np.abs(nu))
    D[1, 3] = p.d_vr
    return D


def damping(nu: np.ndarray, p: VehicleParams) -> np.ndarray:
    """D(nu) nu [N, N m]."""
    f = (p.d_lin + p.d_quad * np.abs(nu)) * nu
    f[1] += p.d_vr * nu[3]
    return f


def restoring(eta: np.ndarray, p: VehicleParams) -> np.ndarray:
    """g(eta): net buoyancy Z_0 acts along +z (up); no roll/pitch, so body z = world z."""
    return np.array([0.0, 0.0, -p.Z_0, 0.0])


def current_body(psi: float, vc_world: np.ndarray) -> np.ndarray:
    """Ocean current velocity in the body frame nu_c = [u_c, v_c, w_c, 0] [m/s]."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([c * vc_world[0] + s * vc_world[1], -s * vc_world[0] + c * vc_world[1],
                     vc_world[2], 0.0])


def actuator_output(a: np.ndarray, a_cmd: np.ndarray, p: VehicleParams) -> np.ndarray:
    """Force the actuators produce: their lag state, or the saturated command where T = 0."""
    return np.where(p.lag > 0.0, a, np.clip(a_cmd, -p.limits, p.limits))


def hydrodynamic(nu: np.ndarray, nu_c: np.ndarray, p: VehicleParams) -> np.ndarray:
    """C_A(nu_r) nu_r + D(nu_r) nu_r [N, N m]: the forces that depend on the relative flow."""
    nu_r = nu - nu_c
    return coriolis(p.M_A, nu_r) + damping(nu_r, p)


def nu_c_dot(nu: np.ndarray, nu_c: np.ndarray) -> np.ndarray:
    """Body-frame rate of a current that is constant in the world frame: -S(r) nu_c."""
    r = nu[3]
    return np.array([r * nu_c[1], -r * nu_c[0], 0.0, 0.0])


def _constants(p: VehicleParams) -> tuple:
    """The parameters plant_rhs needs, as plain floats, computed once per parameter object."""
    c = p.__dict__.get('_rhs_constants')
    if c is None:
        n = p.n_act
        c = (n, p.M_RB.tolist(), p.M_A.tolist(), p.M_inv.tolist(), p.B.tolist(),
             p.d_lin.tolist(), p.d_quad.tolist(), float(p.d_vr), float(p.Z_0),
             p.limits.tolist(), p.lag.tolist())
        object.__setattr__(p, '_rhs_constants', c)    # a cache on the frozen dataclass
    return c


def plant_rhs(t: float, x: np.ndarray, u: np.ndarray, p: VehicleParams) -> np.ndarray:
    """x_dot = f(t, x, u, params): the full plant with actuators (module docstring).

    Written out with floats (the terms of ``coriolis``, ``damping``, ``current_body``,
    ``nu_c_dot`` and ``actuator_output``, in that order), because it runs four times per step.
    ``core/reference.py`` builds the same model from matrices, and a test holds the two equal.
    """
    n, M_RB, M_A, M_inv, B, d_lin, d_quad, d_vr, Z_0, lim, lag = _constants(p)
    xs = x.tolist() if isinstance(x, np.ndarray) else list(x)
    us = u.tolist() if isinstance(u, np.ndarray) else list(u)
    psi = xs[3]
    nu = xs[4:8]
    a = xs[8:8 + n]
    a_cmd, vc, wave = us[:n], us[n:n + 3], us[n + 3:n + 7]
    cs, sn = math.cos(psi), math.sin(psi)
    # current in the body frame and its body-frame rate
    nuc = (cs * vc[0] + sn * vc[1], -sn * vc[0] + cs * vc[1], vc[2], 0.0)
    r = nu[3]
    ncd = (r * nuc[1], -r * nuc[0], 0.0, 0.0)
    # actuator output (lag state, or the saturated command where T = 0) and its rate
    out, a_dot = [], []
    for j in range(n):
        cmd = min(max(a_cmd[j], -lim[j]), lim[j])
        if lag[j] > 0.0:
            out.append(a[j])
            a_dot.append((cmd - a[j]) / lag[j])
        else:
            out.append(cmd)
            a_dot.append(0.0)
    nur = (nu[0] - nuc[0], nu[1] - nuc[1], nu[2] - nuc[2], nu[3] - nuc[3])
    rhs = []
    for i in range(4):
        tau = wave[i]
        for j in range(n):
            tau += B[i][j] * out[j]
        for j in range(2):                   # M_A nu_c_dot (only u, v components)
            tau += M_A[i][j] * ncd[j]
        rhs.append(tau)
    # C(nu) nu of M_RB (with nu) and of M_A (with nu_r), Fossen's 4-DOF form
    for M, w in ((M_RB, nu), (M_A, nur)):
        a0 = M[0][0] * w[0] + M[0][1] * w[1] + M[0][2] * w[2] + M[0][3] * w[3]
        a1 = M[1][0] * w[0] + M[1][1] * w[1] + M[1][2] * w[2] + M[1][3] * w[3]
        rw = w[3]
        rhs[0] -= -rw * a1
        rhs[1] -= rw * a0
        rhs[3] -= w[0] * a1 - w[1] * a0
    # D(nu_r) nu_r and g(eta)
    for i in range(4):
        rhs[i] -= (d_lin[i] + d_quad[i] * abs(nur[i])) * nur[i]
    rhs[1] -= d_vr * nur[3]
    rhs[2] += Z_0
    nu_dot = [M_inv[i][0] * rhs[0] + M_inv[i][1] * rhs[1] + M_inv[i][2] * rhs[2]
              + M_inv[i][3] * rhs[3] for i in range(4)]
    eta_dot = [cs * nu[0] - sn * nu[1], sn * nu[0] + cs * nu[1], nu[2], nu[3]]
    return np.array(eta_dot + nu_dot + a_dot)


def disturbance_wrench(x: np.ndarray, u: np.ndarray, p: VehicleParams) -> np.ndarray:
    """The environmental generalized force of this state and input [N, N m].

    Waves plus what the current adds: the relative-flow forces minus those in still water.
    """
    n = p.n_act
    eta, nu = x[:4], x[4:8]
    vc, tau_wave = u[n:n + 3], u[n + 3:n + 7]
    nu_c = current_body(eta[3], vc)
    still = hydrodynamic(nu, np.zeros(4), p)
    return tau_wave + still - hydrodynamic(nu, nu_c, p) + p.M_A @ nu_c_dot(nu, nu_c)


def kinetic_energy(nu: np.ndarray, p: VehicleParams) -> float:
    """T = nu^T M nu / 2 [J]."""
    return 0.5 * float(nu @ p.M @ nu)


def state_vector(eta, nu, a=None, n_act: int = 3) -> np.ndarray:
    """Assemble x = [eta, nu, a] (a defaults to zeros)."""
    a = np.zeros(n_act) if a is None else np.asarray(a, dtype=float)
    return np.concatenate((np.asarray(eta, dtype=float), np.asarray(nu, dtype=float), a))
