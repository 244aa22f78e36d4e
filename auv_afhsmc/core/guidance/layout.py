"""The thrust-direction guidance's state vector, its slots named once; the line guidance's
state follows it (``line.FIELDS``)."""
from __future__ import annotations

from typing import NamedTuple

from . import line
from ..layout import Layout
from .line import LineConstants
from .params import OUTPUT

#: Layout of the guidance state vector (``ThrustDirectionGuidance.state``); the line-of-sight
#: guidance's state (line.STATE) follows
STATE = Layout('thrust-direction guidance state', (
    'int_x', 'int_y', 'uref', 'uref_set', 'reverse', 'key_kind', 'key_x', 'key_y', 'key_psi',
    'wp_set', 'wp_x', 'wp_y', 'turning', 'turn_time', 'wp_bearing', 'wp_astern', 'phase', 'keep',
    'x_cmd', 'x_lp', 'eps_lp', 'vx_prev', 'vy_prev', 'obs_set', 'cur', 'vane', 'obs_t', 'a_pred',
    'det_t', 'weak_t', 'thr', 'kept', 'track', 'tf_x', 'tf_vx', 'tf_y', 'tf_vy', 't_ic', 't_is',
    't_ph', 't_vdx', 't_vdy', 't_time', 't_arx', 't_ary', 'keep_th0', 'weak_far',
    ('line', line.N_STATE)))
(_INT_X, _INT_Y, _UREF, _UREF_SET, _REVERSE, _KEY_KIND, _KEY_X, _KEY_Y, _KEY_PSI, _WP_SET, _WP_X,
 _WP_Y, _TURNING, _TURN_TIME, _WP_BEARING, _WP_ASTERN, _PHASE, _KEEP, _X_CMD, _X_LP, _EPS_LP,
 _VX_PREV, _VY_PREV, _OBS_SET, _CUR, _VANE, _OBS_T, _A_PRED, _DET_T, _WEAK_T, _THR, _KEPT, _TRACK,
 _TF_X, _TF_VX, _TF_Y, _TF_VY, _T_IC, _T_IS, _T_PH, _T_VDX, _T_VDY, _T_TIME, _T_ARX, _T_ARY,
 _KEEP_TH0, _WEAK_FAR, _LINE) = (STATE.at(f) for f in STATE.names)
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
