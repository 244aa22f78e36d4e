"""The headless closed loop: plant + control law + trajectory, stepped like the ROS graph.

Each control period k at t_k = k * control_period:
1. the plant's output at t_k (pose, twist, applied wrench, disturbance);
2. the trajectory's sample of the last tick k / rate at or before t_k (the controller node
   takes the same one: the trajectory node sends it ahead, and ``ReferenceBuffer`` uses it
   once due);
3. the law computes the command, the plant holds it and integrates to t_{k+1}.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional

import numpy as np

from .control import ControlLaw, ControlOutput, GEOMETRY_TYPE, GUIDANCE_PARAMS_TYPE, LAW_KERNEL, \
    LAW_PARAMS_TYPE, LAW_SIGNATURE, LawParams, STATE_FIELDS
from .estimator import Estimator, TOPIC as ESTIMATE_TOPIC
from .dynamics import M_APPLIED, M_DISTURBANCE, M_ETA, M_ETA_TRUE, M_NU, measure_kernel, \
    N_MEASUREMENT, rk4_work
from .guidance import GuidanceParams, N_OUT
from .jit import compiled, FLOATS, FLOATS_RO, njit_typed, numba, signature
from .laws import make_law
from .layout import Layout
from .plant import advance_into_kernel, command_kernel, Plant, PlantOutput
from .sensors import Measurement
from .trajectory import extrapolate, extrapolate_kernel, reference_kernel, Trajectory
from .vehicle import VehicleParams

StepHook = Callable[['StepRecord'], None]
if numba is not None:
    from numba.types import float64, int64
    ROWS, ROWS_RO = float64[:, ::1], numba.types.Array(float64, 2, 'C', readonly=True)
else:                                       # pragma: no cover - depends on the install
    float64 = int64 = ROWS = ROWS_RO = None

#: Layout of :func:`run_kernel`'s ``loop``, carried over between its calls
LOOP = Layout('loop state', (
    'held',          # a reference is held (0/1)
    'next_ref',      # when the next reference is due [s]
    't',             # the plant's time [s]
    't_ref',         # the held reference's time [s]
))
_HELD, _NEXT_REF, _T, _T_REF = (LOOP.at(f) for f in LOOP.names)


@dataclass
class StepRecord:
    """What happened in one control period (passed to the recording hook)."""

    t: float
    plant: PlantOutput
    reference: Optional[tuple]      # (eta_d, eta_d_dot) when the trajectory published now
    held_reference: tuple           # the reference the controller used
    control: ControlOutput
    measurements: List[Measurement] = field(default_factory=list)   # sensors delivered now
    estimate: Optional[tuple] = None    # the estimator's (eta, nu, covariance) at t


@dataclass
class SimResult:
    """Time series of a run (one row per control period)."""

    t: np.ndarray
    eta: np.ndarray
    nu: np.ndarray
    eta_d: np.ndarray
    wrench: np.ndarray
    applied: np.ndarray
    disturbance: np.ndarray
    diagnostics: np.ndarray
    config: Dict[str, Any] = field(default_factory=dict)
    #: with the sensors on: the estimate of eta and its std, [x, y, z, psi, sd x .. sd psi]
    estimate: Optional[np.ndarray] = None
    #: ... and the estimator's counts per sensor (fused, late, rejected, refused, too late)
    estimator_counts: Optional[Dict[str, Dict[str, int]]] = None
    #: the plant's vehicle (its actuator limits [N, N m], for one)
    vehicle: Optional[VehicleParams] = None


#: :func:`run_kernel`'s signature: compiled once for every law, whose kernel is an argument
_RUN_SIGNATURE = signature(
    int64, int64, float64, int64, float64, LAW_PARAMS_TYPE, FLOATS_RO, FLOATS, FLOATS,
    GUIDANCE_PARAMS_TYPE, GEOMETRY_TYPE, FLOATS, LAW_KERNEL, FLOATS_RO, FLOATS_RO,
    FLOATS, FLOATS, FLOATS_RO, FLOATS, FLOATS_RO, ROWS_RO, int64, FLOATS_RO, float64, FLOATS,
    FLOATS, FLOATS, ROWS, ROWS, ROWS, ROWS, ROWS, ROWS, ROWS) if LAW_SIGNATURE else None


@njit_typed(_RUN_SIGNATURE, allocates=True)
def run_kernel(k0: int, k1: int, period: float, nsub: int, h: float, lp: LawParams,
               lk: np.ndarray, ls: np.ndarray, lw: np.ndarray, gp: GuidanceParams, geo: tuple,
               gs: np.ndarray, law_kernel: Callable, vm: np.ndarray, vp: np.ndarray, x: np.ndarray,
               u: np.ndarray, ep: np.ndarray, es: np.ndarray,
               gm_z: np.ndarray, noise: np.ndarray, ref_kind: int, ref_fixed: np.ndarray,
               ref_period: float, loop: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray,
               rec_eta: np.ndarray, rec_nu: np.ndarray, rec_eta_d: np.ndarray,
               rec_wrench: np.ndarray, rec_applied: np.ndarray, rec_dist: np.ndarray,
               rec_diag: np.ndarray) -> None:
    """Control periods k0 .. k1 - 1 of :func:`simulate`, compiled, recorded into ``rec_*``.

    The same steps as the Python loop, with the same kernels: the plant's output (noise row
    ``noise[k]``), the reference when due, the law (``law_kernel``, any law's: no branch on the
    law here), the command, and the plant's advance (the
    current's draws ``gm_z[k nsub:(k + 1) nsub]``) except after the last period. ``loop``
    (:data:`LOOP`), x, u and the states carry over between calls. The law gets the held
    reference carried forward to t by its rate (:func:`trajectory.extrapolate`), as the
    controller node does.
    """
    meas = np.empty((N_MEASUREMENT, 4))
    eta_x = np.empty(4)
    go = np.zeros(N_OUT)
    wrench = np.zeros(4)
    work = rk4_work(x.shape[0])
    steps = rec_eta.shape[0] - 1
    for k in range(k0, k1):
        t = k * period
        measure_kernel(x, u, vp, noise[k], meas)
        if loop[_HELD] == 0.0 or t >= loop[_NEXT_REF] - 1e-9:
            reference_kernel(ref_kind, ref_fixed, t, eta_d, eta_d_dot)
            loop[_HELD] = 1.0
            loop[_NEXT_REF] += ref_period
            loop[_T_REF] = t
        extrapolate_kernel(eta_d, eta_d_dot, t - loop[_T_REF], eta_x)
        law_kernel(lp, lk, ls, lw, gp, geo, gs, vm, meas[M_ETA], meas[M_NU], eta_x, eta_d_dot,
                   go, wrench, rec_diag[k])
        command_kernel(wrench, vp, u)
        rec_eta[k], rec_nu[k], rec_eta_d[k] = meas[M_ETA_TRUE], meas[M_NU], eta_d
        rec_wrench[k], rec_applied[k], rec_dist[k] = wrench, meas[M_APPLIED], meas[M_DISTURBANCE]
        if k < steps:
            loop[_T] = advance_into_kernel(x, u, loop[_T], nsub, h, vp, ep, es,
                                           gm_z[k * nsub:(k + 1) * nsub], work)


def simulate(config: Mapping[str, Mapping[str, Any]], duration: float,
             hook: Optional[StepHook] = None,
             progress: Optional[Callable[[float], None]] = None,
             compiled: Optional[bool] = None) -> SimResult:
    """Run the closed loop for ``duration`` seconds [s] with a run configuration
    (``{'plant': {...}, 'controller': {...}, 'trajectory': {...}}``, see ``config.py``).

    Without a ``hook`` the whole loop runs in :func:`run_kernel` (``compiled``: None picks it
    where it can, True demands it, False forces the Python loop); both give the same result.
    With the plant's sensors on (``sensors.enabled``) the Python loop runs the estimator on
    them too, and the law takes its estimate when the controller's ``state_topic`` is the
    estimator's (:data:`estimator.TOPIC`), as in the ROS graph.
    """
    plant = Plant(config.get('plant', {}))
    ctrl_cfg = dict(config.get('controller', {}))
    period = float(plant.params['control_period'])
    ctrl_cfg['rate'] = 1.0 / period
    law = make_law(ctrl_cfg)
    traj = Trajectory(config.get('trajectory', {}))
    steps = int(round(duration / period))
    kind = traj.compiled_kind()
    sensing = bool(plant.params['sensors.enabled'])
    if compiled is None:
        compiled = hook is None and kind is not None and not sensing
    if compiled:
        if hook is not None or kind is None or sensing:
            raise ValueError('the compiled loop takes no hook, no waypoint list and no sensors')
        return _simulate_compiled(config, plant, law, traj, kind, period, steps, progress)
    return _simulate_python(config, plant, law, traj, period, steps, hook, progress)


def _simulate_compiled(config, plant: Plant, law: ControlLaw, traj: Trajectory, kind: tuple,
                       period: float, steps: int,
                       progress: Optional[Callable[[float], None]]) -> SimResult:
    """:func:`simulate` by :func:`run_kernel` (in chunks of 500 periods with ``progress``)."""
    nsub, h = plant.substeps(period)
    env = plant.env
    noise = env.noise_draws(steps + 1)
    gm_z = env.draws(max(1, steps * nsub))
    n = steps + 1
    rec = {k: np.zeros((n, 4)) for k in ('eta', 'nu', 'eta_d', 'wrench', 'applied',
                                         'disturbance')}
    rec['diagnostics'] = np.zeros((n, len(STATE_FIELDS)))
    loop = LOOP.pack({'held': 0.0, 'next_ref': 0.0, 't': plant.t, 't_ref': 0.0})
    eta_d, eta_d_dot = np.zeros(4), np.zeros(4)
    g = law.guidance
    x = plant.x.copy()
    # in chunks for the progress callback, else in one call (a call costs ~0.3 ms of dispatch)
    chunk = 500 if progress is not None else n
    for k0 in range(0, n, chunk):
        k1 = min(n, k0 + chunk)
        run_kernel(k0, k1, period, nsub, h, law.params, law.constants, law.state, law.work,
                   g.p, g.geo, g.state, compiled(law.kernel), law.model_packed, plant.packed,
                   x, plant._u, env.packed, env.state, gm_z, noise, kind[0], kind[1],
                   1.0 / float(traj.params['rate']), loop, eta_d, eta_d_dot, rec['eta'],
                   rec['nu'], rec['eta_d'], rec['wrench'], rec['applied'], rec['disturbance'],
                   rec['diagnostics'])
        if progress is not None:
            progress(k0 * period)
    plant.x, plant.t = x, loop[_T]
    return SimResult(t=np.arange(n) * period, config=dict(config), vehicle=plant.vehicle,
                     **rec)


def _simulate_python(config, plant: Plant, law: ControlLaw, traj: Trajectory, period: float,
                     steps: int, hook: Optional[StepHook],
                     progress: Optional[Callable[[float], None]]) -> SimResult:
    """:func:`simulate` step by step in Python, with the recording hook."""
    traj_period = 1.0 / float(traj.params['rate'])
    rows: Dict[str, List[np.ndarray]] = {k: [] for k in (
        't', 'eta', 'nu', 'eta_d', 'wrench', 'applied', 'disturbance', 'diagnostics',
        'estimate')}
    held = None
    next_ref = t_ref = 0.0
    est = Estimator(config.get('estimator', {})) if plant.params['sensors.enabled'] else None
    on_estimate = est is not None and \
        config.get('controller', {}).get('state_topic') == ESTIMATE_TOPIC
    for k in range(steps + 1):
        t = k * period
        out = plant.output()
        eta, nu, sigma = out.eta, out.nu, None
        delivered, estimate = [], None
        if est is not None:         # the estimator node: the sensors, then its odometry
            delivered = plant.measure()
            for m in delivered:
                est.measure(m)
            est.advance(t)
            estimate = est.estimate()
            std = np.sqrt(np.diag(estimate[2])[:8])
            if on_estimate:
                eta, nu, sigma = estimate[0], estimate[1], std
            rows['estimate'].append(np.concatenate((estimate[0], std[:4])))
        published = None
        if held is None or t >= next_ref - 1e-9:
            published = traj.reference(t, out.eta)
            held = published
            next_ref += traj_period
            t_ref = t
        ctrl = law.step(t, eta, nu, extrapolate(held[0], held[1], t - t_ref), held[1], sigma)
        plant.set_command(ctrl.wrench)
        if est is not None:
            est.command(t, ctrl.wrench)
        if hook is not None:
            hook(StepRecord(t, out, published, held, ctrl, delivered, estimate))
        for name, v in (('t', t), ('eta', out.eta_true), ('nu', out.nu), ('eta_d', held[0]),
                        ('wrench', ctrl.wrench), ('applied', out.applied),
                        ('disturbance', out.disturbance), ('diagnostics', ctrl.diagnostics)):
            rows[name].append(v)
        if progress is not None and k % 500 == 0:
            progress(t)
        if k < steps:
            plant.advance(period)
    arrays = {k: np.array(v) for k, v in rows.items()}
    if est is None:
        arrays['estimate'] = None
    return SimResult(config=dict(config), vehicle=plant.vehicle,
                     estimator_counts=None if est is None else est.counts,
                     **arrays)
