"""Full-steer turns, yaw at rest and the cross-flow drag that bounds them (pure, no ROS).

Reference figures (shared/design/physics-anchors.md, "Turning", estimates): at 5 m/s and full steer a
PWC turns on a circle of 2-4 boat lengths (7-13 m for the 3.35 m craft) at 40-85 deg/s, and loses
speed in the turn; with the throttle off a jet craft has no steering authority (SAE J2608).
"""
import math

import numpy as np
import pytest

from pwc_sim_ros.physics.actuators import ActuatorParameters
from pwc_sim_ros.physics.craft_parameters import CraftParameters
from pwc_sim_ros.physics.identification import throttle_for_speed
from pwc_sim_ros.physics.plant_model import PlantModel

CRAFT = CraftParameters()
FULL_STEER = math.radians(24.0)          # the nozzle's travel (thesis 7.1, ActuatorParameters.steer_limit)
DT = 0.01


def _yaw_rate_bound(craft, throttle, steer):
    """Upper bound [rad/s] of |r| at a throttle and nozzle angle: the jet's yaw moment is largest at
    u_r = 0 (static thrust k_T v_2^2, eq. 55), and the cross-flow moment is at least
    1/2 rho T C_d a^4 r^2 / 2 for any sway (crossflow.py), the linear yaw terms only add damping."""
    v2 = craft.jet_velocity(throttle)
    moment = craft.yaw_lever * craft.jet_thrust_gain * v2 * v2 * math.sin(steer)
    k_r = craft.crossflow_coefficient * (0.5 * craft.length) ** 4 / 2.0
    return math.sqrt(moment / k_r)


def _full_steer(u0, throttle, seconds=30.0, steer=FULL_STEER):
    """Craft straight at u0 [m/s], full steer commanded with ``throttle`` held (real actuators)."""
    plant = PlantModel(1, CRAFT, ActuatorParameters())
    plant.reset(nu=[u0, 0, 0, 0, 0, 0], throttle=throttle)
    rows = []
    for _ in range(int(round(seconds / DT))):
        plant.step(throttle, steer, DT)
        rows.append((plant.time, plant.speed[0], plant.nu[0, 5], plant.eta[0, 0], plant.eta[0, 1]))
    return np.array(rows).T


@pytest.mark.parametrize('u0', [2.0, 5.0])
def test_full_steer_for_30_s_is_a_steady_turn_that_keeps_way(u0):
    """Throttle held at the 5 m/s straight-line value (identification.throttle_for_speed), full steer
    for 30 s, starting straight at 2 or at 5 m/s."""
    throttle = throttle_for_speed(5.0, CRAFT)
    t, speed, r, north, east = _full_steer(u0, throttle)
    last = t > 20.0
    r_last = r[last]
    bound = _yaw_rate_bound(CRAFT, throttle, FULL_STEER)
    assert math.degrees(bound) < 95.0                          # 93 deg/s with the shipped constants
    assert np.max(np.abs(r)) <= bound                          # bounded all the way, not only at the end
    assert np.ptp(r_last) < 0.05 * np.mean(r_last)             # steady: varies < 5 % over the last 10 s
    assert 40.0 <= math.degrees(np.mean(r_last)) <= 85.0       # anchors: 40-85 deg/s at 5 m/s, full steer
    assert 0.3 * 5.0 < np.mean(speed[last]) < 0.95 * 5.0       # keeps way, and loses speed in the turn
    diameter = 0.5 * (np.ptp(north[last]) + np.ptp(east[last]))  # > 1.5 turns in the last 10 s
    # anchors: 2-4 boat lengths at 40-85 deg/s, estimated for a turn that keeps 5 m/s (0.5-0.76 g);
    # the craft slows in the turn, so the same yaw rate draws a tighter circle: 1.5 L is the bound
    # that keeps the lateral acceleration u r below the anchors' 0.76 g at 40-85 deg/s
    assert 1.5 * CRAFT.length <= diameter <= 4.0 * CRAFT.length
    assert np.mean(speed[last]) * np.mean(r_last) < 0.76 * 9.81
    assert diameter == pytest.approx(2.0 * np.mean(speed[last]) / np.mean(r_last), rel=0.05)


def test_full_steer_is_symmetric_port_and_starboard():
    throttle = throttle_for_speed(5.0, CRAFT)
    _, s_port, r_port, _, _ = _full_steer(5.0, throttle, 15.0, -FULL_STEER)
    _, s_stbd, r_stbd, _, _ = _full_steer(5.0, throttle, 15.0, FULL_STEER)
    assert r_stbd[-1] > 0.0 > r_port[-1]
    assert r_port[-1] == pytest.approx(-r_stbd[-1], rel=1e-6) and s_port[-1] == pytest.approx(s_stbd[-1], rel=1e-6)


def test_full_steer_from_rest_does_not_spin_up():
    """The issue's case: from rest, 24 deg at throttle 0.3 gave 764 deg/s after 10 s."""
    t, speed, r, _, _ = _full_steer(0.0, 0.3, 10.0)
    assert np.max(np.abs(r)) <= _yaw_rate_bound(CRAFT, 0.3, FULL_STEER)
    assert math.degrees(r[-1]) < 85.0 and speed[-1] > 3.0


def test_a_yawing_craft_at_rest_stops():
    """Spun to 1 rad/s at rest, no thrust.  The cross-flow moment k r^2 alone (k = 1/2 rho T C_d a^4 / 2
    = 285 N m s^2, I = I_zz + N_rdot = 433 kg m^2) gives r = r0 / (1 + k r0 t / I), which tends to 0
    only as 1/t and turns the craft through I/k ln(1 + k r0 t / I), growing for ever; the linear floor
    N_r0 makes the tail exponential (time constant I / N_r0), so the turn is finite."""
    plant = PlantModel(1, CRAFT)
    plant.reset(nu=[0, 0, 0, 0, 0, 1.0])
    inertia = CRAFT.inertia[2] + CRAFT.added_mass[5]
    k = CRAFT.crossflow_coefficient * (0.5 * CRAFT.length) ** 4 / 2.0
    rates = []
    for _ in range(6000):
        plant.step(0.0, 0.0, DT)
        rates.append(plant.nu[0, 5])
        if len(rates) == 3000:
            heading_30 = plant.eta[0, 5]
    rates = np.array(rates)
    for seconds in (5, 10, 30):
        assert 0.0 < rates[100 * seconds - 1] < 1.0 / (1.0 + k * seconds / inertia)   # below the k r^2 decay
    assert heading_30 < inertia / k * math.log(1.0 + k * 30.0 / inertia)
    # 30 -> 60 s: faster than the k r^2 law alone from r(30) (1/t), by at least half the floor's
    # exponential exp(-30 N_r0 / I)
    quadratic_only = 1.0 / (1.0 + k * rates[2999] * 30.0 / inertia)
    tail = rates[5999] / rates[2999]
    assert 0.0 < tail < quadratic_only * math.exp(-0.5 * 30.0 * CRAFT.yaw_damping_linear / inertia)


def test_throttle_off_full_steer_has_no_yaw_authority():
    """SAE J2608 (physics-anchors): off throttle a jet craft hardly steers.  From 5 m/s with the
    throttle off and full steer the yaw rate stays small; cutting the throttle in a steady full-steer
    turn lets the turn die out."""
    _, speed, r, _, _ = _full_steer(5.0, 0.0, 10.0)
    assert np.max(np.abs(r)) < math.radians(1.0) and speed[-1] < 5.0
    throttle = throttle_for_speed(5.0, CRAFT)
    plant = PlantModel(1, CRAFT, ActuatorParameters())
    plant.reset(nu=[5.0, 0, 0, 0, 0, 0], throttle=throttle)
    plant.run(throttle, FULL_STEER, 20.0, DT)
    r_turn = plant.nu[0, 5]
    plant.run(0.0, FULL_STEER, 3.0, DT)
    assert 0.0 < plant.nu[0, 5] < 0.15 * r_turn


# ------------------------------------------------------------------ the cross-flow term itself
def test_heel_in_a_steady_turn_is_outward_and_sized_by_the_lateral_forces_depths():
    """Unmanned craft, no rider leaning in: in a steady turn the hull's lateral force carries the
    centripetal force (m + X_udot) u r plus the jet's outward side force F_j, z_h below G, and heels the
    craft outward; F_j itself, z_j below G, heels it inward.  Quasi-static:
    m g GM_T phi = -(z_h (m + X_udot) u r - (z_j - z_h) F_j) (starboard turn: phi < 0, to port)."""
    throttle = throttle_for_speed(5.0, CRAFT)
    heels = []
    for steer in (math.radians(10.0), FULL_STEER):
        plant = PlantModel(1, CRAFT, ActuatorParameters())
        plant.reset(nu=[5.0, 0, 0, 0, 0, 0], throttle=throttle)
        plant.run(throttle, steer, 30.0, DT)
        u, r, phi = plant.nu[0, 0], plant.nu[0, 5], plant.eta[0, 3]
        assert r > 0.0 and phi < 0.0                                   # starboard turn, heeled to port
        v2 = CRAFT.jet_velocity(throttle)
        f_jet = CRAFT.jet_thrust_gain * v2 * v2 * math.sin(steer)
        moment = (CRAFT.lateral_force_depth * (CRAFT.mass + CRAFT.added_mass[0]) * u * r
                  - (CRAFT.jet_side_force_depth - CRAFT.lateral_force_depth) * f_jet)
        estimate = -moment / (CRAFT.mass * CRAFT.gravity * CRAFT.gm_transverse)
        assert phi == pytest.approx(estimate, rel=0.2)
        heels.append(math.degrees(-phi))
    assert 2.0 < heels[0] < heels[1] < 8.0       # 4.0 and 5.4 deg with the shipped constants
