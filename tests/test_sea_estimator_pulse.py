"""The sea-state estimator's pulse measurement model on synthetic pulse trains with known answers
(pure, no plant, no DDS).

A craft on a straight course at U meets the thesis's pulse sea (docs/plant.md "Pulse force",
slope scaling): during the first tenth of every encounter period its vertical specific force
steps up by V / (m + A_33), its roll and pitch rates (FLU) ramp at K0 sin(gamma) / I_44' and
M0 cos(gamma) / I_55' (FRD pitch moment -M0 cos(gamma), FLU pitch is minus FRD's), with
K0 = m g GM_T k Hs / 2, M0 = K0 GM_L / GM_T, V = K0 / l, k = omega_0^2 / g. The hull answers the
push as a second-order heave (the estimator's heave_natural_frequency and heave_damping_ratio:
the vertical acceleration steps by V / (m + A_33) at the onset, then rings down). The accelerometer
reports the mean over each 20 ms sample interval, the gyro the rate at the sample instant (as
the simulated SBG Ellipse2-D, physics/imu.py). The craft's attitude stays level.
"""
import math

import numpy as np
import pytest

from pwc_msgs_py.frames import quaternion_from_euler, wrap_angle

from pwc_autopilot_ros.sea.estimator import (SeaEstimatorParams, SeaStateEstimator, pulse_height,
                                             pulse_sea_from_steps)

G = 9.81
RATE = 50.0
FINE = 20                      # sub-steps per sample for the interval means
P = SeaEstimatorParams()


def pulse_loads(hs, period, gamma):
    """(V [N], K [N m], M_FRD [N m]) of the slope-scaled pulse (docs/plant.md "Pulse force")."""
    w0 = 2.0 * math.pi / period
    k0 = P.craft_mass * G * P.craft_gm_t * (w0 * w0 / G) * hs / 2.0
    m0 = k0 * P.craft_gm_l / P.craft_gm_t
    return k0 / P.pulse_lever, k0 * math.sin(gamma), -m0 * math.cos(gamma)


def encounter_period(period, speed, gamma):
    w0 = 2.0 * math.pi / period
    return 2.0 * math.pi / abs(w0 - w0 * w0 * speed * math.cos(gamma) / G)


def pulse_record(hs, period, gamma, speed, yaw, duration=80.0, first_hit=1.337, decay=1.5,
                 speed_after=None):
    """(t, quaternion, FLU gyro, FLU specific force) samples of a craft in a pulse sea; the rates
    relax with ``decay`` [1/s] between hits (a stand-in for the hull's damping: smooth, so it
    changes no step). ``speed_after`` (t_change, U2): the craft changes speed, as the plant
    does, the hits then come at the encounter phase omega_0 t - k xi(t) (xi along the travel
    direction). Returns the record, the encounter period at the start and the phase r(t) [-]
    on the fine grid (0 at a hit's start)."""
    te = encounter_period(period, speed, gamma)
    v, k, m_frd = pulse_loads(hs, period, gamma)
    df = v / (P.craft_mass + P.craft_heave_added_mass)
    dp, dq = k / P.craft_roll_inertia, -m_frd / P.craft_pitch_inertia
    h = 1.0 / (RATE * FINE)
    tf = np.arange(0.0, duration, h)
    w0 = 2.0 * math.pi / period
    u = np.full_like(tf, speed)
    if speed_after is not None:
        u[tf >= speed_after[0]] = speed_after[1]
    xi = np.cumsum(u * math.cos(gamma)) * h
    r_phase = ((w0 * (tf - first_hit) - (w0 * w0 / G) * (xi - np.interp(first_hit, tf, xi))) / (2.0 * math.pi)) % 1.0
    on = (r_phase < 0.1) & (tf >= first_hit)
    p = np.zeros_like(tf)
    q = np.zeros_like(tf)
    acc = np.zeros_like(tf)
    wn, zeta = P.heave_natural_frequency, P.heave_damping_ratio
    z = zd = 0.0
    for i in range(1, len(tf)):
        p[i] = p[i - 1] + h * (dp * on[i - 1] - decay * p[i - 1])
        q[i] = q[i - 1] + h * (dq * on[i - 1] - decay * q[i - 1])
        acc[i - 1] = df * on[i - 1] - 2.0 * zeta * wn * zd - wn * wn * z       # semi-implicit Euler
        zd += h * acc[i - 1]
        z += h * zd
    quat = quaternion_from_euler(0.0, 0.0, yaw)
    out = []
    for j in range(1, int(len(tf) / FINE)):
        i = j * FINE
        fz = G + float(np.mean(acc[i - FINE:i]))
        out.append((tf[i], quat, (float(p[i]), float(q[i]), 0.0), (0.0, 0.0, fz), float(u[i])))
    return [o[:4] for o in out] if speed_after is None else out, te, (tf, r_phase)


def run(record, speed, yaw, estimator=None):
    est = estimator or SeaStateEstimator(P)
    for rec in record:
        t, q, w, f = rec[:4]
        est.add_imu(t, q, w, f)
        est.add_odom(t, rec[4] if len(rec) > 4 else speed, 0.0, yaw)
        if est.due(t):
            est.update(t)
    return est.current(record[-1][0])


def test_the_steps_give_back_the_pulse_model_that_made_them():
    """pulse_sea_from_steps and pulse_height invert docs/plant.md's slope scaling exactly."""
    hs, period, gamma = 1.3, 7.0, math.radians(-150.0)
    v, k, m_frd = pulse_loads(hs, period, gamma)
    sea = pulse_sea_from_steps(v / (P.craft_mass + P.craft_heave_added_mass), k / P.craft_roll_inertia,
                               -m_frd / P.craft_pitch_inertia, P)
    assert sea['vertical_force'] == pytest.approx(v, rel=1e-12)
    assert sea['gamma'] == pytest.approx(gamma, abs=1e-12)
    assert pulse_height(sea['vertical_force'], 2.0 * math.pi / period, P) == pytest.approx(hs, rel=1e-12)
    # a downward step is no pulse of the thesis's
    assert pulse_sea_from_steps(-0.5, 0.1, 0.1, P) is None


@pytest.mark.parametrize('gamma_deg, yaw_deg', [(180.0, 0.0), (-90.0, 30.0), (120.0, -100.0)],
                         ids=['head', 'starboard-beam', 'port-bow'])
def test_a_synthetic_pulse_train_reads_as_its_sea(gamma_deg, yaw_deg):
    """Hs 1.1 m, T 6.5 s at 5 m/s: the estimate gives Hs, the wave's own period and its ENU
    travel direction (beta = psi - gamma) within 5 %, 1 % and 3 deg, and the phase lock."""
    gamma, yaw = math.radians(gamma_deg), math.radians(yaw_deg)
    rec, te, _ = pulse_record(1.1, 6.5, gamma, 5.0, yaw)
    e = run(rec, 5.0, yaw)
    assert e is not None and e.phase_ok and e.status.startswith('pulse'), e
    assert e.encounter_period == pytest.approx(te, rel=0.01)
    assert e.wave_height == pytest.approx(1.1, rel=0.05)
    assert e.wave_period == pytest.approx(6.5, rel=0.01)
    assert abs(math.degrees(wrap_angle(e.wave_direction - (yaw - gamma)))) < 3.0
    assert not e.ambiguous


def test_an_overtaking_following_sea_is_reported_ambiguous():
    """gamma 0 (following), T 6 s at 5 m/s: the Doppler relation has more than one wave for the
    encounter period the train shows; the pulse model has no wavenumber to choose and says so."""
    rec, _te, _ = pulse_record(1.0, 6.0, 0.0, 5.0, 0.0, duration=90.0)
    e = run(rec, 5.0, 0.0)
    assert e is not None and e.phase_ok
    assert e.ambiguous and e.status == 'pulse ambiguous' and e.candidates >= 2
    assert abs(math.degrees(wrap_angle(e.wave_direction))) < 3.0


def test_the_phase_and_the_sea_hold_when_the_craft_slows():
    """Head sea Hs 1.1 m, T 6.5 s; at t = 70 s the craft slows from 5 to 2.5 m/s (a rough-sea mode
    does), so the encounter period goes from 4.35 to 5.24 s: the tracker keeps the lock in the
    wave's frame, the phase at the end is within 0.02 of a period of the hits and the sea within
    5 % / 1 %."""
    rec, _te, (tf, r_true) = pulse_record(1.1, 6.5, math.pi, 5.0, 0.0, duration=110.0, speed_after=(70.0, 2.5))
    est = SeaStateEstimator(P)
    e = run(rec, None, 0.0, est)
    t_end = rec[-1][0]
    assert e is not None and e.phase_ok and e.status == 'pulse', e
    assert e.wave_height == pytest.approx(1.1, rel=0.05)
    assert e.wave_period == pytest.approx(6.5, rel=0.01)
    err = ((est.phase(t_end) - float(np.interp(t_end, tf, r_true)) + 0.5) % 1.0) - 0.5
    assert abs(err) < 0.02
    assert e.encounter_period == pytest.approx(2 * math.pi / (2 * math.pi / 6.5 + (2 * math.pi / 6.5) ** 2 * 2.5 / G),
                                               rel=0.02)


@pytest.mark.parametrize('cycles', sorted({2, 3, 4, P.pulse_cycles}), ids=lambda n: f'pulse_cycles={n}')
def test_the_sea_is_read_once_the_chain_of_onsets_is_complete(cycles):
    """Calm water, then a beam pulse sea (Hs 1.2 m, T 6 s at 5 m/s: T_e 6 s) whose first hit comes
    after the estimator's min_window: no sea and no phase before the onset of hit pulse_cycles + 1
    (the chain the onset tracker fits), and the sea (status pulse, Hs 15 %, T 10 %, direction
    20 deg) with the phase at the first update after it."""
    params = SeaEstimatorParams(pulse_cycles=cycles)
    gamma, yaw, first = math.radians(-90.0), math.radians(20.0), P.min_window + 5.3
    te = encounter_period(6.0, 5.0, gamma)
    rec, _te, _ = pulse_record(1.2, 6.0, gamma, 5.0, yaw, duration=first + (cycles + 1.5) * te, first_hit=first)
    onsets = first + te * np.arange(cycles + 2)
    est = SeaStateEstimator(params)
    read = None
    for t, q, w, f in rec:
        est.add_imu(t, q, w, f)
        est.add_odom(t, 5.0, 0.0, yaw)
        if est.due(t):
            e = est.update(t)
            if read is None and e is not None and (e.phase_ok or e.status.startswith('pulse')):
                read = (t, e)
    assert read is not None
    t_read, e = read
    assert onsets[cycles] < t_read <= onsets[cycles] + 1.5, (t_read, onsets)
    assert e.phase_ok and e.status == 'pulse' and e.phase_reason == 'pulse train'
    assert e.wave_height == pytest.approx(1.2, rel=0.15)
    assert e.wave_period == pytest.approx(6.0, rel=0.10)
    assert abs(math.degrees(wrap_angle(e.wave_direction - (yaw - gamma)))) < 20.0
