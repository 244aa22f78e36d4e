"""The thrust-direction guidance's state vector, its slots named once; the line guidance's
state follows it (``line.FIELDS``)."""
from __future__ import annotations

from . import line

#: Layout of the guidance state vector (``ThrustDirectionGuidance.state``)
(_INT_X, _INT_Y, _UREF, _UREF_SET, _REVERSE, _KEY_KIND, _KEY_X, _KEY_Y, _KEY_PSI, _WP_SET,
 _WP_X, _WP_Y, _TURNING, _TURN_TIME, _WP_BEARING, _WP_ASTERN, _PHASE, _KEEP, _X_CMD, _X_LP,
 _EPS_LP, _VX_PREV, _VY_PREV, _OBS_SET, _CUR, _VANE, _OBS_T, _A_PRED, _DET_T, _WEAK_T, _THR,
 _KEPT, _TRACK, _TF_X, _TF_VX, _TF_Y, _TF_VY, _T_IC, _T_IS, _T_PH, _T_VDX, _T_VDY,
 _T_TIME, _T_ARX, _T_ARY) = range(45)
#: the line-of-sight guidance's state follows (line.FIELDS)
_LINE = 45
N_STATE = _LINE + line.N_STATE
#: time constant of the tracked set-point's acceleration estimate [s]: a generator's rate held
#: between its messages (20 Hz) makes the difference of two periods a spike every fourth
_T_AR_TAU = 0.5
#: plan key kinds: none yet, a moving set-point, a fixed one (KEY_X.. hold it)
_KEY_NONE, _KEY_MOVING, _KEY_STATIC = 0.0, 1.0, 2.0
#: Layout of the guidance output vector: GuidanceOutput's fields in order
N_OUT = 9
