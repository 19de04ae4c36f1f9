"""Contract conversions of pwc_msgs_py.frames: wrap (eq. 98, Table 7), ENU/NED, FLU/FRD, quaternions."""
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from pwc_msgs_py import frames

angles = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False)
small = st.floats(min_value=-1e4, max_value=1e4, allow_nan=False)


@given(angles)
def test_wrap_is_in_half_open_interval_and_same_angle(a):
    w = frames.wrap_angle(a)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)


def test_wrap_boundaries():
    assert frames.wrap_angle(math.pi) == -math.pi
    assert frames.wrap_angle(-math.pi) == -math.pi
    assert frames.wrap_angle(3 * math.pi) == -math.pi
    assert frames.wrap_angle(0.0) == 0.0
    arr = frames.wrap_angle(np.array([math.pi, -math.pi, 2 * math.pi, 0.5]))
    assert np.allclose(arr, [-math.pi, -math.pi, 0.0, 0.5])


@pytest.mark.parametrize('heading, reference, error_deg', [
    # Thesis Table 7, degrees: the wrapped error has the magnitude of the short turn and its sign
    (0, 135, 135), (135, -135, 90), (0, -135, -135), (-135, 135, -90), (0, 35, 35), (35, 135, 100),
])
def test_heading_error_table7(heading, reference, error_deg):
    e = frames.heading_error(math.radians(reference), math.radians(heading))
    assert math.degrees(e) == pytest.approx(error_deg)


@given(small, small, small)
def test_enu_ned_round_trip(x, y, z):
    n, e, d = frames.enu_to_ned(x, y, z)
    assert (n, e, d) == (y, x, -z)
    assert frames.ned_to_enu(n, e, d) == (x, y, z)


@given(small, small, small)
def test_flu_frd_round_trip(x, y, z):
    assert frames.frd_to_flu(*frames.flu_to_frd(x, y, z)) == (x, y, z)


@given(angles)
def test_yaw_enu_ned_round_trip(yaw):
    y2 = frames.ned_yaw_to_enu_yaw(frames.enu_yaw_to_ned_yaw(yaw))
    assert math.isclose(frames.wrap_angle(y2 - yaw), 0.0, abs_tol=1e-9) or \
        math.isclose(abs(frames.wrap_angle(y2 - yaw)), 2 * math.pi, abs_tol=1e-9)


def test_yaw_conversion_known_values():
    assert frames.enu_yaw_to_ned_yaw(0.0) == pytest.approx(math.pi / 2)   # East
    assert frames.enu_yaw_to_ned_yaw(math.pi / 2) == pytest.approx(0.0)   # North
    assert frames.enu_yaw_to_ned_yaw(-math.pi / 2) == -math.pi            # South, wrapped


@given(st.floats(-3.0, 3.0), st.floats(-1.5, 1.5), angles)
def test_euler_ned_enu_round_trip(roll, pitch, yaw):
    r, p, y = frames.euler_enu_to_ned(*frames.euler_ned_to_enu(roll, pitch, yaw))
    assert r == roll and p == pytest.approx(pitch)
    assert math.isclose(math.cos(y), math.cos(yaw), abs_tol=1e-9)
    assert math.isclose(math.sin(y), math.sin(yaw), abs_tol=1e-9)


@given(st.floats(-3.1, 3.1), st.floats(-1.55, 1.55), st.floats(-3.1, 3.1))
def test_quaternion_round_trip(roll, pitch, yaw):
    q = frames.quaternion_from_euler(roll, pitch, yaw)
    assert math.isclose(sum(c * c for c in q), 1.0, rel_tol=1e-12)
    r, p, y = frames.euler_from_quaternion(*q)
    # compare as rotations (Euler is singular only at |pitch| = pi/2, excluded)
    assert math.isclose(p, pitch, abs_tol=1e-7)
    assert math.isclose(frames.wrap_angle(r - roll), 0.0, abs_tol=1e-7) or \
        math.isclose(abs(frames.wrap_angle(r - roll)), 2 * math.pi, abs_tol=1e-7)
    assert math.isclose(math.sin(y - yaw), 0.0, abs_tol=1e-7) and math.cos(y - yaw) > 0


def test_quaternion_yaw_of_heading_north():
    q = frames.quaternion_from_euler(0.0, 0.0, math.pi / 2)
    assert q == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))
    assert frames.yaw_from_quaternion(*q) == pytest.approx(math.pi / 2)


def test_zero_quaternion_refused():
    with pytest.raises(ValueError):
        frames.euler_from_quaternion(0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError):
        frames.euler_from_quaternion(float('nan'), 0.0, 0.0, 1.0)


@given(st.floats(-0.5, 0.5))
def test_steer_sign_topic_to_model(steer):
    # topic: positive turns to port (ENU yaw rate > 0); model: positive turns to starboard (NED r > 0)
    assert frames.steer_topic_to_model(steer) == -steer
    assert frames.steer_model_to_topic(frames.steer_topic_to_model(steer)) == steer


def test_twist_frd_flu_for_a_port_turn():
    # a craft turning to port: ENU yaw rate r_flu > 0 is NED r_frd < 0
    p, q, r = frames.flu_to_frd(0.0, 0.0, 0.3)
    assert r == -0.3


def test_is_fresh_refuses_old_and_future_stamps():
    assert frames.is_fresh(9.8, 10.0, 0.5)
    assert not frames.is_fresh(9.0, 10.0, 0.5)          # old
    assert not frames.is_fresh(200.0, 10.0, 0.5)        # from the future: a clock that went back
    assert frames.is_fresh(10.3, 10.0, 0.5)             # a little ahead (clock granularity)
    assert not frames.is_fresh(None, 10.0, 0.5)
