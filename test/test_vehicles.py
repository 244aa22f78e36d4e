"""Vehicle files, the envelope's random family, the gains derived from each vehicle, and the
dead band at rest (issue 14)."""
import math

import numpy as np
import pytest

from auv_afhsmc.core import schema
from auv_afhsmc.core.config import plant_vehicle, run_config, vehicles
from auv_afhsmc.core.control import channel_lags, CONTROLLER, depth_rate, FIELD_INDEX, \
    reaching_rates
from auv_afhsmc.core.dynamics import pack_vehicle, wrap_angle
from auv_afhsmc.core.family import as_overrides, ENVELOPE, family
from auv_afhsmc.core.guidance import model as guidance_model, steers_by_line, turn_drift
from auv_afhsmc.core.integrators import rk4_step
from auv_afhsmc.core.laws import make_law
from auv_afhsmc.core.metrics import criteria
from auv_afhsmc.core.rest import coast_kernel, drift_kernel, N_REST_STATE, rest_kernel, \
    rest_params, RestParams, resting_kernel, S_NU_BAND, S_STEP_FROM, S_STEP_KEY
from auv_afhsmc.core.simulation import simulate
from auv_afhsmc.core.vehicle import VehicleParams

SHIPPED = ('bluerov2_heavy', 'paper', 'remus100')


def test_the_shipped_vehicles_are_listed_and_physically_consistent():
    assert vehicles() == SHIPPED
    for name in SHIPPED:
        cfg = run_config('case1', vehicle=name)
        plant = schema.section(cfg['plant'], 'vehicle')
        model = schema.section(cfg['controller'], 'model')
        assert plant == model, name                     # one file: plant and model alike
        v = VehicleParams.from_dict(plant)
        assert np.all(np.linalg.eigvalsh(v.M) > 0)
        for nu in np.random.default_rng(0).normal(size=(50, 4)):
            f = v.d_lin * nu + v.d_quad * np.abs(nu) * nu
            f[1] += v.d_vr * nu[3]
            assert nu @ f > 0, (name, nu)


def test_a_vehicle_is_one_option_a_name_or_a_file(tmp_path):
    cfg = run_config('case1', vehicle='remus100')
    assert cfg['plant']['vehicle.m'] == 30.48
    f = tmp_path / 'mine.yaml'
    f.write_text('/**/plant:\n  ros__parameters:\n    vehicle:\n      m: 42.0\n')
    assert run_config('case1', vehicle=str(f))['plant']['vehicle.m'] == 42.0
    with pytest.raises(ValueError, match='no such vehicle'):
        run_config('case1', vehicle='nautilus')


def test_quadratic_only_damping_is_dissipative_and_accepted():
    v = VehicleParams.from_dict({'X_u': 0.0, 'Y_v': 0.0, 'Z_w': 0.0, 'N_r': 0.0, 'Y_r': 0.0,
                                 'X_uu': -141.0, 'Y_vv': -217.0, 'Z_ww': -190.0,
                                 'N_rr': -1.5})
    assert np.all(v.d_lin == 0.0)
    with pytest.raises(ValueError, match='Y_v/Y_vv'):
        VehicleParams.from_dict({'Y_v': 0.0, 'Y_vv': 0.0, 'Y_r': 0.0})
    # near rest the cross term v r of Y_r outweighs quadratic terms: it needs linear ones
    with pytest.raises(ValueError, match='Y_r'):
        VehicleParams.from_dict({'Y_v': 0.0, 'N_r': 0.0, 'Y_r': -1.0})


def test_the_family_is_seeded_consistent_and_inside_the_envelope():
    a, b = family(20, seed=3), family(20, seed=3)
    assert a == b and a != family(20, seed=4)
    for d in a:
        v = VehicleParams.from_dict(d)
        m = d['m']
        assert ENVELOPE['m'][0] <= m <= ENVELOPE['m'][1]
        L = (m / 20.0) ** (1.0 / 3.0)
        assert 0.15 * L - 1e-9 <= np.sqrt(d['I_z'] / m) <= 0.45 * L + 1e-9
        acc = v.limits / np.array([v.M[0, 0], v.M[2, 2], v.M[3, 3]])
        assert 0.15 - 1e-9 <= acc[0] <= 2.0 + 1e-9 and 0.3 - 1e-9 <= acc[2] <= 5.0 + 1e-9
        # the top speed at full thrust lies in the table's range, linear share <= 1/2
        for dof, lim, (lo, hi) in ((0, v.limits[0], ENVELOPE['top_u']),
                                   (3, v.limits[2], ENVELOPE['top_r'])):
            d_l, d_q = v.d_lin[dof], v.d_quad[dof]
            top = (2 * lim / (d_l + np.sqrt(d_l ** 2 + 4 * d_q * lim)))
            assert lo - 1e-9 <= top <= hi + 1e-9
            assert d_l * top <= 0.5 * lim + 1e-9


def test_the_reaching_rates_are_bounded_by_the_lags():
    assert reaching_rates((30.0, 1.0, 50.0), (0.1, 0.2, 0.0), 2.5, 30.0) == (25.0, 1.0, 30.0)
    paper = make_law({})
    # one rate, 15 /s, Table 3's yaw (k + delta / phi) / M_44 = 15.4 /s rounded
    assert paper.params.om_n == pytest.approx(200.0 / paper.model.M[3, 3], rel=0.03)
    assert paper.params.om_x == paper.params.om_z == paper.params.om_n == 15.0
    heavy = make_law({'model.m': 185.0})      # ten times heavier: the same rate (was 1.1 /s)
    assert heavy.params.om_x == paper.params.om_x
    rov = make_law({f'model.{k}': v for k, v in
                    schema.section(run_config('case1', vehicle='bluerov2_heavy')['plant'],
                                   'vehicle').items()})
    assert rov.params.om_n == 15.0                # was 340 /s, the paper's k over 0.59 kg m^2
    fast = dict(rov.gains, **{'sliding.rate': 100.0})
    assert make_law(fast).params.om_n == pytest.approx(CONTROLLER['sliding.lag_ratio'].default
                                                       / 0.1)
    slow = make_law({'model.actuator_lag': [0.3, 0.3, 0.3]})
    assert slow.params.om_n == pytest.approx(2.5 / 0.3)


def test_a_rate_at_the_lag_bound_is_damped_through_the_lag():
    """omega T = 0.5 gives damping ratio 1 / (2 sqrt(omega T)) = 0.71 for S_dot = -omega S
    through a first-order lag T: the step response overshoots by about 4 %. The bound's
    default, 2.5, gives 0.32, about the paper's own yaw loop (2.4), which is left as it was."""
    T, dt = 0.1, 0.001

    def f(t, x, u, om):
        return np.array([x[1], (-om * x[0] - x[1]) / T])
    for om, lo, hi in ((5.0, -0.05, -0.02), (25.0, -0.40, -0.30)):
        xs = [np.array([1.0, 0.0])]         # surface S, the lagged actuator's rate
        for k in range(3000):
            xs.append(rk4_step(f, k * dt, xs[-1], None, dt, om))
        s = np.array(xs)[:, 0]
        assert lo < s.min() < hi and abs(s[-1]) < 1e-2, (om, s.min())


def test_coast_distance_against_the_integrated_drag():
    for v, m, d, dq in ((0.01, 20.0, 5.0, 1.0), (0.002, 20.0, 0.0, 200.0),
                        (0.001, 20.0, 0.08, 0.6), (0.03, 8.0, 12.0, 0.0)):
        x, vel, dt = 0.0, v, 0.01
        for _ in range(6000):               # 60 s
            vel -= (d * vel + dq * abs(vel) * vel) / m * dt
            x += vel * dt
        # exact where the vehicle stops within the horizon; never less than the true distance
        c = coast_kernel(v, m, d, dq, 60.0)
        assert x * 0.99 <= c <= x * 1.15, (v, m, d, dq, c, x)


#: the paper's vehicle as the rest's nominal model
PAPER = plant_vehicle(run_config('case1'))
REST = RestParams(**rest_params(PAPER, PAPER.B @ PAPER.limits, channel_lags(PAPER), {}, 0.01))


#: the rest band of every DOF when the step was long (rest.position, rest.heading)
BANDS = np.array([REST.band] * 3 + [REST.band_psi])


def _state(start=(-10.0, -10.0, 10.0, 1.0)):
    """A rest state whose set-point (the origin) came with the vehicle at ``start``."""
    st = np.zeros(N_REST_STATE)
    st[S_STEP_KEY] = 1.0
    st[S_STEP_FROM:S_STEP_FROM + 4] = start
    return st


def _rest(eta, nu, eta_d_dot=(0.0, 0.0, 0.0, 0.0), st=None, wrench=(0.1, 0.0, 0.0, 0.01)):
    rp = REST
    st = _state() if st is None else st
    w = np.array(wrench, dtype=float)
    eta, dot = np.array(eta, float), np.array(eta_d_dot, float)
    # as the laws do: a rest goes on (the law not stepped), or the law's command may start one
    if resting_kernel(rp, st, eta, np.zeros(4), dot):
        w[:] = 0.0
        return True, w, st
    return rest_kernel(rp, st, pack_vehicle(PAPER), eta, np.array(nu, float), np.zeros(4), dot,
                       w), w, st


def test_rest_zeroes_the_command_inside_the_band_and_leaves_it_past_the_exit():
    resting, w, st = _rest([0.004, -0.003, 0.002, 0.002], [0.0, 0.0, 0.0, 0.0])
    assert resting and np.all(w == 0.0)
    # inside the exit band it stays at rest; past it the command comes back
    resting, w, st = _rest([0.015, 0.0, 0.0, 0.0], [0.0] * 4, st=st)
    assert resting
    resting, w, _ = _rest([0.021, 0.0, 0.0, 0.0], [0.0] * 4, st=st)
    assert not resting and w[0] == 0.1


def test_a_short_step_rests_only_within_its_settling_band():
    """A set-point 2 cm from where the vehicle was in x settles within 1 mm there (5 % of
    the step, at least 1 mm): the rest band in x is half of it, so the rest, which lasts
    until 2 bands, stays settled. 4 mm off in x rests after a 10 m step, not after this one;
    the other DOFs keep their bands."""
    assert _rest([0.004, -0.003, 0.002, 0.002], [0.0] * 4, st=_state())[0]
    short = (-0.02, -10.0, 10.0, 1.0)
    assert not _rest([0.004, -0.003, 0.002, 0.002], [0.0] * 4, st=_state(short))[0]
    resting, w, st = _rest([0.0004, -0.003, 0.002, 0.002], [0.0] * 4, st=_state(short))
    assert resting and np.all(w == 0.0)
    assert resting_kernel(REST, st, np.array([0.0009, -0.003, 0.002, 0.002]), np.zeros(4),
                          np.zeros(4))
    assert not resting_kernel(REST, st, np.array([0.0011, -0.003, 0.002, 0.002]), np.zeros(4),
                              np.zeros(4))
    # a new set-point starts a new step, from where the vehicle is then
    st = np.zeros(N_REST_STATE)
    assert not _rest([0.004, 0.0, 0.0, 0.0], [0.0] * 4, st=st)[0]
    assert st[S_STEP_KEY] == 1.0 and st[S_STEP_FROM] == 0.004


def test_a_trajectory_that_stops_keeps_the_step_its_motion_began():
    """A set-point that moved from 10 m away and stopped here: the step is the motion's
    (10 m, band 1 cm), not the last few millimetres of tracking error, so 4 mm off rests."""
    st = np.zeros(N_REST_STATE)
    w = np.array([0.1, 0.0, 0.0, 0.01])
    rest_kernel(REST, st, pack_vehicle(PAPER), np.array([-10.0, -10.0, 10.0, 1.0]), np.zeros(4),
                np.array([-9.9, -9.9, 9.9, 0.99]), np.full(4, 0.1), w)
    assert st[S_STEP_KEY] == 2.0 and st[S_STEP_FROM] == -10.0
    # the set-point moves on (a new value every period); its step stays the motion's
    rest_kernel(REST, st, pack_vehicle(PAPER), np.array([-5.0, -5.0, 5.0, 0.5]), np.zeros(4),
                np.array([-4.9, -4.9, 4.9, 0.49]), np.full(4, 0.1), w.copy())
    assert st[S_STEP_FROM] == -10.0
    resting, w, st = _rest([0.004, -0.003, 0.002, 0.002], [0.0] * 4, st=st)
    assert resting and st[S_STEP_KEY] == 1.0 and st[S_STEP_FROM] == -10.0


@pytest.mark.parametrize('eta, nu, dot, wrench', [
    ([0.004, 0.0, 0.0, 0.0], [0.0] * 4, [0.01, 0.0, 0.0, 0.0], (0.1, 0, 0, 0)),   # moving
    ([0.004, 0.0, 0.0, 0.0], [0.01, 0.0, 0.0, 0.0], [0.0] * 4, (0.1, 0, 0, 0)),   # coasting
    ([0.004, 0.0, 0.0, 0.008], [0.0] * 4, [0.0] * 4, (0.1, 0, 0, 0)),             # heading
    ([0.004, 0.0, 0.0, 0.0], [0.0] * 4, [0.0] * 4, (5.0, 0, 0, 0)),   # holding a force
])
def test_rest_is_not_entered(eta, nu, dot, wrench):
    st = _state()
    st[1:4] = np.array(wrench)[[0, 2, 3]]         # the low-pass has settled on the command
    resting, w, _ = _rest(eta, nu, dot, st=st, wrench=wrench)
    assert not resting and w[0] == wrench[0]


def test_on_an_estimate_a_velocity_within_its_uncertainty_is_no_coast():
    """1 cm/s of surge coasts the paper's vehicle out of the 1 cm band: no rest on the truth.
    On an estimate whose surge speed has 1 cm/s within rest.sigma of its std (the law sets
    the rest state's velocity band), that speed tells no coast from none, and it rests."""
    nu = [0.01, 0.0, 0.0, 0.0]
    resting, _, _ = _rest([0.004, 0.0, 0.0, 0.0], nu)
    assert not resting
    st = _state()
    st[S_NU_BAND:S_NU_BAND + 4] = [0.012, 0.0, 0.0, 0.0]
    resting, w, _ = _rest([0.004, 0.0, 0.0, 0.0], nu, st=st)
    assert resting and np.all(w == 0.0)


def test_the_drift_prediction_has_the_moment_still_in_flight_and_the_couplings():
    """Left alone at the set-point at rest it stays; a yaw moment still coming out of the
    lagged thruster, or a yaw rate whose decay leaves a sway through the paper's CG offset,
    carries it out of the band, although each DOF's own coast distance is inside it."""
    vp, eta_d = pack_vehicle(PAPER), np.array([1.0, 2.0, -3.0, 0.5])
    assert drift_kernel(REST, vp, eta_d.copy(), np.zeros(4), eta_d, np.zeros(3), BANDS)
    # 1 N m through the 0.1 s lag: 0.1 N m s, 0.012 rad/s on 8.3 kg m^2, past 0.005 rad
    assert not drift_kernel(REST, vp, eta_d.copy(), np.zeros(4), eta_d, np.array([0, 0, 1.0]),
                            BANDS)
    # a yaw rate whose sway, over the 120 s horizon, leaves 6 mm inside the band and no more
    nu = np.array([0.0, 0.0, 0.0, -2.3e-4])
    assert coast_kernel(nu[3], REST.m_r, REST.d_r, REST.q_r, REST.horizon) < 0.5 * REST.band_psi
    far = drift_kernel(REST, vp, eta_d.copy(), nu, eta_d, np.zeros(3), BANDS)
    e = eta_d.copy()
    e[:2] += 0.006                      # the paper's case: 6 mm off, the sway not yet there
    assert far and not drift_kernel(REST, vp, e, nu, eta_d, np.zeros(3), BANDS)


def test_the_depth_rate_keeps_the_heave_loop_stable_against_its_lag():
    """T s^3 + s^2 + omega s + omega k2 (docs/controller.md): with Table 3's k2 = 5 /s a
    0.27 s heave lag gave an unstable loop and a full-authority limit cycle at rest; bounded
    by 0.5 / T every vehicle of the envelope keeps a damping ratio of 0.14 or more."""
    assert depth_rate(5.0, 0.1, 10.8) == 5.0           # the paper's vehicle keeps Table 3's
    assert depth_rate(5.0, 0.272, 9.2) == pytest.approx(0.5 / 0.272)
    assert depth_rate(5.0, 0.1, 0.5) == 0.5
    worst = 1.0
    for v in family(40, 3):
        law = make_law(run_config('case1', overrides=as_overrides(v))['controller'])
        T, om, k2 = channel_lags(law.model)[1], law.params.om_z, law.constant('sliding.k2')
        roots = np.roots([T, 1.0, om, om * k2])
        worst = min(worst, min(-r.real / abs(r) for r in roots))
    assert worst >= 0.14, worst


def _criteria(vehicle, setpoint=None, duration=180.0, controller=None):
    over = {'trajectory': {'case': 'setpoint', 'setpoint': setpoint}} if setpoint else {}
    over['controller'] = dict(controller or {})
    cfg = run_config('case1', overrides=over, vehicle=vehicle)
    res = simulate(cfg, duration)
    return criteria(res.t, res.eta, res.eta_d, res.wrench, plant_vehicle(cfg).limits,
                    overshoot=not setpoint), res


def test_the_paper_vehicle_comes_to_rest_in_case_1():
    """With the tracking hold of before its dither never stopped (X RMS 2 %, N 4 % of the
    limits over the last 30 s). Station keeping with the dead band meets every vehicles.md
    criterion in case 1, and the command is exactly zero at rest."""
    c, res = _criteria('paper')
    assert c['ok'], c
    last = res.t >= res.t[-1] - 30.0
    assert np.all(res.wrench[last] == 0.0)
    assert res.diagnostics[last, FIELD_INDEX['resting']].min() == 1.0


def test_the_bluerov2_yaw_command_no_longer_chatters_against_its_lag():
    """With the paper's k and delta as forces its yaw surface ran at about 340 /s against a
    0.1 s lag and the yaw command went bang-bang, RMS 93 % of the limit at rest. Bounded by
    the lag, and under the thrust-direction guidance that chattered, every criterion holds."""
    c, _ = _criteria('bluerov2_heavy', controller={'guidance.puck_tau': 0.0})
    assert c['ok'], c


@pytest.mark.parametrize('vehicle', ('bluerov2_heavy', 'remus100'))
def test_the_line_guidance_brings_the_published_vehicles_to_rest_in_case_1(vehicle):
    """Both have damped sway, so the line-of-sight guidance steers them. Before it REMUS 100
    never settled its heading (0.12-0.35 rad off) and neither came to rest; the BlueROV2's
    heading overshot by 0.168 rad (28 %) until the speed waited for the bow (line_align) and
    the course's slip term was bounded to 0.05 rad."""
    c, res = _criteria(vehicle)
    assert res.config['controller']['guidance.puck_tau'] > 0.0
    assert c['ok'], c


@pytest.mark.parametrize('vehicle, setpoint', (
    ('remus100', [0.0, 0.0, 0.0, 0.5]),              # a heading step at the target
    ('remus100', [-0.05, 0.0, 0.0, 0.0]),            # 5 cm astern
    ('bluerov2_heavy', [0.0, 0.05, 0.0, 0.0])))      # 5 cm abeam
def test_a_set_point_near_the_vehicle_is_taken_where_it_is(vehicle, setpoint):
    """Before, the plan went round by W, D behind the target: the bow turned about (3.1-3.6
    rad off psi_d), the vehicle ran 13-17 m and settled at 65-108 s. Now the final leg starts
    at once, and the re-approach takes out what lateral error the turn leaves."""
    c, res = _criteria(vehicle, setpoint, duration=120.0)
    assert c['ok'], c
    e_psi = np.abs(wrap_angle(res.eta[:, 3] - setpoint[3]))
    assert e_psi.max() <= abs(setpoint[3]) + 0.1
    assert c['settle_s'] < 70.0


def test_the_line_guidance_is_chosen_by_the_sway_time_constant():
    assert make_law(run_config('case1')['controller']).guidance.line is None   # the puck
    rov = run_config('case1', vehicle='bluerov2_heavy')['controller']
    assert make_law(rov).guidance.line is not None
    rov['guidance.puck_tau'] = 0.0
    assert make_law(rov).guidance.line is None


def test_the_line_guidance_takes_the_turn_drift_of_the_nominal_model():
    """The braking counts the turn drift (core/guidance/line.py): the law hands the line
    guidance the nominal model's, Y_r among it."""
    rov = run_config('case1', vehicle='bluerov2_heavy')['controller']
    rov.update({'model.Y_v': -20.0, 'model.N_r': -5.0, 'model.Y_r': 2.0})   # dissipative
    law = make_law(rov)
    m = law.model
    assert law.guidance.line.drift == pytest.approx(turn_drift(m.M_inv, m.d_lin, m.d_vr))
    assert law.guidance.line.drift > 0.01


def test_a_puck_without_turn_drift_is_steered_by_the_line():
    """The thrust direction holds a set-point through the turn drift. Table 3's, -0.051 m/s
    per rad, moves the pivot across 0.5 m at the tilt limit in 33 s (keep_radius, 0.3 m, in
    20 s), within puck_tau (60 s). With the CG on the origin and no sway-yaw coupling (Y_r,
    N_v_dot) the drift is zero, the hold could not move the vehicle sideways, and the line
    steers it, though its sway is as slow."""
    cfg = run_config('case1')['controller']
    m = VehicleParams.from_dict(schema.section(cfg, 'model'))
    args = (m.M, m.d_lin, m.d_quad, turn_drift(m.M_inv, m.d_lin, m.d_vr))
    assert m.M[1, 1] > 60.0 * (m.d_lin[1] + 0.05 * m.d_quad[1])   # the puck's sway
    assert not steers_by_line(*args, 60.0, 0.5, 0.3)
    assert steers_by_line(*args, 60.0, 0.5, 0.3 * 33.0 / 70.0)      # the drift too slow
    assert not steers_by_line(*args, 0.0, 0.5, 0.3)                  # puck_tau 0: thrust
    centred = dict(cfg, **{k: 0.0 for k in ('model.x_g', 'model.y_g', 'model.Y_r',
                                            'model.N_v_dot')})
    assert make_law(centred).guidance.line is not None
    assert make_law(cfg).guidance.line is None


def test_a_slow_sway_puck_whose_turns_move_it_across_is_steered_by_the_line(monkeypatch):
    """The thrust direction's puck keeps its velocity in the world through a turn. With
    mu = M_vv / M_uu a turn by theta at speed u moves it across at u theta (1 - 1 / mu):
    Table 3's 0.05 keeps the thrust direction, a sway added mass of mu 1.5 (0.33, where the
    envelope's slow-sway vehicles gained 8 runs of 13 by the line) gets the line, though its
    sway is as slow and its turn drift as large as before (without the bound, the thrust
    direction)."""
    cfg = run_config('case1')['controller']
    puck_turn = guidance_model.PUCK_TURN

    def by_line(over, bound):
        monkeypatch.setattr(guidance_model, 'PUCK_TURN', bound)
        m = VehicleParams.from_dict(schema.section(dict(cfg, **over), 'model'))
        return steers_by_line(m.M, m.d_lin, m.d_quad, turn_drift(m.M_inv, m.d_lin, m.d_vr),
                              60.0, 0.3, 0.3)

    def steers(over):
        """(by the line without the bound, by the line with it)"""
        return by_line(over, math.inf), by_line(over, puck_turn)

    assert steers({}) == (False, False)                      # the thrust direction
    heavy = {'model.Y_v_dot': -(1.5 * 18.5 - 18.5)}           # mu = 1.5, all else Table 3's
    assert steers(heavy) == (False, True)                     # slow and drifting: the line
    assert make_law(dict(cfg, **heavy)).guidance.line is not None
    centred = {'model.x_g': 0.05, 'model.y_g': 0.01}          # Table 3's mu, CG near the origin
    assert steers(centred) == (False, False)


DIRECTIONS = [float(d) for d in np.linspace(-np.pi, np.pi, 8, endpoint=False)]


def _current_misses(over, vehicle=None):
    """Case 1 for 400 s in a 0.1 m/s current from each of DIRECTIONS, with the run
    overrides ``over`` (and a shipped vehicle): the (direction, error [m]) of each run whose
    position is not within 5 cm over the last 5 s."""
    bad = []
    for direction in DIRECTIONS:
        plant = dict(over.get('plant', {}), **{'current.speed': 0.1,
                                               'current.direction': direction})
        cfg = run_config('case1', vehicle=vehicle,
                         overrides={'plant': plant, 'controller': over.get('controller', {})})
        res = simulate(cfg, 400.0)
        last = res.t >= res.t[-1] - 5.0
        err = np.abs(res.eta[last, :3] - np.array([11.0, 8.0, -5.0])).max()
        if err > 0.05:
            bad.append((direction, err))
    return bad


@pytest.mark.parametrize('vehicle', SHIPPED)
def test_every_shipped_vehicle_holds_position_in_a_0_1_m_s_current_from_8_directions(vehicle):
    """vehicles.md: a 0.1 m/s current, position within 5 cm over the last 5 s of 400 s.
    The paper's vehicle weathervanes in station keeping; the others estimate the current from
    their drag model and hold with the bow upstream (guidance/line.py). Before the upstream
    hold neither held a single direction (2-16 m off)."""
    bad = _current_misses({}, vehicle)
    assert not bad, bad


def test_an_envelope_vehicle_with_a_slow_sway_holds_upstream_in_a_current_from_8_directions():
    """Vehicle 8 of family(12, 91): 12 kg, its sway's time constant 34 s at 1 cm/s. Its
    upstream hold swung 0.2-0.6 m across the flow with a period of 110 s, and held none of 8
    directions of a 0.1 m/s current within 5 cm: the flow moves it across at U_c sin(course
    - chi), and the course follows the bow only through the sway's lag. The lateral speed
    counted with the error (T_d, guidance/line.py) damps that; all 8 hold now
    (config/studies/envelope_currents.yaml: 249 of 288, 233 before)."""
    bad = _current_misses(as_overrides(family(12, 91)[8]))
    assert not bad, bad


def test_a_seeded_family_of_50_envelope_vehicles_keeps_its_share():
    """50 vehicles of the envelope, each with a set-point within 30 m (sweep --family, seed 21,
    calm water, 180 s): 48 meet every criterion of vehicles.md by the checker's settling band
    (none did at the start of issue 14, 29 before the line guidance turned at the target and
    the rest predicted its drift, 31 before a plan along the bearing turned at the target
    without re-approaching first, 33 before the current detector's threshold became a share
    of the cruise speed, 34 before one reaching rate, 41 before a steep approach stopped at
    its waypoint, 42 before the rest and the lateral tolerance kept a short step within its
    settling band, 44 before a re-approach looked half its distance ahead and damped the
    course's lag). A floor two under that measurement catches a regression across the
    family, not one vehicle's luck; raise it as the guidance improves."""
    from auv_afhsmc.sweep import run_sweep
    rows = run_sweep(50, ['afhsmc'], seed=21, duration=180.0, workers=2, current_max=0.0,
                     progress=False, family=True)
    ok = sum(r['criteria_ok'] for r in rows)
    assert ok >= 46, ok
