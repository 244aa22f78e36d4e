"""The controller interface, the diagnostics layout and the PID baseline.

A control law is an object with ``step(t, eta, nu, eta_d, eta_d_dot) -> ControlOutput`` and
``reset()``. Its output is the commanded generalized force [X, Y, Z, N] (body frame) and a fixed
vector of diagnostics (:data:`STATE_FIELDS`), which the controller node publishes on
``/auv/controller/state`` and the simulator records.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional

import numpy as np

from . import schema
from .dynamics import wrap_angle
from .guidance import GuidanceOutput, GuidanceParams, pivot_point, ThrustDirectionGuidance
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
    'status',                            # 0 ok, 1 no set-point, 2 bad state, 3 stale state
)
FIELD_INDEX = {n: i for i, n in enumerate(STATE_FIELDS)}
STATUS_OK, STATUS_NO_SETPOINT, STATUS_BAD_STATE, STATUS_STALE = 0, 1, 2, 3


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


class ControlLaw:
    """Base class of the laws: holds the nominal model, the guidance and the period."""

    name = 'base'

    def __init__(self, model: VehicleParams, gains: Mapping[str, Any], dt: float) -> None:
        self.model = model
        self.gains = dict(gains)
        self.dt = float(dt)
        self.guidance = ThrustDirectionGuidance(
            GuidanceParams(**{k: float(v) for k, v in schema.section(gains, 'guidance').items()}),
            mass=model.M[0, 0], dt=dt,
            pivot=pivot_point(model.M_inv))
        self.limits = model.B @ model.limits  # per-DOF force limit of the layout [N, N m]

    def reset(self) -> None:
        """Forget integrator, adaptation and guidance state."""
        self.guidance.reset()

    def step(self, t: float, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray,
             eta_d_dot: np.ndarray) -> ControlOutput:
        """The command for the state (eta, nu) and the reference (eta_d, eta_d_dot)."""
        raise NotImplementedError

    def guide(self, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray,
              hold: bool = False) -> GuidanceOutput:
        """The guidance references (``guidance.py``); ``hold`` freezes its integral."""
        return self.guidance.step(eta, nu, eta_d, eta_d_dot, hold)

    @staticmethod
    def guidance_diagnostics(g: GuidanceOutput) -> Dict[str, float]:
        """The guidance entries of :data:`STATE_FIELDS`."""
        return dict(u_ref=g.u_ref, r_ref=g.r_ref, psi_ref=g.psi_ref, dist=g.dist,
                    cross_track=g.cross_track, reverse=float(g.reverse))


class PidLaw(ControlLaw):
    """PID baseline: surge speed and yaw rate follow the guidance, depth by a position PID.

    No model: the surge-yaw coupling through the CG offset is left to the yaw loop.
    """

    name = 'pid'

    def __init__(self, model: VehicleParams, gains: Mapping[str, Any], dt: float) -> None:
        super().__init__(model, gains, dt)
        g = self.gains
        self.kp = np.array([g['pid.kp_u'], g['pid.kp_z'], g['pid.kp_r']], dtype=float)
        self.ki = np.array([g['pid.ki_u'], g['pid.ki_z'], g['pid.ki_r']], dtype=float)
        self.kd = float(g['pid.kd_z'])
        self.reset()

    def reset(self) -> None:
        super().reset()
        self.integral = np.zeros(3)
        self.sat = np.zeros(3, dtype=bool)

    def step(self, t, eta, nu, eta_d, eta_d_dot) -> ControlOutput:
        g = self.guide(eta, nu, eta_d, eta_d_dot, hold=bool(self.sat[0]))
        # the origin's surge reference: the pivot's plus the swing r y_P of the origin
        u_ref = g.u_ref + nu[3] * self.guidance.pivot[1]
        err = np.array([u_ref - nu[0], eta_d[2] - eta[2], g.r_ref - nu[3]])
        derr_z = eta_d_dot[2] - nu[2]
        raw = self.kp * err + self.ki * self.integral + np.array([0.0, self.kd * derr_z, 0.0])
        lim = self.limits[[0, 2, 3]]
        out = np.clip(raw, -lim, lim)
        if g.coast:
            out[0] = 0.0                    # turning on the spot: the propeller off
        sat = np.abs(raw) > lim
        self.sat = sat
        # conditional integration: no wind-up while an input is saturated
        self.integral = np.where(sat, self.integral, self.integral + err * self.dt)
        wrench = np.array([out[0], 0.0, out[1], out[2]])
        d = diagnostics(sat_X=float(sat[0]), sat_Z=float(sat[1]), sat_N=float(sat[2]),
                        **self.guidance_diagnostics(g))
        return ControlOutput(wrench, d)


#: Controller parameters (besides ``model.*``). Gains in the units of the channel they act on.
CONTROLLER: Dict[str, schema.Param] = {
    'law': schema.Param('afhsmc', 'control law: afhsmc, hsmc, smc or pid',
                        schema.one_of('afhsmc', 'hsmc', 'smc', 'pid')),
    'rate': schema.Param(100.0, 'control rate on the node clock [Hz]', schema.positive),
    'state_timeout': schema.Param(0.5, 'state older than this is stale: safe wrench [s]',
                                  schema.positive),
    'min_subscribers': schema.Param(0, 'send no command until cmd_wrench has this many '
                                    'subscribers (bringup: plant and recorder) [-]',
                                    schema.integer),
}
_G = GuidanceParams()
for _key, _desc, _check in (
        ('k_s', 'along-track gain of the velocity field [1/s]', schema.positive),
        ('k_s_leg', 'along-track gain on the leg to a waypoint [1/s]', schema.positive),
        ('k_c', 'cross-track gain of the velocity field [1/s]', schema.positive),
        ('u_max', 'speed limit of the velocity field [m/s]', schema.positive),
        ('chi_max', 'steepest approach to the set-point line at full speed [rad]',
         schema.positive),
        ('u_c_min', 'cross-track speed limit at low along-track speed [m/s]',
         schema.positive),
        ('d_wp', 'waypoint distance on the set-point line from the target (0: none) [m]',
         schema.non_negative),
        ('wp_cone', 'a start within this angle of the set-point line needs no waypoint '
         '(0: every far start gets one) [rad]', schema.non_negative),
        ('wp_radius', 'the waypoint counts as reached this close [m]', schema.positive),
        ('wp_speed', 'the waypoint counts as reached this slow [m/s]', schema.positive),
        ('k_v', 'velocity-error gain [1/s]', schema.positive),
        ('k_i', 'world-frame integral gain [1/s^2 per m s]', schema.non_negative),
        ('i_max', 'limit of the integral acceleration [m/s^2]', schema.non_negative),
        ('i_radius', 'the integral runs only this close to the set-point [m]',
         schema.positive),
        ('i_speed', 'the integral runs only this slow relative to the set-point [m/s]',
         schema.positive),
        ('a_max', 'limit of the demanded acceleration [m/s^2]', schema.positive),
        ('k_psi', 'heading gain [1/s]', schema.positive),
        ('r_max', 'yaw-rate reference limit [rad/s]', schema.positive),
        ('u_band', 'anti-windup band of the surge reference |u_ref - u| [m/s]', schema.positive),
        ('hysteresis', 'forward/astern switching margin beyond pi/2 [rad]',
         schema.non_negative),
        ('align_width', 'heading error that cuts the surge acceleration to 1/e [rad]',
         schema.positive),
        ('f0', 'along force below which the small-demand heading lead fades out [N]',
         schema.positive),
        ('f_big', 'demanded force above which the bow turns along it [N]', schema.positive),
        ('hold_radius', 'within this of the set-point the bow never turns along the demand '
         '(0: off) [m]', schema.non_negative),
        ('lead_max', 'limit of the small-demand heading lead [rad]', schema.positive),
        ('turn_tol', 'a leg from rest turns on the spot, propeller off, until the bow is this '
         'close to its bearing [rad]', schema.positive),
        ('turn_rate', '... and turns slower than this [rad/s]', schema.positive),
        ('turn_timeout', '... or for this long at most [s]', schema.positive),
        ('leg_tilt', 'on the leg to the waypoint the bow keeps this close to the leg bearing '
         '[rad]', schema.non_negative),
        ('leg_tilt_gain', '... plus this much per metre of cross-track error [rad/m]',
         schema.non_negative),
        ('final_tilt', 'the same limit on the final leg [rad]', schema.non_negative),
        ('final_radius', '... until this close to the target [m]', schema.non_negative)):
    CONTROLLER[f'guidance.{_key}'] = schema.Param(getattr(_G, _key), 'guidance: ' + _desc,
                                                  _check)
# every GuidanceParams field is a parameter (the law builds GuidanceParams from them all)
if {f'guidance.{f.name}' for f in dataclasses.fields(GuidanceParams)} != \
        {k for k in CONTROLLER if k.startswith('guidance.')}:
    raise RuntimeError('the guidance.* parameters do not match GuidanceParams')
CONTROLLER.update({
    'pid.kp_u': schema.Param(40.0, 'PID surge-speed gain [N s/m]', schema.non_negative),
    'pid.ki_u': schema.Param(4.0, 'PID surge-speed integral gain [N/m]', schema.non_negative),
    'pid.kp_z': schema.Param(30.0, 'PID depth gain [N/m]', schema.non_negative),
    'pid.ki_z': schema.Param(1.0, 'PID depth integral gain [N/(m s)]', schema.non_negative),
    'pid.kd_z': schema.Param(40.0, 'PID depth derivative gain [N s/m]', schema.non_negative),
    'pid.kp_r': schema.Param(20.0, 'PID yaw-rate gain [N m s/rad]', schema.non_negative),
    'pid.ki_r': schema.Param(10.0, 'PID yaw-rate integral gain [N m/rad]', schema.non_negative),
    'sliding.k': schema.Param(100.0, 'reaching gain k of Table 3 in force units [N per unit '
                              'of S]', schema.positive),
    'sliding.delta': schema.Param(5.0, 'switching gain delta of Table 3 [N]',
                                  schema.non_negative),
    'sliding.phi': schema.Param(0.05, 'boundary-layer width of sat(S/phi) [unit of S]',
                                schema.positive),
    'sliding.k1': schema.Param(0.05, 'first-layer gain k1 (Table 3) of surge and yaw [1/s]',
                               schema.non_negative),
    'sliding.k2': schema.Param(5.0, 'first-layer gain k2 (Table 3) of depth [1/s]',
                               schema.positive),
    'sliding.lambda': schema.Param(1.0, 'second-layer weight lambda of the yaw surface [-]',
                                   schema.positive),
    'sliding.c_v': schema.Param(0.2, 'scale of beta = k * lambda * c_v, the sway weight in '
                                'the yaw surface [s]', schema.non_negative),
    'sliding.k_fixed': schema.Param(2.5, 'hsmc: fixed layer weight k [-]', schema.positive),
    'sliding.w_max': schema.Param(1.5, 'depth approach speed limit W of s_z [m/s]',
                                  schema.positive),
    'fuzzy.e_scale': schema.Param(0.5, 'normalization of the fuzzy input e (bearing) [rad]',
                                  schema.positive),
    'fuzzy.edot_scale': schema.Param(0.5, 'normalization of the fuzzy input e_dot [rad/s]',
                                     schema.positive),
    'adaptive.gamma': schema.Param(2.0, 'adaptation rate gamma [1/s^2 per unit of S]',
                                   schema.non_negative),
    'adaptive.sigma': schema.Param(0.05, 'leakage (sigma-modification) [1/s]',
                                   schema.non_negative),
    'adaptive.scale': schema.Param(0.2, 'normalization of S for the fuzzy basis [unit of S]',
                                   schema.positive),
})


def laws() -> Dict[str, type]:
    """The available laws by name (the sliding laws import this module, hence the late import)."""
    from .sliding import HsmcLaw, SlidingLaw, SmcLaw
    return {'pid': PidLaw, 'afhsmc': SlidingLaw, 'hsmc': HsmcLaw, 'smc': SmcLaw}


def controller_schema() -> Dict[str, schema.Param]:
    """All controller parameters: the gains above and the nominal model ``model.*``."""
    out = dict(CONTROLLER)
    out.update({f'model.{k}': v for k, v in schema.VEHICLE.items()})
    return out


def make_law(params: Optional[Mapping[str, Any]] = None) -> ControlLaw:
    """Build the law named by ``law`` from controller parameters (defaults for the rest).

    :raises ValueError: on a bad or unknown parameter.
    """
    p = schema.resolve(controller_schema(), params or {})
    model = VehicleParams.from_dict(schema.section(p, 'model'))
    available = laws()
    if p['law'] not in available:
        raise ValueError(f"parameter law: {p['law']!r} is not available")
    return available[p['law']](model, p, 1.0 / p['rate'])


def heading_error(psi: float, psi_d: float) -> float:
    """psi - psi_d wrapped to (-pi, pi] [rad]."""
    return wrap_angle(psi - psi_d)
