"""The current's estimate of station keeping, which calls for the weathervane
(thrust-direction guidance)."""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from ..dynamics import wrap_kernel
from ..jit import njit
from .layout import (_A_PRED, _CUR, _DET_T, _EPS_LP, _OBS_SET, _OBS_T, _THR, _VANE, _VX_PREV,
                     _VY_PREV, _WEAK_FAR, _WEAK_T, _X_CMD, _X_LP)
from .line import drag_speed
from .params import GuidanceParams

#: the position criterion of vehicles.md in a current [m]: a hold that has kept this close to
#: its goal meets a weak current already (3-7 cm measured alike, 2 cm lost holds at 0.01 m/s;
#: docs/controller.md, "Station keeping")
HOLD_TOL = 0.05


@njit
def _current_kernel(p: GuidanceParams, mod: Tuple, gs: np.ndarray, psi: float, vx: float,
                    vy: float, psid: float, dist: float) -> bool:
    """Estimate the current at rest in station keeping; whether it calls for the weathervane.

    ``mod`` is (dt [s], the nominal d_u [N s/m], d_uq [N s^2/m^2], d_v, d_vq, the pivot's sway
    inertia m_v [kg]); (vx, vy) the pivot's world velocity [m/s], ``dist`` its distance from
    its goal [m].

    Along the bow, the law's steady surge force x balances the drag of the along-bow current
    u_c: (d_u + d_uq |u_c|) u_c = -x. Across it, the pivot's sideways acceleration that the
    law's still-water model does not expect from its wrench (:func:`note_wrench_kernel`) is
    the cross-flow drag: (d_v + d_vq |v_c|) v_c = m_v eps. Entering, the vane turns the bow
    downstream at once.

    The estimate decides only once it has run cur_settle in a row. It enters once it has
    stood above cur_v0 for cur_persist in a row, or above cur_v_weak for cur_weak_persist,
    and leaves once it has stood below half the threshold it entered by for cur_persist.
    Without the first wait, the turn downstream moved the pivot's goal by up to 2 |r_P|
    (1.4 m), station keeping ended, and on its return the estimate, still full of the way back,
    fell under cur_v0 / 2 and turned the vane off again: a cycle of about 45 s. The others
    keep the swings of a hard arrival, and the model's error in them, from passing for a
    current: they pass, a current stays. The weak threshold enters only if the pivot has left
    HOLD_TOL of its goal in its cur_weak_persist (after cur_settle): a hold that kept within
    it meets such a current already, and the vane's turn would move the goal away by up to
    1.4 m, which so weak a cross-flow hardly brings back.
    """
    dt, d_u, d_uq, d_v, d_vq, m_v = mod
    k = min(1.0, dt / p.cur_tau)
    gs[_X_LP] += (gs[_X_CMD] - gs[_X_LP]) * k
    cp, sp = math.cos(psi), math.sin(psi)
    if gs[_OBS_SET] != 0.0:
        a_n = ((vx - gs[_VX_PREV]) * -sp + (vy - gs[_VY_PREV]) * cp) / dt
        eps = a_n - gs[_A_PRED]
        gs[_EPS_LP] += (eps - gs[_EPS_LP]) * k
    else:
        gs[_OBS_T] = 0.0
    gs[_OBS_SET] = 1.0
    gs[_OBS_T] += dt
    gs[_VX_PREV], gs[_VY_PREV] = vx, vy
    x, f_v = gs[_X_LP], m_v * gs[_EPS_LP]
    u_c = -drag_speed(x, d_u, d_uq)
    v_c = drag_speed(f_v, d_v, d_vq)
    speed = math.hypot(u_c, v_c)
    # how long the estimate has stood on the other side of its thresholds: cur_v0, or the
    # weak one for longer (model error passes for a current for a while, a current stays)
    if gs[_CUR] == 0.0:
        gs[_DET_T] = gs[_DET_T] + dt if speed > p.cur_v0 else 0.0
        if p.cur_v_weak > 0.0 and speed > p.cur_v_weak:
            gs[_WEAK_T] += dt
            if gs[_OBS_T] >= p.cur_settle:          # past what the arrival left
                gs[_WEAK_FAR] = max(gs[_WEAK_FAR], dist)
        else:
            gs[_WEAK_T] = gs[_WEAK_FAR] = 0.0
        if gs[_WEAK_T] >= p.cur_weak_persist and gs[_WEAK_FAR] <= HOLD_TOL:
            gs[_WEAK_T] = gs[_WEAK_FAR] = 0.0       # held within HOLD_TOL all along: again
    else:
        gs[_DET_T] = gs[_DET_T] + dt if speed < 0.5 * gs[_THR] else 0.0
    if gs[_OBS_T] < p.cur_settle:
        # not yet: the low-pass still holds what the arrival or a turn left in it
        pass
    elif gs[_CUR] == 0.0 and (gs[_DET_T] >= p.cur_persist or
                              gs[_WEAK_T] >= p.cur_weak_persist):
        gs[_CUR] = 1.0
        gs[_THR] = p.cur_v0 if gs[_DET_T] >= p.cur_persist else p.cur_v_weak
        gs[_DET_T] = gs[_WEAK_T] = gs[_WEAK_FAR] = 0.0
        # the bow downstream: along the flow's body direction from the bow now
        gs[_VANE] = wrap_kernel(psi + math.atan2(v_c, u_c) - (psid - gs[_VANE]))
    elif gs[_CUR] != 0.0 and gs[_DET_T] >= p.cur_persist:
        gs[_CUR] = 0.0
        gs[_VANE] = 0.0
        gs[_DET_T] = 0.0
    return gs[_CUR] != 0.0
