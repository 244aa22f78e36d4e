"""The controller interface, the diagnostics layout and the PID baseline.

A control law is an object with ``step(t, eta, nu, eta_d, eta_d_dot) -> ControlOutput`` and
``reset()``. Its output is the commanded generalized force [X, Y, Z, N] (body frame) and a fixed
vector of diagnostics (:data:`STATE_FIELDS`), which the controller node publishes on
``/auv/controller/state`` and the simulator records.
"""
from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass
import math
from typing import Any, Dict, Mapping, NamedTuple, Optional, Tuple

import numpy as np

from . import schema
from .allocation import work_size
from .dynamics import pack_vehicle
from .guidance import floats, guidance_params, GuidanceParams, line_constants, LineConstants, \
    may_rest_kernel, note_wrench_kernel, PARAMETERS as GUIDANCE_PARAMETERS, pivot_point, \
    sway_mass, steers_by_line, ThrustDirectionGuidance, turn_drift
from .guidance.layout import _LINE, _V_BAND, Geometry
from .guidance.line import SD_U
from .guidance.params import O_CROSS_TRACK, O_DIST, O_PSI_REF, O_R_REF, O_REVERSE, O_U_REF
from .jit import FLOATS, FLOATS_RO, function_type, njit, njit_typed, signature, typeof
from .layout import Layout
from .rest import N_REST_STATE, PARAMETERS as REST_PARAMETERS, rest_kernel, rest_params, \
    RestParams, resting_kernel, S_NU_BAND, uncertainty_band
from .vehicle import VehicleParams

#: Layout of ``/auv/controller/state`` (std_msgs/Float64MultiArray, one dimension labelled with
#: these names joined by commas). Entries a law does not have are 0.
STATE_FIELDS = (
    's_u', 's_z', 's_r', 's_v',          # first-layer sliding surfaces (eq. 7)
    'S_X', 'S_Z', 'S_N',                 # second-layer surfaces, one per input (eq. 7, 14)
    'fuzzy_k',                           # fuzzy layer weight k, beta = k * lambda (eq. 14)
    'adaptive_norm',                     # norm of the adaptive weight vector
    'sat_X', 'sat_Z', 'sat_N',           # 1 when that input was limited this period
    'u_ref', 'r_ref',                    # guidance references [m/s, rad/s]
    'psi_ref', 'dist', 'cross_track',    # guidance: heading reference, distance to the set-point,
    'reverse',                           # cross-track error [rad, m, m]; 1 when thrusting astern
    'status',                            # 0 ok, 1 no set-point, 2 bad state, 3 stale state,
                                         # 4 disabled (the controller node's ~/enable)
    'resting',                           # 1 in the dead band at a fixed set-point (rest.py)
)
DIAGNOSTICS = Layout('controller/state', STATE_FIELDS)
FIELD_INDEX = dict(DIAGNOSTICS.offsets)
STATUS_OK, STATUS_NO_SETPOINT, STATUS_BAD_STATE, STATUS_STALE, STATUS_DISABLED = 0, 1, 2, 3, 4


#: STATE_FIELDS positions, for the kernels
(D_S_U, D_S_Z, D_S_R, D_S_V, D_SX, D_SZ, D_SN, D_FUZZY_K, D_ADAPTIVE_NORM, D_SAT_X, D_SAT_Z,
 D_SAT_N, D_U_REF, D_R_REF, D_PSI_REF, D_DIST, D_CROSS_TRACK, D_REVERSE,
 D_STATUS, D_RESTING) = (DIAGNOSTICS.at(f) for f in DIAGNOSTICS.names)
#: Layout of a law's state vector (``ControlLaw.state``)
LAW_STATE = Layout('law state', (
    'int_u', 'int_r',        # sliding laws: integrals of the surge and yaw-rate errors
    'prev_set',              # whether the previous period's values below are set (0/1)
    'prev_r', 'prev_e',      # the previous period's yaw reference and heading error
    'limited',               # the surge was limited last period (0/1)
    'kf',                    # the fuzzy layer weight k
    ('theta', 9),            # adaptive weights, 3 x 3, one row per channel X, Z, N
    ('pid_int', 3),          # PID: integrals of surge, depth and yaw-rate errors
    ('pid_sat', 3),          # PID: saturation flags of the same
    ('pid_rref', 2),         # PID: the last yaw-rate reference [rad/s], whether it is set
    ('rest', N_REST_STATE),  # the rest state (rest.py)
))
(L_INT_U, L_INT_R, L_PREV_SET, L_PREV_R, L_PREV_E, L_LIMITED, L_KF, L_THETA, L_PID_INT,
 L_PID_SAT, L_PID_RREF, L_REST) = (LAW_STATE.at(f) for f in LAW_STATE.names)
N_LAW_STATE = LAW_STATE.size


class _LawFields(NamedTuple):
    """The constants every law's kernel gets, all derived from the model and the parameters
    (:data:`LawParams` adds the dead band's, among them the per-DOF force limits of the layout
    ``lim_x``, ``lim_z``, ``lim_n`` [N, N m]); a law's own are its :attr:`ControlLaw.CONSTANTS`.
    """

    dt: float                    # control period [s]
    py: float                    # pivot's body y [m] (guidance.pivot_point)
    om_x: float                  # reaching rate of the X, Z, N surfaces [1/s] (reaching_rates)
    om_z: float
    om_n: float
    share: float                 # share of that rate from the switching term, delta/(k phi+delta)


#: The constants every law's kernel reads, as floats: the shared ones (:class:`_LawFields`)
#: and the dead band's (:class:`rest.RestParams`, which :func:`rest.rest_kernel` reads from
#: it); built by :class:`ControlLaw` from the controller parameters and the nominal model.
LawParams = namedtuple('LawParams', _LawFields._fields + RestParams._fields)  # type: ignore


#: The signature every law's kernel has: ``kernel(lp, lk, ls, lw, gp, geo, gs, vp, eta, nu,
#: eta_d, eta_d_dot, go, wrench, diag)`` - the shared constants, the law's own (its
#: :attr:`ControlLaw.CONSTANTS`, read only), its state and its workspace (:data:`W_A`), the
#: guidance's gains, geometry and
#: state, the packed nominal model (read only), the state and reference, and out the guidance
#: output, the wrench and the diagnostics. A law's kernel is compiled for it alone
#: (:data:`law_kernel`), so the compiled loop takes any law's as an argument (:data:`LAW_KERNEL`)
LAW_PARAMS_TYPE, GUIDANCE_PARAMS_TYPE, GEOMETRY_TYPE = (typeof(v) for v in (
    LawParams(*([0.0] * len(LawParams._fields))),
    GuidanceParams(*(float(v) for v in GuidanceParams())),
    Geometry(*([0.0] * (len(Geometry._fields) - 1)),
             LineConstants(*(float(v) for v in LineConstants())))))
LAW_SIGNATURE = signature(
    LAW_PARAMS_TYPE, FLOATS_RO, FLOATS, FLOATS, GUIDANCE_PARAMS_TYPE, GEOMETRY_TYPE,
    FLOATS, FLOATS_RO, FLOATS, FLOATS, FLOATS, FLOATS, FLOATS, FLOATS, FLOATS)
LAW_KERNEL = function_type(LAW_SIGNATURE)
law_kernel = njit_typed(LAW_SIGNATURE)

#: A law's workspace ``lw``, so that a period allocates nothing: its own small vectors, the
#: limited flags of X, Z, N (1.0 limited), then the actuator commands (n floats) and
#: :func:`allocation.allocate_kernel`'s scratch after them; nothing is carried over
LAW_WORK = Layout('law workspace', (('own', 24), ('limited', 3), ('commands', -1)))
W_LIMITED, W_A = LAW_WORK.at('limited'), LAW_WORK.at('commands')


def law_work_size(n: int) -> int:
    """The floats of a law's workspace for ``n`` actuators."""
    return LAW_WORK.size + n + work_size(n)


@dataclass(frozen=True)
class ControlOutput:
    """One control period's result."""

    wrench: np.ndarray        # commanded [X, Y, Z, N] [N, N m]
    diagnostics: np.ndarray   # values in STATE_FIELDS order


def diagnostics(**values: float) -> np.ndarray:
    """A diagnostics vector with the given named entries set."""
    d = np.zeros(len(STATE_FIELDS))
    for k, v in values.items():
        d[FIELD_INDEX[k]] = v
    return d


def safe_output(status: int) -> ControlOutput:
    """Zero wrench with a status: what the controller sends when it cannot control."""
    return ControlOutput(np.zeros(4), diagnostics(status=float(status)))


@njit
def guidance_diagnostics_kernel(go: np.ndarray, diag: np.ndarray) -> None:
    """The guidance entries of :data:`STATE_FIELDS` from a guidance output vector."""
    diag[D_U_REF], diag[D_R_REF], diag[D_PSI_REF] = go[O_U_REF], go[O_R_REF], go[O_PSI_REF]
    diag[D_DIST], diag[D_CROSS_TRACK] = go[O_DIST], go[O_CROSS_TRACK]
    diag[D_REVERSE] = go[O_REVERSE]


@njit
def rest_start_kernel(lp: LawParams, ls: np.ndarray, eta: np.ndarray, eta_d: np.ndarray,
                      eta_d_dot: np.ndarray, wrench: np.ndarray, diag: np.ndarray) -> bool:
    """What every law does first: while at rest (:func:`rest.resting_kernel`) the command is
    zero and the law is not stepped; returns whether it rests."""
    if not resting_kernel(lp, ls[L_REST:L_REST + N_REST_STATE], eta, eta_d, eta_d_dot):
        return False
    wrench[:] = 0.0
    diag[:] = 0.0
    diag[D_RESTING] = 1.0
    # at rest the reference is the set-point itself
    diag[D_PSI_REF] = eta_d[3]
    diag[D_DIST] = math.hypot(eta[0] - eta_d[0], eta[1] - eta_d[1])
    return True


@njit
def finish_kernel(lp: LawParams, ls: np.ndarray, gs: np.ndarray, geo: Tuple, vp: np.ndarray,
                  eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray,
                  go: np.ndarray, wrench: np.ndarray, diag: np.ndarray) -> None:
    """What every law does with its command last: whether it comes to rest now
    (:func:`rest.rest_kernel`, where the guidance's hold may rest), the guidance told the
    final wrench, and the guidance's diagnostics."""
    st = ls[L_REST:L_REST + N_REST_STATE]
    resting = rest_kernel(lp, st, vp, eta, nu, eta_d, eta_d_dot, wrench, may_rest_kernel(gs))
    note_wrench_kernel(gs, geo, vp, nu, wrench)
    guidance_diagnostics_kernel(go, diag)
    diag[D_RESTING] = 1.0 if resting else 0.0


def channel_lags(model: VehicleParams) -> Tuple[float, float, float]:
    """The actuator lag [s] behind the X, Z and N channels: of the actuator that gives most
    of each (the largest |B| entry in its row)."""
    B = np.abs(model.B)
    return tuple(float(model.lag[int(np.argmax(B[dof]))]) for dof in (0, 2, 3))


def reaching_rates(rates: Tuple[float, ...], lags: Tuple[float, ...], lag_ratio: float,
                   rate_max: float) -> Tuple[float, ...]:
    """The reaching rate of each surface [1/s]: ``rates`` (``sliding.rate``) bounded by
    lag_ratio / T_j and rate_max.

    Why: a surface S_dot = -omega S acting through a first-order actuator lag T has the
    characteristic polynomial T s^2 + s + omega, of damping ratio 1 / (2 sqrt(omega T)). The
    paper's k and delta are forces: over the paper vehicle's inertias (M_11 = 18.5 kg, M_44 =
    12.97 kg m^2, 0.1 s lags) they give 10.8 /s and 15.4 /s (omega T 1.1 and 1.5), over a
    BlueROV2's yaw (0.59 kg m^2) 340 /s, omega T 34, which went bang-bang against the lag, and
    over a 185 kg vehicle's surge 1.1 /s (docs/controller.md, "Gains that carry over").
    """
    return tuple(min(w, lag_ratio / t, rate_max) if t > 0.0 else min(w, rate_max)
                 for w, t in zip(rates, lags))


#: the depth surface's position rate k2 at most this over the heave actuator's lag [-]
DEPTH_LAG_SHARE = 0.5


def depth_rate(k2: float, lag: float, omega: float) -> float:
    """The depth surface's position rate [1/s]: k2 (Table 3's 5 /s), at most
    :data:`DEPTH_LAG_SHARE` / T_z and at most the surface's reaching rate omega [1/s].

    Why: with s_z = e_dot + k2 e, the reaching S_dot = -omega S and a first-order lag T the
    depth loop is T s^3 + s^2 + omega s + omega k2, stable only while k2 T < 1 (Routh). The
    paper's vehicle has k2 T = 0.5 (least damping ratio 0.2); with 0.27 s lags Table 3's
    k2 = 5 gave k2 T = 1.36 and a full-authority heave limit cycle of +-2 mm at rest. Without
    the lag the loop is s^2 + omega s + omega k2, of damping ratio sqrt(omega / k2) / 2: the
    position loop must not outrun the surface's (a heavy vehicle's omega is 0.5 /s). Bounded
    both ways the least damping ratio stays at 0.14 or more across the envelope.
    """
    bound = min(k2, omega)
    return min(bound, DEPTH_LAG_SHARE / lag) if lag > 0.0 else bound


class ControlLaw:
    """Base class of the laws: the nominal model, the guidance, the period, and the kernel
    (:data:`LAW_SIGNATURE`, compiled by :data:`law_kernel`) that computes one period from the
    shared constants :attr:`params`, the law's own :attr:`constants` and its state
    :attr:`state`.

    A law (a module of ``core/laws/``) gives its name, its kernel, its parameters
    (``PARAMETERS``, a schema section the registry adds to the controller's) and the layout of
    its own constants (``CONSTANTS``): a field named as one of its parameters takes that
    parameter's value, and :meth:`own_constants` gives the rest (or overrides one). State of
    its own beyond :data:`LAW_STATE` (``STATE``) follows it in :attr:`state`, from
    :data:`N_LAW_STATE` on.
    """

    name = 'base'
    kernel: Any = None
    PARAMETERS: Dict[str, schema.Param] = {}
    CONSTANTS = Layout('no constants of its own', ())
    STATE = Layout('no state of its own', ())

    def __init__(self, model: VehicleParams, gains: Mapping[str, Any], dt: float) -> None:
        self.model = model
        self.gains = dict(gains)
        self.dt = float(dt)
        g = self.gains
        p = self.parameter
        self.limits = model.B @ model.limits  # per-DOF force limit of the layout [N, N m]
        lags = channel_lags(model)
        rates = reaching_rates((p('sliding.rate'),) * 3, lags,
                               p('sliding.lag_ratio'), p('sliding.rate_max') / self.dt)
        gp = guidance_params(schema.section(gains, 'guidance'))
        pivot = pivot_point(model.M_inv)
        drift = turn_drift(model.M_inv, model.d_lin, model.d_vr)
        line = None
        if steers_by_line(model.M, model.d_lin, model.d_quad, drift, gp.puck_tau,
                          gp.keep_radius, gp.keep_tilt):
            line = line_constants(model.M, model.d_lin, model.d_quad, self.limits, dt,
                                  rates[2], gp, pivot, drift, lags[2])
        self.guidance = ThrustDirectionGuidance(
            gp, mass=model.M[0, 0], dt=dt, pivot=pivot, drift=drift,
            damping=(model.d_lin[0], model.d_quad[0], model.d_lin[1], model.d_quad[1]),
            sway_mass=sway_mass(model.M_inv), line=line, surge_limit=self.limits[0])
        self.model_packed = pack_vehicle(model)
        #: the estimate's uncertainty band, in its standard deviations (``rest.sigma``)
        self.sigma_band = p('rest.sigma')
        values = {'dt': self.dt, 'py': self.guidance.pivot[1],
                  'lim_x': self.limits[0], 'lim_z': self.limits[2], 'lim_n': self.limits[3],
                  'om_x': rates[0], 'om_z': rates[1], 'om_n': rates[2],
                  'share': p('sliding.share')}
        values.update(rest_params(model, self.limits, lags, g, self.dt))
        self.params = LawParams(**{k: float(v) for k, v in values.items()})
        own = {f: self.parameter(f) for f in self.CONSTANTS.names if '.' in f}
        own.update(self.own_constants(lags, rates))
        self.constants = self.CONSTANTS.pack(own)
        self.constants.setflags(write=False)
        self._wrench = np.zeros(4)
        self._diag = np.zeros(len(STATE_FIELDS))
        #: the kernel's scratch (:data:`W_A`): no state, nothing carried between periods
        self.work = np.zeros(law_work_size(model.B.shape[1]))
        self.reset()

    def parameter(self, name: str) -> float:
        """A controller parameter of this law, or its default."""
        if name in self.gains:
            return float(self.gains[name])
        return float((self.PARAMETERS[name] if name in self.PARAMETERS else CONTROLLER[name])
                     .default)

    def own_constants(self, lags: Tuple[float, ...], rates: Tuple[float, ...]
                      ) -> Dict[str, float]:
        """The law's own constants that are not a parameter's value as it is (the channels'
        actuator lags [s] and reaching rates [1/s] given)."""
        return {}

    def constant(self, name: str) -> float:
        """One of the law's own constants (:attr:`CONSTANTS`) by name."""
        return float(self.constants[self.CONSTANTS.at(name)])

    def reset(self) -> None:
        """Forget integrator, adaptation and guidance state."""
        self.guidance.reset()
        self.state = np.zeros(N_LAW_STATE + self.STATE.size)

    def step(self, t: float, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray,
             eta_d_dot: np.ndarray, sigma: Optional[np.ndarray] = None) -> ControlOutput:
        """The command for the state (eta, nu) and the reference (eta_d, eta_d_dot).

        ``sigma``: the std of eta [m, m, m, rad] when the state is an estimate, optionally
        followed by that of nu [m/s, m/s, m/s, rad/s]. The errors within ``rest.sigma`` of
        eta's count as none (:func:`rest.uncertainty_band`); the surge speed's tells the line
        guidance's current estimate what force the speed's uncertainty hides (``line._current``),
        and the horizontal velocity's, within ``rest.sigma``, counts as no drift to the thrust
        direction's station keeping (``thrust.thrust_kernel``).
        """
        g = self.guidance
        if sigma is not None and self.sigma_band > 0.0:
            eta = uncertainty_band(eta, floats(eta_d), self.sigma_band * np.asarray(sigma[:4]))
        has_nu = sigma is not None and len(sigma) > 4
        g.state[_LINE + SD_U] = float(sigma[4]) if has_nu else 0.0
        band = self.state[L_REST + S_NU_BAND:L_REST + S_NU_BAND + 4]
        band[:] = self.sigma_band * np.asarray(sigma[4:8]) if has_nu else 0.0
        g.state[_V_BAND] = max(band[0], band[1])     # the horizontal velocity's [m/s]
        self.kernel(self.params, self.constants, self.state, self.work, g.p, g.geo, g.state,
                    self.model_packed,
                    floats(eta), floats(nu), floats(eta_d), floats(eta_d_dot), g.out,
                    self._wrench, self._diag)
        return ControlOutput(self._wrench.copy(), self._diag.copy())

    @property
    def theta(self) -> np.ndarray:
        """The adaptive weights, one row per channel X, Z, N (sliding laws)."""
        return self.state[L_THETA:L_THETA + 9].reshape(3, 3).copy()


#: Controller parameters every law has (besides ``model.*``; each law adds its own, and the
#: registry ``core.laws`` the ``law`` choice). Gains in the units of the channel they act on.
CONTROLLER: Dict[str, schema.Param] = {
    'rate': schema.Param(100.0, 'control rate on the node clock [Hz]', schema.positive),
    'state_timeout': schema.Param(0.5, 'state older than this is stale: safe wrench [s]',
                                  schema.positive),
    'min_subscribers': schema.Param(0, 'send no command until cmd_wrench has this many '
                                    'subscribers (bringup: plant and recorder) [-]',
                                    schema.integer),
    'state_topic': schema.Param('odom', 'nav_msgs/Odometry topic of the state (the node): pose '
                                'in its frame (odom), twist in its child frame (base_link), '
                                "as REP-105 has it; '' takes the pose and twist topics",
                                schema.text),
}
for _key, _default, _desc, _check in GUIDANCE_PARAMETERS:
    CONTROLLER[f'guidance.{_key}'] = schema.Param(_default, _desc, _check)
CONTROLLER.update({
    **REST_PARAMETERS,
    'sliding.rate': schema.Param(15.0, 'reaching rate of every surface (S_X, S_Z, S_N), each '
                                 'bounded by its actuator\'s lag (Table 3\'s fastest: yaw, '
                                 '(k + delta / phi) / M_44 = 200 N m over 12.97 kg m^2 = '
                                 '15.4) [1/s]', schema.positive),
    'sliding.share': schema.Param(0.5, 'share of the switching term delta sat(S / phi) in the '
                                  'reaching rate inside the boundary layer (Table 3: delta / '
                                  '(k phi + delta) = 5 / (5 + 5)) [-]', schema.between(0.0, 1.0)),
    'sliding.lag_ratio': schema.Param(2.5, 'reaching rate of each surface at most this over '
                                      'its actuator\'s lag (damping ratio 1 / (2 sqrt(ratio)) '
                                      'against the lag; Table 3\'s yaw runs at 1.5) [-]',
                                      schema.positive),
    'sliding.rate_max': schema.Param(0.3, 'reaching rate at most, times the control period '
                                     '(a lag-free actuator) [-]', schema.positive),
    'sliding.phi': schema.Param(0.05, 'boundary-layer width of sat(S/phi) [unit of S: m/s, '
                                'rad/s]', schema.positive),
})
