"""The controller core: Table 2 rule by rule, the surfaces, the guidance rest point, case 1."""
import math

import numpy as np
import pytest

from auv_afhsmc.core import fuzzy
from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.control import FIELD_INDEX
from auv_afhsmc.core.laws import make_law
from auv_afhsmc.core.guidance import GuidanceParams, pivot_point, ThrustDirectionGuidance, \
    turn_drift
from auv_afhsmc.core.metrics import run_metrics
from auv_afhsmc.core.simulation import simulate
from auv_afhsmc.core.vehicle import VehicleParams
from auv_afhsmc.ros.controller_node import check_setpoint

# Table 2 as printed: rows e_dot = +1, 0, -1; columns e = -1, 0, +1 (output indices)
TABLE2 = {1: (0, -1, -2), 0: (1, 0, -1), -1: (2, 1, 0)}


@pytest.mark.parametrize('e_dot', (1, 0, -1))
@pytest.mark.parametrize('col', (0, 1, 2))
def test_each_rule_fires_alone_at_its_peak(e_dot, col):
    e = (-1, 0, 1)[col]
    expected = fuzzy.SINGLETONS[TABLE2[e_dot][col]]
    assert fuzzy.layer_weight(e, e_dot) == pytest.approx(expected)


def test_fuzzy_weight_interpolates_saturates_and_basis_sums_to_one():
    # halfway between rules (e=0, e_dot=0) -> 2.0 and (e=1, e_dot=0) -> 2.5
    assert fuzzy.layer_weight(0.5, 0.0) == pytest.approx(2.25)
    assert fuzzy.layer_weight(7.0, -9.0) == fuzzy.layer_weight(1.0, -1.0)
    for x in np.linspace(-2, 2, 41):
        b = fuzzy.basis(x)
        assert b.sum() == pytest.approx(1.0) and np.all(b >= 0)
    assert fuzzy.SINGLETONS == {-2: 3.0, -1: 2.5, 0: 2.0, 1: 2.5, 2: 3.0}


def _law(name='afhsmc'):
    return make_law({'law': name})


def test_rest_at_the_target_is_a_rest_point_of_every_law():
    target = np.array([3.0, -2.0, -4.0, 1.1])
    for name in ('afhsmc', 'hsmc', 'smc', 'pid'):
        law = _law(name)
        for _ in range(5):
            out = law.step(0.0, target.copy(), np.zeros(4), target, np.zeros(4))
        # smc keeps the paper's sgn: at S = 0 up to rounding it still switches by delta
        tol = 2 * 5.0 if name == 'smc' else 1e-9
        assert np.all(np.abs(out.wrench) <= tol), (name, out.wrench)
        d = out.diagnostics
        assert abs(d[FIELD_INDEX['psi_ref']] - 1.1) < 1e-9


def test_surfaces_follow_eq7_and_the_depth_input_opposes_the_error():
    law = _law('hsmc')
    eta = np.array([0.0, 0.0, 0.0, 0.0])
    out = law.step(0.0, eta, np.zeros(4), np.array([0.0, 0.0, -1.0, 0.0]), np.zeros(4))
    d = out.diagnostics
    # s_z = e_z_dot + W tanh(k2 e_z / W) with e_z = +1 m (above the target), W = 1.5, k2 = 5
    assert d[FIELD_INDEX['s_z']] == pytest.approx(1.5 * math.tanh(5.0 / 1.5))
    assert out.wrench[2] < 0          # pushes down towards z = -1
    assert d[FIELD_INDEX['S_Z']] == pytest.approx(d[FIELD_INDEX['s_z']])


def test_pivot_point_is_not_accelerated_by_a_yaw_moment():
    cfg = run_config('case1')
    from auv_afhsmc.core import schema
    m = VehicleParams.from_dict(schema.section(cfg['controller'], 'model'))
    px, py = pivot_point(m.M_inv)
    acc = m.M_inv @ np.array([0.0, 0.0, 0.0, 1.0])
    assert acc[0] - acc[3] * py == pytest.approx(0.0, abs=1e-12)
    assert acc[1] + acc[3] * px == pytest.approx(0.0, abs=1e-12)


def test_turn_drift_predicts_the_sway_a_slow_turn_leaves_in_the_plant():
    """A slow turn on the spot (0.2 N m for 3 s, then none) of the Table 3 plant leaves the
    pivot drifting sideways; turn_drift predicts its sign and size per radian of turn."""
    from auv_afhsmc.core.dynamics import plant_rhs, state_vector
    from auv_afhsmc.core.integrators import rk4_step
    from auv_afhsmc.core.vehicle import default_vehicle
    p = default_vehicle()
    px, py = pivot_point(p.M_inv)
    x = state_vector([0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0])
    for k in range(600):
        u = np.zeros(10)                          # commands, no current, no waves
        u[2] = 0.2 if k < 300 else 0.0
        x = rk4_step(plant_rhs, k * 0.01, x, u, 0.01, p)
    psi, v, r = x[3], x[5], x[7]
    assert psi > 0.04 and abs(r) < 1e-3          # turned, and no longer turning
    measured = (v + r * px) / psi                 # the pivot's sway per radian [m/s]
    predicted = turn_drift(p.M_inv, p.d_lin, p.d_vr)
    assert predicted < 0 and measured < 0
    assert measured == pytest.approx(predicted, rel=0.1)


def test_setpoints_with_nan_absurd_values_or_a_wrong_frame_are_refused():
    good = np.array([1.0, 2.0, -3.0, 0.5])
    assert check_setpoint('odom', good) is None
    assert 'NaN' in check_setpoint('odom', np.array([np.nan, 0, 0, 0]))
    assert 'beyond' in check_setpoint('odom', np.array([1e9, 0, 0, 0]))
    assert 'frame' in check_setpoint('base_link', good)


@pytest.fixture(scope='module')
def case1_runs():
    """Case 1 of afhsmc and of the smc baseline, with their metrics."""
    out = {}
    for law in ('afhsmc', 'smc'):
        cfg = run_config('case1', overrides={'controller': {'law': law}})
        r = simulate(cfg, 120.0)
        out[law] = run_metrics(r.t, r.eta, r.t, r.eta_d, r.t, r.wrench)
    return out


def test_case1_afhsmc_beats_the_paper_in_settling_and_reaches_the_target(case1_runs):
    m = case1_runs['afhsmc']
    paper = {'x': 36.0, 'y': 46.0, 'z': 12.0, 'psi': 39.0}
    for dof, limit in paper.items():
        assert m[dof]['settling_s'] is not None and m[dof]['settling_s'] <= 0.75 * limit, dof
    assert m['y']['overshoot_pct'] <= 11.25 and m['x']['overshoot_pct'] <= 5.0
    assert m['z']['overshoot_pct'] <= 5.0
    for dof, tol in (('x', 0.05), ('y', 0.05), ('z', 0.02), ('psi', 0.01)):
        assert m[dof]['final_abs_error_max'] <= tol, dof


def test_afhsmc_chatters_at_most_a_fifth_of_the_sgn_smc(case1_runs):
    ratio = case1_runs['afhsmc']['chattering_total_per_s'] / \
        case1_runs['smc']['chattering_total_per_s']
    assert ratio <= 0.2, ratio


def test_case1_overshoot_beats_the_paper_by_a_quarter(case1_runs):
    m = case1_runs['afhsmc']
    assert m['psi']['overshoot_pct'] <= 0.75 * 21.67, m['psi']['overshoot_pct']
    assert m['y']['overshoot_pct'] <= 0.75 * 11.25


@pytest.mark.parametrize('setpoint', ([11.0, 8.0, -5.0, 0.5], [11.0, 8.0, -5.0, 0.7],
                                      [10.0, 8.0, -5.0, 0.6], [12.0, 8.0, -5.0, 0.6],
                                      [11.0, 7.0, -5.0, 0.6], [11.0, 9.0, -5.0, 0.6]))
def test_setpoints_around_case1_are_reached_as_fast(setpoint):
    """Not tuned to one geometry: a metre or 0.1 rad off case 1 settles as fast."""
    cfg = run_config('case1', overrides={'trajectory': {'case': 'setpoint',
                                                        'setpoint': setpoint}})
    r = simulate(cfg, 120.0)
    m = run_metrics(r.t, r.eta, r.t, r.eta_d)
    for dof, limit in (('x', 36.0), ('y', 46.0), ('psi', 39.0)):
        assert m[dof]['settling_s'] is not None and m[dof]['settling_s'] <= limit, dof
    for dof, tol in (('x', 0.05), ('y', 0.05), ('psi', 0.01)):
        assert m[dof]['final_abs_error_max'] <= tol, dof


def test_a_leg_from_rest_starts_with_a_turn_on_the_spot_with_the_propeller_off():
    cfg = run_config('case1')
    r = simulate(cfg, 8.0)
    first_thrust = int(np.argmax(r.wrench[:, 0] != 0.0))
    assert first_thrust > 100, 'the propeller ran before the bow was turned'
    psi_ref = r.diagnostics[first_thrust, FIELD_INDEX['psi_ref']]
    assert abs(r.eta[first_thrust, 3] - psi_ref) < 0.05
    # the turn leaves the pivot on the leg's line (a turn with thrust left 10-20 cm)
    assert abs(r.diagnostics[first_thrust, FIELD_INDEX['cross_track']]) < 0.02


def test_the_world_integral_only_grows_along_the_bow():
    """At rest beside the target the lateral error is out of the thrust's reach: integrating
    it would wind up and, through the heading lead, swing the bow (seen as a limit cycle).
    (Station keeping's integral: the tracking, track_keep, holds a fixed set-point by default.)"""
    g = ThrustDirectionGuidance(GuidanceParams(track_keep=0.0), mass=18.5, dt=0.01,
                                surge_limit=40.0)
    target = np.array([0.0, 0.0, 0.0, 0.0])
    eta = np.array([0.05, 0.08, 0.0, 0.0])           # 5 cm short, 8 cm to port, at rest
    for _ in range(3000):
        g.step(eta, np.zeros(4), target, np.zeros(4))
    assert g.integral[0] > 0.5 and abs(g.integral[1]) < 1e-12, g.integral


def test_a_turn_on_the_spot_that_cannot_finish_gives_up_after_turn_timeout():
    """A bow that never settles (here: a yaw rate the gate never sees below turn_rate) must not
    hold the propeller off for ever."""
    g = ThrustDirectionGuidance(GuidanceParams(turn_timeout=2.0), mass=18.5, dt=0.01,
                                surge_limit=40.0)
    target = np.array([10.0, 0.0, 0.0, 0.0])
    spinning = np.array([0.0, 0.0, 0.0, 0.2])          # turning at 0.2 rad/s all the time
    coasts = [g.step(np.zeros(4), spinning, target, np.zeros(4)).coast for _ in range(400)]
    assert coasts[0] and coasts[150] and not coasts[250] and not coasts[-1]


def test_station_keeping_low_passes_its_tilt():
    """Station keeping's tilt theta0 = sat((-k_n c - v_k) / drift) is 20 rad per m/s of drift
    on the paper's vehicle. Answered within the period, a plant whose turn drift is not the
    model's rang in yaw against its limits (7 of 40 case 1 runs 20 % off the model): theta0
    follows its target through a first-order lag at the heading loop's bandwidth instead."""
    from auv_afhsmc.core.guidance.layout import _KEEP, _KEEP_TH0
    g = make_law(run_config('case1')['controller']).guidance
    tau = 1.0 / g.p.k_psi
    target, eta = np.zeros(4), np.array([0.0, 0.1, 0.0, 0.0])   # 10 cm abeam, at rest
    g.step(eta, np.zeros(4), target, np.zeros(4))
    assert g.state[_KEEP] == 1.0
    g.state[_KEEP_TH0] = 0.0
    drifting = np.array([0.0, 0.01, 0.0, 0.0])     # 1 cm/s of sway: theta0 at its limit
    th0 = []
    for _ in range(int(round(5.0 * tau / g.dt))):
        g.step(eta, drifting, target, np.zeros(4))
        th0.append(g.state[_KEEP_TH0])
    lim = g.p.keep_tilt
    assert abs(th0[-1]) == pytest.approx(lim, rel=0.01)
    assert abs(th0[0]) == pytest.approx(lim * g.dt / tau, rel=0.01)
    tau_step = int(round(tau / g.dt)) - 1
    assert abs(th0[tau_step]) == pytest.approx(lim * (1.0 - math.exp(-1.0)), rel=0.02)


@pytest.mark.parametrize('v_band, moved', ((0.0, True), (0.003, False)))
def test_station_keeping_takes_a_drift_within_the_estimates_band_for_none(v_band, moved):
    """On an estimate the velocity is known to its std: station keeping's tilt theta0 (20 rad
    per m/s of drift on the paper's vehicle) and its dither chase a drift only beyond the band
    the law hands it (rest.sigma std). With 2 mm/s of sway at the target: the truth (band 0)
    tilts and dithers, an estimate with a 3 mm/s band holds the bow on psi_d."""
    from auv_afhsmc.core.guidance.layout import _KEEP, _KEEP_TH0, _V_BAND
    g = make_law(run_config('case1')['controller']).guidance
    target = np.zeros(4)
    drifting = np.array([0.0, 0.002, 0.0, 0.0])
    refs = []
    for _ in range(200):
        g.state[_V_BAND] = v_band
        refs.append(g.step(target, drifting, target, np.zeros(4)).psi_ref)
    assert g.state[_KEEP] == 1.0
    assert (abs(g.state[_KEEP_TH0]) > 1e-3) == moved
    assert (np.ptp(refs) > 1e-3) == moved


def test_the_law_hands_the_guidance_its_velocity_band_on_an_estimate():
    """rest.sigma times the larger std of u and v; none on the truth."""
    from auv_afhsmc.core.guidance.layout import _V_BAND
    law = make_law(run_config('case1')['controller'])
    eta_d = np.array([1.0, 0.0, 0.0, 0.0])
    sigma = np.array([0.05, 0.05, 0.01, 0.01, 0.001, 0.0015, 0.001, 0.001])
    law.step(0.0, np.zeros(4), np.zeros(4), eta_d, np.zeros(4), sigma)
    assert law.guidance.state[_V_BAND] == pytest.approx(law.sigma_band * 0.0015)
    law.step(0.01, np.zeros(4), np.zeros(4), eta_d, np.zeros(4))
    assert law.guidance.state[_V_BAND] == 0.0


@pytest.mark.parametrize('far', (False, True))
def test_a_weak_current_turns_the_vane_only_for_a_hold_that_left_the_tolerance(far):
    """An estimate above cur_v_weak for cur_weak_persist enters the weathervane only if the
    hold left HOLD_TOL of its goal meanwhile (once, 3 cm beyond it). A hold that kept within
    it meets the current already, and the vane's turn moves the goal by up to 1.4 m, which a
    current so weak hardly brings back (2 of 8 holds lost at 0.01 m/s)."""
    from auv_afhsmc.core.guidance.current import _current_kernel, HOLD_TOL
    from auv_afhsmc.core.guidance.layout import _CUR, _X_CMD, _X_LP, N_STATE
    p = GuidanceParams()
    dt, d_u, d_v, m_v = 0.05, 6.53, 0.08, 19.35
    u_c = 0.5 * (p.cur_v_weak + p.cur_v0)               # between the two thresholds [m/s]
    gs = np.zeros(N_STATE)
    gs[_X_CMD] = gs[_X_LP] = -d_u * u_c                 # the surge force that balances it
    n = int(round((p.cur_settle + 2.0 * p.cur_weak_persist) / dt))
    spike = int(round((p.cur_settle + 10.0) / dt))
    entered = None
    for k in range(n):
        dist = HOLD_TOL + 0.03 if far and k == spike else 0.5 * HOLD_TOL
        if _current_kernel(p, (dt, d_u, 0.0, d_v, 0.0, m_v), gs, 0.0, 0.0, 0.0, 0.0, dist):
            entered = k * dt
            break
    if far:
        assert entered == pytest.approx(p.cur_weak_persist, abs=1.0)
        assert gs[_CUR] == 1.0
    else:
        assert entered is None


def test_guidance_params_fill_in_the_design_constants_and_refuse_them_as_parameters():
    from auv_afhsmc.core.guidance.params import DESIGN, guidance_params
    gp = guidance_params({'k_s': 0.3})
    assert gp.k_s == 0.3 and gp.turn_tol == DESIGN['turn_tol']
    with pytest.raises(ValueError, match='turn_tol'):
        guidance_params({'turn_tol': 0.05})
