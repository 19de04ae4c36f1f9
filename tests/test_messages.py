"""Builders and parsers of pwc_msgs_py.messages round-trip the contract's messages."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from pwc_msgs_py import messages as m

fin = st.floats(-1e4, 1e4, allow_nan=False)


@settings(max_examples=60)
@given(st.floats(0, 1e6), fin, fin, st.floats(-3.0, 3.0), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1),
       fin, fin, fin)
def test_odometry_round_trip(t, x, y, roll, pitch, yaw, u, v, r):
    s = m.CraftState(t, x, y, 0.1, roll, pitch, yaw, u, v, 0.0, 0.01, -0.02, r)
    back = m.state_from_odometry(m.odometry(s))
    assert back.t == pytest.approx(t, abs=1e-9)
    assert (back.x, back.y, back.u, back.v, back.r) == (x, y, u, v, r)
    assert back.pitch == pytest.approx(pitch, abs=1e-7)
    assert math.sin(back.yaw - yaw) == pytest.approx(0.0, abs=1e-7)
    assert math.sin(back.roll - roll) == pytest.approx(0.0, abs=1e-7)


def test_odometry_frames():
    msg = m.odometry(m.CraftState(1.5, 0, 0))
    assert msg.header.frame_id == 'map' and msg.child_frame_id == 'base_link'
    assert msg.header.stamp.sec == 1 and msg.header.stamp.nanosec == 500_000_000


def test_odometry_nan_refused():
    msg = m.odometry(m.CraftState(0, 0, 0))
    msg.pose.pose.position.x = float('nan')
    with pytest.raises(ValueError):
        m.state_from_odometry(msg)


@given(st.floats(0, 1e6), st.floats(-90, 90), st.floats(-180, 180), st.floats(0.1, 10))
def test_navsatfix_round_trip(t, lat, lon, sigma):
    f = m.parse_navsatfix(m.navsatfix(t, lat, lon, 2.0, sigma=sigma))
    assert (f.lat, f.lon, f.alt, f.status) == (lat, lon, 2.0, m.STATUS_FIX)
    assert f.horizontal_variance == pytest.approx(sigma ** 2)
    assert f.t == pytest.approx(t, abs=1e-9)


def test_navsatfix_unknown_covariance():
    f = m.parse_navsatfix(m.navsatfix(0.0, 57.6, 11.6))
    assert f.horizontal_variance is None


@given(st.floats(0, 1e6), fin, fin, st.floats(-3.1, 3.1))
def test_pose_round_trip(t, x, y, yaw):
    t2, x2, y2, yaw2 = m.parse_pose_stamped(m.pose_stamped(t, x, y, yaw))
    assert (x2, y2) == (x, y) and math.sin(yaw2 - yaw) == pytest.approx(0, abs=1e-7)


def test_twist_round_trip_and_nan():
    assert m.parse_twist_stamped(m.twist_stamped(2.0, 1.0, -2.0)) == (2.0, 1.0, -2.0)
    bad = m.twist_stamped(2.0, float('inf'), 0.0)
    with pytest.raises(ValueError):
        m.parse_twist_stamped(bad)


@given(st.floats(0, 4e9))
def test_stamp_round_trip(t):
    assert m.seconds_from_stamp(m.stamp_from_seconds(t)) == pytest.approx(t, abs=1e-9 + 1e-15 * t)


def test_scalar_messages():
    from pwc_msgs_py.topics import SeaMode
    assert m.float64(3).data == 3.0
    assert m.boolean(1).data is True
    assert m.string(SeaMode.BEAM).data == 'beam'
