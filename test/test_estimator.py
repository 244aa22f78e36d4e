"""The navigation sensors and the EKF (core.sensors, core.estimator): consistency over seeds,
late and bad measurements, a DVL outage, and the estimator node in the lockstep graph."""
import math
import os

import numpy as np
import pytest
from scipy.stats import chi2

from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.estimator import Estimator, LATE, REFUSED, TOPIC
from auv_afhsmc.core.plant import Plant
from auv_afhsmc.core.sensors import Measurement
from auv_afhsmc.core.simulation import simulate

CASE1 = np.array([11.0, 8.0, -5.0, 0.6])


def _config(seed=0, plant=None, on_estimate=True, vehicle=None):
    over = {'plant': {'seed': seed, 'sensors.enabled': True, **(plant or {})}}
    if on_estimate:
        over['controller'] = {'state_topic': TOPIC}
    return run_config('case1', overrides=over, vehicle=vehicle)


def _errors(r):
    e = r.estimate[:, :4] - r.eta
    e[:, 3] = (e[:, 3] + np.pi) % (2 * np.pi) - np.pi
    return e


def test_the_estimate_is_consistent_over_seeds():
    """The mean NEES of x, y, z, psi over 16 seeds lies inside the two-sided 95 % chi-square
    bounds of 64 degrees of freedom (its diagonal form: the recorded std; the full form is
    in scripts/estimation_table.py), averaged over 5-30 s of case 1 on the estimate; and the
    seeds' average stays inside the bounds at 80 % of the instants or more."""
    seeds, per = 16, []
    for seed in range(seeds):
        r = simulate(_config(seed), 30.0)
        e, sd = _errors(r), r.estimate[:, 4:]
        keep = r.t >= 5.0
        per.append(np.sum((e[keep] / sd[keep]) ** 2, axis=1))
    avg = np.mean(per, axis=0)
    lo, hi = chi2.ppf(0.025, 4 * seeds) / seeds, chi2.ppf(0.975, 4 * seeds) / seeds
    assert lo <= avg.mean() <= hi, (avg.mean(), lo, hi)
    assert np.mean((avg >= lo) & (avg <= hi)) >= 0.8, np.mean((avg >= lo) & (avg <= hi))


def _feed(est, items, t_end, dt=0.01):
    """Advance ``est`` on the grid to t_end, giving each (deliver time, measurement) when due
    and a zero command every step."""
    items = sorted(items, key=lambda i: i[0])
    for k in range(int(round(t_end / dt)) + 1):
        t = k * dt
        while items and items[0][0] <= t + 1e-9:
            est.measure(items.pop(0)[1])
        est.advance(t)
        est.command(t, np.zeros(4))
    return est


def _samples(seed=3, t_end=4.0):
    rng = np.random.default_rng(seed)
    out = []
    for k in range(int(t_end * 100) + 1):
        t = k * 0.01
        out.append((t, Measurement('imu', t, t, np.array([0.2 + 0.01 * rng.standard_normal(),
                                                          0.0, 0.0, 0.0, 9.8]),
                                   np.array([1e-4, 4e-6, 1e-3, 1e-3, 1e-3]))))
        if k % 20 == 0:
            out.append((t, Measurement('dvl', t, t, 0.01 * rng.standard_normal(3),
                                       np.full(3, 1e-4))))
        if k % 100 == 0:
            out.append((t, Measurement('usbl', t, t, np.array([1.0, 2.0, -3.0]) +
                                       0.5 * rng.standard_normal(3), np.full(3, 0.25))))
    return out


def test_a_late_fix_is_fused_at_its_stamp():
    """A USBL fix that arrives 1 s after its stamp leaves the estimate exactly where the same
    fix on time does, once the filter is past the arrival."""
    items = _samples()
    on_time = _feed(Estimator(), list(items), 4.0)
    late = [(d + 1.0 if m.kind == 'usbl' and m.stamp == 2.0 else d, m) for d, m in items]
    delayed = Estimator()
    _feed(delayed, late, 4.0)
    assert delayed.counts['usbl'][LATE] == 1
    np.testing.assert_allclose(delayed.s, on_time.s, atol=1e-9)
    np.testing.assert_allclose(delayed.P, on_time.P, atol=1e-12)
    # and it did change the estimate: without that fix the estimate is another
    without = _feed(Estimator(), [(d, m) for d, m in items
                                  if not (m.kind == 'usbl' and m.stamp == 2.0)], 4.0)
    assert np.abs(without.s[:2] - on_time.s[:2]).max() > 1e-4


def test_nan_and_negative_variances_are_refused_before_the_filter():
    est = _feed(Estimator(), _samples(t_end=1.0), 1.0)
    s, P = est.s.copy(), est.P.copy()
    for z, var in ((np.array([np.nan, 0.0, 0.0]), np.full(3, 1e-4)),
                   (np.zeros(3), np.array([1e-4, -1.0, 1e-4])),
                   (np.array([np.inf, 0.0, 0.0]), np.full(3, 1e-4))):
        assert est.measure(Measurement('dvl', 1.0, 1.0, z, var)) == REFUSED
    est.advance(1.0)
    assert est.counts['dvl'][REFUSED] == 3
    np.testing.assert_array_equal(est.s, s)
    np.testing.assert_array_equal(est.P, P)
    with pytest.raises(ValueError):
        est.measure(Measurement('sonar', 1.0, 1.0, np.zeros(1), np.ones(1)))


def test_a_20_m_outlier_fix_is_rejected():
    """A fix thrown 20 m off at t = 20 s is rejected by the gate: the estimate does not jump
    (largest step of the position estimate near it under 5 cm)."""
    r = simulate(_config(plant={'sensors.usbl.outlier_at': 20.0}), 24.0)
    assert r.estimator_counts['usbl']['rejected'] >= 1
    near = (r.t > 19.5) & (r.t < 24.0)
    steps = np.abs(np.diff(r.estimate[near, :2], axis=0)).max()
    assert steps < 0.05, steps
    assert np.abs(_errors(r)[near, :2]).max() < 0.5


def test_twenty_seconds_without_dvl_and_back():
    """Bottom lock lost from 40 to 60 s of case 1 (on the estimate): the true position stays
    within 0.5 m of the estimate's and of the set-point's course, and the estimate is back
    within 0.15 m by 80 s."""
    r = simulate(_config(plant={'sensors.dvl.outage': [40.0, 60.0]}), 90.0)
    e = _errors(r)
    out = (r.t >= 40.0) & (r.t <= 60.0)
    assert np.abs(e[out, :3]).max() < 0.5
    assert np.abs(r.eta[out, :2] - CASE1[:2]).max() < 0.5
    assert np.abs(e[r.t >= 80.0, :3]).max() < 0.15


def test_a_torpedo_at_rest_on_the_estimate_takes_no_current_from_its_own_commands():
    """REMUS 100, case 1 on the estimate, seed 4: at rest its line guidance estimated a
    current from the commands' few mN (its quadratic-only drag puts cm/s behind them), turned
    the bow upstream and ended 3.1 rad off psi_d. The force the surge speed's uncertainty
    hides counts as none: from its arrival on, neither the heading reference nor the bow
    leaves psi_d by 0.1 rad."""
    from auv_afhsmc.core.control import FIELD_INDEX
    r = simulate(_config(seed=4, vehicle='remus100'), 180.0)
    after = r.t >= 60.0
    for psi in (r.diagnostics[after, FIELD_INDEX['psi_ref']], r.eta[after, 3]):
        off = (psi - r.eta_d[after, 3] + np.pi) % (2 * np.pi) - np.pi
        assert np.abs(off).max() <= 0.1


def test_the_filter_estimates_a_current_and_stays_consistent_in_it(monkeypatch):
    """A 0.1 m/s current towards 1 rad, the controller on the truth. Without the current in
    its state the model's still-water speed under the thrust that holds the vehicle
    contradicted the DVL: the filter, trusting its model, drifted 13 m in 200 s while its
    covariance claimed 7 cm. With it, the estimate stays within 0.3 m and mostly inside its
    3 sigma, and it finds the current."""
    cfg = _config(plant={'current.speed': 0.1, 'current.direction': 1.0}, on_estimate=False)
    est = {}
    from auv_afhsmc.core import simulation

    class Keep(Estimator):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            est['filter'] = self

    monkeypatch.setattr(simulation, 'Estimator', Keep)
    r = simulate(cfg, 150.0)
    e = _errors(r)
    late = r.t >= 20.0
    assert np.abs(e[late, :2]).max() < 0.3
    inside = np.abs(e[late, :2]) <= 3.0 * r.estimate[late, 4:6]
    assert inside.mean() > 0.9
    c, sd = est['filter'].current
    np.testing.assert_allclose(c, [0.1 * math.cos(1.0), 0.1 * math.sin(1.0)], atol=0.02)
    assert sd.max() < 0.02


def test_the_sensors_draw_from_their_own_stream():
    """Switching the sensors on leaves the plant's own random processes as they were: the
    truth of a run on the true state is the same with and without them."""
    base = run_config('case1', overrides={'plant': {'seed': 4, 'noise.position_std': 0.01}})
    a = simulate(base, 3.0, compiled=False)
    b = simulate(_config(4, {'noise.position_std': 0.01}, on_estimate=False), 3.0)
    np.testing.assert_array_equal(a.eta, b.eta)
    assert b.estimate is not None and a.estimate is None


def test_pressure_gives_depth():
    plant = Plant({'sensors.enabled': True, 'initial_pose': [0.0, 0.0, -7.0, 0.0],
                   'sensors.depth.std': 0.0})
    depth = [m for m in plant.measure() if m.kind == 'depth'][0]
    assert math.isclose(depth.z[0], 101325.0 + 1025.0 * 9.80665 * 7.0)


def test_the_estimator_node_in_the_lockstep_graph(tmp_path):
    """bringup with the sensors: the estimator node's odometry, with its covariance, is the
    controller's state; the recording keeps the truth and the estimate, which stays inside
    its own 3 sigma and near the headless run's."""
    from auv_afhsmc import bringup
    from auv_afhsmc.report import load_run, metrics_of
    env = dict(os.environ, ROS_DOMAIN_ID=str(150 + (os.getpid() + 41) % 80))
    config = _config()
    config['plant']['mode'] = 'lockstep'
    out = str(tmp_path / 'est.mcap')
    codes = bringup.run(config, 12.0, out, env=env)
    assert all(c in (0, -2) for c in codes.values()), codes
    from auv_afhsmc.core.bag import read_bag
    topics = read_bag(out).topics
    for rel in ('estimate/odom', 'imu/data', 'dvl/twist', 'depth/pressure', 'gnss/pose',
                'usbl/pose', 'pose', 'odom'):
        assert f'/auv/{rel}' in topics, rel
    run = load_run(out)
    res = metrics_of(run)
    assert res['estimate_samples'] > 1000
    assert min(res['estimate_within_3sigma'].values()) > 0.95, res['estimate_within_3sigma']
    te, est = run['estimate/odom']
    head = simulate(config, 12.0)
    k = np.round(te * 100).astype(int)
    late = (te > 3.0) & (k < len(head.t))
    d = np.abs(est[late, :3] - head.estimate[k[late], :3]).max()
    print(f'graph against headless estimate: {d:.4f} m at most')
    assert d < 0.05, d


def test_the_estimator_node_refuses_nan_with_a_diagnostic():
    """Over DDS: an estimator node fed IMU samples publishes an estimate for each; a DVL
    sample with NaN is refused (counted, WARN on /diagnostics naming it) and the estimate
    goes on, finite."""
    import subprocess
    import sys
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from nav_msgs.msg import Odometry
    from auv_afhsmc.ros import convert
    from auv_afhsmc.ros.graph import SENSOR_TOPICS
    from procs import ros_tester, spin_until, stop
    domain = 150 + (os.getpid() + 43) % 80
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    proc = subprocess.Popen([sys.executable, '-m', 'auv_afhsmc.ros.estimator_node'], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        with ros_tester(domain, 'estimator_tester') as node:
            pubs = {k: node.create_publisher(cls, '/auv/' + topic, qos)
                    for k, (topic, cls, qos) in SENSOR_TOPICS.items()}
            odoms, diags = [], []
            node.create_subscription(Odometry, '/auv/estimate/odom', odoms.append, 100)
            node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 10)
            spin_until(node, lambda: pubs['imu'].get_subscription_count() > 0 and
                       pubs['dvl'].get_subscription_count() > 0, 30, 'the estimator')
            k = [0]

            def imu():
                t = 0.01 * k[0]
                k[0] += 1
                pubs['imu'].publish(convert.measurement_msg(Measurement(
                    'imu', t, t, np.array([0.3, 0.0, 0.0, 0.0, 9.8]),
                    np.array([1e-4, 4e-6, 1e-3, 1e-3, 1e-3]))))
            for _ in range(5):
                imu()
            spin_until(node, lambda: len(odoms) >= 5, 30, 'five estimates')
            bad = Measurement('dvl', 0.05, 0.05, np.array([np.nan, 0.0, 0.0]), np.full(3, 1e-4))
            pubs['dvl'].publish(convert.measurement_msg(bad))
            for _ in range(5):
                imu()

            def refused():
                for a in diags:
                    for s in a.status:
                        if s.name.startswith('auv/estimator') and \
                                s.level == DiagnosticStatus.WARN and \
                                'refused' in s.message and 'dvl' in s.message:
                            return s
                return None
            spin_until(node, lambda: refused() is not None and len(odoms) >= 10, 30,
                       'the refusal on /diagnostics')
            values = {v.key: v.value for v in refused().values}
            assert values['dvl fused/late/rejected/refused'] == '0/0/0/1'
            eta, nu = convert.odom_from_msg(odoms[-1])
            assert convert.finite(eta, nu)
            assert abs(eta[3] - 0.3) < 0.05
    finally:
        stop(proc)


def test_the_uncertainty_band_shrinks_the_errors_and_zeroes_them_inside():
    from auv_afhsmc.core.rest import uncertainty_band
    eta_d = np.array([1.0, 2.0, -3.0, 3.1])
    r = np.array([0.1, 0.05, 0.02, 0.01])
    inside = uncertainty_band(np.array([1.06, 2.06, -3.01, -3.18]), eta_d, r)
    np.testing.assert_allclose(inside, eta_d)         # heading across the wrap: 0.0032 rad
    out = uncertainty_band(np.array([1.3, 2.4, -3.1, 3.0]), eta_d, r)
    e = out - eta_d
    assert math.isclose(math.hypot(e[0], e[1]), 0.5 - 0.1)      # horizontal: one vector
    np.testing.assert_allclose(e[:2] / np.linalg.norm(e[:2]), [0.6, 0.8])
    np.testing.assert_allclose(e[2:], [-0.08, -0.09], atol=1e-12)
    eta = np.array([1.3, 2.4, -3.1, 3.0])
    uncertainty_band(eta, eta_d, r)
    np.testing.assert_array_equal(eta, [1.3, 2.4, -3.1, 3.0])   # the caller's array kept


def test_an_odometry_covariance_gives_the_controller_its_std():
    from nav_msgs.msg import Odometry
    from auv_afhsmc.ros import convert
    m = Odometry()
    assert convert.state_std(m) is None                 # the plant's truth: no covariance
    P = np.diag([0.04, 0.09, 0.0001, 0.0004, 1e-4, 4e-6, 1e-6, 9e-6, 1e-4])
    convert.odom_covariance(m, P)
    np.testing.assert_allclose(convert.state_std(m),
                               [0.2, 0.3, 0.01, 0.02, 0.01, 0.002, 0.001, 0.003])
    m.twist.covariance[0] = float('nan')                # a twist without it: 0 there
    np.testing.assert_allclose(convert.state_std(m)[4:], [0.0, 0.002, 0.001, 0.003])
    m.pose.covariance[0] = float('nan')
    assert convert.state_std(m) is None


def test_a_sample_of_the_first_step_that_comes_late_is_taken_at_once():
    """The start: a GNSS fix of t = 0 that comes after the IMU sample of t = 0 (a lockstep
    graph whose topics match one by one) gives the estimate the headless run has, not one
    that takes it in over output_tau."""
    imu = Measurement('imu', 0.0, 0.0, np.array([0.3, 0.0, 0.0, 0.0, 9.8]),
                      np.array([1e-4, 4e-6, 1e-3, 1e-3, 1e-3]))
    fix = Measurement('gnss', 0.0, 0.0, np.array([-0.6, -0.6, 0.0]), np.array([1.0, 1.0, 2.0]))
    together, late = Estimator(), Estimator()
    together.measure(imu)
    together.measure(fix)
    together.advance(0.0)
    late.measure(imu)
    late.advance(0.0)
    assert late.measure(fix) == LATE
    late.advance(0.0)
    np.testing.assert_allclose(late.estimate()[0], together.estimate()[0], atol=1e-12)
    assert together.estimate()[0][0] < -0.5
