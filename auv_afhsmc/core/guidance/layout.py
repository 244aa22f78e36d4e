"""The thrust-direction guidance's state, each mode's fields named once with their units; the
line guidance's state follows it (``line.FIELDS``).

The compiled kernels take the state as one float vector (``ThrustDirectionGuidance.state``),
so each mode's fields are a :class:`Layout` of their own, placed in that vector by
:data:`STATE`, and a kernel reads a field by a module-level index (``_KEY_X``), a constant to
numba. A flag is 0.0 or 1.0.
"""
from __future__ import annotations

from typing import Dict, NamedTuple

from . import line
from ..layout import Layout
from .line import LineConstants
from .params import OUTPUT

#: what the thrust direction's own loop keeps across its modes (thrust.py)
SHARED = Layout('thrust direction, shared', (
    'int_x', 'int_y',       # world-frame integral of the along-bow error [m s]
    'uref',                 # the pivot's surge reference [m/s]
    'uref_set',             # flag: uref holds a value
    'reverse',              # flag: thrusting astern
    'x_cmd',                # the law's surge force of the last period [N] (note_wrench_kernel)
    'v_band',               # on an estimate: its horizontal velocity's band, rest.sigma std
                            # (0: the truth) [m/s]
))
#: the plan of the approach in legs (legs.py)
LEGS = Layout('legs', (
    'key_kind',             # what was planned for: _KEY_NONE, _KEY_MOVING, _KEY_STATIC
    'key_x', 'key_y',       # the fixed set-point planned for [m]
    'key_psi',              # ... and its heading [rad]
    'wp_set',               # flag: the leg to the waypoint runs
    'wp_x', 'wp_y',         # the waypoint [m]
    'wp_bearing',           # the leg's bearing, the bow's (astern: reversed) [rad]
    'wp_astern',            # flag: the leg runs astern
    'turning',              # flag: the turn on the spot before a leg runs
    'turn_time',            # ... for this long [s]
    'kept',                 # flag: station keeping has held since the plan
))
#: station keeping (thrust.py)
KEEP = Layout('station keeping', (
    'keep',                 # flag: station keeping holds
    'phase',                # phase of its along-track dither [rad]
    'keep_th0',             # its held tilt theta0, low-passed [rad]
))
#: the current's estimate and the weathervane (current.py)
CURRENT = Layout('current and weathervane', (
    'obs_set',              # flag: the estimate runs
    'obs_t',                # ... for this long in a row [s]
    'x_lp',                 # the law's surge force, low-passed [N]
    'eps_lp',               # the pivot's unexpected sideways acceleration, low-passed [m/s^2]
    'vx_prev', 'vy_prev',   # the pivot's world velocity last period [m/s]
    'a_pred',               # its sideways acceleration the model expects [m/s^2]
    'det_t',                # time past the threshold (or, in the vane, under half of it) [s]
    'weak_t',               # time past the weak threshold [s]
    'weak_far',             # farthest from the goal in that time, once settled [m]
    'cur',                  # flag: weathervaned
    'vane',                 # the set-point line's turn to the flow [rad]
    'thr',                  # the threshold it entered by [m/s]
))
#: tracking a slowly moving set-point (tracking.py)
TRACK = Layout('tracking', (
    'track',                # flag: tracking holds
    'tf_x', 'tf_y',         # the wave filter's pivot error [m]
    'tf_vx', 'tf_vy',       # ... and its rate [m/s]
    't_ic',                 # integral of the lateral error [m s]
    't_is',                 # integral of the along-track error [m s]
    't_ph',                 # phase of the surge-yaw dither [rad]
    't_vdx', 't_vdy',       # the set-point's velocity last period [m/s]
    't_time',               # time since tracking began [s]
    't_arx', 't_ary',       # the set-point's acceleration, low-passed [m/s^2]
))

#: working rows of a period, nothing carried over (so that a period allocates nothing): the
#: leg's target pose [m, m, m, rad] (legs.py), the nominal model's acceleration of the law's
#: command [m/s^2, rad/s^2] and its forces [N, N m] (thrust.note_wrench_kernel)
WORK = Layout('thrust direction, working', (('target', 4), ('accel', 4), ('forces', 4)))
#: Layout of the guidance state vector (``ThrustDirectionGuidance.state``): the modes' fields,
#: then the line-of-sight guidance's (line.STATE)
STATE = Layout('thrust-direction guidance state', (
    ('shared', SHARED.size), ('legs', LEGS.size), ('keep', KEEP.size),
    ('current', CURRENT.size), ('track', TRACK.size), ('work', WORK.size),
    ('line', line.N_STATE)))


def _placed(mode: str, fields: Layout) -> Dict[str, int]:
    """Each field of a mode's layout at its index in :data:`STATE`."""
    return {f: STATE.at(mode) + fields.at(f) for f in fields.names}


_AT = {**_placed('shared', SHARED), **_placed('legs', LEGS), **_placed('keep', KEEP),
       **_placed('current', CURRENT), **_placed('track', TRACK)}
(_INT_X, _INT_Y, _UREF, _UREF_SET, _REVERSE, _X_CMD, _V_BAND) = (_AT[f] for f in SHARED.names)
(_KEY_KIND, _KEY_X, _KEY_Y, _KEY_PSI, _WP_SET, _WP_X, _WP_Y, _WP_BEARING, _WP_ASTERN, _TURNING,
 _TURN_TIME, _KEPT) = (_AT[f] for f in LEGS.names)
(_KEEP, _PHASE, _KEEP_TH0) = (_AT[f] for f in KEEP.names)
(_OBS_SET, _OBS_T, _X_LP, _EPS_LP, _VX_PREV, _VY_PREV, _A_PRED, _DET_T, _WEAK_T, _WEAK_FAR, _CUR,
 _VANE, _THR) = (_AT[f] for f in CURRENT.names)
(_TRACK, _TF_X, _TF_Y, _TF_VX, _TF_VY, _T_IC, _T_IS, _T_PH, _T_VDX, _T_VDY, _T_TIME, _T_ARX,
 _T_ARY) = (_AT[f] for f in TRACK.names)
_W_TARGET, _W_ACCEL, _W_FORCES = (STATE.at('work') + WORK.at(f) for f in WORK.names)
_LINE = STATE.at('line')
N_STATE = STATE.size
#: time constant of the tracked set-point's acceleration estimate [s]: a generator's rate held
#: between its messages (20 Hz) makes the difference of two periods a spike every fourth
_T_AR_TAU = 0.5
#: plan key kinds: none yet, a moving set-point, a fixed one (KEY_X.. hold it)
_KEY_NONE, _KEY_MOVING, _KEY_STATIC = 0.0, 1.0, 2.0
#: the guidance output vector's length (params.OUTPUT)
N_OUT = OUTPUT.size


class Geometry(NamedTuple):
    """The nominal model's numbers the guidance reads (``ThrustDirectionGuidance.geo``)."""

    mass: float            # surge inertia M_11 [kg]
    dt: float              # control period [s]
    px: float              # the pivot point's body x, y [m] (model.pivot_point)
    py: float
    drift: float           # sway per yaw rate in a steady turn [m/s per rad/s] (turn_drift)
    d_u: float             # surge damping, linear [N s/m] and quadratic [N s^2/m^2]
    d_uq: float
    d_v: float             # sway damping, linear and quadratic
    d_vq: float
    m_v: float             # sway's effective mass [kg] (model.sway_mass)
    a_x: float             # surge authority X_max / M_11 [m/s^2], the *_share parameters' unit
    line: float            # 1: the line-of-sight guidance steers (damped sway), 0: the thrust
    lc: LineConstants      # direction; the line guidance's constants
