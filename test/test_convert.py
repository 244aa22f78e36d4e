"""Message conversions: yaw <-> quaternion, and state round trips through messages."""
import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from auv_afhsmc.core.control import STATE_FIELDS
from auv_afhsmc.ros import convert


@pytest.mark.parametrize('psi', [0.0, 0.6, -2.5, math.pi, 3.0 * math.pi / 4])
def test_yaw_quaternion_round_trip(psi):
    q = convert.yaw_to_quaternion(psi)
    assert sum(c * c for c in q) == pytest.approx(1.0)
    back = convert.quaternion_to_yaw(*q)
    assert math.isclose(math.remainder(back - psi, 2 * math.pi), 0.0, abs_tol=1e-12)
    assert -math.pi < back <= math.pi


def test_state_messages_round_trip_through_cdr():
    eta, nu, w = np.array([11.0, 8.0, -5.0, 0.6]), np.array([0.5, -0.1, 0.2, 0.05]), \
        np.array([40.0, 0.0, -3.0, 1.5])
    pose = deserialize_message(serialize_message(convert.pose_msg(12.34, eta)),
                               type(convert.pose_msg(0, eta)))
    assert np.allclose(convert.pose_from_msg(pose), eta)
    assert convert.from_time(pose.header.stamp) == pytest.approx(12.34)
    assert pose.header.frame_id == 'odom'
    assert np.allclose(convert.twist_from_msg(convert.twist_msg(0, nu)), nu)
    assert np.allclose(convert.wrench_from_msg(convert.wrench_msg(0, w)), w)
    odom = convert.odom_msg(1.0, eta, nu)
    assert odom.child_frame_id == 'base_link' and odom.twist.twist.angular.z == nu[3]
    st = convert.state_msg(np.arange(len(STATE_FIELDS)))
    assert st.layout.dim[0].label.split(',') == list(STATE_FIELDS)


def test_a_message_refilled_in_place_equals_a_new_one():
    """The nodes reuse their messages every period (convert.stamped)."""
    eta, nu = [1.0, -2.0, -3.0, 2.5], [0.3, -0.1, 0.05, -0.2]
    for build in (lambda t, out=None: convert.pose_msg(t, eta, out=out),
                  lambda t, out=None: convert.twist_msg(t, nu, out=out),
                  lambda t, out=None: convert.wrench_msg(t, nu, out=out),
                  lambda t, out=None: convert.odom_msg(t, eta, nu, out=out),
                  lambda t, out=None: convert.state_msg(range(len(STATE_FIELDS)), out=out)):
        old = build(0.5)
        again = build(12.25, out=old)
        assert again is old and again == build(12.25)
