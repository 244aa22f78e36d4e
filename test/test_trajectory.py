"""The set-point generator: the paper's cases and a waypoint list."""
import math

import numpy as np
import pytest

from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.simulation import simulate
from auv_afhsmc.core.trajectory import extrapolate, HOLD_HORIZON, PREVIEW, ReferenceBuffer, \
    Trajectory

WPS = [6.0, 0.0, -2.0, 0.0, 6.0, 6.0, -2.0, 1.57]


def test_case2_reference_and_its_rate_agree():
    tr = Trajectory({'case': 'case2'})
    (p0, v0), (p1, _) = tr.reference(100.0), tr.reference(100.01)
    assert p0[2] == -10.0 and p0[3] == 0.0
    assert np.allclose((p1 - p0) / 0.01, v0, atol=1e-5)
    assert p0[0] == pytest.approx(3.0 * math.sin(1.0))
    assert p0[1] == pytest.approx(2.0 * math.cos(1.0))


def test_a_held_moving_set_point_is_carried_forward_by_its_rate():
    """Between two 20 Hz messages (and a little before one) the first-order hold keeps case 2
    within a micrometre of the exact reference; the heading wraps; beyond HOLD_HORIZON the
    set-point is held as it came."""
    tr = Trajectory({'case': 'case2'})
    p0, v0 = tr.reference(100.0)
    for age in (-0.01, 0.01, 0.03, 0.05):
        exact = tr.reference(100.0 + age)[0]
        assert np.max(np.abs(extrapolate(p0, v0, age) - exact)) < 1e-6, age
        assert np.max(np.abs(p0 - exact)) > 1e-4 * abs(age) / 0.01   # held, it would lag
    turn = extrapolate(np.array([0.0, 0.0, 0.0, 3.1]), np.array([0.0, 0.0, 0.0, 1.0]), 0.1)
    assert turn[3] == pytest.approx(3.2 - 2.0 * math.pi)
    assert np.array_equal(extrapolate(p0, v0, 2.0 * HOLD_HORIZON), p0)
    # a fixed set-point comes back bit for bit (atan2(sin, cos) does not always)
    fixed = np.array([10.7227, 6.1901, -4.0810, 0.4897])
    assert np.array_equal(extrapolate(fixed, np.zeros(4), 0.03), fixed)


def test_waypoints_advance_only_when_the_vehicle_is_near_and_stop_at_the_last():
    tr = Trajectory({'case': 'waypoints', 'waypoints': WPS, 'waypoint_radius': 0.5})
    far, first, second = np.zeros(4), np.array(WPS[:4]), np.array(WPS[4:])
    assert np.array_equal(tr.reference(0.0, far)[0], first)
    assert np.array_equal(tr.reference(1.0, far)[0], first)
    assert np.array_equal(tr.reference(2.0, first + [0.3, 0.0, 0.0, 0.0])[0], second)
    assert np.array_equal(tr.reference(3.0, second)[0], second)     # the last one holds
    assert not np.any(tr.reference(4.0, far)[1])                     # fixed set-points


def test_waypoints_not_a_multiple_of_four_are_refused():
    with pytest.raises(ValueError, match='4 values per waypoint'):
        Trajectory({'case': 'waypoints', 'waypoints': WPS[:6]})


def test_a_waypoint_mission_is_flown_to_its_last_waypoint():
    """Through the first waypoint and to the second, a 90 degree turn away, within the switch
    radius of each."""
    cfg = run_config('case1', overrides={'trajectory': {
        'case': 'waypoints', 'waypoints': WPS, 'waypoint_radius': 0.5}})
    r = simulate(cfg, 150.0)
    passed_first = np.min(np.linalg.norm(r.eta[:, :3] - WPS[:3], axis=1))
    assert passed_first < 0.5
    e = r.eta[-1] - WPS[4:]
    assert np.hypot(e[0], e[1]) < 0.5 and abs(e[2]) < 0.02, e


def test_the_trajectory_node_listens_to_the_pose_only_for_waypoints():
    """Every subscription wakes the node for each message: pose (100 Hz) only when a waypoint
    list needs the vehicle's position."""
    import os

    import rclpy
    from rclpy.parameter import Parameter

    from auv_afhsmc.ros.trajectory_node import TrajectoryNode
    rclpy.init(domain_id=40 + os.getpid() % 50)
    node = TrajectoryNode()
    try:
        def listeners():
            return [i.node_name for i in node.get_subscriptions_info_by_topic('/auv/pose')]
        assert node.pose_sub is None and 'trajectory' not in listeners()
        res = node.set_parameters_atomically([
            Parameter('waypoints', Parameter.Type.DOUBLE_ARRAY, WPS),
            Parameter('case', Parameter.Type.STRING, 'waypoints')])
        assert res.successful, res.reason
        assert node.pose_sub is not None and 'trajectory' in listeners()
        assert node.set_parameters([Parameter('case', Parameter.Type.STRING, 'case1')])[0] \
            .successful
        assert node.pose_sub is None and 'trajectory' not in listeners()
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def test_the_reference_buffer_gives_the_sample_due_at_a_states_time():
    """A sample sent ahead is used from its stamp on, with the rate of its own stamp, whatever
    came first; one stamped beyond HOLD_HORIZON ahead is due at once; a jump back keeps the
    set-point in use."""
    buf = ReferenceBuffer()
    assert not buf
    buf.add_pose(0.0, [1.0, 0, 0, 0])
    buf.add_pose(0.05, [2.0, 0, 0, 0])          # sent a period ahead
    assert buf and not buf.has_rate
    buf.add_rate(0.05, [0.2, 0, 0, 0])          # its rate came before the rate of stamp 0
    assert buf.has_rate
    buf.add_rate(0.0, [0.1, 0, 0, 0])
    for t, (stamp, x, rate) in ((0.0, (0.0, 1.0, 0.1)), (0.04, (0.0, 1.0, 0.1)),
                                (0.05, (0.05, 2.0, 0.2)), (0.07, (0.05, 2.0, 0.2))):
        s, eta_d, eta_d_dot = buf.due(t)
        assert (s, eta_d[0], eta_d_dot[0]) == (stamp, x, rate), t
    # the first sample of a clock a little ahead: the newest, as nothing else is there
    only = ReferenceBuffer()
    only.add_pose(0.3, [3.0, 0, 0, 0])
    assert only.due(0.0)[0] == 0.3 and not np.any(only.due(0.0)[2])
    # a clock of its own (a wall-clock stamp on a sim-time graph): due at once
    buf.add_pose(0.05 + 2 * HOLD_HORIZON, [4.0, 0, 0, 0])
    assert buf.due(0.06)[1][0] == 4.0
    buf.add_pose(0.07, [5.0, 0, 0, 0])           # a sample within the horizon replaces it
    assert buf.due(0.07)[1][0] == 5.0 and buf.due(0.065)[1][0] == 4.0
    # a new run (the time went back from 5.05 s to 0): the set-point in use, stamped then
    old = ReferenceBuffer()
    for stamp, x in ((5.0, 1.0), (5.05, 2.0), (5.1, 3.0)):
        old.add_pose(stamp, [x, 0, 0, 0])
        old.add_rate(stamp, [x / 10, 0, 0, 0])
    old.restart(0.0, 5.05)
    s, eta_d, eta_d_dot = old.due(0.0)
    assert (s, eta_d[0], eta_d_dot[0]) == (0.0, 2.0, 0.2) and len(old.poses) == 1
    # ... unless the new timeline's samples came first: they are kept, the old ones dropped
    old.add_pose(6.0, [9.0, 0, 0, 0])
    for stamp, x in ((0.0, 4.0), (0.05, 5.0)):
        old.add_pose(stamp, [x, 0, 0, 0])
    old.restart(0.0, 6.0)
    assert [s for s, _ in old.poses] == [0.0, 0.0, 0.05] and old.due(0.0)[1][0] == 4.0


def test_the_trajectory_node_sends_a_time_reference_a_period_ahead():
    """Case 2 at 20 Hz: each sample once, stamped on the grid k / rate, received up to
    PREVIEW before its time."""
    import os
    import time

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from auv_afhsmc.ros import convert
    from auv_afhsmc.ros.graph import TOPICS
    from auv_afhsmc.ros.trajectory_node import TrajectoryNode
    rclpy.init(domain_id=100 + os.getpid() % 50)
    got = []
    node = None
    try:
        listener = rclpy.create_node('listener', namespace='auv')
        listener.create_subscription(
            TOPICS['setpoint'][0], 'setpoint',
            lambda m: got.append((convert.from_time(m.header.stamp), time.time())),
            TOPICS['setpoint'][1])
        node = TrajectoryNode(parameter_overrides=[
            Parameter('case', Parameter.Type.STRING, 'case2')])
        ex = SingleThreadedExecutor()
        for n in (node, listener):
            ex.add_node(n)
        end = time.monotonic() + 30.0
        while len(got) < 12 and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        assert len(got) >= 12, got
        stamps = np.array([g[0] for g in got])
        ahead = np.array([g[0] - g[1] for g in got])
        assert np.allclose(stamps / 0.05, np.round(stamps / 0.05), atol=1e-4), stamps
        assert np.allclose(np.diff(stamps), 0.05, atol=1e-4), stamps
        assert PREVIEW / 2 < np.max(ahead) < PREVIEW + 0.01, ahead
        listener.destroy_node()
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
