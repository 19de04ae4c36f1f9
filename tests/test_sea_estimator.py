"""The sea-state estimator on synthetic IMU records with known answers (pure, no plant, no DDS).

A craft much shorter than the waves follows the surface: its up axis is the surface normal,
its specific force is (0, 0, g + zeta'') in map rotated into the body. Waves travel along
beta (ENU) with deep-water dispersion; the craft moves at U along its heading, so it meets
them at the Doppler-shifted encounter frequency.
"""
import math

import numpy as np
import pytest

from pwc_msgs_py.frames import quaternion_from_euler, wrap_angle

from pwc_autopilot_ros.sea.estimator import (SeaEstimatorParams, SeaStateEstimator, doppler_roots,
                                             heave_response, height_degrees_of_freedom, map_to_true_frequency,
                                             munk_coefficient, peak_jackknife_sigma, welch_kwargs, young_peak,
                                             pitch_response, roll_response)

G = 9.81
RATE = 50.0
# an ideal, stiff craft: no heave resonance correction to speak of, and an up axis that is the
# surface normal (no roll / pitch response to undo: estimator module docstring, 4a)
PARAMS = SeaEstimatorParams(heave_natural_frequency=100.0, heave_damping_ratio=0.0, attitude_correction=False)


def surface_record(components, speed, heading, duration=120.0, noise=0.0, seed=0, response=None):
    """(t, quaternion, gyro, specific force) samples of a surface-following craft.

    components: [(amplitude m, omega rad/s, direction ENU rad, phase rad)]. ``response``: a
    SeaEstimatorParams whose craft rolls and pitches as the estimator's model says (roll_response
    on the transverse slope, pitch_response on the longitudinal slope plus the Munk term
    munk_coefficient * d zeta / dt), instead of lying in the surface."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration, 1.0 / RATE)
    x = speed * math.cos(heading) * t
    y = speed * math.sin(heading) * t
    zeta = np.zeros_like(t)
    acc = np.zeros_like(t)
    sx = np.zeros_like(t)
    sy = np.zeros_like(t)
    for a, w, beta, ph in components:
        k = w * w / G
        arg = w * t - k * (x * math.cos(beta) + y * math.sin(beta)) + ph
        we = w - k * speed * math.cos(beta - heading)
        zeta += a * np.cos(arg)
        acc += -a * we * we * np.cos(arg)
        if response is None:
            sx += a * k * math.cos(beta) * np.sin(arg)
            sy += a * k * math.sin(beta) * np.sin(arg)
            continue
        # complex amplitudes along the track, x = Re(X exp(i (we t + phase))) with arg = we t + phase
        # for we > 0 (this helper's waves are all met bow-on enough for that)
        assert we > 0.0
        k_f, k_l = k * math.cos(beta - heading), k * math.sin(beta - heading)
        s_f = -1j * a * k_f
        f_meas = pitch_response(we, response) * (s_f + munk_coefficient(speed, response) * 1j * w * a)
        l_meas = roll_response(w, we, response) * (-1j * a * k_l)
        e_arg = np.exp(1j * arg)
        m_f, m_l = np.real(f_meas * e_arg), np.real(l_meas * e_arg)
        sx += m_f * math.cos(heading) - m_l * math.sin(heading)
        sy += m_f * math.sin(heading) + m_l * math.cos(heading)
    out = []
    for i in range(len(t)):
        n = np.array([-sx[i], -sy[i], 1.0])
        n /= np.linalg.norm(n)
        # body up = surface normal, body x along the heading in the tangent plane
        fwd = np.array([math.cos(heading), math.sin(heading), 0.0])
        fwd -= n * fwd.dot(n)
        fwd /= np.linalg.norm(fwd)
        left = np.cross(n, fwd)
        r = np.column_stack([fwd, left, n])             # body -> map
        pitch = -math.asin(max(-1.0, min(1.0, r[2, 0])))
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
        f_map = np.array([0.0, 0.0, G + acc[i]])
        f_body = r.T @ f_map + noise * rng.standard_normal(3)
        out.append((t[i], quaternion_from_euler(roll, pitch, yaw), (0.0, 0.0, 0.0), tuple(f_body)))
    return out


def run(record, speed, heading, params=PARAMS):
    est = SeaStateEstimator(params)
    for t, q, w, f in record:
        est.add_imu(t, q, w, f)
        est.add_odom(t, speed, 0.0, heading)
        if est.due(t):
            est.update(t)
    return est, record[-1][0]


def jonswap_components(hs, tp, beta, n=60, seed=3):
    from scipy.integrate import trapezoid
    rng = np.random.default_rng(seed)
    wp = 2 * math.pi / tp
    w = np.linspace(0.6 * wp, 3.0 * wp, n)
    sig = np.where(w <= wp, 0.07, 0.09)
    s = w ** -5 * np.exp(-1.25 * (wp / w) ** 4) * 3.3 ** np.exp(-0.5 * ((w - wp) / (sig * wp)) ** 2)
    s *= (hs / 4.0) ** 2 / trapezoid(s, w)
    dw = w[1] - w[0]
    amp = np.sqrt(2 * s * dw)
    amp *= (hs / 4.0) / math.sqrt(0.5 * np.sum(amp ** 2))
    return [(a, wi, beta, rng.uniform(0, 2 * math.pi)) for a, wi in zip(amp, w)]


def test_doppler_roots_invert_the_encounter_frequency():
    for w, u in ((1.0, 5.0), (0.7, -5.0), (1.5, 2.0)):
        we = w - w * w * u / G
        roots = [r for r, _ in doppler_roots(we, u)]
        assert any(abs(r - w) < 1e-9 for r in roots)
        mapped = [map_to_true_frequency(np.array([we]), u, 1, s)[0] for _, s in doppler_roots(we, u)]
        assert any(abs(m - w) < 1e-9 for m in mapped)


def gaussian_records(encounter_period, bandwidth, n, fs=5.0, count=200, seed=7):
    """``count`` records of n samples at ``fs`` [Hz] of a Gaussian process whose spectrum is Gaussian-shaped
    about 1 / ``encounter_period`` with equivalent bandwidth ``bandwidth`` [Hz]: complex normal Fourier
    coefficients (Rayleigh amplitudes, uniform phases) over a 4 n periodic record, its first n samples."""
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(4 * n, 1.0 / fs)
    spectrum = np.exp(-0.5 * ((f - 1.0 / encounter_period) / (bandwidth / math.sqrt(2.0 * math.pi))) ** 2)
    for _ in range(count):
        c = (rng.standard_normal(len(f)) + 1j * rng.standard_normal(len(f))) * np.sqrt(spectrum)
        yield np.fft.irfft(c)[:n]


@pytest.mark.parametrize('encounter_period, bandwidth', [(6.0, 0.08), (13.0, 0.008)])
def test_hs_sigma_counts_the_independent_samples_the_record_holds(encounter_period, bandwidth):
    """Gaussian heave records of 80 s at 5 Hz (the estimator's Hs record) with a Gaussian-shaped spectrum of
    equivalent bandwidth ``bandwidth`` [Hz]: a broad head-sea-like one, and a narrow one as a craft meets
    riding with the wave groups in a following sea. height_degrees_of_freedom's nu must give the scatter of
    the record's mean square over 200 records, 2 / nu = Var(m0) / m0^2, to within a factor 0.6-1.8 in both
    (so the published Hs sigma, 0.5 sqrt(2 / nu) of Hs, is honest), and a narrow record far fewer samples."""
    fs, n = 5.0, 400
    m0, nu = [], []
    for x in gaussian_records(encounter_period, bandwidth, n, fs):
        m0.append(np.var(x))
        nu.append(height_degrees_of_freedom(x, SeaEstimatorParams().height_sigma_max_lag))
    scatter = np.var(m0) / np.mean(m0) ** 2
    assert 0.6 < np.mean(2.0 / np.asarray(nu)) / scatter < 1.8
    expected = 2.0 * (n / fs) * bandwidth                     # 2 T B_eff, Bendat & Piersol's mean-square estimate
    assert 0.4 * expected < np.median(nu) < 2.5 * max(expected, 2.0)


@pytest.mark.parametrize('encounter_period, bandwidth', [(6.0, 0.05), (2.5, 0.1)])
def test_period_sigma_s_jackknife_gives_the_peak_s_scatter_over_records(encounter_period, bandwidth):
    """Gaussian heave records of 100 s at 5 Hz with a Gaussian-shaped spectrum, read with the estimator's
    Welch set-up (40 s Hann segments, half overlapping, nfft 4 nperseg): the jackknife of Young's peak over the
    segments must give, as an rms over 200 records, the scatter of that peak from record to record within a
    factor 0.6-1.6 (the period's sigma then says how far a short record of a real sea moves its peak)."""
    from scipy import signal
    fs, n, nper = 5.0, 500, 200
    kw = welch_kwargs(fs, nper)
    peaks, sigmas = [], []
    for x in gaussian_records(encounter_period, bandwidth, n, fs, seed=3):
        fs_, _, seg = signal.spectrogram(x, **kw, scaling='density', mode='psd')
        # the estimator's segments are Welch's: their mean is signal.welch with the same set-up
        welch = signal.welch(x, **kw)[1]
        assert np.allclose(seg.mean(axis=1), welch, rtol=1e-9, atol=1e-12 * np.max(welch))
        band = (fs_ >= 0.04) & (fs_ <= 1.0)
        w = 2.0 * math.pi * fs_[band]
        peaks.append(young_peak(w, seg[band].mean(axis=1)))
        sigmas.append(peak_jackknife_sigma(w, seg[band].T))
    assert 0.6 < math.sqrt(np.mean(np.square(sigmas))) / np.std(peaks) < 1.6
    assert peak_jackknife_sigma(w, seg[band][:, :1].T) == 0.0        # one segment: nothing to jackknife


def test_a_craft_the_sea_carries_whole_heaves_with_the_surface_and_reads_its_height():
    """heave_response at heave_wave_inertia_ratio 1 (the SI plant: the sea supplies the added mass's and the
    Froude-Krylov inertia and the damping acts on the relative velocity) is 1 at every frequency: there is no
    resonance to undo. At ratio 0 (the sea's force on the hull alone) the same craft amplifies the wave by
    1 / (2 zeta) at resonance. With the shipped craft constants a surface-following record reads the same Hs
    as the stiff ideal craft of the other tests."""
    d = SeaEstimatorParams()
    w = np.linspace(0.05, 3.0 * d.heave_natural_frequency, 400)
    h1 = heave_response(w, d.heave_natural_frequency, d.heave_damping_ratio, 1.0)
    assert np.max(np.abs(h1 - 1.0)) < 1e-12
    h0 = heave_response(d.heave_natural_frequency, d.heave_natural_frequency, d.heave_damping_ratio, 0.0)
    assert abs(h0) == pytest.approx(1.0 / (2.0 * d.heave_damping_ratio), rel=1e-9)
    assert d.heave_wave_inertia_ratio == pytest.approx(1.0, abs=1e-3)
    hs, tp, heading, speed = 1.2, 6.5, 0.0, 5.0
    rec = surface_record(jonswap_components(hs, tp, math.pi), speed, heading)
    stiff, t_end = run(rec, speed, heading)
    shipped, _ = run(rec, speed, heading, params=SeaEstimatorParams(attitude_correction=False))
    assert shipped.current(t_end).wave_height == pytest.approx(stiff.current(t_end).wave_height, rel=0.02)


@pytest.mark.parametrize('name, gamma_deg', [('head', 180.0), ('beam', 90.0), ('quartering', 45.0)])
def test_regular_wave_height_period_direction_and_phase(name, gamma_deg):
    hs, tp, heading, speed = 1.2, 6.5, 0.3, 5.0
    beta = wrap_angle(heading + math.radians(gamma_deg))
    a = hs / (2.0 * math.sqrt(2.0))                    # a sinusoid of Hs = 4 sigma
    comp = [(a, 2 * math.pi / tp, beta, 0.4)]
    est, t_end = run(surface_record(comp, speed, heading), speed, heading)
    e = est.current(t_end)
    assert e.wave_height == pytest.approx(hs, rel=0.05)
    assert e.wave_period == pytest.approx(tp, rel=0.05)
    assert abs(math.degrees(wrap_angle(e.wave_direction - beta))) < 10.0
    assert e.phase_ok and e.phase_reason == 'regular'       # a sine is no pulse train
    # the true phase: the crest passes the craft hit_lead after a hit (thesis 5.4.3 hit window)
    w = 2 * math.pi / tp
    k = w * w / G
    arg = w * t_end - k * speed * t_end * math.cos(beta - heading) + 0.4
    r_true = (arg / (2 * math.pi) + PARAMS.hit_lead) % 1.0
    err = (est.phase(t_end) - r_true + 0.5) % 1.0 - 0.5
    assert abs(err) < 0.05


@pytest.mark.parametrize('gamma_deg, tp, raw_bias_deg', [(135.0, 9.0, 4.0), (45.0, 9.0, 4.0)])
def test_the_craft_s_roll_and_pitch_response_is_undone_before_the_direction(gamma_deg, tp, raw_bias_deg):
    """A craft that does not lie in the surface: its roll is the transverse slope through
    roll_response (the hull's lateral force z_h below G turns the sway velocity relative to the
    water into a roll moment: 0.94 of the slope in a bow sea of Tp 9 s at 5 m/s) and its pitch the
    longitudinal slope plus the Munk moment's term (1.13 of it there), as the plant's craft
    (docs/sea_state_estimator.md "Bow seas of Tp 9 s"). Read as a buoy the direction is 5.6 deg off
    in that bow sea (6.6 in a quartering one) and Tp long with it; with the response undone, the
    sea's own direction within 1 deg (measured 0.0-0.1) and its period within 2 %. (At Tp 4 s the
    raw reading is only 1.7 deg off: too little to tell the correction from the estimator's own
    resolution, so it is not a case here.)"""
    hs, heading, speed = 1.2, 0.3, 5.0
    beta = wrap_angle(heading + math.radians(gamma_deg))
    # the craft of the EQ48 plant (eq. 48's kg/L heave and pitch added mass, its Munk moment on the absolute
    # heave velocity): the default SI plant's pitch follows the slope (0.99-1.0), this one's does not
    eq48 = dict(craft_heave_added_mass=2.9674, craft_pitch_inertia=190.28, craft_pitch_damping=300.0,
                craft_pitch_wave_inertia=0.0, craft_munk_mass=18.458 - 2.9674)
    craft = SeaEstimatorParams(**eq48)
    comp = [(hs / (2.0 * math.sqrt(2.0)), 2 * math.pi / tp, beta, 0.4)]
    rec = surface_record(comp, speed, heading, response=craft)
    stiff = dict(heave_natural_frequency=100.0, heave_damping_ratio=0.0, **eq48)
    raw, t_end = run(rec, speed, heading, SeaEstimatorParams(attitude_correction=False, **stiff))
    fixed, _ = run(rec, speed, heading, SeaEstimatorParams(**stiff))
    e_raw, e = raw.current(t_end), fixed.current(t_end)
    err_raw = math.degrees(wrap_angle(e_raw.wave_direction - beta))
    assert err_raw > raw_bias_deg                             # the bias the correction removes
    assert abs(math.degrees(wrap_angle(e.wave_direction - beta))) < 1.0, err_raw
    print(f'gamma {gamma_deg} Tp {tp}: raw {err_raw:+.1f} deg, Tp {e_raw.wave_period:.2f} s; corrected '
          f'{math.degrees(wrap_angle(e.wave_direction - beta)):+.1f} deg, Tp {e.wave_period:.2f} s')
    assert e.wave_period == pytest.approx(tp, rel=0.02)
    assert e.wave_height == pytest.approx(hs, rel=0.05)


def test_overtaken_following_sea_is_resolved_by_the_slope_to_heave_ratio():
    # 4 s waves (c = 6.2 m/s) met from astern at 8 m/s: the craft overtakes them, the encounter
    # frequency is negative and the quadrature spectra alone point the waves the wrong way
    hs, tp, heading, speed = 1.0, 4.0, 0.0, 8.0
    beta = 0.0
    w = 2 * math.pi / tp
    assert w - w * w * speed / G < 0.0
    comp = [(hs / (2 * math.sqrt(2)), w, beta, 0.0)]
    est, t_end = run(surface_record(comp, speed, heading), speed, heading)
    e = est.current(t_end)
    assert abs(math.degrees(wrap_angle(e.wave_direction - beta))) < 10.0
    assert e.wave_period == pytest.approx(tp, rel=0.05)
    assert e.check_factor == pytest.approx(1.0, rel=0.15)


def test_irregular_sea_height_within_15_percent_and_no_phase():
    hs, tp, heading, speed = 1.5, 7.0, 0.0, 5.0
    beta = math.pi
    est, t_end = run(surface_record(jonswap_components(hs, tp, beta), speed, heading), speed, heading)
    e = est.current(t_end)
    assert e.wave_height == pytest.approx(hs, rel=0.15)
    assert e.wave_period == pytest.approx(tp, rel=0.10)
    assert abs(math.degrees(wrap_angle(e.wave_direction - beta))) < 20.0
    assert est.phase(t_end) is None and e.phase_reason == 'too irregular'


def test_calm_water_noise_is_no_sea():
    rec = surface_record([], 5.0, 0.0, noise=0.0055 * math.sqrt(RATE / 2) / 10.0 * 10.0)
    est, t_end = run(rec, 5.0, 0.0)
    e = est.current(t_end)
    assert e.wave_height < 0.15
    assert e.wave_period is None and e.wave_direction is None
    assert est.phase(t_end) is None


def test_bad_input_is_counted_and_never_corrupts_the_estimate_then_goes_stale():
    comp = [(0.4, 2 * math.pi / 6.0, math.pi, 0.0)]
    rec = surface_record(comp, 5.0, 0.0, duration=100.0)
    est, t_end = run(rec, 5.0, 0.0)
    before = est.current(t_end).wave_height
    q = rec[-1][1]
    assert est.add_imu(t_end + 0.02, q, (0.0, 0.0, 0.0), (0.0, math.nan, 9.81)) == 'imu_nonfinite'
    assert est.add_imu(t_end + 0.02, q, (0.0, 0.0, 0.0), (0.0, 0.0, 500.0)) == 'imu_out_of_range'
    assert est.add_imu(t_end - 5.0, q, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)) == 'imu_stamp_backwards'
    assert est.add_imu(t_end + 0.02, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)) == \
        'imu_bad_orientation'
    assert est.add_odom(t_end + 0.02, math.inf, 0.0, 0.0) == 'odom_nonfinite'
    est.update(t_end + 0.5)
    assert est.current(t_end + 0.5).wave_height == pytest.approx(before, rel=0.01)
    for reason in ('imu_nonfinite', 'imu_out_of_range', 'imu_stamp_backwards', 'imu_bad_orientation',
                   'odom_nonfinite'):
        assert est.rejected[reason] == 1
    # input stops: held for hold_time, then stale (nothing published)
    assert est.current(t_end + PARAMS.hold_time - 1.0) is not None
    assert est.current(t_end + PARAMS.hold_time + 1.0) is None
    assert est.phase(t_end + PARAMS.phase_max_age + 1.0) is None
    # a gap restarts the window: counted, and no estimate until min_window of new data
    est.add_imu(t_end + 30.0, q, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81))
    assert est.rejected['imu_gap'] == 1
    assert est.data_span() == 0.0


def _rotation(q):
    """body -> map rotation matrix of a quaternion (x, y, z, w)."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def broach(record, t0, duration=3.0, roll_deg=110.0):
    """The record with a broach from t0: the craft heels to roll_deg and back (a half sine over
    ``duration`` s) while it heaves with the sea as before: the same specific force in map, seen from
    the heeled body. Past 90 deg the craft is briefly on its side and beyond."""
    out = []
    for t, q, w, f in record:
        if not t0 <= t < t0 + duration:
            out.append((t, q, w, f))
            continue
        f_map = _rotation(q) @ np.asarray(f)
        roll = math.radians(roll_deg) * math.sin(math.pi * (t - t0) / duration)
        q_new = quaternion_from_euler(roll, 0.0, 0.0)
        out.append((t, q_new, w, tuple(_rotation(q_new).T @ f_map)))
    return out


def test_a_broach_is_counted_off_the_surface_and_never_becomes_a_sea():
    """A craft heeled past max_tilt is no slope sensor: those samples are counted (imu_off_surface),
    their slopes dropped and their heave kept, so the sea read through the event is the sea's.
    Opening the gate (max_tilt 89 deg, a heel to 85 deg) lets the heel's slopes in, and the period and
    direction go wrong (1.8 s and 95 deg off, measured)."""
    comp = jonswap_components(1.2, 6.5, 0.75 * math.pi)
    clean = surface_record(comp, 5.0, 0.0, duration=150.0)
    rec = broach(clean, 120.0)
    est, t_end = run(rec, 5.0, 0.0)
    assert est.rejected['imu_off_surface'] > 1.0 * RATE      # past 45 deg for 2.2 of the 3 s
    e = est.current(t_end)
    ref = run(clean, 5.0, 0.0)[0].current(t_end)
    assert e.wave_height == pytest.approx(ref.wave_height, rel=0.03)
    assert e.wave_period == pytest.approx(ref.wave_period, rel=0.03)
    assert abs(math.degrees(wrap_angle(e.wave_direction - ref.wave_direction))) < 3.0
    assert e.wave_height == pytest.approx(1.2, rel=0.15)
    # the gate opened to 89 deg: the heel's slopes are read as the sea's
    open_gate = SeaEstimatorParams(heave_natural_frequency=100.0, heave_damping_ratio=0.0,
                                   attitude_correction=False, max_tilt=math.radians(89.0))
    e2 = run(broach(clean, 120.0, roll_deg=85.0), 5.0, 0.0, open_gate)[0].current(t_end)
    assert (abs(e2.wave_period / ref.wave_period - 1.0) > 0.3
            or abs(math.degrees(wrap_angle(e2.wave_direction - ref.wave_direction))) > 45.0)


def pulse_record(onsets, step, pulse_length, duration, noise=2.75e-3, seed=0):
    """(t, quaternion, gyro, specific force) of a level craft hit by force pulses: a_up steps by
    ``step`` [m/s^2] at each onset for ``pulse_length`` s and the heave rings after it (the plant's
    heave resonance, 11.9 rad/s, damping 0.18); 50 Hz integrate-and-dump samples of a 1 kHz
    simulation, with white noise of the Ellipse2-D accelerometer (5.5e-4 m/s^2/sqrt(Hz) at 50 Hz)."""
    rng = np.random.default_rng(seed)
    dt, sub = 1e-3, int(round(1.0 / (RATE * 1e-3)))
    wn, zeta = 11.9, 0.18
    tf = np.arange(0.0, duration, dt)
    force = np.zeros_like(tf)
    for t0 in onsets:
        force[(tf >= t0) & (tf < t0 + pulse_length)] = step
    z = v = 0.0
    acc = np.empty_like(tf)
    for i, fi in enumerate(force):
        a = fi - 2.0 * zeta * wn * v - wn * wn * z
        acc[i] = a
        v += a * dt
        z += v * dt
    n = len(tf) // sub
    a_s = acc[:n * sub].reshape(n, sub).mean(axis=1)
    t_s = tf[sub - 1:n * sub:sub] + dt
    level = quaternion_from_euler(0.0, 0.0, 0.0)
    return [(t, level, (0.0, 0.0, 0.0), (0.0, 0.0, G + a + noise * rng.standard_normal()))
            for t, a in zip(t_s, a_s)]


def test_pulse_train_phase_is_locked_to_the_hit_onsets():
    """A pulse sea's hits, 0.5 m/s^2 steps every 4.3 s (the slope-sized pulse of Hs 0.8-1.5 m,
    T 8-5 s, is 0.3-1.5 m/s^2): the published phase is 0 at every true onset within 0.02 of a period."""
    te, t_first = 4.3, 1.234
    onsets = t_first + te * np.arange(30)
    est = SeaStateEstimator(PARAMS)
    errs = []
    for t, q, w, f in pulse_record(onsets, 0.5, 0.1 * te, 120.0):
        est.add_imu(t, q, w, f)
        est.add_odom(t, 5.0, 0.0, 0.0)
        if est.due(t):
            est.update(t)
        k = int(np.searchsorted(onsets, t))
        if k > 0 and t - onsets[k - 1] < 1.0 / RATE and est.phase(t) is not None:
            r_onset = (est.phase(t) - (t - onsets[k - 1]) / te) % 1.0
            errs.append((r_onset + 0.5) % 1.0 - 0.5)
    e = est.current(120.0)
    assert e.phase_ok and e.phase_reason == 'pulse train'
    assert e.encounter_period == pytest.approx(te, rel=0.01)
    assert len(errs) >= 15 and max(abs(x) for x in errs) < 0.02, errs


@pytest.mark.parametrize('seed', [5, 9])
def test_irregular_pulse_train_has_no_phase(seed):
    """Pulses at intervals jittered by +-20 %: no hit can be predicted, nothing is published, at
    any update (a chain of 3 or 4 onsets, pulse_cycles 2 or 3, locks in 13-37 of these 75)."""
    rng = np.random.default_rng(seed)
    onsets = 1.0 + np.cumsum(4.3 * rng.uniform(0.8, 1.2, 30))
    est = SeaStateEstimator(PARAMS)
    published = []
    for t, q, w, f in pulse_record(onsets, 0.5, 0.43, 120.0):
        est.add_imu(t, q, w, f)
        est.add_odom(t, 5.0, 0.0, 0.0)
        if est.due(t):
            e = est.update(t)
            if e is not None and (e.phase_ok or e.status.startswith('pulse')):
                published.append(round(t, 2))
    assert est.updates > 60
    assert published == []


def test_the_estimators_decimation_is_scipys_decimate_to_the_bit():
    """_series decimates with a filter designed once per factor (estimator.decimation_filter);
    the spectra must see exactly what scipy.signal.decimate(ftype='iir', zero_phase=True) gives."""
    from scipy import signal
    from pwc_autopilot_ros.sea.estimator import decimation_filter
    rng = np.random.default_rng(7)
    for q in (2, 10, 20):
        for n in (301, 5000):
            x = np.cumsum(rng.normal(size=n))
            y = signal.sosfiltfilt(decimation_filter(q), x)[::q]
            assert np.array_equal(y, signal.decimate(x, q, ftype='iir', zero_phase=True)), (q, n)
    decimation_filter(10)[0, 0] = 99.0                  # a caller's copy: the design is not changed
    assert decimation_filter(10)[0, 0] != 99.0
