"""Rest at a fixed set-point: a dead band with hysteresis, as dynamic positioning does.

A neutrally buoyant vehicle at its set-point in still water needs no force; a command that
keeps moving there (a dither, a limit cycle against the actuator lag) wears the thrusters.
So every law's command passes :func:`rest_kernel`:

- it *enters* rest when the set-point is fixed, the recent command is small (the low-pass of
  its magnitude, time constant ``rest.tau``, within ``rest.force`` of each actuator's limit:
  nothing, such as a current or a net buoyancy, is being held, and no oscillation is going
  on), each DOF's error plus the distance it would still coast with no force stays inside
  the band (``rest.position`` [m], ``rest.heading`` [rad]), and so does the nominal model
  left alone for ``rest.horizon`` (:func:`drift_kernel`);
- while it rests the command is zero and the law is not stepped (its state waits);
- it *leaves* rest when an error passes ``rest.exit`` times the band, or the set-point moves
  or changes; the law then corrects as before.

The band of a DOF is also at most its settling band over ``rest.exit``
(:func:`bands_kernel`): 5 % of the step from where the vehicle was when the set-point came, at
least 1 mm or 1 mrad (``metrics.band``). So a rest, which lasts until an error passes
``rest.exit`` bands, stays settled: a set-point 2 cm away in x rests within 0.5 mm in x, and
resting 8 mm off there was never settled (vehicles.md's criterion, as
``../shared/tools/mcap_metrics.py`` measures it).

On an estimate the law hands the rest its velocities' uncertainty (``rest.sigma`` standard
deviations, the rest state's ``nu_band``): a velocity within it tells no coast from none, as
the errors within the position's uncertainty count as none (:func:`uncertainty_band`).

The coast distance comes from the nominal model, per DOF with inertia m, linear and quadratic
damping d, d_q and speed v: with d > 0 the vehicle stops after (m / d_q) ln(1 + d_q |v| / d)
(m |v| / d when d_q = 0); with d_q only it never stops, and in the horizon T it goes
(m / d_q) ln(1 + d_q |v| T / m); at most |v| T in any case. It is the cheap first test.

The prediction then runs the coupled model: what the actuators still deliver once the command
is zero (the past commands through the nominal first-order lags, the actuators then dying
out through their own), and the couplings of a CG offset or added-mass cross terms, through which a
decaying yaw rate leaves a sway. Without it a vehicle with quadratic-only yaw damping entered
rest as its yaw rate crossed zero and coasted out of the band on the moment still in flight,
and the paper's vehicle drifted out of the band on the sway its last yaw rate left.
"""
from __future__ import annotations

import math
from typing import Any, Dict, NamedTuple, Tuple

import numpy as np

from . import schema
from .dynamics import _N, command_kernel, rk4_step_kernel, rk4_work, wrap_kernel
from .jit import njit
from .layout import Layout
from .metrics import band as settling_band
from .vehicle import VehicleParams

#: Controller parameters ``rest.*``
PARAMETERS: Dict[str, schema.Param] = {
    'rest.position': schema.Param(0.01, 'rest: position band, error plus coast distance, per '
                                  'axis of x-y and in z, at most the settling band of the '
                                  'step over rest.exit (0: never rest) [m]',
                                  schema.non_negative),
    'rest.heading': schema.Param(0.005, 'rest: heading band, error plus coast angle, at most '
                                 'the settling band of the step over rest.exit [rad]',
                                 schema.positive),
    'rest.exit': schema.Param(2.0, 'rest: an error past this many bands ends the rest '
                              '(hysteresis) [-]', schema.positive),
    'rest.force': schema.Param(0.005, 'rest: the low-passed command must lie within this share '
                               'of each actuator limit [-]', schema.non_negative),
    'rest.tau': schema.Param(2.0, 'rest: time constant of that low-pass [s]', schema.positive),
    'rest.horizon': schema.Param(120.0, 'rest: horizon of the coast distance [s]',
                                 schema.positive),
    'rest.sigma': schema.Param(2.0, 'a state with a covariance (an estimator\'s odometry): '
                               'its horizontal, depth and heading errors within this many '
                               'standard deviations count as none, so the law does not chase '
                               'the estimate\'s wander (0: off) [-]', schema.non_negative),
}


@njit
def dead_band(x: float, radius: float) -> float:
    """``x`` shrunk towards zero by ``radius`` (>= 0), and zero inside it."""
    return math.copysign(max(0.0, abs(x) - radius), x)


def uncertainty_band(eta: np.ndarray, eta_d: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """The state the law is given when eta is uncertain: its error from the set-point eta_d
    shrunk by ``radius`` [m, m, m, rad] (its std times ``rest.sigma``), horizontally as one
    vector (by max(radius x, radius y)), in depth and heading each, and zero inside it: a
    dead band as wide as the estimate's own uncertainty (docs/estimation.md). A new array."""
    out = np.array(eta, dtype=float)
    e = out[:2] - eta_d[:2]
    d, r = math.hypot(e[0], e[1]), max(radius[0], radius[1])
    out[:2] = eta_d[:2] + (e * (1.0 - r / d) if d > r else 0.0)
    for i in (2, 3):
        ei = out[i] - eta_d[i]
        if i == 3:
            ei = wrap_kernel(ei)
        out[i] = eta_d[i] + dead_band(ei, radius[i])
    return out


class RestParams(NamedTuple):
    """The constants of :func:`rest_kernel`, as floats."""

    band: float = 0.01           # position band [m] (0: never rest)
    band_psi: float = 0.005      # heading band [rad]
    exit: float = 2.0            # hysteresis factor [-]
    force: float = 0.005         # command share [-]
    k_lp: float = 0.005          # low-pass step, dt / tau [-]
    horizon: float = 120.0       # coast horizon [s]
    m_u: float = 1.0             # nominal inertias [kg, kg m^2]
    m_v: float = 1.0
    m_w: float = 1.0
    m_r: float = 1.0
    d_u: float = 1.0             # linear damping [N s/m, N m s]
    d_v: float = 1.0
    d_w: float = 1.0
    d_r: float = 1.0
    q_u: float = 0.0             # quadratic damping [N s^2/m^2, N m s^2]
    q_v: float = 0.0
    q_w: float = 0.0
    q_r: float = 0.0
    lim_x: float = 1.0           # per-DOF force limits [N, N m]
    lim_z: float = 1.0
    lim_n: float = 1.0
    k_x: float = 1.0             # actuator lag steps dt / T of the X, Z, N channels [-]
    k_z: float = 1.0
    k_n: float = 1.0


#: Layout of the rest state (in the law's state vector)
REST_STATE = Layout('rest state', (
    'resting',             # 1 while at rest
    ('command_lp', 3),     # the low-passed |X|, |Z|, |N| command [N, N m]
    ('setpoint', 4),       # the set-point the rest began at
    ('applied', 3),        # the X, Z, N the actuators still apply (through their nominal lags)
    ('nu_band', 4),        # the velocities' uncertainty band, rest.sigma std (0: the truth)
    ('step_key', 5),       # 0 none yet, 1 fixed, 2 moving; and the set-point of the step
    ('step_from', 4),      # where the vehicle was when that set-point came [m, rad]
    ('bands', 4),          # this period's rest band of x, y, z [m] and psi [rad]
    ('nu_judged', 4),      # the velocity judged this period: inside nu_band taken as none
))
(S_RESTING, S_CMD, S_SETPOINT, S_APPLIED, S_NU_BAND, S_STEP_KEY, S_STEP_FROM, S_BANDS,
 S_NU_JUDGED) = (REST_STATE.at(f) for f in REST_STATE.names)
N_REST_STATE = REST_STATE.size


def rest_params(model: VehicleParams, limits: np.ndarray, lags: Tuple[float, float, float],
                g: Dict[str, Any], dt: float) -> Dict[str, float]:
    """The fields of :class:`RestParams` from the controller parameters ``g``, the nominal
    model, the per-DOF force limits [N, N m] of the layout and the X, Z, N channels' actuator
    lags [s]. A law's own constants tuple carries these fields too, and :func:`rest_kernel`
    reads them from it."""
    def get(name: str) -> float:
        return float(g.get(name, PARAMETERS[name].default))
    M, d, q = model.M, model.d_lin, model.d_quad
    return dict(
        band=get('rest.position'), band_psi=get('rest.heading'), exit=get('rest.exit'),
        force=get('rest.force'), k_lp=min(1.0, dt / get('rest.tau')),
        horizon=get('rest.horizon'), m_u=M[0, 0], m_v=M[1, 1], m_w=M[2, 2], m_r=M[3, 3],
        d_u=d[0], d_v=d[1], d_w=d[2], d_r=d[3], q_u=q[0], q_v=q[1], q_w=q[2], q_r=q[3],
        lim_x=limits[0], lim_z=limits[2], lim_n=limits[3],
        k_x=min(1.0, dt / lags[0]) if lags[0] > 0 else 1.0,
        k_z=min(1.0, dt / lags[1]) if lags[1] > 0 else 1.0,
        k_n=min(1.0, dt / lags[2]) if lags[2] > 0 else 1.0)


@njit
def coast_kernel(v: float, m: float, d: float, dq: float, horizon: float) -> float:
    """How far [m or rad] a DOF moving at ``v`` still goes with no force, within ``horizon``
    [s] (module docstring)."""
    a = abs(v)
    out = a * horizon
    if d > 0.0:
        out = min(out, m * a / d if dq <= 0.0 else m / dq * math.log1p(dq * a / d))
    if dq > 0.0:
        out = min(out, m / dq * math.log1p(dq * a * horizon / m))
    return out


#: step of the coast's prediction [s]
COAST_STEP = 0.05
#: the step key's kinds (``step_key``'s first entry): none yet, a fixed set-point, a moving one
_STEP_FIXED, _STEP_MOVING = 1.0, 2.0


@njit
def bands_kernel(rp: Any, st: np.ndarray, eta: np.ndarray, eta_d: np.ndarray,
                 moving: bool = False) -> None:
    """The rest band of x, y, z [m] and psi [rad]: ``rest.position`` and ``rest.heading``,
    each at most its settling band over ``rest.exit`` (module docstring). A fixed set-point
    not seen before starts a step from ``eta``, and so does a set-point that starts to move
    (``moving``); one that stops keeps the step its motion began, as a run's step is from
    its start to the set-point where the trajectory ends. Written into the rest state's
    ``bands`` (no array made each period)."""
    key = st[S_STEP_KEY:S_STEP_KEY + 5]
    changed = eta_d[0] != key[1] or eta_d[1] != key[2] or eta_d[2] != key[3] or \
        eta_d[3] != key[4]
    if moving:
        if key[0] != _STEP_MOVING:
            _copy4(eta, st, S_STEP_FROM)
        key[0] = _STEP_MOVING
        _copy4(eta_d, key, 1)
    elif key[0] == 0.0 or (key[0] == _STEP_FIXED and changed):
        key[0] = _STEP_FIXED
        _copy4(eta_d, key, 1)
        _copy4(eta, st, S_STEP_FROM)
    elif key[0] == _STEP_MOVING:
        key[0] = _STEP_FIXED                # stopped: the step its motion began
        _copy4(eta_d, key, 1)
    start = st[S_STEP_FROM:S_STEP_FROM + 4]
    out = st[S_BANDS:S_BANDS + 4]
    for i in range(4):
        step = wrap_kernel(eta_d[i] - start[i]) if i == 3 else eta_d[i] - start[i]
        out[i] = min(rp.band_psi if i == 3 else rp.band, settling_band(step) / rp.exit)


@njit
def _copy4(src: np.ndarray, dst: np.ndarray, at: int) -> None:
    """dst[at:at + 4] = src[:4], without the copy numba makes of a slice's source."""
    for i in range(4):
        dst[at + i] = src[i]


@njit(allocates=True)
def drift_kernel(rp: Any, vp: np.ndarray, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray,
                 applied: np.ndarray, bands: np.ndarray) -> bool:
    """Whether the vehicle, left alone now, stays inside the ``bands`` (x, y, z [m], psi
    [rad]; :func:`bands_kernel`) for the horizon: the nominal
    model (``vp``, :func:`dynamics.pack_vehicle`) in still water, integrated by the plant's own
    :func:`dynamics.rk4_kernel` from (eta, nu) with a zero command, its actuators starting from
    the X, Z, N they still apply (``applied``) and dying out through their lags. Unlike the
    per-DOF coast distance this has the couplings: a yaw rate that decays through a CG offset
    or an added-mass cross term leaves a sway."""
    n = int(vp[_N])
    x = np.zeros(8 + n)
    x[:4], x[4:8] = eta, nu
    w = np.zeros(4)
    w[0], w[2], w[3] = applied[0], applied[1], applied[2]
    command_kernel(w, vp, x[8:])            # the actuators' outputs now
    u = np.zeros(n + 7)                     # no command, no current, no waves
    t = 0.0
    work = rk4_work(x.shape[0])
    while t < rp.horizon:
        rk4_step_kernel(x, u, COAST_STEP, vp, work, x)
        t += COAST_STEP
        if abs(x[0] - eta_d[0]) > bands[0] or abs(x[1] - eta_d[1]) > bands[1] or \
                abs(x[2] - eta_d[2]) > bands[2] or abs(wrap_kernel(x[3] - eta_d[3])) > bands[3]:
            return False
    return True


@njit
def moving_kernel(eta_d_dot: np.ndarray) -> bool:
    """Whether the set-point moves (any rate of eta_d)."""
    return abs(eta_d_dot[0]) + abs(eta_d_dot[1]) + abs(eta_d_dot[2]) + abs(eta_d_dot[3]) > 0.0


@njit
def resting_kernel(rp: Any, st: np.ndarray, eta: np.ndarray, eta_d: np.ndarray,
                   eta_d_dot: np.ndarray) -> bool:
    """Whether a rest goes on this period, checked before the law runs: the law is then not
    stepped at all (its integrals, adaptation and guidance state keep their values until it
    resumes) and the command is zero. A set-point that moves or changes, or an error past
    ``rest.exit`` bands, ends the rest."""
    if st[S_RESTING] == 0.0:
        return False
    moving = moving_kernel(eta_d_dot)
    bands_kernel(rp, st, eta, eta_d, moving)
    b = st[S_BANDS:S_BANDS + 4]
    far = abs(eta[0] - eta_d[0]) > rp.exit * b[0] or abs(eta[1] - eta_d[1]) > rp.exit * b[1] or \
        abs(eta[2] - eta_d[2]) > rp.exit * b[2] or \
        abs(wrap_kernel(eta[3] - eta_d[3])) > rp.exit * b[3]
    sp = st[S_SETPOINT:S_SETPOINT + 4]
    changed = eta_d[0] != sp[0] or eta_d[1] != sp[1] or eta_d[2] != sp[2] or eta_d[3] != sp[3]
    if moving or far or changed:
        st[S_RESTING] = 0.0
        return False
    _applied_kernel(rp, st, 0.0, 0.0, 0.0)
    return True


@njit
def _applied_kernel(rp: Any, st: np.ndarray, x: float, z: float, n: float) -> None:
    """The X, Z, N [N, N m] the actuators apply, as the command (x, z, n) through their
    nominal first-order lags."""
    st[S_APPLIED] += (x - st[S_APPLIED]) * rp.k_x
    st[S_APPLIED + 1] += (z - st[S_APPLIED + 1]) * rp.k_z
    st[S_APPLIED + 2] += (n - st[S_APPLIED + 2]) * rp.k_n


@njit
def rest_kernel(rp: Any, st: np.ndarray, vp: np.ndarray, eta: np.ndarray, nu: np.ndarray,
                eta_d: np.ndarray, eta_d_dot: np.ndarray, wrench: np.ndarray,
                allowed: bool = True) -> bool:
    """Whether the vehicle comes to rest now (and ``allowed``: the guidance may rest), checked
    after the law ran; if so ``wrench`` is set to zero.

    ``rp`` is a :class:`RestParams` or any named tuple with its fields (a law's constants),
    ``st`` the rest state (:data:`N_REST_STATE`), ``wrench`` the law's command [N, N m].
    """
    k = rp.k_lp
    st[S_CMD] += (abs(wrench[0]) - st[S_CMD]) * k
    st[S_CMD + 1] += (abs(wrench[2]) - st[S_CMD + 1]) * k
    st[S_CMD + 2] += (abs(wrench[3]) - st[S_CMD + 2]) * k
    moving = moving_kernel(eta_d_dot)
    bands_kernel(rp, st, eta, eta_d, moving)   # every period: a new set-point starts a step
    b = st[S_BANDS:S_BANDS + 4]
    if rp.band <= 0.0 or not allowed or moving:
        _applied_kernel(rp, st, wrench[0], wrench[2], wrench[3])
        return False
    ex, ey, ez = eta[0] - eta_d[0], eta[1] - eta_d[1], eta[2] - eta_d[2]
    e_psi = abs(wrap_kernel(eta[3] - eta_d[3]))
    h = rp.horizon
    band = st[S_NU_BAND:S_NU_BAND + 4]
    if band[0] + band[1] + band[2] + band[3] > 0.0:
        # an estimate's velocity within its uncertainty tells no coast from none
        judged = st[S_NU_JUDGED:S_NU_JUDGED + 4]
        for i in range(4):
            judged[i] = dead_band(nu[i], band[i])
        nu = judged
    c_xy = coast_kernel(nu[0], rp.m_u, rp.d_u, rp.q_u, h) + \
        coast_kernel(nu[1], rp.m_v, rp.d_v, rp.q_v, h)
    near = abs(ex) + c_xy <= b[0] and abs(ey) + c_xy <= b[1] and \
        abs(ez) + coast_kernel(nu[2], rp.m_w, rp.d_w, rp.q_w, h) <= b[2] and \
        e_psi + coast_kernel(nu[3], rp.m_r, rp.d_r, rp.q_r, h) <= b[3]
    cmd = st[S_CMD:S_CMD + 3]
    quiet = abs(cmd[0]) <= rp.force * rp.lim_x and abs(cmd[1]) <= rp.force * rp.lim_z and \
        abs(cmd[2]) <= rp.force * rp.lim_n
    if not (near and quiet and drift_kernel(rp, vp, eta, nu, eta_d,
                                            st[S_APPLIED:S_APPLIED + 3], b)):
        _applied_kernel(rp, st, wrench[0], wrench[2], wrench[3])
        return False
    _applied_kernel(rp, st, 0.0, 0.0, 0.0)
    st[S_RESTING] = 1.0
    _copy4(eta_d, st, S_SETPOINT)
    for i in range(4):
        wrench[i] = 0.0
    return True
