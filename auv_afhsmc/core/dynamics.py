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

from .jit import njit
from .layout import Layout
from .vehicle import VehicleParams

N_ETA = 4
N_NU = 4


def wrap_angle(a):
    """Wrap an angle (or array of angles) to (-pi, pi] [rad]."""
    if isinstance(a, float):                     # the hot path of the control loop
        return wrap_kernel(a)
    w = np.mod(np.asarray(a, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    w = np.where(w == -np.pi, np.pi, w)
    return float(w) if np.ndim(w) == 0 else w


def J(psi: float) -> np.ndarray:
    """Kinematic transform J(eta) = blockdiag(R(psi), 1, 1) (paper eq. 1)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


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


#: Layout of :func:`pack_vehicle`: the model's matrices row-major, then the actuators' n
#: columns (:data:`ACTUATORS`)
VEHICLE_PACK = Layout('packed vehicle', (
    'n', 'd_vr', 'Z_0', ('M_RB', 16), ('M_A', 16), ('M_inv', 16), ('M', 16), ('d_lin', 4),
    ('d_quad', 4), ('actuators', -1)))
#: the actuators' part of it, offsets in units of n: B (4 x n), B_pinv (n x 4), limits, lags
ACTUATORS = Layout('actuators per actuator', (('B', 4), ('B_pinv', 4), 'limits', 'lag'))
_N, _DVR, _Z0, _MRB, _MA, _MINV, _M, _DLIN, _DQUAD, _B = (
    VEHICLE_PACK.at(f) for f in ('n', 'd_vr', 'Z_0', 'M_RB', 'M_A', 'M_inv', 'M', 'd_lin',
                                 'd_quad', 'actuators'))
_A_BPINV, _A_LIMITS, _A_LAG = (ACTUATORS.at(f) for f in ('B_pinv', 'limits', 'lag'))


def pack_vehicle(p: VehicleParams) -> np.ndarray:
    """The parameters the kernels need as one read-only float vector (:data:`VEHICLE_PACK`),
    built once per object."""
    c = p.__dict__.get('_packed')
    if c is None:
        # the columns in ACTUATORS' order, each field n times its size
        tail = np.concatenate([np.ravel(getattr(p, f)) for f in ACTUATORS.names])
        c = VEHICLE_PACK.pack({'n': p.n_act, 'd_vr': p.d_vr, 'Z_0': p.Z_0, 'M_RB': p.M_RB,
                               'M_A': p.M_A, 'M_inv': p.M_inv, 'M': p.M, 'd_lin': p.d_lin,
                               'd_quad': p.d_quad, 'actuators': tail})
        c.setflags(write=False)
        object.__setattr__(p, '_packed', c)    # a cache on the frozen dataclass
    return c


@njit
def wrap_kernel(a: float) -> float:
    """Wrap an angle to (-pi, pi] [rad] (the kernels' scalar form of :func:`wrap_angle`)."""
    w = a + math.pi
    if not 0.0 <= w < 2.0 * math.pi:        # fmod(w, 2 pi) is w itself inside [0, 2 pi)
        w = np.fmod(w, 2.0 * math.pi)
        w = w + 2.0 * math.pi if w < 0.0 else w
    w -= math.pi
    return math.pi if w == -math.pi else w


@njit
def _sub_coriolis(vp: np.ndarray, m0: int, w: np.ndarray, rhs: np.ndarray) -> None:
    """rhs -= C(w) w of the mass matrix at ``vp[m0:m0 + 16]`` (:func:`coriolis`)."""
    a0 = vp[m0] * w[0] + vp[m0 + 1] * w[1] + vp[m0 + 2] * w[2] + vp[m0 + 3] * w[3]
    a1 = vp[m0 + 4] * w[0] + vp[m0 + 5] * w[1] + vp[m0 + 6] * w[2] + vp[m0 + 7] * w[3]
    rhs[0] += w[3] * a1
    rhs[1] -= w[3] * a0
    rhs[3] -= w[0] * a1 - w[1] * a0


@njit
def _sub_damping(vp: np.ndarray, w: np.ndarray, rhs: np.ndarray) -> None:
    """rhs -= D(w) w, linear plus quadratic diagonal damping and the sway-yaw term
    (:func:`damping`)."""
    for i in range(4):
        rhs[i] -= (vp[_DLIN + i] + vp[_DQUAD + i] * abs(w[i])) * w[i]
    rhs[1] -= vp[_DVR] * w[3]


@njit
def _minv_mul(vp: np.ndarray, rhs: np.ndarray, out: np.ndarray, o: int) -> None:
    """out[o:o + 4] = M^-1 rhs, the accelerations nu_dot of the generalized forces rhs."""
    for i in range(4):
        out[o + i] = (vp[_MINV + 4 * i] * rhs[0] + vp[_MINV + 4 * i + 1] * rhs[1]
                      + vp[_MINV + 4 * i + 2] * rhs[2] + vp[_MINV + 4 * i + 3] * rhs[3])


@njit
def nominal_forces_kernel(vp: np.ndarray, nu: np.ndarray, out: np.ndarray) -> None:
    """n(nu) = -(C(nu) nu + D(nu) nu + g) of the still-water model M nu_dot = tau + n(nu) into
    ``out`` [N, N, N, N m]: C of M = M_RB + M_A (C is linear in M), no current knowledge."""
    out[:] = 0.0
    _sub_coriolis(vp, _M, nu, out)
    _sub_damping(vp, nu, out)
    out[2] += vp[_Z0]


@njit(allocates=True)
def nominal_accel_kernel(vp: np.ndarray, nu: np.ndarray, tau: np.ndarray,
                         out: np.ndarray) -> None:
    """nu_dot of the still-water model M nu_dot = tau + n(nu) (:func:`nominal_forces_kernel`;
    no actuator lag) into ``out``: what a controller expects its wrench tau [N, N, N, N m] to
    do, for ``vp`` of :func:`pack_vehicle`."""
    nominal_accel_into(vp, nu, tau, out, np.empty(4))


@njit
def nominal_accel_into(vp: np.ndarray, nu: np.ndarray, tau: np.ndarray, out: np.ndarray,
                       rhs: np.ndarray) -> None:
    """:func:`nominal_accel_kernel` with the scratch ``rhs`` (4 floats): no allocation."""
    nominal_forces_kernel(vp, nu, rhs)
    for i in range(4):
        rhs[i] += tau[i]
    _minv_mul(vp, rhs, out, 0)


@njit(allocates=True)
def rhs_kernel(x: np.ndarray, u: np.ndarray, vp: np.ndarray, out: np.ndarray) -> None:
    """x_dot of the full plant (module docstring) into ``out``; ``vp`` from :func:`pack_vehicle`.

    Written out with floats (the terms of ``coriolis``, ``damping``, ``current_body``,
    ``nu_c_dot`` and ``actuator_output``, in that order), because it runs four times per step.
    ``core/reference.py`` builds the same model from matrices, and a test holds the two equal.
    """
    _rhs_kernel(x, u, vp, out, np.empty(4), np.empty(4))


@njit
def _rhs_kernel(x: np.ndarray, u: np.ndarray, vp: np.ndarray, out: np.ndarray,
                nur: np.ndarray, rhs: np.ndarray) -> None:
    """:func:`rhs_kernel` with its two 4-vectors of scratch given (no allocation)."""
    n = int(vp[_N])
    b0 = _B
    lim0 = _B + _A_LIMITS * n
    lag0 = _B + _A_LAG * n
    psi = x[3]
    cs, sn = math.cos(psi), math.sin(psi)
    vc0, vc1, vc2 = u[n], u[n + 1], u[n + 2]
    # current in the body frame and its body-frame rate
    nuc0, nuc1, nuc2 = cs * vc0 + sn * vc1, -sn * vc0 + cs * vc1, vc2
    r = x[7]
    ncd0, ncd1 = r * nuc1, -r * nuc0
    nu0, nu1, nu2, nu3 = x[4], x[5], x[6], x[7]
    nur[0], nur[1], nur[2], nur[3] = nu0 - nuc0, nu1 - nuc1, nu2 - nuc2, nu3
    for i in range(4):
        rhs[i] = u[n + 3 + i]
    # actuator output (lag state, or the saturated command where T = 0) and its rate
    for j in range(n):
        lim, lag = vp[lim0 + j], vp[lag0 + j]
        cmd = min(max(u[j], -lim), lim)
        if lag > 0.0:
            o = x[8 + j]
            out[8 + j] = (cmd - o) / lag
        else:
            o = cmd
            out[8 + j] = 0.0
        for i in range(4):
            rhs[i] += vp[b0 + i * n + j] * o
    for i in range(4):                       # M_A nu_c_dot (only u, v components)
        rhs[i] += vp[_MA + 4 * i] * ncd0 + vp[_MA + 4 * i + 1] * ncd1
    # C(nu) nu of M_RB (with nu) and of M_A (with nu_r), Fossen's 4-DOF form
    _sub_coriolis(vp, _MRB, x[4:8], rhs)
    _sub_coriolis(vp, _MA, nur, rhs)
    # D(nu_r) nu_r and g(eta)
    _sub_damping(vp, nur, rhs)
    rhs[2] += vp[_Z0]
    _minv_mul(vp, rhs, out, 4)
    out[0] = cs * nu0 - sn * nu1
    out[1] = sn * nu0 + cs * nu1
    out[2] = nu2
    out[3] = nu3


@njit
def command_kernel(wrench: np.ndarray, vp: np.ndarray, u: np.ndarray) -> None:
    """Actuator commands ``u[:n]`` for a generalized force through the least-squares inverse
    of B [N, N m]."""
    n = int(vp[_N])
    bp = _B + _A_BPINV * n
    for j in range(n):
        a = 0.0
        for i in range(4):
            a += vp[bp + 4 * j + i] * wrench[i]
        u[j] = a


@njit(allocates=True)
def rk4_kernel(x: np.ndarray, u: np.ndarray, h: float, vp: np.ndarray) -> np.ndarray:
    """One RK4 step of :func:`rhs_kernel` with the input held (``integrators.rk4_step``)."""
    out = np.empty_like(x)
    rk4_step_kernel(x, u, h, vp, rk4_work(x.shape[0]), out)
    return out


@njit(allocates=True)
def rk4_work(m: int) -> np.ndarray:
    """The scratch of :func:`rk4_step_kernel` for a state of ``m`` entries."""
    return np.empty((7, max(m, 4)))


@njit
def rk4_step_kernel(x: np.ndarray, u: np.ndarray, h: float, vp: np.ndarray, work: np.ndarray,
                    out: np.ndarray) -> None:
    """:func:`rk4_kernel` into ``out`` (which may be ``x``) with the scratch ``work``
    (:func:`rk4_work`): no allocation, the same arithmetic in the same order."""
    m = x.shape[0]
    k1, k2, k3, k4, xt = work[0, :m], work[1, :m], work[2, :m], work[3, :m], work[4, :m]
    nur, rhs = work[5, :4], work[6, :4]
    hh = 0.5 * h
    _rhs_kernel(x, u, vp, k1, nur, rhs)
    for i in range(m):
        xt[i] = x[i] + hh * k1[i]
    _rhs_kernel(xt, u, vp, k2, nur, rhs)
    for i in range(m):
        xt[i] = x[i] + hh * k2[i]
    _rhs_kernel(xt, u, vp, k3, nur, rhs)
    for i in range(m):
        xt[i] = x[i] + h * k3[i]
    _rhs_kernel(xt, u, vp, k4, nur, rhs)
    h6 = h / 6.0
    for i in range(m):
        out[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


def plant_rhs(t: float, x: np.ndarray, u: np.ndarray, p: VehicleParams) -> np.ndarray:
    """x_dot = f(t, x, u, params): the full plant with actuators (module docstring)."""
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    n = p.B.shape[1]
    # the compiled kernel does not check bounds: a short u would be read past its end
    if x.shape != (N_ETA + N_NU + n,) or u.shape != (n + 7,):
        raise ValueError(f'plant_rhs: x needs {N_ETA + N_NU + n} entries and u {n + 7} '
                         f'(commands, current, wave wrench), got {x.shape} and {u.shape}')
    out = np.empty(x.shape[0])
    rhs_kernel(x, u, pack_vehicle(p), out)
    return out


@njit
def _hydro_kernel(vp: np.ndarray, nu: np.ndarray, nuc0: float, nuc1: float, nuc2: float,
                  w: np.ndarray, out: np.ndarray) -> None:
    """C_A(nu_r) nu_r + D(nu_r) nu_r [N, N m] (:func:`hydrodynamic`) into ``out``, the relative
    velocity nu_r [m/s, rad/s] into ``w``."""
    w[0], w[1], w[2], w[3] = nu[0] - nuc0, nu[1] - nuc1, nu[2] - nuc2, nu[3]
    for i in range(4):
        out[i] = 0.0
    _sub_coriolis(vp, _MA, w, out)
    _sub_damping(vp, w, out)
    for i in range(4):
        out[i] = -out[i]


#: Rows of :func:`measure_kernel`'s output (each a 4-vector); the last three are its
#: working rows: the hydrodynamic forces in still water and in the current, and the velocity
#: relative to the water
MEASUREMENT = Layout('measurement rows', ('eta', 'nu', 'applied', 'disturbance', 'eta_true',
                                          'still', 'moving', 'nu_r'))
M_ETA, M_NU, M_APPLIED, M_DISTURBANCE, M_ETA_TRUE, _M_STILL, _M_MOVING, _M_NU_R = (
    MEASUREMENT.at(f) for f in MEASUREMENT.names)
N_MEASUREMENT = MEASUREMENT.size


@njit
def measure_kernel(x: np.ndarray, u: np.ndarray, vp: np.ndarray, noise: np.ndarray,
                   out: np.ndarray) -> None:
    """What the plant publishes, into the rows of ``out`` (:data:`MEASUREMENT`, 8 x 4).

    Rows: measured eta (plus ``noise[:4]``, yaw wrapped), measured nu (plus ``noise[4:]``),
    the wrench the actuators produce, the environmental wrench (:func:`disturbance_wrench`)
    and the noise-free eta.
    """
    n = int(vp[_N])
    lim0 = _B + _A_LIMITS * n
    for i in range(4):
        out[M_ETA_TRUE, i] = x[i]
        out[M_ETA, i] = x[i] + noise[i]
        out[M_NU, i] = x[4 + i] + noise[4 + i]
        out[M_APPLIED, i] = 0.0
    out[M_ETA, 3] = wrap_kernel(out[M_ETA, 3])
    for j in range(n):
        lim = vp[lim0 + j]
        o = x[8 + j] if vp[_B + _A_LAG * n + j] > 0.0 else min(max(u[j], -lim), lim)
        for i in range(4):
            out[M_APPLIED, i] += vp[_B + i * n + j] * o
    # waves plus what the current adds: the relative-flow forces minus those in still water
    nu = x[4:8]
    cs, sn = math.cos(x[3]), math.sin(x[3])
    vc0, vc1, vc2 = u[n], u[n + 1], u[n + 2]
    nuc0, nuc1 = cs * vc0 + sn * vc1, -sn * vc0 + cs * vc1
    still, moving, w = out[_M_STILL], out[_M_MOVING], out[_M_NU_R]
    _hydro_kernel(vp, nu, 0.0, 0.0, 0.0, w, still)
    _hydro_kernel(vp, nu, nuc0, nuc1, vc2, w, moving)
    r = nu[3]
    ncd0, ncd1 = r * nuc1, -r * nuc0
    for i in range(4):
        out[M_DISTURBANCE, i] = (u[n + 3 + i] + still[i] - moving[i]
                                 + vp[_MA + 4 * i] * ncd0 + vp[_MA + 4 * i + 1] * ncd1)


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
