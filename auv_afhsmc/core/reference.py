"""A naive reference implementation of the plant model, for cross-checks and the benchmark.

The same equations as ``dynamics.plant_rhs`` (docs/model.md), written the plain way. On every
call it builds M_RB, M_A, C_RB(nu), C_A(nu_r) and D(nu_r) as 4x4 lists from the Table 3
parameters. It solves M nu_dot = tau by Gaussian elimination, with no precomputed inverse and
no numpy. It shares nothing with ``dynamics.py`` except the parameter object, so it checks that
module independently (test_dynamics), and ``make bench`` times it against it.
"""
from __future__ import annotations

import math
from typing import List, Sequence

from .vehicle import VehicleParams

Matrix = List[List[float]]


def _zeros() -> Matrix:
    return [[0.0] * 4 for _ in range(4)]


def _matvec(A: Matrix, x: Sequence[float]) -> List[float]:
    return [sum(A[i][j] * x[j] for j in range(4)) for i in range(4)]


def _solve(A: Matrix, b: Sequence[float]) -> List[float]:
    """Gaussian elimination with partial pivoting (A is 4x4)."""
    n = 4
    M = [list(A[i]) + [b[i]] for i in range(n)]
    for k in range(n):
        piv = max(range(k, n), key=lambda i: abs(M[i][k]))
        M[k], M[piv] = M[piv], M[k]
        for i in range(k + 1, n):
            f = M[i][k] / M[k][k]
            for j in range(k, n + 1):
                M[i][j] -= f * M[k][j]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        x[i] = (M[i][n] - sum(M[i][j] * x[j] for j in range(i + 1, n))) / M[i][i]
    return x


def _rigid_body_mass(p: VehicleParams) -> Matrix:
    m, xg, yg = p.m, p.x_g, p.y_g
    M = _zeros()
    M[0][0] = M[1][1] = M[2][2] = m
    M[0][3] = M[3][0] = -m * yg
    M[1][3] = M[3][1] = m * xg
    M[3][3] = p.I_z + m * (xg * xg + yg * yg)      # parallel-axis term (docs/model.md)
    return M


def _coriolis(M: Matrix, nu: Sequence[float]) -> Matrix:
    """Fossen's C(nu) for the (u, v, w, r) subset of a symmetric M."""
    a = [sum(M[i][j] * nu[j] for j in range(4)) for i in range(3)]
    C = _zeros()
    C[0][3], C[1][3] = -a[1], a[0]
    C[3][0], C[3][1] = a[1], -a[0]
    return C


def naive_rhs(t: float, x: Sequence[float], u: Sequence[float], p: VehicleParams) -> List[float]:
    """x_dot of the plant, x = [eta (4), nu (4), a (n)], u = [a_cmd (n), V_c (3), tau_wave (4)]."""
    n = p.n_act
    eta, nu, a = list(x[:4]), list(x[4:8]), list(x[8:8 + n])
    a_cmd, vc, wave = list(u[:n]), list(u[n:n + 3]), list(u[n + 3:n + 7])
    c, s = math.cos(eta[3]), math.sin(eta[3])
    nu_c = [c * vc[0] + s * vc[1], -s * vc[0] + c * vc[1], vc[2], 0.0]
    nu_r = [nu[i] - nu_c[i] for i in range(4)]
    M_RB = _rigid_body_mass(p)
    M_A = [[float(p.M_A[i][j]) for j in range(4)] for i in range(4)]
    M = [[M_RB[i][j] + M_A[i][j] for j in range(4)] for i in range(4)]
    D = _zeros()
    for i in range(4):
        D[i][i] = float(p.d_lin[i]) + float(p.d_quad[i]) * abs(nu_r[i])
    D[1][3] = float(p.d_vr)
    act = []
    for j in range(n):
        lim = float(p.limits[j])
        act.append(a[j] if p.lag[j] > 0 else max(-lim, min(lim, a_cmd[j])))
    tau = [sum(float(p.B[i][j]) * act[j] for j in range(n)) + wave[i] for i in range(4)]
    r = nu[3]
    ncd = [r * nu_c[1], -r * nu_c[0], 0.0, 0.0]          # body rate of a world-fixed current
    tau = [tau[i] + sum(M_A[i][j] * ncd[j] for j in range(4)) for i in range(4)]
    crb = _matvec(_coriolis(M_RB, nu), nu)
    ca = _matvec(_coriolis(M_A, nu_r), nu_r)
    d = _matvec(D, nu_r)
    g = [0.0, 0.0, -p.Z_0, 0.0]
    rhs = [tau[i] - crb[i] - ca[i] - d[i] - g[i] for i in range(4)]
    nu_dot = _solve(M, rhs)
    eta_dot = [c * nu[0] - s * nu[1], s * nu[0] + c * nu[1], nu[2], nu[3]]
    a_dot = []
    for j in range(n):
        lim = float(p.limits[j])
        target = max(-lim, min(lim, a_cmd[j]))
        a_dot.append((target - a[j]) / p.lag[j] if p.lag[j] > 0 else 0.0)
    return eta_dot + nu_dot + a_dot


def naive_rk4(x: Sequence[float], u: Sequence[float], p: VehicleParams, dt: float) -> List[float]:
    """One classical Runge-Kutta step of :func:`naive_rhs` [dt in s]."""
    def add(a: Sequence[float], b: Sequence[float], h: float) -> List[float]:
        return [ai + h * bi for ai, bi in zip(a, b)]
    k1 = naive_rhs(0.0, x, u, p)
    k2 = naive_rhs(0.0, add(x, k1, dt / 2), u, p)
    k3 = naive_rhs(0.0, add(x, k2, dt / 2), u, p)
    k4 = naive_rhs(0.0, add(x, k3, dt), u, p)
    return [xi + dt / 6 * (a + 2 * b + 2 * c + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4)]
