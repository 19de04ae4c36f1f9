"""Encounter kinematics, the pulse wave model and the irregular sea (thesis sec. 3.2-3.3, 5.4.3)."""
import math

import numpy as np
import pytest

from pwc_msgs_py.encounter import (EncounterPhase, EncounterSector, classify_encounter, encounter_frequency,
                                   encounter_period, phase_speed, wave_frequency, wave_number, wavelength,
                                   angle_of_attack)
from pwc_sim_ros.physics.waves import IrregularWaves, PulseWaves, WaveSpectrum, wave_spectrum

G = 9.81


def craft(n=1, heading=0.0, u=0.0, north=0.0, east=0.0):
    eta = np.zeros((n, 6))
    nu = np.zeros((n, 6))
    eta[:, 0] = north
    eta[:, 1] = east
    eta[:, 5] = heading
    nu[:, 0] = u
    return eta, nu


# --- encounter.py --------------------------------------------------------------------

def test_wave_frequency_is_two_pi_over_period_not_one_over_period():
    assert wave_frequency(6.0) == pytest.approx(2 * math.pi / 6.0)
    # a craft at rest meets the waves at their own period
    assert encounter_period(0.0, 6.0, 0.0) == pytest.approx(6.0)
    assert encounter_frequency(0.0, 6.0, 1.0) == pytest.approx(2 * math.pi / 6.0)


def test_deep_water_relations():
    assert phase_speed(3.0) == pytest.approx(4.68, abs=0.01)
    assert phase_speed(6.0) == pytest.approx(9.37, abs=0.01)
    assert wave_number(6.0) == pytest.approx((2 * math.pi / 6.0) ** 2 / G)
    assert wavelength(6.0) == pytest.approx(G * 36 / (2 * math.pi))


def test_head_sea_meets_waves_more_often_and_following_less():
    w0 = 2 * math.pi / 6.0
    head = encounter_frequency(5.0, 6.0, math.pi)
    follow = encounter_frequency(5.0, 6.0, 0.0)
    beam = encounter_frequency(5.0, 6.0, math.pi / 2)
    assert head == pytest.approx(w0 + w0 ** 2 / G * 5.0)
    assert follow == pytest.approx(w0 - w0 ** 2 / G * 5.0)
    assert beam == pytest.approx(w0)
    assert follow < beam < head
    # T = 6 s, 5 m/s head on: T_e = 2 pi / 1.606 = 3.91 s
    assert encounter_period(5.0, 6.0, math.pi) == pytest.approx(3.912, abs=0.005)


def test_riding_with_the_wave_gives_infinite_encounter_period():
    c = phase_speed(3.0)
    assert encounter_frequency(c, 3.0, 0.0) == pytest.approx(0.0, abs=1e-12)
    assert math.isinf(encounter_period(c, 3.0, 0.0))
    # faster than the waves: overtaking them, finite again
    assert np.isfinite(encounter_period(2 * c, 3.0, 0.0))


def test_angle_of_attack_convention():
    # waves travelling North (beta = 0), craft heading South: head sea
    assert abs(angle_of_attack(0.0, math.pi)) == pytest.approx(math.pi)
    assert angle_of_attack(0.0, 0.0) == pytest.approx(0.0)
    assert angle_of_attack(0.1, 2 * math.pi) == pytest.approx(0.1)


@pytest.mark.parametrize('deg, sector', [
    (0, EncounterSector.FOLLOWING), (14.9, EncounterSector.FOLLOWING), (15, EncounterSector.QUARTERING),
    (-45, EncounterSector.QUARTERING), (75, EncounterSector.BEAM), (-90, EncounterSector.BEAM),
    (120, EncounterSector.BOW), (-149, EncounterSector.BOW), (150, EncounterSector.HEAD),
    (165, EncounterSector.HEAD), (179.9, EncounterSector.HEAD), (-180, EncounterSector.HEAD),
    (360 + 170, EncounterSector.HEAD)])
def test_sectors_of_section_4_2_2(deg, sector):
    assert classify_encounter(math.radians(deg)) is sector


def test_sector_classification_vectorised():
    out = classify_encounter(np.radians([0, 30, 90, 130, 170]))
    assert list(out) == [EncounterSector.FOLLOWING, EncounterSector.QUARTERING, EncounterSector.BEAM,
                         EncounterSector.BOW, EncounterSector.HEAD]


def test_phase_follows_eq_72_at_constant_period():
    ph = EncounterPhase(1)
    w = 2 * math.pi / 4.0
    for t in np.arange(0.0, 10.0, 0.1):
        r = ph.update(t, w)
        assert r[0] == pytest.approx((t % 4.0) / 4.0, abs=1e-9) or abs(r[0] - (t % 4.0) / 4.0) > 0.99


def test_phase_is_continuous_when_the_encounter_period_changes():
    ph = EncounterPhase(2)
    ph.update(0.0, [2 * math.pi / 4.0, 2 * math.pi / 4.0])
    r_before = ph.update(1.3, [2 * math.pi / 4.0, 2 * math.pi / 4.0]).copy()
    # craft 0 changes T_e from 4 s to 7 s at t_c = 1.3; craft 1 by 0.5 % only (ignored)
    r_at = ph.update(1.3, [2 * math.pi / 7.0, 2 * math.pi / 4.02])
    np.testing.assert_allclose(r_at, r_before, atol=1e-12)
    assert ph.encounter_period[0] == pytest.approx(7.0)
    assert ph.encounter_period[1] == pytest.approx(4.0)   # within the 1 % threshold: kept
    assert ph.t_c[0] == pytest.approx(1.3) and ph.r_c[0] == pytest.approx(1.3 / 4.0)
    r_later = ph.update(2.0, [2 * math.pi / 7.0, 2 * math.pi / 4.02])
    assert r_later[0] == pytest.approx(1.3 / 4.0 + 0.7 / 7.0)     # eq. 73
    assert r_later[1] == pytest.approx(2.0 / 4.0)


def test_phase_freezes_when_riding_with_the_wave():
    ph = EncounterPhase(1)
    ph.update(0.0, 2 * math.pi / 5.0)
    r0 = ph.update(2.0, 0.0).copy()
    assert r0[0] == pytest.approx(0.4)
    assert ph.frozen[0] and math.isinf(ph.encounter_period[0])
    for t in (5.0, 50.0, 500.0):
        assert ph.update(t, 0.0)[0] == pytest.approx(0.4)
    # and resumes continuously
    assert ph.update(500.0, 2 * math.pi / 5.0)[0] == pytest.approx(0.4)
    assert ph.update(501.0, 2 * math.pi / 5.0)[0] == pytest.approx(0.6)


# --- PulseWaves ----------------------------------------------------------------------

def test_pulse_only_during_first_tenth_of_each_encounter_period():
    waves = PulseWaves(1, height=1.8, period=6.0, direction=0.0)
    eta, nu = craft(heading=math.pi, u=5.0)     # head sea
    te = encounter_period(5.0, 6.0, math.pi)
    dt = 0.01
    on_times = []
    for t in np.arange(0.0, 4 * te, dt):
        tau = waves.update(t, eta, nu)
        if tau[0, 2] != 0.0:
            on_times.append(t)
            assert tau[0, 2] == pytest.approx(-waves.vertical_force)
        assert waves.encounter_period[0] == pytest.approx(te)
    on = np.array(on_times)
    assert np.all(np.mod(on, te) < 0.1 * te + 1e-9)
    assert len(on) == pytest.approx(4 * 0.1 * te / dt, abs=4)
    assert waves.hits_by_sector[EncounterSector.HEAD][0] == 4
    assert sum(int(v[0]) for v in waves.hits_by_sector.values()) == 4


# slope scaling at Hs 1.8 m, T 6 s: max slope k Hs/2, k = omega_0^2 / g; moments m g GM slope
SLOPE_1_8 = (2.0 * math.pi / 6.0) ** 2 / 9.81 * 1.8 / 2.0
K0_1_8 = 348.0 * 9.81 * 0.625 * SLOPE_1_8          # [N m], ~215
M0_1_8 = 348.0 * 9.81 * 3.47 * SLOPE_1_8           # [N m], ~1192


def first_pulse(heading, direction=0.0, u=0.0):
    waves = PulseWaves(1, height=1.8, period=6.0, direction=direction)
    eta, nu = craft(heading=heading, u=u)
    tau = waves.update(0.0, eta, nu)
    assert waves.hit[0]
    return tau[0], waves


def test_head_sea_pulse_raises_the_bow():
    tau, waves = first_pulse(heading=math.pi)       # waves travel North, craft heads South
    assert tau[2] < 0.0                              # upward (NED z down)
    assert tau[4] == pytest.approx(M0_1_8)           # positive pitch moment: bow up
    assert abs(tau[3]) < 1e-9
    assert waves.sector[0] == EncounterSector.HEAD


def test_following_sea_pulse_pushes_the_stern_up():
    tau, _ = first_pulse(heading=0.0, u=3.0)
    assert tau[4] == pytest.approx(-M0_1_8)          # bow down / stern up
    assert abs(tau[3]) < 1e-9


def test_starboard_beam_pulse_rolls_to_port():
    # waves travelling West (NED yaw -pi/2); craft heading North: they hit its starboard side
    tau, waves = first_pulse(heading=0.0, direction=-math.pi / 2)
    assert tau[3] == pytest.approx(-K0_1_8)          # negative roll moment: roll to port
    assert abs(tau[4]) < 1e-9
    assert waves.sector[0] == EncounterSector.BEAM
    tau, _ = first_pulse(heading=0.0, direction=math.pi / 2)   # port beam: roll to starboard
    assert tau[3] == pytest.approx(K0_1_8)


def test_slope_pulse_pushes_as_hard_as_the_irregular_seas_steepest_slope():
    """The slope-scaled hit's roll moment is the irregular model's moment per radian of slope times
    a regular wave's maximum slope k Hs/2, and at the beam scenarios' Hs 1.2 m it stays well below
    the hull's maximum righting moment (348 kg * 9.81 * 0.235 m = 802 N m); the thesis's 5000 N
    at 0.5 m exceeds it 3 times."""
    for hs, period in ((1.2, 6.0), (1.2, 8.0), (2.0, 5.0)):
        pulse = PulseWaves(1, height=hs, period=period, direction=0.0)
        irregular = IrregularWaves(1, hs, period, 0.0)
        slope = (2.0 * math.pi / period) ** 2 / 9.81 * hs / 2.0
        assert pulse.roll_moment == pytest.approx(irregular.roll_stiffness * slope)
        assert pulse.pitch_moment == pytest.approx(irregular.pitch_stiffness * slope)
        assert pulse.vertical_force == pytest.approx(pulse.roll_moment / pulse.lever)
    assert PulseWaves(1, height=1.2, period=6.0, direction=0.0).roll_moment < 0.25 * 802.0
    thesis = PulseWaves(1, height=1.2, period=6.0, direction=0.0, scaling='constant')
    assert thesis.roll_moment == pytest.approx(2500.0) and thesis.roll_moment > 3.0 * 802.0


def test_pulse_scales_with_wave_height_and_vanishes_on_a_flat_sea():
    eta, nu = craft(heading=math.pi)
    for h, v in ((0.0, 0.0), (0.9, 2500.0), (3.6, 10000.0)):
        tau = PulseWaves(1, height=h, period=6.0, direction=0.0, scaling='height').update(0.0, eta, nu)
        assert -tau[0, 2] == pytest.approx(v)
    for h in (0.6, 1.2, 2.4):
        tau = PulseWaves(1, height=h, period=6.0, direction=0.0).update(0.0, eta, nu)
        assert tau[0, 4] == pytest.approx(M0_1_8 * h / 1.8)
    flat = PulseWaves(1, height=0.0, period=6.0, direction=0.0)
    for t in np.arange(0, 20, 0.1):
        assert not np.any(flat.update(t, eta, nu))
    assert sum(int(v[0]) for v in flat.hits_by_sector.values()) == 0
    const = PulseWaves(1, height=0.5, period=6.0, direction=0.0, scaling="constant")
    assert const.update(0.0, eta, nu)[0, 2] == pytest.approx(-5000.0)


def test_pulse_batch_is_independent_per_craft():
    waves = PulseWaves(3, height=1.8, period=6.0, direction=0.0)
    eta, nu = craft(3)
    eta[:, 5] = [math.pi, 0.0, -math.pi / 2]
    nu[:, 0] = [5.0, 5.0, 5.0]
    te = np.array([encounter_period(5.0, 6.0, g) for g in (math.pi, 0.0, math.pi / 2)])
    for t in np.arange(0.0, 30.0, 0.02):
        waves.update(t, eta, nu)
    np.testing.assert_allclose(waves.encounter_period, te)
    counts = waves.hit_counts.sum(axis=1)
    np.testing.assert_array_equal(counts, np.floor(29.99 / te) + 1)


def test_phase_continuity_through_a_turn():
    waves = PulseWaves(1, height=1.8, period=6.0, direction=0.0)
    eta, nu = craft(heading=math.pi, u=5.0)
    prev = None
    for t in np.arange(0.0, 20.0, 0.01):
        eta[0, 5] = math.pi - 0.1 * t          # a slow turn changes T_e continuously
        waves.update(t, eta, nu)
        r = waves.phase[0]
        if prev is not None:
            step = (r - prev) % 1.0
            assert step < 0.02                  # never jumps (only advances by ~dt / T_e)
        prev = r


# --- IrregularWaves ------------------------------------------------------------------

@pytest.mark.parametrize('spectrum, gamma', [(WaveSpectrum.JONSWAP, 3.3), (WaveSpectrum.JONSWAP, 1.0),
                                             (WaveSpectrum.PIERSON_MOSKOWITZ, 3.3)])
def test_spectrum_integrates_to_hs(spectrum, gamma):
    w = np.linspace(1e-3, 30.0, 300001)
    for hs, tp in ((1.2, 6.0), (2.0, 9.0), (0.5, 3.0)):
        m0 = np.trapezoid(wave_spectrum(w, hs, tp, spectrum, gamma), w)
        assert m0 == pytest.approx(hs ** 2 / 16.0, rel=0.03)


def test_jonswap_is_peaked_at_the_peak_period():
    w = np.linspace(0.2, 4.0, 20001)
    s = wave_spectrum(w, 1.5, 7.0)
    assert w[np.argmax(s)] == pytest.approx(2 * math.pi / 7.0, rel=0.01)
    pm = wave_spectrum(w, 1.5, 7.0, WaveSpectrum.PIERSON_MOSKOWITZ)
    assert s.max() > 2.0 * pm.max()


def test_irregular_surface_has_the_requested_significant_height():
    waves = IrregularWaves(1, height=1.5, peak_period=6.0, direction=0.3, seed=3)
    assert waves.variance == pytest.approx(1.5 ** 2 / 16)
    t = np.arange(0.0, 3600.0, 0.5)
    zeta = np.cos(np.multiply.outer(t, waves.omega) + waves.phase_offset) @ waves.amplitude
    assert 4.0 * zeta.std() == pytest.approx(1.5, rel=0.1)
    # elevation() agrees with that at the origin
    assert waves.elevation(12.5, [0.0], [0.0])[0] == pytest.approx(zeta[25])


def test_irregular_sea_is_reproducible_from_its_seed():
    a = IrregularWaves(2, 1.2, 6.0, 0.0, seed=7)
    b = IrregularWaves(2, 1.2, 6.0, 0.0, seed=7)
    c = IrregularWaves(2, 1.2, 6.0, 0.0, seed=8)
    eta, nu = craft(2, u=4.0)
    eta[1, :2] = [30.0, -12.0]
    for t in (0.0, 1.0, 2.5):
        np.testing.assert_array_equal(a.update(t, eta, nu), b.update(t, eta, nu))
    pts = (np.array([0.0, 50.0]), np.array([10.0, -5.0]))
    np.testing.assert_array_equal(a.elevation(3.0, *pts), b.elevation(3.0, *pts))
    assert not np.allclose(a.elevation(3.0, *pts), c.elevation(3.0, *pts))


def test_flat_irregular_sea_gives_nothing():
    waves = IrregularWaves(1, 0.0, 6.0, 0.0)
    eta, nu = craft(u=5.0)
    for t in np.arange(0.0, 10.0, 0.5):
        assert not np.any(waves.update(t, eta, nu))
    assert waves.elevation(1.0, [0.0], [0.0])[0] == 0.0


def long_crested(direction=0.0, period=8.0, hull_averaging=True):
    return IrregularWaves(1, 1.0, period, direction, spreading_s=None, n_components=60, seed=1,
                          hull_averaging=hull_averaging)


def test_irregular_heave_force_follows_the_surface():
    waves = long_crested()
    eta, nu = craft()
    z, f = [], []
    for t in np.arange(0.0, 60.0, 0.25):
        f.append(waves.update(t, eta, nu)[0, 2])
        z.append(waves.elevation(t, [0.0], [0.0])[0])
    z, f = np.array(z), np.array(f)
    assert np.corrcoef(z, -f)[0, 1] > 0.97          # crest above -> upward (negative Z) force
    assert np.std(f) / np.std(z) == pytest.approx(1014 * 9.81 * 1.5 * 3.35, rel=0.1)


def test_irregular_moments_tilt_the_craft_with_the_local_surface():
    # the hydrostatic / Froude-Krylov moments alone: the sway damping's share, a moment in phase
    # with the orbital velocity (lateral_force_depth), is tests/test_waves_on_plant.py's beam swell;
    # the pitch damping and added mass on the slope's rates, its regular-wave tests
    waves = IrregularWaves(1, 1.0, 8.0, 0.0, spreading_s=None, n_components=60, seed=1, hull_averaging=False,
                           lateral_force_depth=0.0, added_mass=(0.0, 0.0, 0.0, 0.0),
                           pitch_damping=0.0)    # waves travel North
    eta_head, nu = craft(heading=math.pi)           # head sea
    eta_port, _ = craft(heading=math.pi / 2)        # heading East: waves come from starboard
    for t in np.arange(0.0, 40.0, 0.37):
        d = 0.01
        ahead = waves.elevation(t, [-d], [0.0])[0] - waves.elevation(t, [d], [0.0])[0]
        tau = waves.update(t, eta_head, nu)[0]
        if abs(ahead) > 1e-5:
            assert np.sign(tau[4]) == np.sign(ahead)  # surface rising ahead -> bow up
        starboard = waves.elevation(t, [-d], [0.0])[0] - waves.elevation(t, [d], [0.0])[0]
        tau = waves.update(t, eta_port, nu)[0]
        if abs(starboard) > 1e-5:
            assert np.sign(tau[3]) == -np.sign(starboard)   # rising to starboard -> roll to port


def test_irregular_phase_wraps_when_a_crest_passes():
    waves = long_crested(period=6.0)
    eta, nu = craft(heading=math.pi, u=5.0)          # head sea
    dt = 0.02
    hits = 0
    for t in np.arange(0.0, 60.0, dt):
        eta[0, 0] = -5.0 * t                         # moving South at 5 m/s
        waves.update(t, eta, nu)
        hits += int(waves.hit[0])
        assert 0.0 <= waves.phase[0] < 1.0
    te = encounter_period(5.0, 6.0, math.pi)
    assert hits == pytest.approx(60.0 / te, abs=1.5)
    assert waves.hits_by_sector[EncounterSector.HEAD][0] == hits
    assert waves.encounter_period[0] == pytest.approx(te)


def test_hull_averaging_only_filters_waves_shorter_than_the_hull():
    long_sea = IrregularWaves(1, 1.0, 8.0, 0.0, seed=2)
    point = IrregularWaves(1, 1.0, 8.0, 0.0, seed=2, hull_averaging=False)
    eta, nu = craft(heading=math.pi)
    a = np.array([long_sea.update(t, eta, nu)[0] for t in np.arange(0, 60, 0.2)])
    b = np.array([point.update(t, eta, nu)[0] for t in np.arange(0, 60, 0.2)])
    assert np.corrcoef(a[:, 2], b[:, 2])[0, 1] > 0.98
    assert np.corrcoef(a[:, 4], b[:, 4])[0, 1] > 0.9
    assert np.std(a[:, 4]) <= np.std(b[:, 4])


def test_single_craft_fast_path_agrees_with_batch_path():
    """PulseWaves / EncounterPhase have a plain-float path for n = 1 (speed); it must give
    exactly what the vectorised path gives for the same craft."""
    one = PulseWaves(1, 1.2, 6.0, 0.3)
    two = PulseWaves(2, 1.2, 6.0, 0.3)
    eta1, nu1 = np.zeros((1, 6)), np.zeros((1, 6))
    eta2, nu2 = np.zeros((2, 6)), np.zeros((2, 6))
    for k in range(3000):
        t = 0.01 * k
        psi, u = 0.4 * math.sin(0.05 * t) + (2.0 if t > 15 else 0.0), 4.0 + math.sin(0.3 * t)
        eta1[0, 5] = eta2[:, 5] = psi
        nu1[0, 0] = nu2[:, 0] = u
        tau1, tau2 = one.update(t, eta1, nu1), two.update(t, eta2, nu2)
        assert np.allclose(tau1[0], tau2[0], atol=1e-9) and np.allclose(tau2[0], tau2[1])
        assert one.phase[0] == pytest.approx(two.phase[0], abs=1e-9)
        assert bool(one.hit[0]) == bool(two.hit[0])
    assert np.array_equal(one.hit_counts[0], two.hit_counts[0]) and one.hit_counts.sum() >= 4


def test_single_craft_loads_equal_the_batch_loads_for_every_scaling_and_a_horizontal_push():
    """Three craft in seas of their own: each alone in a one-craft PulseWaves (the plain-float
    path) and all three in the Monte-Carlo's BatchPulseWaves (the vectorised pulse_loads) get
    the same hits and the same six loads, the horizontal push included, to rounding."""
    from pwc_sim_ros.evaluation.monte_carlo import BatchPulseWaves
    seas = [dict(height=1.2, period=6.0, direction=0.3, scaling='slope'),
            dict(height=0.8, period=4.5, direction=-1.9, scaling='height'),
            dict(height=1.5, period=8.0, direction=2.8, scaling='constant')]
    singles = [PulseWaves(1, horizontal_fraction=0.3, **s) for s in seas]
    batch = BatchPulseWaves([PulseWaves(1, horizontal_fraction=0.3, **s) for s in seas])
    eta, nu = np.zeros((3, 6)), np.zeros((3, 6))
    hits = np.zeros(3, dtype=int)
    largest_push = 0.0
    for k in range(2000):
        t = 0.02 * k
        eta[:, 5] = [0.5 * math.sin(0.07 * t), math.pi - 0.3 * t / 40.0, 1.0 + 0.2 * math.cos(0.1 * t)]
        nu[:, 0] = [4.0 + math.sin(0.3 * t), 2.0, 6.0 - 0.05 * t]
        nu[:, 1] = [0.2, -0.3 * math.sin(0.2 * t), 0.0]
        tau_batch = batch.update(t, eta, nu)
        largest_push = max(largest_push, float(np.abs(tau_batch[:, :2]).max()))
        for i, w in enumerate(singles):
            tau_one = w.update(t, eta[i:i + 1], nu[i:i + 1])
            assert tau_one[0] == pytest.approx(tau_batch[i], rel=1e-12, abs=1e-9), (t, i)
            assert bool(w.hit[0]) == bool(batch.hit[i])
            hits[i] += bool(w.hit[0])
    assert np.all(hits > 20)                                   # every craft was hit repeatedly
    assert largest_push > 50.0                                 # the horizontal push was exercised [N]
    for i, w in enumerate(singles):
        assert np.array_equal(w.hit_counts[0], batch.hit_counts[i])
