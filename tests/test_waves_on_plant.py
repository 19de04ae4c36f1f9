"""Wave forces and the plant's restoring in one frame (issue 12), on the plant, no ROS.

The wave loads that are vertical or horizontal in the world (the irregular sea's
Froude-Krylov / hydrostatic force) are resolved into body axes
with the craft's attitude, as the plant's NED-vertical heave restoring force is
(thesis eq. 10, force rows of eq. 37). In a body-z frame the restoring's surge
component k_z D sin(theta) went unbalanced and an irregular head sea of Hs 2 m,
Tp 5 s drove a craft held at 5 m/s throttle astern (-4 m/s mean).
"""
import math

import numpy as np
import pytest

from pwc_sim_ros.physics import hydrodynamics as hd
from pwc_sim_ros.physics.craft_parameters import CraftParameters
from pwc_sim_ros.physics.identification import throttle_for_speed
from pwc_sim_ros.physics.plant_model import PlantModel
from pwc_sim_ros.physics.waves import IrregularWaves, wave_spectrum

DT = 0.01
FULL_STEER = math.radians(24.0)   # the nozzle's travel (ActuatorParameters.steer_limit)
CALM_SPEED = 5.0      # [m/s], the throttle below is eq. 53 = eq. 55 at this speed


def made_good(plant, heading, duration):
    """Mean speed over ground along the initial heading [m/s]."""
    return (plant.eta[0, 0] * math.cos(heading) + plant.eta[0, 1] * math.sin(heading)) / duration


def test_wave_force_on_a_pitched_and_heeled_craft_is_vertical_in_the_world():
    """A craft riding with the surface: wave load and restoring cancel in every body axis."""
    craft = CraftParameters()
    sea = IrregularWaves(1, 1.5, 6.0, 0.0, hull_averaging=False, horizontal_coefficient=0.0,
                         linear_damping=(0.0, 0.0, 0.0), added_mass=(0.0, 0.0, 0.0, 0.0), seed=4,
                         speed_terms=None, froude_krylov=None, added_resistance=None)   # the hydrostatic part alone
    for t, phi, theta in ((1.0, 0.0, 0.25), (2.3, -0.3, 0.1), (7.7, 0.4, -0.35)):
        zeta = sea.elevation(t, [0.0], [0.0])[0]
        eta = np.array([[0.0, 0.0, -zeta, phi, theta, 2.0]])        # CG on the local surface
        tau = sea.update(t, eta, np.zeros((1, 6)))[0]
        net = tau[:3] - hd.restoring_force(eta, craft)[0, :3]
        assert abs(zeta) > 0.05
        assert np.all(np.abs(net) < 1e-6 * craft.heave_stiffness)


@pytest.mark.parametrize('peak_period', [5.0, 7.0])
def test_irregular_head_sea_leaves_the_craft_most_of_its_calm_water_speed(peak_period):
    """Issue 12's case: Hs 2 m head sea, throttle held for 5 m/s, 90 s. Before: -4 m/s mean at
    Tp 5 s. Now about 4.8-5.0 m/s; a head sea never adds speed (no added thrust from waves)."""
    craft = CraftParameters()
    thr = throttle_for_speed(CALM_SPEED, craft)
    heading = math.pi                                 # waves travel North, craft heads South
    plant = PlantModel(1, craft=craft, disturbances=[IrregularWaves(1, 2.0, peak_period, 0.0, seed=0)])
    plant.reset(eta=[0, 0, 0, 0, 0, heading], nu=[CALM_SPEED, 0, 0, 0, 0, 0], throttle=thr)
    duration = 90.0
    u, off = [], []
    for _ in range(int(duration / DT)):
        # the heading is held (a PD on the NED heading error: the craft has no directional stability of
        # its own, open loop the waves' sway and roll turn it off the head sea within a minute)
        err = math.remainder(heading - plant.eta[0, 5], 2.0 * math.pi)
        steer = min(max(1.5 * err - 0.3 * plant.nu[0, 5], -FULL_STEER), FULL_STEER)
        plant.step(thr, steer, DT)
        u.append(plant.nu[0, 0])
        off.append(abs(err))
    print(f'Tp {peak_period}: made good {made_good(plant, heading, duration):.2f} m/s, '
          f'mean u {np.mean(u):.2f}, min u {np.min(u):.2f}')
    assert not plant.capsized[0]
    assert math.degrees(np.mean(off)) < 10.0                       # it stayed a head sea
    assert 0.5 * CALM_SPEED <= made_good(plant, heading, duration) <= 1.01 * CALM_SPEED
    assert min(u) > 0.0                               # never driven astern


def stokes_drift(height, peak_period):
    """Surface Stokes drift of the JONSWAP sea, int 2 omega^3 / g S(omega) d omega [m/s] (Kenyon 1969)."""
    w = np.linspace(0.01, 8.0 * math.pi / peak_period, 20000)
    return float(np.trapezoid(2.0 * w ** 3 / 9.81 * wave_spectrum(w, height, peak_period), w))


@pytest.mark.parametrize('heading_deg', [180.0, 90.0])
def test_free_floating_craft_drifts_no_faster_than_second_order_drift(heading_deg):
    """No thrust, Hs 1.2 m, Tp 6 s, 120 s. A hull 3.35 m long in 56 m waves moves with the
    water particles; their mean (Lagrangian) drift is the Stokes drift, 0.05 m/s here, and the
    reflected-wave drift force of so short a body is of higher order still. The model has no
    second-order force; what drift it shows comes from second-order coupling of the rigid-body
    motion, measured 0.057 m/s (head) and 0.033 m/s (beam) on the SI plant (0.08 and 0.04 on eq. 48's).
    Bound: 3 x the Stokes drift.
    With the heave force along body z it was 1.9 m/s head-on (0.17 m/s beam-on); with the
    frame fixed but damping against still water, 0.35-0.48 m/s head-on, into the waves."""
    assert stokes_drift(1.2, 6.0) == pytest.approx(0.050, abs=0.005)
    plant = PlantModel(1, disturbances=[IrregularWaves(1, 1.2, 6.0, 0.0, seed=0)])
    plant.reset(eta=[0, 0, 0, 0, 0, math.radians(heading_deg)])
    duration = 120.0
    for _ in range(int(duration / DT)):
        plant.step(0.0, 0.0, DT)
    drift = math.hypot(plant.eta[0, 0], plant.eta[0, 1]) / duration
    print(f'heading {heading_deg}: drift {drift:.3f} m/s')
    assert drift < 3.0 * stokes_drift(1.2, 6.0)


def test_free_floating_craft_in_a_long_beam_swell_rolls_with_the_surface_slope():
    """A long-crested beam swell (Hs 1.5 m, Tp 10 s, lambda 156 m): a small craft rides the surface,
    so its roll follows the slope under it (long-wave limit), not more. The sea's relative-velocity
    damping in sway acts where the hull's lateral force acts (z_h below G), so the craft carried
    sideways by the orbital velocity (about 0.5 m/s) gets no roll moment from its own damping;
    with that part at G (lateral_force_depth 0) it rolled 4.4 deg RMS and 17.4 deg at most
    against a slope of 1.5 deg RMS and 4.1 deg at most."""
    sea = IrregularWaves(1, 1.5, 10.0, math.pi / 2.0, spreading_s=None, seed=2)   # travelling East
    plant = PlantModel(1, disturbances=[sea])
    plant.reset(eta=[0, 0, 0, 0, 0, 0.0], nu=[0, 0, 0, 0, 0, 0], throttle=0.0)     # heading North: beam-on
    roll, slope = [], []
    h = 0.5                                                    # [m] finite-difference half-step
    for k in range(int(90.0 / DT)):
        plant.step(0.0, 0.0, DT)
        if k * DT >= 20.0:
            n, e = plant.eta[0, 0], plant.eta[0, 1]
            t = plant.time[0] if np.ndim(plant.time) else plant.time
            dz = (sea.elevation(t, [n], [e + h])[0] - sea.elevation(t, [n], [e - h])[0]) / (2.0 * h)
            roll.append(plant.eta[0, 3])
            slope.append(math.atan(dz))
    roll, slope = np.degrees(roll), np.degrees(slope)
    print({'roll_rms_deg': float(np.sqrt(np.mean(roll ** 2))), 'slope_rms_deg': float(np.sqrt(np.mean(slope ** 2))),
           'roll_max_deg': float(np.max(np.abs(roll))), 'slope_max_deg': float(np.max(np.abs(slope)))})
    assert np.sqrt(np.mean(slope ** 2)) > 0.5                 # the swell tilts the surface by degrees
    assert np.sqrt(np.mean(roll ** 2)) < 1.5 * np.sqrt(np.mean(slope ** 2))
    assert np.max(np.abs(roll)) < 1.5 * np.max(np.abs(slope))


def regular_wave(period, direction, amplitude=0.25, seed=2):
    """An IrregularWaves sea reduced to its peak component: a long-crested regular wave of the given
    period [s], travel direction [rad, NED] and amplitude [m] (crest at the origin at t = 0)."""
    sea = IrregularWaves(1, 2.0 * amplitude, period, direction, spreading_s=None, seed=seed)
    amp = np.zeros_like(sea.amplitude)
    amp[sea.peak_index] = amplitude
    sea.amplitude = amp
    return sea


@pytest.mark.parametrize('period, direction_deg, speed, tolerance',
                         [(8.0, 90.0, 0.0, 0.05), (12.0, 90.0, 0.0, 0.05), (9.0, 135.0, 5.0, 0.10)])
def test_roll_in_a_long_regular_wave_follows_the_slope_as_a_one_dof_oscillator(period, direction_deg, speed,
                                                                              tolerance):
    """Long-wave limit of the roll: a 3.35 m craft in a wave of 100-225 m rolls with the slope under
    it, times the dynamic amplification 1 / (1 - (omega_e / omega_n)^2) of its own roll
    (omega_n = sqrt(m g GM_T / (I_xx + K_pdot)) = 5.0 rad/s, omega_e the encounter frequency): within
    5 % beam-on at rest (T 8 and 12 s; measured +2 %), within 10 % from 45 deg off the port bow at the
    5 m/s throttle (T 9 s; measured -6.5 %: at speed the Froude-Krylov force, the water's acceleration at
    a fixed point, omega^2, and the water's acceleration along the path, omega omega_e, differ, so the
    craft cannot move exactly with the water and some relative sway, with its moment at z_h, remains).
    The craft carried with the water must meet no sway force from it: before the added mass acted on
    the water's acceleration too (waves.long_wave_loads), the sway damping supplied Y_vdot a_w through
    a lag behind the water, at z_h below G, and its roll moment held the roll to 0.80 / 0.82 of the
    slope at rest and 0.68 in the bow sea."""
    craft = CraftParameters()
    sea = regular_wave(period, math.radians(direction_deg))
    plant = PlantModel(1, craft=craft, disturbances=[sea])
    throttle = throttle_for_speed(speed, craft) if speed > 0.0 else 0.0
    plant.reset(nu=[speed, 0, 0, 0, 0, 0], throttle=throttle)
    k = sea.wave_number[sea.peak_index]
    roll, slope, u = [], [], []
    for i in range(int(120.0 / DT)):
        plant.step(throttle, 0.0, DT)
        if (i + 1) * DT < 60.0:
            continue
        arg = sea._arg((i + 1) * DT, plant.eta[:, 0], plant.eta[:, 1])[0, sea.peak_index]
        rel = sea.component_direction[sea.peak_index] - plant.eta[0, 5]
        slope.append(-0.25 * k * math.sin(rel) * math.sin(arg))    # surface rising to starboard: roll to port
        roll.append(plant.eta[0, 3])
        u.append(plant.nu[0, 0])
    roll, slope = np.array(roll), np.array(slope)
    omega = 2.0 * math.pi / period
    omega_e = abs(omega - k * np.mean(u) * math.cos(math.radians(direction_deg)))
    omega_n = math.sqrt(craft.mass * craft.gravity * craft.gm_transverse / (craft.inertia[0] + craft.added_mass[3]))
    expected = 1.0 / (1.0 - (omega_e / omega_n) ** 2)
    ratio = float(np.std(roll) / np.std(slope))
    print({'ratio': ratio, 'expected': expected, 'omega_e': omega_e, 'omega_n': omega_n,
           'correlation': float(np.corrcoef(roll, slope)[0, 1])})
    assert np.corrcoef(roll, slope)[0, 1] > 0.95                 # in phase with the slope
    assert ratio == pytest.approx(expected, rel=tolerance)
