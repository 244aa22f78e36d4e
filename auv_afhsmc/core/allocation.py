"""Allocation of the laws' channel demands through the nominal model to the actuators.

A law asks for a surge rate of the pivot, a heave rate and a yaw-surface rate; the nominal
model M nu_dot + n(nu) = B a is solved together with those for nu_dot and the actuator
commands a (the unactuated sway's acceleration is part of the solution), with the saturation
handled here for every law that uses it (docs/controller.md, "What is implemented").
"""
from __future__ import annotations

import math
from typing import Dict, Tuple

import numpy as np

from .dynamics import _A_LIMITS, _B, _MINV, _N, nominal_forces_kernel
from .jit import njit
from .vehicle import VehicleParams


#: the actuator layout's constants that a law using :func:`allocate_kernel` keeps among its
#: own (:func:`actuator_constants`): a sway input (0/1), the sign of the sway's response to the
#: yaw input, the actuator columns of X, Z, N and Y
ACTUATOR_FIELDS = ('sway_actuated', 'sigma_v', 'col_x', 'col_z', 'col_n', 'col_y')


def actuator_constants(model: VehicleParams, who: str = 'this law') -> Dict[str, float]:
    """The :data:`ACTUATOR_FIELDS` of a model, as floats (:func:`actuator_columns`)."""
    cols, sway, sigma_v = actuator_columns(model, who)
    return {'sway_actuated': float(sway), 'sigma_v': sigma_v, 'col_x': float(cols[0]),
            'col_z': float(cols[2]), 'col_n': float(cols[3]), 'col_y': float(cols.get(1, 0))}


def actuator_columns(model: VehicleParams, who: str = 'this law'
                     ) -> Tuple[Dict[int, int], bool, float]:
    """The actuator column that gives most of each DOF's force ({dof: column}), whether sway
    has an input, and the sign of the sway's response to the yaw input (keeps eq. 12-13's
    lambda g1 + beta g2 away from zero).

    :raises ValueError: without surge, heave and yaw inputs, or with other than 3 or 4.
    """
    B = model.B
    cols = {dof: int(np.argmax(np.abs(B[dof]))) for dof in (0, 1, 2, 3)
            if np.any(np.abs(B[dof]) > 1e-9)}
    if not {0, 2, 3} <= set(cols):
        raise ValueError(f'{who}: an actuator layout with surge (X), heave (Z) and yaw (N) '
                         'inputs is needed')
    sway_actuated = 1 in cols
    if model.n_act != 3 + int(sway_actuated):
        raise ValueError(f'{who}: 3 (X, Z, N) or 4 (X, Y, Z, N) actuators are supported, got '
                         f'{model.n_act}')
    g_v = model.M_inv[1] @ B[:, cols[3]]
    return cols, sway_actuated, -1.0 if g_v < 0 else 1.0


@njit
def solve_kernel(A: np.ndarray, b: np.ndarray, Aw: np.ndarray, x: np.ndarray) -> None:
    """x of A x = b (b with several columns) by Gaussian elimination with partial pivoting,
    with ``Aw`` (A's shape) as the elimination's scratch: A and b are not modified, nothing
    is allocated. The systems here are 3 x 3 or 4 x 4 and well conditioned."""
    m = A.shape[0]
    for i in range(m):
        for j in range(m):
            Aw[i, j] = A[i, j]
        for j in range(b.shape[1]):
            x[i, j] = b[i, j]
    A = Aw
    for k in range(m):
        piv = k
        for i in range(k + 1, m):
            if abs(A[i, k]) > abs(A[piv, k]):
                piv = i
        if A[piv, k] == 0.0:
            raise ValueError('singular allocation system')
        if piv != k:
            for j in range(m):
                A[k, j], A[piv, j] = A[piv, j], A[k, j]
            for j in range(x.shape[1]):
                x[k, j], x[piv, j] = x[piv, j], x[k, j]
        for i in range(k + 1, m):
            f = A[i, k] / A[k, k]
            if f != 0.0:
                for j in range(k, m):
                    A[i, j] -= f * A[k, j]
                for j in range(x.shape[1]):
                    x[i, j] -= f * x[k, j]
    for k in range(m - 1, -1, -1):
        for j in range(x.shape[1]):
            acc = x[k, j]
            for i in range(k + 1, m):
                acc -= A[k, i] * x[i, j]
            x[k, j] = acc / A[k, k]


@njit
def work_size(n: int) -> int:
    """The floats of :func:`allocate_kernel`'s workspace for ``n`` actuators."""
    return 2 * n * n + 11 * n + 8


@njit
def allocate_kernel(vp: np.ndarray, nu: np.ndarray, acc_u: float, acc_w: float, acc_S: float,
                    beta: float, py: float, lam: float, sigma_v: float, om_sway: float,
                    sway_actuated: float, cols4: Tuple[int, int, int, int], coast: bool,
                    a_out: np.ndarray, limited: np.ndarray, work: np.ndarray) -> None:
    """Solve the nominal model and the surface-rate equations for the actuator commands.

    Unknowns [nu_dot (4), a (n)]: M nu_dot - B a = n(nu) and one equation per channel.
    The commands are affine in the surge demand; when an input would exceed its limit the
    surge demand is moved to the nearest value that keeps every input feasible. ``coast``
    (the guidance turns on the spot) replaces the surge equation by X = 0.
    The channel equations: the pivot's surge rate u_dot - y_P r_dot = acc_u (``py`` the
    pivot's body y [m]), w_dot = acc_w, lam r_dot + beta sigma_v v_dot = acc_S, and with a sway
    input v_dot = -om_sway v. ``cols4`` are the actuator columns of X, Z, N and Y
    (:func:`actuator_columns`). Writes the commands into ``a_out`` and the limited flags of X,
    Z, N into ``limited`` (1.0 limited, 0.0 not). ``work``: at least :func:`work_size` floats of
    scratch, so that a period allocates nothing.

    The model's rows are eliminated first (its Schur complement): nu_dot = M^-1 (n(nu) + B a),
    so each channel equation c . nu_dot + e . a = rhs becomes (c M^-1 B + e) a =
    rhs - c M^-1 n(nu), an n x n system in the commands alone, solved again for each input
    that meets its limit (its row then says a_j = +-limit).
    """
    n = int(vp[_N])
    ws = work[:work_size(n)]
    for i in range(ws.shape[0]):
        ws[i] = 0.0
    A = ws[:n * n].reshape((n, n))
    Aw = ws[n * n:2 * n * n].reshape((n, n))
    o = 2 * n * n
    rhs = ws[o:o + 2 * n].reshape((n, 2))
    sol = ws[o + 2 * n:o + 4 * n].reshape((n, 2))
    o += 4 * n
    G = ws[o:o + 4 * n].reshape((4, n))                # M^-1 B
    q = ws[o + 4 * n:o + 4 * n + 4]                    # M^-1 n(nu)
    nom = ws[o + 4 * n + 4:o + 4 * n + 8]
    o += 4 * n + 8
    a = ws[o:o + n]
    rows = ws[o + n:o + 2 * n]
    fixed = ws[o + 2 * n:o + 3 * n]
    nominal_forces_kernel(vp, nu, nom)
    for i in range(4):
        acc = 0.0
        for k in range(4):
            acc += vp[_MINV + 4 * i + k] * nom[k]
        q[i] = acc
        for j in range(n):
            acc = 0.0
            for k in range(4):
                acc += vp[_MINV + 4 * i + k] * vp[_B + k * n + j]
            G[i, j] = acc
    cols = (cols4[0], cols4[1], cols4[2])
    # the channel rows as c . nu_dot = rhs, c a combination of nu_dot's components
    for j in range(n):
        A[0, j] = G[0, j] - py * G[3, j]               # u_p_dot = u_dot - y_P r_dot
        A[1, j] = G[2, j]                              # w_dot
        A[2, j] = lam * G[3, j] + beta * sigma_v * G[1, j]   # lambda r_dot + beta sigma v_dot
    rhs[0, 0] = -(q[0] - py * q[3])                # the surge demand: its own column
    rhs[0, 1] = 1.0                                    # sensitivity to the surge demand
    rhs[1, 0] = acc_w - q[2]
    rhs[2, 0] = acc_S - (lam * q[3] + beta * sigma_v * q[1])
    if sway_actuated != 0.0:
        for j in range(n):
            A[3, j] = G[1, j]
        rhs[3, 0] = -om_sway * nu[1] - q[1]            # sway: damp it (v_ref = 0)
    if coast:
        for j in range(n):
            A[0, j] = 0.0
        A[0, cols[0]] = 1.0                            # the propeller off
        rhs[0, 0] = rhs[0, 1] = 0.0
    solve_kernel(A, rhs, Aw, sol)
    lim0 = _B + _A_LIMITS * n
    lo, hi = -math.inf, math.inf
    for j in range(n):
        a1 = sol[j, 1]
        if abs(a1) > 1e-12:
            lim = vp[lim0 + j]
            b1 = (-lim - sol[j, 0]) / a1
            b2 = (lim - sol[j, 0]) / a1
            lo, hi = max(lo, min(b1, b2)), min(hi, max(b1, b2))
    au = acc_u
    if lo <= hi:
        au = min(max(acc_u, lo), hi)
    # the surge demand may be reduced to zero for the other channels, never reversed
    au = min(max(au, min(0.0, acc_u)), max(0.0, acc_u))
    for j in range(n):
        a[j] = sol[j, 0] + sol[j, 1] * au
    # an input still beyond its limit is held there and its channel equation dropped, so
    # the other inputs are solved for the force it really gives (no hidden cancellation)
    for j in range(n):
        rows[j] = -1.0
    for i in range(3):
        rows[cols[i]] = i
    if sway_actuated != 0.0:
        rows[cols4[3]] = 3
    for _ in range(n):
        worst, ratio = -1, 0.0
        for j in range(n):
            lim = vp[lim0 + j]
            if abs(a[j]) > lim + 1e-9 and fixed[j] == 0.0 and abs(a[j]) / lim > ratio:
                worst, ratio = j, abs(a[j]) / lim
        if worst < 0:
            break
        fixed[worst] = 1.0
        row = int(rows[worst])
        for j in range(n):
            A[row, j] = 0.0
        A[row, worst] = 1.0
        rhs[row, 0] = math.copysign(vp[lim0 + worst], a[worst])
        rhs[row, 1] = 0.0
        solve_kernel(A, rhs, Aw, sol)
        for j in range(n):
            a[j] = sol[j, 0] + sol[j, 1] * au
    for j in range(n):
        lim = vp[lim0 + j]
        a_out[j] = min(max(a[j], -lim), lim)
    for i in range(3):
        c = cols[i]
        limited[i] = 1.0 if fixed[c] != 0.0 or abs(a[c] - a_out[c]) > 1e-9 else 0.0
    if abs(au - acc_u) > 1e-9:
        limited[0] = 1.0


@njit
def wrench_kernel(vp: np.ndarray, a: np.ndarray, wrench: np.ndarray) -> None:
    """The generalized force B a [N, N m] of the actuator commands ``a`` into ``wrench``."""
    n = int(vp[_N])
    for i in range(4):
        acc = 0.0
        for j in range(n):
            acc += vp[_B + i * n + j] * a[j]
        wrench[i] = acc
