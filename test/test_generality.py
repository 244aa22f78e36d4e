"""Generality of the controller (issue 3): seeded random draws of set-points, model error and
currents, each held to its figure (none is marked as expected to fail)."""
import numpy as np
import pytest

from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.dynamics import wrap_angle
from auv_afhsmc.core.simulation import simulate

CASE1 = np.array([11.0, 8.0, -5.0, 0.6])
TOL = np.array([0.05, 0.05, 0.02, 0.02])


def _final_error(plant=None, trajectory=None, duration=150.0):
    over = {}
    if plant:
        over['plant'] = plant
    if trajectory:
        over['trajectory'] = trajectory
    cfg = run_config('case1', overrides=over)
    r = simulate(cfg, duration)
    target = np.array(cfg['trajectory']['setpoint']) if trajectory else CASE1
    e = r.eta[-1] - target
    e[3] = wrap_angle(e[3])
    return e


@pytest.mark.parametrize('scale', (0.8, 1.2))
def test_case1_converges_with_the_vehicle_20_percent_off_the_nominal_model(scale):
    inv = 2.0 - scale
    plant = {'vehicle.m': 18.5 * scale, 'vehicle.I_z': 1.57 * scale,
             'vehicle.Y_v_dot': -0.85 * scale, 'vehicle.N_r_dot': -2.15 * scale,
             'vehicle.X_u': 6.53 * inv, 'vehicle.Y_v': 0.08 * inv, 'vehicle.N_r': -12.32 * inv}
    e = _final_error(plant=plant)
    assert np.all(np.abs(e) <= TOL), e


def _random_setpoints(n, seed=7):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        r, th = rng.uniform(3.0, 30.0), rng.uniform(-np.pi, np.pi)
        yield [float(v) for v in (r * np.cos(th), r * np.sin(th), rng.uniform(-10.0, 0.0),
                                  rng.uniform(-np.pi, np.pi))]


def _window_error(cfg, duration, target, window=10.0):
    """The largest |error| per DOF over the last ``window`` s: converged, not passing by."""
    res = simulate(cfg, duration)
    last = res.t >= res.t[-1] - window
    e = res.eta[last] - np.asarray(target)
    e[:, 3] = [wrap_angle(float(a)) for a in e[:, 3]]
    return np.abs(e).max(axis=0)


def test_random_setpoints_within_30_m_and_any_heading_converge():
    """All 30 seeded draws (3..30 m away, any heading, any depth) end within the tolerance
    over their last 10 s of 200 s. Before station keeping 13 of them did."""
    bad = []
    for sp in _random_setpoints(30):
        cfg = run_config('case1', overrides={'trajectory': {'case': 'setpoint', 'setpoint': sp}})
        err = _window_error(cfg, 200.0, sp)
        if not np.all(err <= TOL):
            bad.append((sp, err))
    assert not bad, bad


@pytest.mark.parametrize('start', [(1.0, 0.5, 0.3, 0.02), (-1.0, -0.5, -0.3, -0.02),
                                   (0.3, 0.1, 0.0, 0.0), (-0.3, 0.5, 0.0, 0.02),
                                   (0.3, -0.1, -0.3, 0.0), (1.0, 0.1, 0.3, -0.02)])
def test_station_keeping_from_a_nearby_drifting_start(start):
    """From beside the set-point, turned and drifting sideways (s, c [m], heading error [rad],
    sway [m/s]), the vehicle comes to rest at the set-point: with the endgame of before,
    none of these did (the bow swung across for a lateral error and never came to rest)."""
    s, c, th, v = start
    cfg = run_config('case1', overrides={
        'plant': {'initial_pose': [s, c, 0.0, th], 'initial_twist': [0.0, v, 0.0, 0.0]},
        'trajectory': {'case': 'setpoint', 'setpoint': [0.0, 0.0, 0.0, 0.0]}})
    err = _window_error(cfg, 200.0, [0.0, 0.0, 0.0, 0.0])
    assert np.all(err <= TOL), err


DIRECTIONS = [float(d) for d in np.linspace(-np.pi, np.pi, 8, endpoint=False)]


@pytest.mark.parametrize('start', [(-1.0, -0.1, -0.3, 0.0), (-1.0, -0.5, 0.3, 0.0)])
def test_station_keeping_with_a_light_vehicle_does_not_weathervane_in_still_water(start):
    """With the vehicle 20 % light, a hard arrival reads as up to 0.04 m/s of current to the
    estimate; these two starts turned for it and never came to rest with cur_v0 at
    0.008 m/s. They must hold the set-point heading too."""
    s, c, th, v = start
    plant = {'vehicle.m': 18.5 * 0.8, 'vehicle.I_z': 1.57 * 0.8,
             'vehicle.Y_v_dot': -0.85 * 0.8, 'vehicle.N_r_dot': -2.15 * 0.8,
             'vehicle.X_u': 6.53 * 1.2, 'vehicle.Y_v': 0.08 * 1.2, 'vehicle.N_r': -12.32 * 1.2,
             'initial_pose': [s, c, 0.0, th], 'initial_twist': [0.0, v, 0.0, 0.0]}
    cfg = run_config('case1', overrides={
        'controller': {'guidance.track_keep': 0.0},        # the station keeping's estimate
        'plant': plant, 'trajectory': {'case': 'setpoint', 'setpoint': [0.0, 0.0, 0.0, 0.0]}})
    err = _window_error(cfg, 300.0, [0.0, 0.0, 0.0, 0.0])
    assert np.all(err <= TOL), err


@pytest.mark.parametrize('speed', (0.002, 0.005, 0.006, 0.009, 0.01, 0.012, 0.02, 0.03, 0.1, 0.2,
                                   0.3))
def test_case1_holds_position_and_heading_in_steady_currents_from_any_direction(speed):
    """Position first, and here the heading too: the tracking hold (guidance.track_keep 0.5)
    holds the set-point with the bow at psi_d (within 0.06 rad), its surge-yaw dither meeting
    the cross-flow drag. The station keeping, the default since it comes to rest, weathervanes
    instead (test_station_keeping_holds_position_in_steady_currents_from_any_direction)."""
    bad = []
    for direction in DIRECTIONS:
        cfg = run_config('case1', overrides={
            'controller': {'guidance.track_keep': 0.5},
            'plant': {'current.speed': speed, 'current.direction': direction}})
        err = _window_error(cfg, 400.0, CASE1)
        if not (np.all(err[:3] <= TOL[:3]) and err[3] <= 0.06):
            bad.append((direction, err))
    assert not bad, bad


@pytest.mark.parametrize('speed', (0.006, 0.01, 0.02, 0.03, 0.1))
def test_station_keeping_holds_position_in_steady_currents_from_any_direction(speed):
    """The default hold: position within 5 cm over the last 5 s of 400 s from 8 directions
    (vehicles.md's current criterion), the bow weathervaned where the current needs it."""
    bad = []
    for direction in DIRECTIONS:
        cfg = run_config('case1', overrides={
            'plant': {'current.speed': speed, 'current.direction': direction}})
        err = _window_error(cfg, 400.0, CASE1, window=5.0)
        if not np.all(err[:3] <= 0.05):
            bad.append((direction, err))
    assert not bad, bad


@pytest.mark.parametrize('speed', (0.05, 0.3))
def test_station_keeping_weathervanes_in_a_current_with_the_tracking_off(speed):
    """guidance.track_keep 0: the station keeping of before finds the current and turns the
    bow downstream along the flow (within 0.6 rad: the vane steers by its angle off the
    flow), with the body origin on the target. Above cur_v0 (0.03 m/s): below it the weak
    threshold turns the vane only for a hold that left HOLD_TOL, and a hold within it keeps
    its heading (the test above holds 0.03 m/s)."""
    bad = []
    for direction in DIRECTIONS:
        cfg = run_config('case1', overrides={
            'controller': {'guidance.track_keep': 0.0},
            'plant': {'current.speed': speed, 'current.direction': direction}})
        res = simulate(cfg, 400.0)
        e = res.eta[res.t >= 390.0] - np.array(CASE1)
        err = np.abs(e).max(axis=0)
        along = abs(wrap_angle(float(res.eta[-1, 3]) - direction))     # bow downstream
        if not (np.all(err[:3] <= TOL[:3]) and along < 0.6):
            bad.append((direction, err, along))
    assert not bad, bad


def test_pushed_out_of_station_keeping_the_legs_are_planned_again():
    """A run of the perturbed sweep: the weathervane's late turn in a weak current moved the
    goal 0.7 m, station keeping ended, and at rest abeam of the line no tilt brought the
    vehicle back; it drifted 4 m off with the current. Beyond d_wp_min / 2 the legs are now
    planned again, to the weathervaned line, and it ends on the target."""
    plant = {'vehicle.m': 18.0494, 'vehicle.I_z': 1.3144, 'vehicle.Y_v_dot': -0.7839,
             'vehicle.N_r_dot': -1.7494, 'vehicle.X_u': 7.5787, 'vehicle.Y_v': 0.077,
             'vehicle.N_r': -13.9282, 'current.speed': 0.0162, 'current.direction': 1.9594}
    target = [10.7227, 6.1901, -4.0810, 0.4897]
    cfg = run_config('case1', overrides={
        'controller': {'guidance.track_keep': 0.0},
        'plant': plant, 'trajectory': {'case': 'setpoint', 'setpoint': target}})
    err = _window_error(cfg, 400.0, target)
    assert np.all(err[:3] <= TOL[:3]), err
