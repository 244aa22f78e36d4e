"""Vehicle parameters and the matrices derived from them (docs/model.md, paper Table 3).

DOF order everywhere: eta = [x, y, z, psi] (world ``odom``, z up), nu = [u, v, w, r]
(body ``base_link``, FLU). Generalized forces tau = [X, Y, Z, N] in N, N, N, N m.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from . import schema
from .layout import Layout

#: the body velocity nu's components (the rows and columns of the 4 x 4 matrices)
NU = Layout('nu', ('u', 'v', 'w', 'r'))
U, V, W, R = (NU.at(f) for f in NU.names)


@dataclass(frozen=True)
class VehicleParams:
    """Validated vehicle parameters with the derived matrices precomputed.

    Build with :meth:`from_dict`. Numbers follow Fossen's naming (hydrodynamic derivatives);
    damping magnitudes are used so that D is dissipative whatever sign the source prints.
    """

    m: float                  # rigid-body mass [kg]
    I_z: float                # yaw inertia about the CG [kg m^2]
    x_g: float                # CG offset x [m]
    y_g: float                # CG offset y [m]
    added: Mapping[str, float]   # added-mass derivatives [kg, kg m, kg m^2]
    d_lin: np.ndarray         # linear damping [d_u, d_v, d_w, d_r] [N s/m, N m s/rad]
    d_quad: np.ndarray        # quadratic damping magnitudes [N s^2/m^2, N m s^2/rad^2]
    d_vr: float               # sway force per yaw rate, D[v, r] = -Y_r [N s]
    Z_0: float                # net buoyancy [N]
    B: np.ndarray             # actuator matrix (4 x n) [-]
    limits: np.ndarray        # actuator saturation (n) [N, N m]
    lag: np.ndarray           # actuator lag time constants (n) [s]
    M_RB: np.ndarray = field(repr=False)     # rigid-body mass matrix about the origin (4 x 4)
    M_A: np.ndarray = field(repr=False)      # added-mass matrix (4 x 4)
    M: np.ndarray = field(repr=False)        # M_RB + M_A (4 x 4), symmetric positive definite
    M_inv: np.ndarray = field(repr=False)    # inverse of M
    B_pinv: np.ndarray = field(repr=False)   # least-squares map wrench -> actuator commands

    @property
    def n_act(self) -> int:
        """Number of actuators (columns of B)."""
        return int(self.B.shape[1])

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> 'VehicleParams':
        """Build from ``{name: value}`` (names of ``schema.VEHICLE``), defaults for the rest.

        :raises ValueError: on an unknown name, a bad value, a B matrix of the wrong shape,
            a mass matrix that is not symmetric positive definite, or damping that is not
            dissipative.
        """
        p = schema.resolve(schema.VEHICLE, values)
        m, iz, xg, yg = p['m'], p['I_z'], p['x_g'], p['y_g']
        b_flat = np.asarray(p['B'], dtype=float)
        if b_flat.size == 0 or b_flat.size % 4:
            raise ValueError(f'parameter B: needs 4 x n values (row-major), got {b_flat.size}')
        B = b_flat.reshape(4, -1)
        n = B.shape[1]
        limits = np.asarray(p['actuator_limits'], dtype=float)
        lag = np.asarray(p['actuator_lag'], dtype=float)
        if limits.shape != (n,):
            raise ValueError(f'parameter actuator_limits: needs {n} values (one per column '
                             f'of B), got {limits.size}')
        if lag.shape != (n,):
            raise ValueError(f'parameter actuator_lag: needs {n} values (one per column of '
                             f'B), got {lag.size}')
        if np.linalg.matrix_rank(B) < n:
            raise ValueError('parameter B: columns must be independent')
        M_RB = rigid_body_mass(m, iz, xg, yg)
        M_A = added_mass(p)
        M = M_RB + M_A
        if not np.all(np.linalg.eigvalsh(M) > 0):
            raise ValueError('mass matrix M = M_RB + M_A is not positive definite; check m, '
                             'I_z and the added-mass derivatives')
        d_lin = np.abs([p['X_u'], p['Y_v'], p['Z_w'], p['N_r']]).astype(float)
        d_quad = np.abs([p['X_uu'], p['Y_vv'], p['Z_ww'], p['N_rr']]).astype(float)
        d_vr = -float(p['Y_r'])
        why = dissipative(d_lin, d_quad, d_vr)
        if why:
            raise ValueError(f'damping is not dissipative: {why}')
        added = {k: float(p[k]) for k in ('X_u_dot', 'Y_v_dot', 'Z_w_dot', 'N_r_dot',
                                          'Z_u_dot', 'N_v_dot')}
        for a in (M_RB, M_A, M, B, limits, lag, d_lin, d_quad):
            a.setflags(write=False)
        M_inv = np.linalg.inv(M)
        B_pinv = np.linalg.pinv(B)
        M_inv.setflags(write=False)
        B_pinv.setflags(write=False)
        return cls(m=m, I_z=iz, x_g=xg, y_g=yg, added=added, d_lin=d_lin, d_quad=d_quad,
                   d_vr=d_vr, Z_0=float(p['Z_0']), B=B, limits=limits, lag=lag,
                   M_RB=M_RB, M_A=M_A, M=M, M_inv=M_inv, B_pinv=B_pinv)


def dissipative(d_lin: np.ndarray, d_quad: np.ndarray, d_vr: float) -> str:
    """Why D(nu) is not dissipative (nu^T D(nu) nu > 0 for every nu != 0), or ''.

    Each DOF needs a linear or a quadratic term: quadratic-only damping (BlueROV2, REMUS 100)
    is dissipative. The sway-yaw term adds d_vr v r to nu^T D nu; near rest only the linear
    terms can outweigh it, so d_vr != 0 needs 4 d_v d_r > d_vr^2.
    """
    names = ('X_u/X_uu', 'Y_v/Y_vv', 'Z_w/Z_ww', 'N_r/N_rr')
    for i, name in enumerate(names):
        if d_lin[i] + d_quad[i] <= 0.0:
            return f'{name}: every DOF needs a linear or a quadratic term'
    if d_vr != 0.0 and 4.0 * d_lin[V] * d_lin[R] <= d_vr ** 2:
        return 'a sway-yaw term Y_r needs 4 |Y_v| |N_r| > Y_r^2'
    return ''


def rigid_body_mass(m: float, iz: float, xg: float, yg: float) -> np.ndarray:
    """M_RB about the body origin for nu = [u, v, w, r] (Fossen 2011, eq. 3.44, z_g = 0).

    The yaw entry uses the parallel-axis term I_z + m (x_g^2 + y_g^2): I_z is about the CG.
    """
    return np.array([
        [m, 0.0, 0.0, -m * yg],
        [0.0, m, 0.0, m * xg],
        [0.0, 0.0, m, 0.0],
        [-m * yg, m * xg, 0.0, iz + m * (xg * xg + yg * yg)],
    ])


def added_mass(p: Mapping[str, float]) -> np.ndarray:
    """M_A = -[derivatives] with symmetric cross terms (Z_u_dot = X_w_dot, N_v_dot = Y_r_dot)."""
    return -np.array([
        [p['X_u_dot'], 0.0, p['Z_u_dot'], 0.0],
        [0.0, p['Y_v_dot'], 0.0, p['N_v_dot']],
        [p['Z_u_dot'], 0.0, p['Z_w_dot'], 0.0],
        [0.0, p['N_v_dot'], 0.0, p['N_r_dot']],
    ])


def default_vehicle() -> VehicleParams:
    """The Table 3 vehicle with the default actuator layout (X, Z, N)."""
    return VehicleParams.from_dict({})
