"""The line-of-sight guidance mode by mode: given this state, this reference
(core/guidance/line.py)."""
import math

import numpy as np
import pytest

from auv_afhsmc.core.guidance import line as lg
from auv_afhsmc.core.guidance.line import drag_speed, line_kernel, LineConstants
from auv_afhsmc.core.guidance.params import guidance_params

LC = LineConstants(dt=0.01, U=0.5, a=0.2, r_max=0.3, k_psi=1.0, k_s=0.6, look=2.0, D=5.0,
                   D_re=2.5, s_0=0.5, c_tol=0.01, n_re=3.0, mass_ratio=1.5, tilt_max=0.05,
                   d_u=2.0, q_u=1.0, m_u=20.0, cur_v0=0.01, k_cur=0.001)
TARGET = np.array([10.0, 0.0, -2.0, 0.0])
ZERO = np.zeros(4)


def _step(gs, eta, nu, target=TARGET, x_cmd=0.0, lc=LC):
    go = np.zeros(9)
    line_kernel(lc, gs, np.asarray(eta, float), np.asarray(nu, float), target, ZERO, x_cmd, go)
    return go


def test_drag_speed_inverts_the_drag():
    for d, dq, v in ((2.0, 1.0, 0.7), (0.0, 141.0, -0.3), (13.7, 0.0, 0.2)):
        assert drag_speed((d + dq * abs(v)) * v, d, dq) == pytest.approx(v)
    assert drag_speed(0.0, 0.0, 5.0) == 0.0


def test_a_start_on_the_line_behind_the_target_runs_the_final_leg_with_the_los():
    gs = np.zeros(lg.N_STATE)
    go = _step(gs, [0.0, -0.5, -2.0, 0.0], ZERO)
    assert gs[lg.PHASE] == lg.FINAL
    # ahead (sigma = +1): c = -0.5 steers left, psi_d + atan(|c| / Delta'), Delta' = |s| / 2
    assert go[3] == pytest.approx(math.atan(0.5 / 5.0), rel=1e-6)
    assert 0.0 < go[0] <= LC.a * LC.dt + 1e-12        # the surge reference ramps at a


def test_a_start_off_the_line_approaches_the_waypoint_behind_the_target():
    gs = np.zeros(lg.N_STATE)
    go = _step(gs, [10.0, 8.0, -2.0, 0.0], ZERO)
    assert gs[lg.PHASE] == lg.APPROACH
    assert (gs[lg.WP_X], gs[lg.WP_Y]) == pytest.approx((10.0 - LC.D, 0.0))
    assert go[3] == pytest.approx(math.atan2(-8.0, -LC.D))
    # facing away from W, the speed waits for the bow
    assert abs(go[0]) < 1e-6


@pytest.mark.parametrize('start, heading', (
    ((10.0, 0.0), 0.5),           # at the target, a heading step only
    ((10.05, 0.0), 0.0),          # 5 cm ahead
    ((10.0, 0.05), 0.0),          # 5 cm abeam
    ((10.4, -0.9), 2.0)))         # 1 m ahead and across, the bow across L
def test_a_start_near_the_target_runs_the_final_leg_at_once(start, heading):
    """Within half the re-approach's back-off of the target, from any side, no way round by W
    (D behind the target, the bow turned about): the final leg at once, whose re-approach
    takes out what lateral error is left. A heading step at the target turns there: the
    pivot, off the origin, then lies a few millimetres ahead of its place at psi_d, and before
    the vehicle turned about to go round by W."""
    lc = LC._replace(px=-0.03, py=0.02)
    gs = np.zeros(lg.N_STATE)
    go = _step(gs, [start[0], start[1], -2.0, heading], ZERO, lc=lc)
    assert gs[lg.PHASE] == lg.FINAL
    assert abs(go[3]) < 0.6                             # the bow towards psi_d, not about
    far = np.zeros(lg.N_STATE)
    _step(far, [10.0 + 0.6 * lc.D_re, 0.0, -2.0, 0.0], ZERO, lc=lc)
    assert far[lg.PHASE] == lg.APPROACH                  # beyond it (ahead), the way by W


def _approach_near_w(bearing_off_l):
    """A vehicle in the approach, 1 m from W (inside the lookahead, outside s_0), moving at
    the cruise speed with the bow on the bearing to W, which lies ``bearing_off_l`` off L."""
    gs = np.zeros(lg.N_STATE)
    _step(gs, [-10.0, 0.0, -2.0, 0.0], ZERO)              # plan: W at (5, 0), L along +x
    wx, wy = 10.0 - LC.D, 0.0
    x, y = wx - math.cos(bearing_off_l), wy - math.sin(bearing_off_l)
    gs[lg.PHASE], gs[lg.UREF], gs[lg.UREF_SET] = lg.APPROACH, LC.U, 1.0
    return gs, _step(gs, [x, y, -2.0, bearing_off_l], [LC.U, 0.0, 0.0, 0.0])


def test_a_steep_approach_stops_at_the_waypoint_before_it_turns_onto_the_line():
    gs, go = _approach_near_w(1.2)
    # inside the lookahead of W, but a steep entry runs on to within s_0 of W
    assert gs[lg.PHASE] == lg.APPROACH
    assert go[3] == pytest.approx(1.2)                   # still on the bearing to W
    # and brakes: the speed it asks for is the profile to a creep at s_0 from W
    target = math.sqrt(2.0 * LC.a * (1.0 - LC.s_0)) + lg.CREEP * LC.U
    assert target < LC.U - LC.a * LC.dt
    assert go[0] == pytest.approx(LC.U - LC.a * LC.dt)  # slowing at the ramp's rate
    gs[lg.UREF] = 0.0
    wx = 10.0 - LC.D
    x, y = wx - 0.4 * math.cos(1.2), -0.4 * math.sin(1.2)
    _step(gs, [x, y, -2.0, 1.2], [0.02, 0.0, 0.0, 0.0])
    assert gs[lg.PHASE] == lg.FINAL                      # within s_0: the final leg


def test_the_approach_steers_the_course_on_the_waypoint_and_decides_steep_on_the_bearing():
    """A sway carried on the approach (a vehicle with M_vv near M_uu keeps that of every turn
    at speed) is taken out of the course as on the final leg, at most SLIP_MAX; whether the
    approach is steep is still decided on the bearing to W."""
    wx = 10.0 - LC.D
    for v, bearing, d_w in ((0.01, 0.3, 4.0), (0.1, 0.3, 4.0), (0.1, 0.52, 1.0)):
        gs = np.zeros(lg.N_STATE)
        _step(gs, [-10.0, 0.0, -2.0, 0.0], ZERO)              # plan: W at (5, 0), L along +x
        gs[lg.PHASE], gs[lg.UREF], gs[lg.UREF_SET] = lg.APPROACH, LC.U, 1.0
        x, y = wx - d_w * math.cos(bearing), -d_w * math.sin(bearing)
        go = _step(gs, [x, y, -2.0, bearing], [LC.U, v, 0.0, 0.0])
        slip = min(lg.SLIP_MAX, math.atan(v * LC.U / (LC.U ** 2 + (0.1 * LC.U) ** 2)))
        assert go[3] == pytest.approx(bearing - slip)
        assert gs[lg.PHASE] == lg.APPROACH                   # steep, 1 m from W: on to W
    assert slip == lg.SLIP_MAX


def test_a_shallow_approach_runs_onto_the_final_leg_within_the_lookahead():
    gs, go = _approach_near_w(0.3)
    assert gs[lg.PHASE] == lg.FINAL
    assert go[0] >= LC.U - LC.a * LC.dt - 1e-12         # at speed: no stop at W


def test_stopped_at_the_target_with_a_lateral_error_it_backs_off_astern():
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)              # plan from behind, on the line
    go = _step(gs, [10.0, 0.03, -2.0, 0.0], ZERO)       # at the target, 3 cm off, stopped
    assert gs[lg.GOAL_S] == -LC.D_re and gs[lg.N_RE] == 1.0
    go = _step(gs, [10.0, 0.03, -2.0, 0.0], ZERO)
    assert go[7] == 1.0                                 # astern
    assert go[3] > 0.0                                  # astern, c > 0: the bow turns left


def test_within_the_tolerance_it_counts_as_arrived_and_holds():
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, -0.5, -2.0, 0.0], ZERO)             # a y step of 0.5 m: band 2.5 cm
    go = _step(gs, [10.0, 0.005, -2.0, 0.0], ZERO)
    assert gs[lg.ARRIVED] == lg.STILL and gs[lg.GOAL_S] == 0.0
    # the hysteresis: 1.5 cm (under 2 c_tol) keeps it arrived
    go = _step(gs, [10.0, 0.015, -2.0, 0.0], ZERO)
    assert gs[lg.ARRIVED] == lg.STILL and gs[lg.GOAL_S] == 0.0
    assert abs(go[3]) < 1e-3                            # the heading ends on psi_d


@pytest.mark.parametrize('sway, sd_u', ((0.0, 0.0), (5e-4, 0.0), (5e-4, 1e-3)))
def test_still_at_the_target_a_sway_that_would_coast_out_of_the_tolerance_re_approaches(
        sway, sd_u):
    """Arrived within c_tol while still moving, then still (surge and yaw rate under
    u_still): a sway that quadratic damping would let coast across L past the tolerance
    within STILL_T calls for the re-approach now, not minutes later once it has coasted
    there. With none the hold is still, and a sway after that counts for nothing (the
    hysteresis of 2 c_tol takes over). On an estimate whose surge speed has 1 mm/s of std,
    0.5 mm/s of sway cannot be told from none."""
    lc = LC._replace(m_v=30.0, d_v=0.0, q_v=300.0)
    # 5e-4 m/s coasts (m_v / q_v) ln(1 + q_v v STILL_T / m_v) = 4.7 cm in 120 s
    coast = 30.0 / 300.0 * math.log1p(300.0 * 5e-4 * lg.STILL_T / 30.0)
    assert 2.0 * LC.c_tol < coast + 0.002

    def step(eta, nu):
        line_kernel(lc, gs, np.asarray(eta, float), np.asarray(nu, float), TARGET, ZERO, 0.0,
                    np.zeros(9))
    gs = np.zeros(lg.N_STATE)
    gs[lg.SD_U] = sd_u
    step([0.0, -0.5, -2.0, 0.0], ZERO)                   # a y step of 0.5 m: band 2.5 cm
    step([10.0, 0.002, -2.0, 0.0], [0.005, 0.0, 0.0, 0.0])
    assert gs[lg.ARRIVED] == lg.ARRIVING                 # stopped (under 1 cm/s), not still
    step([10.0, 0.002, -2.0, 0.0], [0.0, sway, 0.0, 0.0])
    if sway and not sd_u:
        assert gs[lg.N_RE] == 1.0 and gs[lg.GOAL_S] == -lc.D_re
        assert gs[lg.ARRIVED] == 0.0
    else:
        assert gs[lg.ARRIVED] == lg.STILL and gs[lg.N_RE] == 0.0
        step([10.0, 0.002, -2.0, 0.0], [0.0, 5e-4, 0.0, 0.0])
        assert gs[lg.ARRIVED] == lg.STILL and gs[lg.N_RE] == 0.0


def test_the_surge_a_vehicle_counts_as_still_turned_into_sway_coasts_c_tol_in_still_t():
    M = np.diag([30.0, 45.0, 40.0, 5.0])
    lc = lg.line_constants(M, np.array([2.0, 0.0, 3.0, 1.0]), np.array([5.0, 90.0, 9.0, 2.0]),
                           np.array([40.0, 0.0, 40.0, 10.0]), 0.01, 2.0, guidance_params({}))
    assert lc.u_still == pytest.approx(45.0 / 30.0 * lc.c_tol / lg.STILL_T)
    assert (lc.m_v, lc.d_v, lc.q_v) == (45.0, 0.0, 90.0)


def test_the_lateral_tolerance_keeps_a_short_step_within_its_settling_band():
    """No step in y (the start on L): y settles within 1 mm (5 % of the step, at least
    1 mm), so 5 mm across L calls for a re-approach, and 0.4 mm is arrived. With L along y the
    same holds for x, and y, along L, leaves c_tol as it is."""
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)
    _step(gs, [10.0, 0.005, -2.0, 0.0], ZERO)
    assert gs[lg.N_RE] == 1.0 and gs[lg.ARRIVED] == 0.0
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)
    _step(gs, [10.0, 0.0004, -2.0, 0.0], ZERO)
    assert gs[lg.N_RE] == 0.0 and gs[lg.ARRIVED] == lg.STILL
    along_y = np.array([0.0, 10.0, -2.0, 0.5 * math.pi])
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.5 * math.pi], ZERO, target=along_y)
    _step(gs, [0.003, 10.0, -2.0, 0.5 * math.pi], ZERO, target=along_y)
    assert gs[lg.N_RE] == 1.0
    assert lg._lateral_tol(LC, gs, along_y, 0.5 * math.pi) == pytest.approx(0.0005)
    gs[lg.FROM_X] = -1.0                                # an x step of 1 m: band 5 cm
    assert lg._lateral_tol(LC, gs, along_y, 0.5 * math.pi) == pytest.approx(LC.c_tol)


def test_a_set_point_that_stopped_keeps_the_step_its_motion_began():
    """Pursued from (0, -5) and stopped at the target: the y step is the motion's 5 m, so
    5 mm across L is arrived (tolerance c_tol), not the re-approach of a step of 5 mm."""
    gs = np.zeros(lg.N_STATE)
    go = np.zeros(9)
    line_kernel(LC, gs, np.array([0.0, -5.0, -2.0, 0.0]), np.zeros(4), TARGET,
                np.array([0.1, 0.0, 0.0, 0.0]), 0.0, go)
    assert gs[lg.PHASE] == lg.PURSUIT and gs[lg.FROM_Y] == -5.0
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)                # the set-point stops
    assert gs[lg.FROM_Y] == -5.0
    _step(gs, [10.0, 0.005, -2.0, 0.0], ZERO)
    assert gs[lg.ARRIVED] == lg.STILL and gs[lg.N_RE] == 0.0


def test_braking_tilts_the_bow_by_the_lateral_momentum_over_the_speed():
    gs = np.zeros(lg.N_STATE)
    _step(gs, [9.0, 0.0, -2.0, 0.0], [0.3, 0.0, 0.0, 0.0])
    gs[lg.UREF] = 0.3                                   # at 0.3 m/s, 0.2 m to go: k_s e_s 0.12
    v = 0.004
    go = _step(gs, [9.8, 0.0, -2.0, 0.0], [0.3, v, 0.0, 0.0])
    assert go[1] < 0.0                                  # braking
    zeta_over_mu = LC.mass_ratio * v + 0.3 * 0.0        # theta = 0
    assert go[3] == pytest.approx(zeta_over_mu / 0.3)


@pytest.mark.parametrize('k', (0.2, 0.0, -0.2))
def test_braking_leaves_the_sway_of_a_positive_turn_drift_out_of_the_lateral_momentum(k):
    """Braking at 0.3 m/s with the bow tilted by 0.02 rad and the sway k theta that the tilt's
    own turn gave through the turn drift k: for k > 0 that sway is the turn's (the turn back
    at rest takes it out), so the momentum is m_u u theta and the tilt stays where it is.
    (Counted as lateral momentum, it fed the tilt that made it: an envelope vehicle of k 0.21
    m/s per rad stopped on tilt_max six times.) For k <= 0 the sway counts, as before: with
    sway damping the feedback of a negative k is unstable."""
    lc = LC._replace(drift=k)
    gs = np.zeros(lg.N_STATE)
    theta, u = 0.02, 0.3
    v = k * theta
    go = np.zeros(9)
    for eta in ([9.0, 0.0, -2.0, 0.0], [9.8, 0.0, -2.0, theta]):
        line_kernel(lc, gs, np.asarray(eta, float), np.array([u, v, 0.0, 0.0]), TARGET, ZERO,
                    0.0, go)
        gs[lg.UREF] = u                                 # 0.2 m to go: k_s e_s 0.12, braking
    assert gs[lg.BRAKING] == 1.0
    counted = v if k < 0.0 else 0.0
    assert go[3] == pytest.approx(theta + LC.mass_ratio * counted / u, rel=1e-9)


@pytest.mark.parametrize('k', (-0.1, 0.1))
def test_a_negative_turn_drift_limits_the_braking_tilt_to_its_net_share(k):
    """For k < 0 the turn back at rest gives |k| theta of the sway back, of the u theta / mu
    that braking on the tilt takes out: the limit is tilt_max (1 - |k| mu / u), and none
    under u = |k| mu (0.15 m/s here). For k > 0 the limit stays tilt_max."""
    lc = LC._replace(drift=k)
    for u, to_go in ((0.3, 0.2), (0.12, 0.1)):
        gs = np.zeros(lg.N_STATE)
        go = np.zeros(9)
        for x in (9.0, 10.0 - to_go):
            line_kernel(lc, gs, np.array([x, 0.0, -2.0, 0.0]), np.array([u, 0.02, 0.0, 0.0]),
                        TARGET, ZERO, 0.0, go)
            gs[lg.UREF] = u
        assert gs[lg.BRAKING] == 1.0
        wanted = LC.mass_ratio * 0.02 / u               # zeta / (m_u u): past tilt_max
        assert wanted > LC.tilt_max
        share = 1.0 if k > 0.0 else max(0.0, 1.0 - abs(k) * LC.mass_ratio / u)
        assert go[3] == pytest.approx(LC.tilt_max * share, abs=1e-12)


def test_the_braking_decision_holds_while_the_bow_slows_the_reference():
    """The vehicle a hair faster than the final leg's profile asks, the reference just above
    it: braking, the bow tilted, every period. (Decided on the reference, the tilt's speed cut
    took the reference under the profile the next period, the LOS took over, and psi_ref, N
    and X alternated at 50 Hz.)"""
    gs = np.zeros(lg.N_STATE)
    _step(gs, [9.0, 0.0, -2.0, 0.0], [0.3, 0.0, 0.0, 0.0])
    profile = LC.k_s * 0.2                              # 0.2 m to go: k_s e_s under the brake
    gs[lg.UREF] = profile + 0.001
    v = 0.004
    nu = [profile + 0.001, v, 0.0, 0.0]
    tilt = LC.mass_ratio * v / nu[0]
    refs = [_step(gs, [9.8, 0.0, -2.0, 0.0], nu)[3] for _ in range(20)]
    assert refs == pytest.approx([tilt] * 20)
    assert gs[lg.UREF] == pytest.approx(profile, abs=1e-9)    # at the profile, not cut below


def test_the_braking_ends_once_the_speed_falls_under_the_profile_by_the_hysteresis():
    gs = np.zeros(lg.N_STATE)
    _step(gs, [9.0, 0.0, -2.0, 0.0], [0.3, 0.0, 0.0, 0.0])
    profile = LC.k_s * 0.2
    v = 0.004
    go = _step(gs, [9.8, 0.0, -2.0, 0.0], [profile + 0.01, v, 0.0, 0.0])
    assert gs[lg.BRAKING] == 1.0 and go[3] != 0.0
    go = _step(gs, [9.8, 0.0, -2.0, 0.0], [profile - 0.8 * lg.BRAKE_OFF * LC.U, v, 0.0, 0.0])
    assert gs[lg.BRAKING] == 1.0 and go[3] != 0.0       # inside the hysteresis: still braking
    u = profile - 1.2 * lg.BRAKE_OFF * LC.U
    go = _step(gs, [9.8, 0.0, -2.0, 0.0], [u, v, 0.0, 0.0])
    assert gs[lg.BRAKING] == 0.0
    # on the line: the LOS asks for psi_d less the sideslip (faded by (u / U)^2)
    slip = (u / LC.U) ** 2 * math.atan(v * u / (u * u + (0.1 * LC.U) ** 2))
    assert go[3] == pytest.approx(-slip, rel=1e-9)


def test_in_a_current_the_hold_turns_upstream():
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)
    gs[lg.CUR_ON], gs[lg.CUR_X], gs[lg.CUR_Y] = 1.0, 0.0, 0.1     # flowing towards +y
    go = _step(gs, [10.0, 0.0, -2.0, -math.pi / 2], ZERO)
    assert go[3] == pytest.approx(-math.pi / 2, abs=1e-6)          # the bow upstream


def test_the_current_is_estimated_from_the_drag_while_holding_still():
    """At rest in a current u_c towards +x, bow upstream (-x), the thrust that holds it is
    the drag of the flow past the bow: the estimate settles on the current."""
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)
    gs[lg.PHASE], gs[lg.UREF] = lg.FINAL, 0.0
    u_c = 0.1
    x_hold = (LC.d_u + LC.q_u * u_c) * u_c              # thrust ahead, bow at pi (upstream)
    eta = [10.0, 0.0, -2.0, math.pi]
    for _ in range(6000):
        lg._current(LC, gs, eta[3], 0.0, 0.0, x_hold, True)
    assert (gs[lg.CUR_X], gs[lg.CUR_Y]) == pytest.approx((u_c, 0.0), abs=2e-3)
    assert gs[lg.CUR_ON] == 1.0


def test_on_an_estimate_a_force_its_speed_uncertainty_hides_is_no_current():
    """Quadratic-only surge drag (a REMUS 100's) puts 5.6 cm/s of flow behind 5 mN. At rest on
    the truth such a force is a current; on an estimate whose surge speed has a std of
    1 mm/s, a force that small moves the vehicle within tau = 10 s by less than 3 std
    (3 sigma_u m_u / tau = 6 mN), so it tells no current from none."""
    lc = LC._replace(d_u=0.0, q_u=1.6)
    found = []
    for sd_u in (0.0, 0.001):
        gs = np.zeros(lg.N_STATE)
        gs[lg.SD_U] = sd_u
        for _ in range(6000):
            lg._current(lc, gs, 0.0, 0.0, 0.0, 0.005, True)
        found.append((gs[lg.CUR_ON], math.hypot(gs[lg.CUR_X], gs[lg.CUR_Y])))
    assert found[0][0] == 1.0 and found[0][1] == pytest.approx(math.sqrt(0.005 / 1.6), rel=0.01)
    assert found[1] == (0.0, 0.0)


def test_a_sway_that_coasts_on_its_own_damping_is_no_cross_flow():
    """At rest in still water after a turn, the vehicle's sway coasts down as its damping
    slows it (m_v v_dot = -(d_v + q_v |v|) v): no cross-flow, the estimate waits. The same
    sway held steady (a vehicle carried by a cross-flow), or coasting once a current is held,
    is taken in."""
    lc = LC._replace(m_v=30.0, d_v=3.0, q_v=20.0)

    def run(coasting, held=False):
        gs = np.zeros(lg.N_STATE)
        gs[lg.CUR_ON] = 1.0 if held else 0.0
        v = 0.05
        gs[lg.V_PREV] = v
        for _ in range(2000):
            if coasting:
                v -= (lc.d_v + lc.q_v * abs(v)) * v / lc.m_v * lc.dt
            lg._current(lc, gs, 0.0, 0.0, v, 0.0, True)
        return gs

    gs = run(True)
    assert gs[lg.CUR_T] < 0.5 and abs(gs[lg.CUR_Y]) < 1e-3     # only the filter's start
    for gs in (run(False), run(True, held=True)):
        assert gs[lg.CUR_T] == pytest.approx(20.0, abs=0.5) and gs[lg.CUR_Y] > 0.0


def test_a_speed_cut_by_the_bow_is_no_braking():
    """At cruise with the bow 0.1 rad off the line the speed waits for the bow (line_align);
    that slowing is no braking, and the bow is steered by the LOS, not tilted (the tilt fed
    on the cut it caused, and held a BlueROV2's bow 0.05 rad off for 100 s)."""
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], [0.5, 0.0, 0.0, 0.0])
    gs[lg.UREF] = 0.5
    go = _step(gs, [0.5, 0.0, -2.0, 0.1], [0.5, 0.0, 0.0, 0.0])
    assert go[1] < 0.0                                  # slowing
    assert go[3] == pytest.approx(0.0, abs=1e-9)        # on the line: the LOS asks for psi_d


def test_a_final_heading_opposite_the_bearing_turns_at_the_target():
    """The target 10 m ahead with its heading astern: the final leg runs along the bearing
    (not past the target to the far end of L and back), and the bow turns at the target once
    there within c_tol; the heading ends on psi_d."""
    back = np.array([10.0, 0.0, -2.0, math.pi])
    gs = np.zeros(lg.N_STATE)
    go = _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO, target=back)
    assert gs[lg.PHASE] == lg.FINAL and gs[lg.LINE_PSI] == pytest.approx(0.0)
    assert go[3] == pytest.approx(0.0, abs=1e-9)        # the bow on the bearing, not on psi_d
    _step(gs, [10.0, 0.004, -2.0, 0.0], ZERO, target=back)     # there, stopped, 4 mm off
    assert gs[lg.LINE_PSI] == math.pi
    go = _step(gs, [10.0, 0.004, -2.0, 0.0], ZERO, target=back)
    assert abs(abs(go[3]) - math.pi) < 0.01 and abs(go[0]) < 1e-3      # turning on the spot
    # a final heading within 90 degrees of the bearing keeps L through the target
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO, target=np.array([10.0, 0.0, -2.0, 1.2]))
    assert gs[lg.LINE_PSI] == 1.2 and gs[lg.PHASE] == lg.APPROACH


def test_the_transit_speed_lets_the_munk_moment_take_the_whole_yaw_authority():
    """The cruise U is where the Munk moment (M_vv - M_uu) U^2 beta takes line_munk_share of
    the yaw authority; the transit speed U_far where it takes all of it."""
    M = np.diag([30.0, 60.0, 40.0, 5.0])
    p = guidance_params({})
    lc = lg.line_constants(M, np.array([2.0, 0.0, 3.0, 1.0]), np.array([5.0, 90.0, 9.0, 2.0]),
                           np.array([40.0, 0.0, 40.0, 5.0]), 0.01, 2.0, p)
    assert lc.U == pytest.approx(math.sqrt(p.line_munk_share * 5.0 / (30.0 * p.line_beta)))
    assert lc.U_far == pytest.approx(math.sqrt(lg.TRANSIT_MUNK * 5.0 / (30.0 * p.line_beta)))
    # no Munk moment (M_uu = M_vv): both are the share of the top speed
    lc = lg.line_constants(np.diag([30.0, 30.0, 40.0, 5.0]), np.array([2.0, 0.0, 3.0, 1.0]),
                           np.array([5.0, 90.0, 9.0, 2.0]), np.array([10.0, 0.0, 40.0, 10.0]),
                           0.01, 2.0, p)
    assert lc.U == lc.U_far == pytest.approx(p.line_u_share * drag_speed(10.0, 2.0, 5.0))


def _transit_step(x, r=0.0, target=np.array([10.0, 0.0, -2.0, math.pi])):
    """The guidance's second period at (x, 0) [m], the bow along +x and moving that way at
    1 m/s with the surge reference there, turning at ``r`` [rad/s], towards ``target``
    (its heading astern: the final leg along the bearing), with the transit speed 1 m/s over
    a cruise of 0.5 m/s."""
    lc = LC._replace(U_far=1.0)
    gs = np.zeros(lg.N_STATE)
    eta, nu = [x, 0.0, -2.0, 0.0], [1.0, 0.0, 0.0, r]
    _step(gs, eta, nu, target, lc=lc)                         # the plan
    gs[lg.UREF], gs[lg.UREF_SET] = 1.0, 1.0
    return gs, _step(gs, eta, nu, target, lc=lc)


def test_far_from_the_goal_the_line_guidance_cruises_at_the_transit_speed():
    """Along the bearing to a target 40 m ahead, a vehicle at the transit speed keeps it, and
    it slows to the cruise U before the final leg's length and lookahead from the goal, at the
    acceleration limit; it slows in a turn (a Munk moment beyond line_munk_share), and on a
    final leg along psi_d (where the LOS turns to take out a lateral error) it cruises at U."""
    gs, go = _transit_step(-30.0)
    assert gs[lg.PHASE] == lg.FINAL and gs[lg.LINE_PSI] == pytest.approx(0.0)
    assert go[0] == pytest.approx(1.0)                          # transit: held
    reach = LC.D + LC.look + (1.0 - LC.U ** 2) / (2.0 * LC.a)   # where the profile meets 1 m/s
    for x, slows in ((10.0 - reach - 0.5, False), (10.0 - reach + 0.5, True)):
        go = _transit_step(x)[1]
        assert go[0] == pytest.approx(1.0 - LC.a * LC.dt if slows else 1.0)
    go = _transit_step(-30.0, r=0.2 * LC.r_max)[1]            # turning: back to U
    assert go[0] == pytest.approx(1.0 - LC.a * LC.dt)
    # the final leg along psi_d, 40 m behind the target on L
    far = np.array([10.0, 0.0, -2.0, 0.0])
    gs, go = _transit_step(-30.0, target=far)
    assert gs[lg.PHASE] == lg.FINAL and gs[lg.LINE_PSI] == 0.0
    assert go[0] == pytest.approx(1.0 - LC.a * LC.dt)
    # the approach to W, 0.45 rad off L (shallow) with the bow on W: held far from it, and
    # slowing to U by the lookahead from it, where the final leg begins
    lc = LC._replace(U_far=1.0, look=1.0)
    for d_w, slows in ((30.0, False), (lc.look + 1.6, True)):
        gs = np.zeros(lg.N_STATE)
        eta = [10.0 - lc.D - d_w * math.cos(0.45), -d_w * math.sin(0.45), -2.0, 0.45]
        _step(gs, eta, [1.0, 0.0, 0.0, 0.0], far, lc=lc)
        assert gs[lg.PHASE] == lg.APPROACH
        gs[lg.UREF], gs[lg.UREF_SET] = 1.0, 1.0
        go = _step(gs, eta, [1.0, 0.0, 0.0, 0.0], far, lc=lc)
        assert go[3] == pytest.approx(0.45)                    # the bow on the bearing to W
        assert go[0] == pytest.approx(1.0 - lc.a * lc.dt if slows else 1.0)


@pytest.mark.parametrize('case', ('carried', 'still', 'left', 'unsettled'))
def test_spent_and_carried_off_by_a_weak_current_the_hold_turns_upstream(case):
    """Stopped at the target with its re-approaches spent, a vehicle carried past CARRIED
    re-approach tolerances across L by a current under cur_v0 drifted off with it (a REMUS 100
    3.6 m in 200 s of 0.02 m/s): a settled estimate past WEAK cur_v0 now turns the hold
    upstream, and it ends under half the speed it entered at. Not without drift (still), not
    while re-approaches are left (and the last one made progress), not on an estimate that has
    not run three time constants."""
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)
    gs[lg.PHASE], gs[lg.UREF], gs[lg.UREF_SET] = lg.FINAL, 0.0, 1.0
    gs[lg.N_RE] = LC.n_re - 1.0 if case == 'left' else LC.n_re
    weak = 0.3 * LC.cur_v0                                     # flowing towards +y [m/s]
    gs[lg.CUR_X], gs[lg.CUR_Y] = 0.0, 0.0 if case == 'still' else weak
    gs[lg.CUR_T] = 0.0 if case == 'unsettled' else 100.0
    c = (lg.CARRIED + 0.5) * LC.c_tol
    gs[lg.C_LAST] = 10.0 * c                    # the last re-approach made progress
    _step(gs, [10.0, c, -2.0, 0.0], ZERO)                      # at rest on the target, abeam
    if case == 'carried':
        assert gs[lg.CUR_ON] == 1.0 and gs[lg.CUR_THR] == pytest.approx(weak, rel=0.01)
        go = _step(gs, [10.0, c, -2.0, 0.0], ZERO)
        assert abs(go[3] + math.pi / 2) < 0.3                  # the bow upstream, LOS on c
        gs[lg.PHASE] = lg.FINAL
        for _ in range(6000):                                  # under half: no more
            lg._current(LC, gs, 0.0, 0.0, 0.4 * weak, 0.0, True)
        assert gs[lg.CUR_ON] == 0.0
    else:
        assert gs[lg.CUR_ON] == 0.0


def test_the_upstream_hold_follows_the_estimate_through_a_slower_lag():
    """The hold's line starts on the estimate's upstream direction and follows a change of it
    through a first-order lag of SLOW estimate time constants: in a weak flow the vehicle's own
    motion moves the estimate, and a line that followed it at once swung the bow."""
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)
    gs[lg.PHASE], gs[lg.CUR_ON], gs[lg.CUR_X], gs[lg.CUR_Y] = lg.FINAL, 1.0, 0.0, 0.1
    pose = [10.0, 0.0, -2.0, -math.pi / 2]
    assert _step(gs, pose, ZERO)[3] == pytest.approx(-math.pi / 2, abs=1e-6)
    gs[lg.CUR_X], gs[lg.CUR_Y] = -0.1, 0.0          # the estimate turns: now towards -x
    tau = lg.SLOW * LC.dt / LC.k_cur                 # the hold's time constant [s]
    n = int(round(tau / LC.dt))
    for _ in range(n):
        gs[lg.CUR_X], gs[lg.CUR_Y] = -0.1, 0.0       # held there (the kernel does not run it)
        _step(gs, pose, ZERO)
    hx, hy = gs[lg.HOLD_X], gs[lg.HOLD_Y]
    assert hx == pytest.approx(-0.1 * (1.0 - math.exp(-1.0)), rel=0.01)
    assert hy == pytest.approx(0.1 * math.exp(-1.0), rel=0.01)


@pytest.mark.parametrize('tau_v', (0.0, 2.0, 40.0))
def test_the_upstream_hold_damps_its_lateral_motion_by_the_sways_lag(tau_v):
    """On the upstream line with no lateral error, a lateral speed across it turns the bow
    against it by atan(T_d c_dot / look): the flow's crossing rate follows the bow through the
    sway's lag tau_v, and T_d = 2 sqrt(T tau_v) - T, at most T = look / U_c, damps that. A
    quick sway (T_d 0) does not turn the bow."""
    lc = LC._replace(tau_v=tau_v)
    gs = np.zeros(lg.N_STATE)
    go = np.zeros(9)
    pose = np.array([10.0, 0.0, -2.0, -math.pi / 2])
    line_kernel(lc, gs, np.array([0.0, 0.0, -2.0, 0.0]), ZERO, TARGET, ZERO, 0.0, go)
    gs[lg.PHASE], gs[lg.CUR_ON], gs[lg.CUR_X], gs[lg.CUR_Y] = lg.FINAL, 1.0, 0.0, 0.1
    v = 0.01                                        # body sway, bow along -y: towards -x
    line_kernel(lc, gs, pose, np.array([0.0, v, 0.0, 0.0]), TARGET, ZERO, 0.0, go)
    u_c = math.hypot(gs[lg.CUR_X], gs[lg.CUR_Y])            # 0.1 m/s, as the step left it
    look = max(0.2 * lc.look, min(lc.look, 15.0 * u_c))     # the hold's lookahead [m]
    t_c = look / u_c
    t_d = min(lg.TD_MAX * t_c, max(0.0, 2.0 * math.sqrt(t_c * tau_v) - t_c))
    chi = math.atan2(-gs[lg.HOLD_Y], -gs[lg.HOLD_X])   # upstream (-pi/2; the step's estimate
    c_dot = v * math.cos(chi + math.pi / 2)             # moved it by 1e-4 rad)
    assert chi == pytest.approx(-math.pi / 2, abs=1e-3)
    assert go[3] == pytest.approx(chi - math.atan(t_d * c_dot / look), abs=1e-9)
    assert (go[3] == pytest.approx(chi, abs=1e-12)) == (t_d == 0.0)


@pytest.mark.parametrize('tau_v', (0.0, 40.0))
def test_a_re_approach_looks_half_the_distance_ahead_and_damps_the_lateral_speed(tau_v):
    """Running in again on a re-approach, the LOS looks half the distance to go ahead (at least
    RE_LOOK s_0), not the final leg's lookahead, and counts the lateral speed with the lateral
    error by T_d (the upstream hold's rule, T = look / |u|). The first run-in keeps the final
    leg's lookahead, and its sway here (tau 1 s at the default damping) is quick enough to
    count none."""
    lc = LC._replace(tau_v=tau_v)
    u, v, c, s = 0.2, 0.01, 0.03, -1.5                 # running in, 3 cm left of L [m/s, m]
    refs = {}
    for n_re in (0.0, 1.0):
        gs = np.zeros(lg.N_STATE)
        go = np.zeros(9)
        line_kernel(lc, gs, np.array([0.0, 0.0, -2.0, 0.0]), ZERO, TARGET, ZERO, 0.0, go)
        gs[lg.N_RE], gs[lg.UREF], gs[lg.UREF_SET] = n_re, u, 1.0
        pose = np.array([TARGET[0] + s, c, -2.0, 0.0])
        line_kernel(lc, gs, pose, np.array([u, v, 0.0, 0.0]), TARGET, ZERO, 0.0, go)
        refs[n_re] = go[3]
    sigma = math.tanh(-s / lc.s_0)
    q = min(1.0, (u / lc.U) ** 2)
    slip = max(-0.05, min(0.05, q * math.atan(v * u / (u * u + (0.1 * lc.U) ** 2))))
    look0 = max(lc.look, 0.5 * abs(s))
    assert refs[0.0] == pytest.approx(-sigma * math.atan(c / look0) - slip, abs=1e-9)
    look = max(lg.RE_LOOK * lc.s_0, 0.5 * abs(s))
    t_c = look / u
    t_d = min(lg.TD_MAX * t_c, max(0.0, 2.0 * math.sqrt(t_c * tau_v) - t_c))
    c_los = c + t_d * v                                 # bow along L: the sway is c_dot
    assert look < look0
    assert refs[1.0] == pytest.approx(-sigma * math.atan(c_los / look) - slip, abs=1e-9)


@pytest.mark.parametrize('d_v, q_v, v', ((0.5, 0.0, 0.01), (0.0, 300.0, 0.01),
                                         (0.0, 300.0, 0.05), (30.0, 0.0, 0.01)))
def test_the_first_leg_damps_the_lag_of_its_sway_at_the_sway_it_has(d_v, q_v, v):
    """On the first final leg the lateral speed counts with c by T_d = 2 zeta sqrt(T tau) - T
    (zeta ``FIRST_ZETA``, T = look / |u|), tau the sway's time constant at the sway it has:
    M_vv / (Y_v + Y_vv |v|). A slow linear sway (60 s) and a quadratic one at 1 cm/s (10 s)
    are damped; the quadratic one at 5 cm/s (2 s) and a quick linear one (1 s) are not."""
    lc = LC._replace(m_v=30.0, d_v=d_v, q_v=q_v, tau_v=1000.0)   # tau_v: the hold's, not used
    u, c, s = 0.4, 0.3, -4.0                           # cruising in, 0.3 m left of L
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO, lc=lc)                # the plan
    gs[lg.UREF], gs[lg.UREF_SET] = u, 1.0
    go = _step(gs, [TARGET[0] + s, c, -2.0, 0.0], [u, -v, 0.0, 0.0], lc=lc)
    assert gs[lg.PHASE] == lg.FINAL and gs[lg.N_RE] == 0.0 and gs[lg.BRAKING] == 0.0
    tau = 30.0 / (d_v + q_v * v)
    look = max(lc.look, 0.5 * abs(s))
    t_c = look / u
    t_d = min(t_c, max(0.0, 2.0 * lg.FIRST_ZETA * math.sqrt(t_c * tau) - t_c))
    assert (t_d > 0.0) == (tau > t_c / (4.0 * lg.FIRST_ZETA ** 2))
    assert (t_d > 0.0) == (tau >= 10.0)
    sigma = math.tanh(-s / lc.s_0)
    slip = max(-0.05, min(0.05, min(1.0, (u / lc.U) ** 2) *
                          math.atan(-v * u / (u * u + (0.1 * lc.U) ** 2))))
    c_los = c - t_d * v                                 # bow along L: the sway is c_dot
    assert go[3] == pytest.approx(-sigma * math.atan(c_los / look) - slip, abs=1e-9)


@pytest.mark.parametrize('case', ('no_progress', 'progress', 'weak', 'first', 'arrived'))
def test_a_re_approach_that_made_no_progress_turns_the_hold_upstream(case):
    """Stopped at the target after a re-approach whose lateral error is still past PROGRESS of
    the one it set out to take out, a vehicle whose current estimate is past half cur_v0
    holds upstream (the estimate need not have run three time constants). Having halved it,
    it re-approaches again; so it does on an estimate under half cur_v0, on the first
    arrival, and once arrived and carried off (a coasting sway reads as a cross-flow)."""
    gs = np.zeros(lg.N_STATE)
    _step(gs, [0.0, 0.0, -2.0, 0.0], ZERO)
    gs[lg.PHASE], gs[lg.UREF], gs[lg.UREF_SET] = lg.FINAL, 0.0, 1.0
    gs[lg.N_RE] = 0.0 if case == 'first' else 1.0
    gs[lg.ARRIVED] = 1.0 if case == 'arrived' else 0.0
    gs[lg.C_LAST] = 0.05                                       # it set out to take out 5 cm
    flow = (0.3 if case == 'weak' else 0.8) * LC.cur_v0        # towards +y [m/s]
    gs[lg.CUR_X], gs[lg.CUR_Y] = 0.0, flow
    gs[lg.CUR_T] = 0.0                                         # not settled
    c = 0.02 if case == 'progress' else 0.04
    _step(gs, [10.0, c, -2.0, 0.0], ZERO)                      # at rest on the target
    if case == 'no_progress':
        assert gs[lg.CUR_ON] == 1.0 and gs[lg.CUR_THR] == pytest.approx(flow, rel=0.01)
        assert gs[lg.N_RE] == 1.0 and gs[lg.GOAL_S] == 0.0
    else:
        assert gs[lg.CUR_ON] == 0.0
        assert gs[lg.N_RE] == (1.0 if case == 'first' else 2.0)
        assert gs[lg.GOAL_S] == -LC.D_re and gs[lg.C_LAST] == pytest.approx(c)


def test_the_yaw_rate_limit_is_what_the_full_yaw_moment_stops_after_its_delay():
    """line_constants derives the yaw acceleration N_max (M^-1)_rr and the delay (the
    actuator's lag and the law's reaching time); from r_lim the turn, decelerated at that
    acceleration after that delay, stops within the heading error."""
    M = np.diag([30.0, 60.0, 40.0, 5.0])
    M[1, 3] = M[3, 1] = 2.0                                       # a sway-yaw coupling
    p = guidance_params({})
    lc = lg.line_constants(M, np.array([2.0, 0.0, 3.0, 1.0]), np.array([5.0, 90.0, 9.0, 2.0]),
                           np.array([40.0, 0.0, 40.0, 0.5]), 0.01, 4.0, p, yaw_lag=0.1)
    assert lc.alpha_r == pytest.approx(0.5 * np.linalg.inv(M)[3, 3])
    assert lc.t_r == pytest.approx(0.1 + 1.0 / 4.0)
    for e in (0.02, 0.3, 1.5):
        r = lg._stop_rate(lc, e)
        assert r * lc.t_r + r * r / (2.0 * lc.alpha_r) == pytest.approx(e)
    assert lg._stop_rate(LC, 1.0) == math.inf                      # no limit without alpha_r


def _turn_step(lc, psi):
    """The yaw-rate reference at rest at the start of a final leg along +x, the bow at
    ``psi`` [rad]."""
    return _step(np.zeros(lg.N_STATE), [0.0, 0.0, -2.0, psi], ZERO, lc=lc)[2]


def test_a_turn_is_asked_no_faster_than_the_yaw_moment_can_stop_it():
    """Far off its heading the reference is r_max without a yaw braking limit; with a weak
    yaw moment it is the stop rate of the error, and near the heading the gain's k_psi e."""
    weak = LC._replace(alpha_r=0.05, t_r=0.3)
    assert _turn_step(LC, 0.6) == pytest.approx(-LC.r_max)
    r = _turn_step(weak, 0.6)
    assert r == pytest.approx(-lg._stop_rate(weak, 0.6)) and -LC.r_max < r < 0.0
    assert _turn_step(weak, 0.001) == pytest.approx(-LC.k_psi * 0.001, rel=1e-3)
