"""Heading PID: short-way turns (Table 7), saturation, anti-windup, failsafes, closed loop on Nomoto."""
import math

import pytest

from pwc_autopilot_ros.control.heading import HeadingController, HeadingControllerParams, SteerReason
from pwc_autopilot_ros.control.pole_placement import nomoto_at

D = math.radians
LIMIT = D(24.0)


def _step(c, t, ref, yaw, r=0.0, u=5.0, **kw):
    return c.step(t, ref, t, yaw, r, u, t, **kw)


@pytest.mark.parametrize('heading,ref,expected_sign', [
    # Table 7 (thesis: NED, "right" = starboard); mirrored into ENU, positive = port
    (0, 135, +1), (135, -135, +1), (0, -135, -1), (-135, 135, -1), (0, 35, +1), (35, 135, +1),
    (179, -179, +1), (-179, 179, -1),
])
def test_table7_wrap_cases_steer_the_short_way(heading, ref, expected_sign):
    out = _step(HeadingController(), 0.0, D(ref), D(heading))
    assert math.copysign(1.0, out.steer) == expected_sign
    assert abs(out.error) <= math.pi


def test_steer_never_beyond_limit_and_derivative_on_measured_rate():
    c = HeadingController()
    out = _step(c, 0.0, D(90), 0.0)
    assert out.steer == pytest.approx(LIMIT) and out.saturated
    # reference step gives no derivative kick: steer depends on the measured rate only
    c2 = HeadingController()
    a = _step(c2, 0.0, D(2), 0.0, r=0.0).steer
    b = _step(HeadingController(), 0.0, D(2), 0.0, r=0.5).steer
    assert b < a


def test_custom_steer_limit():
    c = HeadingController(HeadingControllerParams(steer_limit_deg=15.0))
    assert abs(_step(c, 0.0, D(-90), 0.0).steer) == pytest.approx(D(15.0))


def test_integrator_does_not_wind_up_while_saturated_or_ventilated():
    c = HeadingController()
    for k in range(500):
        _step(c, k * 0.02, D(90), 0.0)
    assert c.integral == 0.0          # outside the integral zone and saturated
    c = HeadingController()
    for k in range(500):
        _step(c, k * 0.02, D(3), 0.0, ventilated=True)
    assert c.integral == 0.0
    c = HeadingController()
    for k in range(500):
        _step(c, k * 0.02, D(3), 0.0)
    g = c.gains(5.0)
    assert g.ki * abs(c.integral) <= c.params.integral_limit + 1e-12
    assert c.integral > 0.0


@pytest.mark.parametrize('case', ['estop', 'stale_odom', 'stale_ref'])
def test_failsafes_give_zero_steer(case):
    c = HeadingController()
    _step(c, 0.0, D(3), 0.0)
    if case == 'estop':
        out = c.step(1.0, D(90), 1.0, 0.0, 0.0, 5.0, 1.0, estop=True)
        assert out.reason is SteerReason.ESTOP
    elif case == 'stale_odom':
        out = c.step(1.0, D(90), 1.0, 0.0, 0.0, 5.0, 0.4)
        assert out.reason is SteerReason.STALE_ODOM
    else:
        out = c.step(1.0, D(90), 0.4, 0.0, 0.0, 5.0, 1.0)
        assert out.reason is SteerReason.STALE_REFERENCE
    assert out.steer == 0.0 and c.integral == 0.0


def test_tuned_gains_override():
    c = HeadingController(HeadingControllerParams(gains_mode='tuned', kp_tuned=15.0, ki_tuned=0.5, kd_tuned=5.0))
    assert c.gains(2.0).kp == 15.0 and c.gains(6.0).kd == 5.0
    with pytest.raises(ValueError):
        HeadingController(HeadingControllerParams(gains_mode='bogus'))


def _nomoto_step(u, step_deg, dt=0.01, duration=6.0):
    """90 deg step on the Nomoto model of Table 4 at speed u (RK4 on r, psi)."""
    k, tn = nomoto_at(u)
    c = HeadingController()
    psi, r, t = 0.0, 0.0, 0.0
    ref = D(step_deg)
    hist = []
    while t < duration:
        steer = c.step(t, ref, t, math.remainder(psi, 2 * math.pi), r, u, t).steer

        def f(state):
            return (state[1], (k * steer - state[1]) / tn)
        s = (psi, r)
        k1 = f(s)
        k2 = f((s[0] + dt / 2 * k1[0], s[1] + dt / 2 * k1[1]))
        k3 = f((s[0] + dt / 2 * k2[0], s[1] + dt / 2 * k2[1]))
        k4 = f((s[0] + dt * k3[0], s[1] + dt * k3[1]))
        psi += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        r += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        t += dt
        hist.append((t, math.degrees(psi)))
    return hist


@pytest.mark.parametrize('u', [2.5, 4.0, 5.0, 6.0])
def test_90deg_step_on_nomoto_models_settles_without_large_overshoot(u):
    hist = _nomoto_step(u, 90.0)
    overshoot = max(h[1] for h in hist) - 90.0
    outside = [t for t, p in hist if abs(p - 90.0) > 5.0]
    assert overshoot <= 10.0
    assert outside[-1] <= 3.5
    assert abs(hist[-1][1] - 90.0) < 1.0


def test_future_odometry_stamp_is_stale():
    c = HeadingController()
    out = c.step(10.0, 1.0, 10.0, 0.0, 0.0, 5.0, 500.0)
    assert out.steer == 0.0 and out.reason is SteerReason.STALE_ODOM


def test_gains_divided_by_the_jets_steering_authority():
    """A jet steers by its momentum flux (~ throttle): at 3 m/s with full throttle the craft answers the
    nozzle 1 / x_ss(3 m/s) = 6.8 times harder than Table 4's model at that speed, and the gains are
    divided by it;
    at the speed's own steady throttle nothing changes, and without a throttle neither."""
    from pwc_autopilot_ros.control.pole_placement import steady_state_throttle
    c = HeadingController()
    base = _step(c, 0.0, D(10), 0.0, u=3.0)
    same = _step(HeadingController(), 0.0, D(10), 0.0, u=3.0, throttle=steady_state_throttle(3.0))
    full = _step(HeadingController(), 0.0, D(10), 0.0, u=3.0, throttle=1.0)
    assert same.gains.kp == pytest.approx(base.gains.kp) and same.authority_ratio == pytest.approx(1.0)
    ratio = 1.0 / steady_state_throttle(3.0)
    assert 6.0 < ratio < 8.0
    assert full.authority_ratio == pytest.approx(ratio) and full.gains.kp == pytest.approx(base.gains.kp / ratio)
    assert abs(full.steer) < abs(base.steer)
    idle = _step(HeadingController(), 0.0, D(10), 0.0, u=3.0, throttle=0.0)
    assert idle.authority_ratio == 0.5 and idle.gains.kp == pytest.approx(2.0 * base.gains.kp)
    off = _step(HeadingController(HeadingControllerParams(authority_scheduling=False)), 0.0, D(10), 0.0,
                u=3.0, throttle=1.0)
    assert off.gains.kp == pytest.approx(base.gains.kp)


def test_nozzle_limited_so_a_steady_turn_stays_below_the_lateral_acceleration():
    """Heel in turns: at cruise (5 m/s, the throttle that holds it) the whole 24 deg stays; at 6 m/s
    and full throttle (K_eff = K(6) x 3.1) the nozzle is held to a_max / (u K_eff), a turn of at most
    5 m/s^2 of u r; the contract's limit is never exceeded either way."""
    from pwc_autopilot_ros.control.pole_placement import steady_state_throttle
    cruise = _step(HeadingController(), 0.0, D(90), 0.0, u=5.0, throttle=steady_state_throttle(5.0))
    assert cruise.steer == pytest.approx(LIMIT)
    fast = _step(HeadingController(), 0.0, D(90), 0.0, u=6.0, throttle=1.0)
    k_eff = nomoto_at(6.0)[0] * fast.authority_ratio
    assert fast.steer == pytest.approx(5.0 / (6.0 * k_eff)) and fast.steer < 0.3 * LIMIT
    assert 6.0 * k_eff * fast.steer == pytest.approx(5.0)
    off = _step(HeadingController(HeadingControllerParams(max_lateral_accel=50.0)), 0.0, D(90), 0.0, u=6.0,
                throttle=1.0)
    assert off.steer == pytest.approx(LIMIT)
