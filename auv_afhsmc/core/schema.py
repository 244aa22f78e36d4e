"""Parameter schema shared by the nodes, the headless simulator and the config loader.

Every parameter has a default, a unit-bearing description and a check. Nodes declare the same
names as ROS parameters (with the description) and validate run-time changes with
:func:`check`; ``auv-afhsmc sim`` validates a parameters file with the same function, so a value
refused by a node is refused by the simulator too.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, Mapping, Optional, Sequence

Check = Callable[[Any], Optional[str]]


@dataclass(frozen=True)
class Param:
    """One parameter: default value, description (with units) and a value check."""

    default: Any
    description: str
    check: Optional[Check] = None


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def positive(v: Any) -> Optional[str]:
    """Check: a finite number > 0."""
    return None if _finite(v) and v > 0 else f'must be a finite number > 0, got {v!r}'


def non_negative(v: Any) -> Optional[str]:
    """Check: a finite number >= 0."""
    return None if _finite(v) and v >= 0 else f'must be a finite number >= 0, got {v!r}'


def finite(v: Any) -> Optional[str]:
    """Check: a finite number."""
    return None if _finite(v) else f'must be a finite number, got {v!r}'


def integer(v: Any) -> Optional[str]:
    """Check: an integer >= 0."""
    ok = isinstance(v, int) and not isinstance(v, bool) and v >= 0
    return None if ok else f'must be an integer >= 0, got {v!r}'


def vector(n: Optional[int] = None, check: Check = finite) -> Check:
    """Check: a list of numbers (of length ``n`` when given), each passing ``check``."""
    def _check(v: Any) -> Optional[str]:
        if not isinstance(v, (list, tuple)):
            return f'must be a list of numbers, got {v!r}'
        if n is not None and len(v) != n:
            return f'must have {n} elements, got {len(v)}'
        for i, x in enumerate(v):
            why = check(x)
            if why:
                return f'element {i} {why}'
        return None
    return _check


def one_of(*choices: str) -> Check:
    """Check: one of the given strings."""
    def _check(v: Any) -> Optional[str]:
        return None if v in choices else f'must be one of {", ".join(choices)}; got {v!r}'
    return _check


def between(lo: float, hi: float) -> Check:
    """Check: a finite number in [lo, hi]."""
    def _check(v: Any) -> Optional[str]:
        if not _finite(v) or not lo <= float(v) <= hi:
            return f'must be a number in [{lo:g}, {hi:g}], got {v!r}'
        return None
    return _check


def text(v: Any) -> Optional[str]:
    """Check: a string."""
    return None if isinstance(v, str) else f'must be a string, got {v!r}'


def strings(v: Any) -> Optional[str]:
    """Check: a list of strings."""
    ok = isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v)
    return None if ok else f'must be a list of strings, got {v!r}'


def boolean(v: Any) -> Optional[str]:
    """Check: true or false."""
    return None if isinstance(v, bool) else f'must be true or false, got {v!r}'


# --- the vehicle (paper Table 3 as read by docs/model.md) ----------------------------------
VEHICLE: Dict[str, Param] = {
    'm': Param(18.5, 'rigid-body mass [kg] (Table 3)', positive),
    'I_z': Param(1.57, 'yaw inertia about the CG [kg m^2] (Table 3)', positive),
    'x_g': Param(0.5, 'CG offset from the body origin along x [m]', finite),
    'y_g': Param(0.5, 'CG offset from the body origin along y [m]', finite),
    'X_u_dot': Param(6.83e-6, 'surge added-mass derivative [kg]; M_A[u,u] = -X_u_dot', finite),
    'Y_v_dot': Param(-0.85, 'sway added-mass derivative [kg]; M_A[v,v] = -Y_v_dot', finite),
    'Z_w_dot': Param(-0.32e-6, 'heave added-mass derivative [kg]; M_A[w,w] = -Z_w_dot', finite),
    'N_r_dot': Param(-2.15, 'yaw added-mass derivative [kg m^2]; M_A[r,r] = -N_r_dot', finite),
    'Z_u_dot': Param(0.32, 'surge-heave added-mass cross term [kg] (= X_w_dot)', finite),
    'N_v_dot': Param(0.32, 'sway-yaw added-mass cross term [kg m] (= Y_r_dot)', finite),
    'X_u': Param(6.53, 'linear surge damping [N s/m] (magnitude used)', finite),
    'X_uu': Param(-0.58, 'quadratic surge damping [N s^2/m^2] (magnitude used)', finite),
    'Y_v': Param(0.08, 'linear sway damping [N s/m] (magnitude used)', finite),
    'Y_vv': Param(-0.62, 'quadratic sway damping [N s^2/m^2] (magnitude used)', finite),
    'Y_r': Param(-1.03, 'sway force per yaw rate [N s]; D[v,r] = -Y_r', finite),
    'Z_w': Param(4.57, 'linear heave damping [N s/m] (magnitude used)', finite),
    'Z_ww': Param(1.15e-6, 'quadratic heave damping [N s^2/m^2] (magnitude used)', finite),
    'N_r': Param(-12.32, 'linear yaw damping [N m s/rad] (magnitude used)', finite),
    'N_rr': Param(0.5e-6, 'quadratic yaw damping [N m s^2/rad^2] (magnitude used)', finite),
    'Z_0': Param(0.0, 'net buoyancy, buoyancy minus weight [N] (positive: floats up)', finite),
    'B': Param([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
               'actuator matrix, 4 rows (X, Y, Z, N) x n actuators, row-major [-]',
               vector()),
    'actuator_limits': Param([40.0, 40.0, 10.0],
                             'saturation of each actuator [N or N m] (X, Z, N by default)',
                             vector(check=positive)),
    'actuator_lag': Param([0.1, 0.1, 0.1], 'first-order lag time constant of each actuator [s]',
                          vector(check=non_negative)),
}

# --- the plant node / simulator ------------------------------------------------------------
PLANT: Dict[str, Param] = {
    'initial_pose': Param([0.0, 0.0, 0.0, 0.0], 'initial eta: x, y, z [m] (z up), psi [rad]',
                          vector(4)),
    'initial_twist': Param([0.0, 0.0, 0.0, 0.0], 'initial nu: u, v, w [m/s], r [rad/s]',
                           vector(4)),
    'physics_dt': Param(0.01, 'RK4 integration step, 10 us .. 1 s [s]', between(1e-5, 1.0)),
    'control_period': Param(0.01, 'period of the control loop and of state publication, '
                            '0.1 ms .. 10 s [s]', between(1e-4, 10.0)),
    'mode': Param('lockstep', 'timing: lockstep (waits for each command, publishes /clock) or '
                  'realtime (wall timer)', one_of('lockstep', 'realtime')),
    'rate_factor': Param(1.0, 'realtime mode: simulated seconds per wall second [-]', positive),
    'clock_rate': Param(50.0, 'realtime mode: /clock is published at most this often, in sim '
                        'time (0: every period; lockstep: always every period) [Hz]',
                        non_negative),
    'publish_tf': Param(True, 'the node: broadcast odom -> base_link on /tf '
                        '(tf2_msgs/TFMessage) every period', boolean),
    'frame_prefix': Param('', 'the node: prefix of the body frame on /tf, in odom and of the '
                          "markers (a fleet's vehicles: 'auv1/') [-]", text),
    'marker_rate': Param(2.0, 'the node: visualization markers (vehicle, set-point, path) this '
                         'often, steady clock (0: none) [Hz]', non_negative),
    'trail_length': Param(600, "the node: positions in the markers' path, one per marker "
                          'message [-]', lambda v: integer(v) or positive(v)),
    'watchdog_timeout': Param(0.5, 'a command older than this (sim time) is replaced by zero '
                              'force [s]', positive),
    'wait_for_command': Param(True, 'realtime: hold t = 0 until the first command (a run '
                              'starts with its controller; lockstep always waits)', boolean),
    'lockstep_timeout': Param(5.0, 'lockstep: wall time to wait for a command before '
                              're-publishing the state [s]', positive),
    'seed': Param(0, 'seed of every random process (current, waves, noise) [-]', integer),
    'current.speed': Param(0.0, 'mean ocean current speed [m/s]', non_negative),
    'current.direction': Param(0.0, 'direction the water flows towards, world frame [rad]',
                               finite),
    'current.vertical': Param(0.0, 'vertical current, world frame, z up [m/s]', finite),
    'current.gm_sigma': Param(0.0, 'Gauss-Markov variation of the current speed, stationary '
                              'std [m/s]', non_negative),
    'current.gm_tau': Param(60.0, 'Gauss-Markov correlation time of the current [s]', positive),
    'waves.amplitude': Param([0.0, 0.0, 0.0, 0.0], 'wave force amplitude per DOF: X, Y, Z [N], '
                             'N [N m]', vector(4, non_negative)),
    'waves.period': Param(8.0, 'mean wave period [s]', positive),
    'waves.components': Param(5, 'number of sinusoids summed per DOF [-]', integer),
    'noise.position_std': Param(0.0, 'std of the noise on the published position [m]',
                                non_negative),
    'noise.yaw_std': Param(0.0, 'std of the noise on the published yaw [rad]', non_negative),
    'noise.velocity_std': Param(0.0, 'std of the noise on the published velocities [m/s, '
                                'rad/s]', non_negative),
}
PLANT.update({f'vehicle.{k}': v for k, v in VEHICLE.items()})


def check(schema: Mapping[str, Param], name: str, value: Any) -> Optional[str]:
    """Return why ``value`` is not acceptable for ``name``, or None when it is.

    Integers are accepted where a float is expected (YAML writes ``5`` for ``5.0``).
    """
    if name not in schema:
        return f'unknown parameter {name!r}'
    p = schema[name]
    d = p.default
    if isinstance(d, float) and isinstance(value, bool):
        return f'must be a number, got {value!r}'
    if isinstance(d, str) and not isinstance(value, str):
        return f'must be a string, got {value!r}'
    return p.check(value) if p.check else None


def resolve(schema: Mapping[str, Param], values: Mapping[str, Any],
            strict: bool = True) -> Dict[str, Any]:
    """Merge ``values`` over the schema defaults, validating each given value.

    :raises ValueError: naming the first bad or (with ``strict``) unknown parameter.
    """
    out = {k: p.default for k, p in schema.items()}
    for k, v in values.items():
        if k not in schema:
            if strict:
                raise ValueError(f'unknown parameter {k!r}')
            continue
        why = check(schema, k, v)
        if why:
            raise ValueError(f'parameter {k}: {why}')
        out[k] = to_default_type(schema[k].default, v)
    return out


def to_default_type(default: Any, value: Any) -> Any:
    """Coerce ints to floats where the default is a float (or a list of floats)."""
    if isinstance(default, float) and isinstance(value, int):
        return float(value)
    if isinstance(default, list) and default and isinstance(default[0], float):
        return [float(x) for x in value]
    if isinstance(default, list):
        return list(value)
    return value


def section(values: Mapping[str, Any], prefix: str) -> Dict[str, Any]:
    """The entries of ``values`` under ``prefix.`` with the prefix removed."""
    n = len(prefix) + 1
    return {k[n:]: v for k, v in values.items() if k.startswith(prefix + '.')}


def flatten(tree: Mapping[str, Any], prefix: str = '') -> Dict[str, Any]:
    """Flatten nested dicts to dotted names, as ROS 2 parameters files nest them."""
    out: Dict[str, Any] = {}
    for k, v in tree.items():
        name = f'{prefix}{k}'
        if isinstance(v, Mapping):
            out.update(flatten(v, name + '.'))
        else:
            out[name] = v
    return out


def as_float_list(v: Sequence[Any]) -> list:
    """A list of floats (ROS double[] parameters arrive as array.array or lists)."""
    return [float(x) for x in v]
