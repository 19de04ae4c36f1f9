"""Sea state from the craft's own motions: the craft as a wave buoy (pure Python, numpy + scipy.signal).

Inputs: IMU samples (sensor_msgs/Imu content: orientation in map ENU, angular velocity and
specific force in base_link FLU, REP-145) and odometry (ground velocity and heading).
Outputs: significant wave height Hs, peak period Tp of the waves themselves, propagation
direction (ENU), and the encounter phase r of the dominant wave (0 at a hit, thesis eq. 72-73),
each with an uncertainty; or nothing where the data cannot support it.

Method (every update, over the last ``window`` s of valid samples):

1. Heave and slopes. The specific force is rotated into map with the AHRS attitude and g is
   taken out: a_z = (R f)_z - g (attitude used to remove gravity: Bender et al. 2010 show
   Hs within about 1 % this way, 26 % high without). A craft much shorter than the waves
   follows the surface, so its up axis n = R e_z is the surface normal: slopes
   dzeta/dE = -n_E / n_U, dzeta/dN = -n_N / n_U.
2. Spectra (scipy.signal.welch / csd, Hann, ``segment`` s segments, 50 % overlap) after
   anti-alias decimation to ``analysis_rate`` (scipy.signal.decimate). Heave displacement
   spectrum S_z = S_a / omega_e^4 / |H(omega_e)|^2 (double integration in the frequency domain,
   between ``low_cut`` and ``high_cut``; H is the craft's heave response to the wave, the "own
   response" a ship-as-a-wave-buoy method must undo: ``heave_response``, a second-order system with
   ``heave_natural_frequency`` and ``heave_damping_ratio`` whose numerator carries the share
   ``heave_wave_inertia_ratio`` of its inertia and damping the sea itself supplies, as the plant's
   relative-motion sea does. On the SI plant that share is 1.000, so H = 1: the craft heaves with
   the surface and there is no resonance to undo). Hs = 4 sqrt(m0).
3. Encounter peak frequency: Young's weighted integral omega_e = int omega S^4 / int S^4
   (Young 1995, Ocean Eng. 22(7): far less variable than the arg max of a raw periodogram).
4. Apparent direction as a pitch-roll buoy (Longuet-Higgins et al. 1963): the quadrature
   spectra of heave with the two slopes around the peak give the first directional moments
   a1, b1; beta_a = atan2(b1, a1), the spread sigma = sqrt(2 (1 - r1)). For a wave met with a
   positive encounter frequency the slope lags the heave by 90 deg, so the sign of the
   quadrature spectrum resolves the 180 deg ambiguity of the slopes. When the craft overtakes
   the waves (negative encounter frequency) time runs backwards for the craft and the apparent
   direction is reversed.
4a. The craft's attitude is not the slope (``attitude_correction``). A buoy drifts with the water
   and meets each wave at its own frequency; a craft under way meets it at omega_e != omega, and
   its roll and pitch then answer more than the slope (a ship-as-a-wave-buoy method's "own
   response", here in closed form from the hull constants, ``craft_*``):
   - roll (``roll_response``): the Froude-Krylov sway force accelerates the craft as the water at
     the fixed point (i omega V) while it meets the wave at omega_e, and it carries its sway added
     mass A_22 (met by the diffraction force along its path, at omega_e), so it does not drift
     with the orbital velocity V; the damping D_v of the relative sway velocity acts at the hull's
     centre of lateral resistance z_h below G and rolls the craft. Transverse slope read =
     G_r(omega, omega_e) x the wave's: 0.94 in a bow sea of Tp 9 s at 5 m/s; beam-on the roll
     resonance alone;
   - pitch (``pitch_response``, ``munk_coefficient``): the pitch resonance, whose numerator carries the
     added and Froude-Krylov pitch inertia ``craft_pitch_wave_inertia`` the sea supplies on the slope
     (0.99 of the slope at 2 rad/s on the SI plant), and the Munk moment -(A_11 - A_33) u w of a hull at
     surge speed u whose body heave velocity w is -d zeta / dt at the fixed point (a craft riding the
     surface), theta = H_p (dzeta/dx + mu d zeta / dt), mu = ``craft_munk_mass`` u / C_55. The SI
     plant's Munk moment acts on the heave relative to the water, which a craft riding the surface
     does not meet, so ``craft_munk_mass`` is 0 (on eq. 48's plant, whose Munk moment acted on the
     absolute heave, the longitudinal slope read 1.13 x in a bow sea of Tp 9 s, 0.87 x in a quartering
     one).
   Both are undone bin by bin over the peak, in the frame of the craft's mean heading, on the
   Doppler branch the direction picks (three passes of the fixed point). Measured on the plant
   before its diffraction terms (docs/sea_state_estimator.md "Bow seas of Tp 9 s"): the craft's
   slopes were 0.70 / 1.12 of the surface's at the CG in that bow sea, and the direction read
   13 deg toward the head sea for it; with them the roll is 0.96 of the slope in a regular bow
   wave (docs/plant.md "One frame"), and the roll model here is the one of that plant.
5. Doppler undone, following-sea ambiguity resolved: with U the ground velocity along a
   candidate direction, omega_e = omega - omega^2 U / g (Fossen eq. 8.80 form,
   signed). Candidates: beta_a with +omega_e (0, 1 or 2 roots: two in following seas below
   g / (4 U)) and beta_a + pi with -omega_e (overtaking). The wavenumber measured by the ratio
   of slope to heave spectra, k^2 = (S_sE + S_sN) / S_z (the buoy's "check factor"), picks the
   candidate with k = omega^2 / g closest in log ratio; if the runner-up is within
   ``ambiguity_ratio`` the choice is reported as ambiguous. Tp is the encounter peak's image
   on the chosen branch.
6. Encounter phase: the fundamental is the harmonic-sum maximum of the heave spectrum (a pulse
   train's harmonics carry as much heave as its fundamental), the heave acceleration is
   band-passed around it (Butterworth, scipy.signal.butter + sosfiltfilt, zero phase) and
   demodulated cycle by cycle over the last ``phase_cycles`` encounter periods (a lock-in); a
   straight line through the unwrapped cycle phases is the phase-locked tracker (slope = the
   frequency offset, intercept = the phase). Published only when the phase
   residual stays under ``phase_max_residual`` and the envelope varies less than
   ``phase_max_envelope_cv`` (a sea regular enough to predict) and the fundamental's
   acceleration amplitude is at least ``phase_min_acceleration`` (not too calm). r = 0 where
   the hit begins: ``hit_lead`` of a period before the peak of the upward load (the wave's heave
   maximum, corrected for the heave response phase). The thesis's hit window is the first
   tenth of the encounter period (sec. 5.4.3, eq. 72-73): its load peaks half of it, 0.05, in.
7. Pulse-train onset tracker (``_track_pulse``, tried first): the thesis's pulse sea switches
   its force on at once, so a_up steps within one IMU sample. The largest two-sample jumps over
   ``pulse_search`` s, their height-weighted lag autocorrelation (T_e) and a chain of one onset
   per cycle over ``pulse_cycles`` periods (pulse_cycles + 1 onsets) fitted by a line
   t_n = t_0 + n T_e give the phase
   (r = 0 at an onset), published when the chain is regular, sharp and large enough
   (``pulse_max_residual``, ``pulse_max_height_cv``, ``pulse_min_sharpness``, ``pulse_min_jump``).
   Once a pulse sea has been read (8), the onsets are timed in the wave's frame instead:
   tau = t - (k / omega_0) xi(t), xi the craft's position along the travel direction
   (dead-reckoned from the odometry's ground velocity), which runs at the wave's own period
   whatever the craft does (the rough-sea modes slow it at each hit or turn it, and the train
   then no longer repeats at one encounter period); the same chain and line fit, on tau, give
   the phase r = (tau(now) - tau_last) / T mod 1 and T itself (no Doppler to undo). Where that
   fails the sea is dropped and the tracker starts again on t.
8. Pulse measurement model (deviation: a real craft never meets the thesis's idealised pulse;
   such a sea can only be read through the model that defines it, as the spectral path reads
   irregular seas through linear wave theory). When the onset tracker holds a train, the
   steps at its onsets are read through the thesis's pulse (sec. 3.3, 5.4.3, eq. 71-73 as the
   plant implements it, slope scaling of docs/plant.md "Pulse force":
   K0 = m g GM_T k Hs / 2, M0 = m g GM_L k Hs / 2, V = K0 / l, k = omega_0^2 / g;
   Z = -V, K = K0 sin(gamma), M = -M0 cos(gamma) in FRD, gamma = beta - psi in NED):
   - the vertical specific-force step (``step_of_mean``, median over the onsets) is
     V / (m + A_33): the loads other than the pulse are continuous in the state, so only the
     pulse steps at its onset;
   - the roll and pitch angular-acceleration steps (kinks of the FLU gyro rates, ``slope_step``)
     are K / I_44' and -M / I_55' (FLU pitch is minus FRD's), so
     gamma = atan2(I_44' dp', I_55' dq' GM_T / GM_L) (``pulse_sea_from_steps``) and the ENU
     travel direction is beta = psi - gamma (psi: the ENU heading at the onsets);
   - omega_0 from the tracker's T_e through the Doppler relation along beta (the spectral path's
     candidates, in its order: met with +omega_e on either root, then overtaken). The pulse has
     no wavenumber to choose between them, so where there are several (following seas below
     g / (4 U)) the first is published and the estimate marked ambiguous;
   - Hs = 2 K0 / (m g GM_T k) = 2 V l / (m GM_T omega_0^2) (``pulse_height``).
   Published (wave_height, wave_period = the wave's own period, wave_direction as the
   spectral path's, status ``pulse``) when the spectral Hs is below the pulse model's; the
   craft constants are SeaEstimatorParams' ``craft_*`` and ``pulse_lever``.

9. Uncertainties (in /diagnostics): Hs's from the heave record's own autocorrelation, the variance of a
   Gaussian record's mean square (``height_degrees_of_freedom``: a Welch spectrum cannot see the slow envelope
   a craft riding with the wave groups meets); Tp's from the spectrum's resolution and the jackknife of the
   encounter peak over the Welch segments (``peak_jackknife_sigma``), both through the Doppler slope; the
   direction's from the spreading over the Welch degrees of freedom (Hann noise bandwidth 1.5 bins).

Nothing is published that the data cannot support: no estimate before ``min_window`` s of
valid samples, no period / direction in seas below ``calm_height``, no phase unless as above,
and nothing after the input stops for ``hold_time`` (stale). Bad input is counted under its
reason (``rejected`` counters) and never enters the buffers; a gap longer than ``max_gap``
restarts the analysis window. A sample tilted beyond ``max_tilt`` (broaching, capsizing) is counted
as ``imu_off_surface``: its up axis is not the surface normal, so its slopes are dropped, and those
of the samples within ``off_surface_margin`` before and after it (the heel's build-up and decay),
but its heave is kept (dropping it would leave a hole in the record the double integration cannot
bridge: the capsizes of the batch were read as metres of heave at a 20 s period that way).
"""
from __future__ import annotations

import functools
import math
from collections import deque
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np


def _signal():
    """scipy.signal, imported on first use rather than with this module: every autopilot node
    imports this module for SeaEstimatorParams (pwc_autopilot_ros.parameters), and only the
    estimator itself needs scipy.signal (about 1 s of CPU to import, more on a loaded machine).
    SeaStateEstimator() imports it when it is built, so a node pays for it at start-up, never
    in the middle of a control tick."""
    from scipy import signal
    return signal

GRAVITY = 9.81                      # m/s^2 (pwc_msgs_py.encounter.GRAVITY)
TWO_PI = 2.0 * math.pi
HANN_ENBW_BINS = 1.5                # equivalent noise bandwidth of the Hann window [bins of 1 / segment] (Harris 1978)


def decimation_filter(q: int) -> np.ndarray:
    """The anti-alias filter of a decimation by q, as second-order sections (a fresh copy): the
    one scipy.signal.decimate(ftype='iir', zero_phase=True) designs at every call (8th-order
    Chebyshev type I, 0.05 dB ripple, cut-off 0.8 of the decimated Nyquist frequency), to be
    applied forward and backward with sosfiltfilt, keeping every q-th sample. Designed once per
    q: the design (cheby1 + zpk2sos), three times per update, was a quarter of the estimator's
    time."""
    return _decimation_sos(int(q)).copy()


@functools.lru_cache(maxsize=8)
def _decimation_sos(q: int) -> np.ndarray:
    return _signal().cheby1(8, 0.05, 0.8 / q, output='sos')


@dataclass(frozen=True)
class SeaEstimatorParams:
    window: float = 100.0                # window: analysis window [s], [30, 600]
    min_window: float = 45.0             # min_window: no estimate before this much valid data [s], [10, 600]
    segment: float = 40.0                # segment: Welch segment length [s], [5, 300]
    update_period: float = 1.0           # update_period: spectra recomputed every [s], [0.1, 30]
    analysis_rate: float = 5.0           # analysis_rate: decimated sample rate of the analysis [Hz], [1, 50]
    low_cut: float = 0.04                # low_cut: lowest encounter frequency integrated [Hz], [0.005, 0.5]
    high_cut: float = 1.0                # high_cut: highest encounter frequency integrated [Hz], [0.2, 2.5]
    height_sigma_max_lag: float = 0.5    # height_sigma_max_lag: the heave autocorrelation summed for Hs's sigma up to
    #                                      this fraction of the record [-], [0.1, 1] (height_degrees_of_freedom; a fit:
    #                                      of 0.25, 0.5 and 1 the one whose median |Hs error| / sigma on a perfect buoy
    #                                      in Gaussian seas is centred on an honest sigma's 0.674: 0.40-1.09 over 15
    #                                      seas, 30 seeds each (the cut trades the noise floor of the squared sample
    #                                      autocorrelations against the correlation beyond it; docs/
    #                                      sea_state_estimator.md "What the estimator says of its own uncertainty")
    heave_natural_frequency: float = 6.033  # heave_natural_frequency: craft heave resonance [rad/s], [1, 100]:
    #                                      sqrt(rho g A_wp / (m + A_33)) = sqrt(49,985 N/m / 1,373.3 kg), the SI plant
    heave_damping_ratio: float = 0.2206  # heave_damping_ratio: of the heave resonance [-], [0, 2]: B_33 / (2 sqrt(
    #                                      rho g A_wp (m + A_33))) = 3,656 N s/m / 16,571 N s/m
    heave_wave_inertia_ratio: float = 1.0   # heave_wave_inertia_ratio: (A_33 + m_w) / (m + A_33) [-], [0, 1.5]: the
    #                                      share of the craft's heave inertia the sea itself supplies (added mass on the
    #                                      water's acceleration, Froude-Krylov inertia m_w = rho int S dx = 348 kg):
    #                                      (1,025.3 + 348) / 1,373.3 = 1.000, so the craft heaves with the surface
    peak_band: float = 0.35              # peak_band: +- fraction of the peak frequency for direction / k [-]
    calm_height: float = 0.15            # calm_height: below this Hs no period / direction is published [m]
    ambiguity_ratio: float = 1.3         # ambiguity_ratio: runner-up k mismatch within this factor -> ambiguous [-]
    phase_cycles: float = 5.0            # phase_cycles: encounter periods the phase tracker fits [-], [2, 20]
    phase_max_residual: float = 0.35     # phase_max_residual: rms phase residual to publish the phase [rad]
    phase_max_envelope_cv: float = 0.25  # phase_max_envelope_cv: envelope std / mean to publish the phase [-]
    phase_min_acceleration: float = 0.005  # phase_min_acceleration: fundamental heave accel amplitude [m/s^2]
    phase_low_cut: float = 0.07          # phase_low_cut: lowest encounter frequency the tracker locks to [Hz]
    phase_harmonics: int = 4             # phase_harmonics: harmonics summed to find the fundamental [-], [1, 8]
    hit_lead: float = 0.05               # hit_lead: a hit starts this fraction of the encounter period before the
    #                                      peak of the upward load the tracker locks to (thesis 5.4.3: the hit
    #                                      window is the first 0.1 of the period, its centroid 0.05 in) [-]
    pulse_search: float = 100.0          # pulse_search: span of the pulse-onset search [s], [10, 600]
    pulse_cycles: int = 5            # pulse_cycles: encounter periods the pulse-onset chain fits [-], [2, 20]
    pulse_threshold: float = 0.6         # pulse_threshold: candidate onset jump, fraction of the largest [-]
    pulse_lag_ratio: float = 0.8         # pulse_lag_ratio: onset autocorrelation at T_e / its largest [-]
    pulse_max_residual: float = 0.02     # pulse_max_residual: rms onset residual of the line fit [period]
    pulse_max_height_cv: float = 0.3     # pulse_max_height_cv: onset jump std / mean to publish [-]
    pulse_min_sharpness: float = 3.0     # pulse_min_sharpness: onset jump / rms jerk within 0.3 s of it [-]
    pulse_min_jump: float = 0.05         # pulse_min_jump: smallest onset step of a_up [m/s^2]
    pulse_fit_span: float = 0.1          # pulse_fit_span: half-span of the step fits at each onset [s], [0.04, 0.5]
    # the craft constants of the pulse measurement model (module docstring, 8): what the autopilot knows of its hull
    craft_mass: float = 348.0            # craft_mass: m, dry weight [kg] (thesis Table 2, eq. 24)
    craft_heave_added_mass: float = 1025.29  # craft_heave_added_mass: A_33 = -Z_wdot [kg] (strip theory over the
    #                                      Lewis sections, as the plant: docs/plant.md, CraftParameters.added_mass)
    craft_gm_t: float = 0.625            # craft_gm_t: transverse metacentric height GM_T [m] (eq. 43)
    craft_gm_l: float = 3.47             # craft_gm_l: longitudinal metacentric height GM_L [m] (eq. 44)
    craft_roll_inertia: float = 85.70    # craft_roll_inertia: I_44' = I_xx + A_44 = 48.94 + 36.76 [kg m^2]
    #                                      (half cylinder eq. 20-23; strip theory K_pdot, docs/plant.md)
    craft_pitch_inertia: float = 715.19  # craft_pitch_inertia: I_55' = I_yy + A_55 = 187.20 + 527.99 [kg m^2]
    #                                      (eq. 20-23; strip theory's M_qdot, docs/plant.md)
    pulse_lever: float = 0.5             # pulse_lever: l, from the CG to where V acts [m] (thesis sec. 3.3, 5.4.3)
    attitude_correction: bool = True     # attitude_correction: undo the craft's roll / pitch response (4a)
    # the craft constants of the attitude response (module docstring, 4a: roll and pitch are not the slope)
    craft_surge_added_mass: float = 18.458   # craft_surge_added_mass: A_11 = -X_udot [kg] (docs/plant.md)
    craft_sway_added_mass: float = 223.504   # craft_sway_added_mass: A_22 = -Y_vdot [kg] (docs/plant.md)
    craft_sway_damping: float = 3000.0   # craft_sway_damping: linear sway damping D_v [N s/m] (docs/plant.md)
    craft_lateral_force_depth: float = 0.224  # craft_lateral_force_depth: z_h, hull lateral force below G [m]
    #                                      (KG - T/2 = 0.34 - 0.116, docs/plant.md "Heel in turns")
    craft_roll_damping: float = 40.0     # craft_roll_damping: linear roll damping B_44 [N m s/rad]
    craft_pitch_damping: float = 2292.6  # craft_pitch_damping: linear pitch damping B_55 [N m s/rad] (zero-speed
    #                                      strip theory at the pitch resonance, as the plant: docs/plant.md)
    craft_pitch_wave_inertia: float = 750.99  # craft_pitch_wave_inertia: A_55 + J_w [kg m^2]: the pitch inertia the sea
    #                                      supplies on the slope's acceleration (added inertia 527.99, Froude-Krylov
    #                                      J_w = rho int x^2 S dx = 223.00; the plant's waves.long_wave_loads)
    craft_munk_mass: float = 0.0         # craft_munk_mass: A_11 - A_33 of a Munk moment on the absolute heave velocity
    #                                      [kg]: 0, the plant's Munk moment acts on the heave relative to the water
    phase_max_age: float = 2.0           # phase_max_age: phase extrapolated at most this past the last sample [s]
    max_gap: float = 0.5                 # max_gap: a larger gap between samples restarts the window [s]
    hold_time: float = 10.0              # hold_time: estimate held this long after the input stops, then stale [s]
    max_specific_force: float = 156.9    # max_specific_force: out-of-range IMU sample above this [m/s^2] (16 g)
    max_angular_rate: float = 7.85       # max_angular_rate: out-of-range IMU sample above this [rad/s] (450 deg/s)
    max_tilt: float = 0.7854             # max_tilt: up axis further than this from the vertical: the craft is not
    #                                      riding the surface (capsizing, broaching): counted as imu_off_surface, its
    #                                      slopes dropped, its heave kept [rad] (45 deg: the steepest wave's slope is 30 deg,
    #                                      Stokes' 120 deg limiting crest; the hull's GZ peaks at 32 deg,
    #                                      python -m pwc_sim_ros.hydrostatics), [0.35, 1.4]
    off_surface_margin: float = 1.3      # off_surface_margin: slopes also dropped this long before and after a sample
    #                                      past max_tilt, the heel's build-up and decay [s] (the roll natural period
    #                                      2 pi sqrt(I_44' / m g GM_T) = 1.26 s, docs/plant.md), [0, 10]
    g: float = GRAVITY                   # g: gravity [m/s^2]


@dataclass(frozen=True)
class Candidate:
    direction: float          # ENU propagation direction [rad]
    omega: float              # true peak frequency [rad/s]
    sign: int                 # +1: met with positive encounter frequency, -1: overtaken
    root: int                 # which root of the Doppler quadratic (+1 / -1)
    mismatch: float           # |ln(k / k_measured)|


@dataclass
class SeaEstimate:
    """One update's result. None where not supported."""
    t: float
    wave_height: Optional[float] = None
    wave_height_sigma: Optional[float] = None
    wave_period: Optional[float] = None
    wave_period_sigma: Optional[float] = None
    wave_direction: Optional[float] = None
    wave_direction_sigma: Optional[float] = None
    encounter_period: Optional[float] = None
    spreading: Optional[float] = None          # circular spread of the sea [rad]
    check_factor: Optional[float] = None       # k_measured / k(omega) of the chosen candidate [-]
    ambiguous: bool = False                    # following-sea ambiguity not resolved
    candidates: int = 0
    narrowness: Optional[float] = None         # Longuet-Higgins spectral width nu [-]
    phase_ok: bool = False
    phase_residual: Optional[float] = None     # rad
    envelope_cv: Optional[float] = None
    phase_reason: str = ''
    status: str = ''


def heave_response(omega, natural_frequency: float, damping_ratio: float, wave_inertia_ratio: float = 0.0):
    """H(omega) = z / zeta of a second-order heave, complex: (k + r (i c w - M w^2)) / (k - M w^2 + i c w). r = 0
    (the default): the sea's force on the hull alone, k zeta; r = ``heave_wave_inertia_ratio``: the sea's
    relative-motion form, its inertia r M (added mass and Froude-Krylov inertia) on the water's acceleration and
    the damping on the velocity relative to the water (plant waves.long_wave_loads; r = 1: H = 1, the craft
    heaves with the surface, and there is no resonance to undo)."""
    x = np.asarray(omega, dtype=float) / natural_frequency
    d = 2j * damping_ratio * x
    return (1.0 + wave_inertia_ratio * (d - x * x)) / (1.0 - x * x + d)


def height_degrees_of_freedom(z, max_lag_fraction: float = 0.5) -> float:
    """nu of the chi-square that the mean square of the record ``z`` follows [-]: 2 m0^2 / Var(m0 estimate).

    For a Gaussian record of N samples, Var(m0 estimate) / m0^2 = (2 / N) sum_{|k| < N} (1 - |k| / N) rho_k^2
    (Bendat & Piersol 2010, Random Data, 4th ed., sec. 8.2.2, the mean-square estimate), rho_k its
    autocorrelation. The biased sample autocovariance c_k = (1 - |k| / N) R_k estimates it, so
    (1 - |k| / N) rho_k^2 = (c_k / c_0)^2 / (1 - |k| / N), summed up to ``max_lag_fraction`` of the record.
    This sees what a Welch spectrum cannot: a craft riding with the wave groups meets an envelope that
    changes over longer than a Welch segment, so its encounter spectrum is narrower than the segment
    resolves, and the record holds fewer independent samples of the sea than that spectrum's width says.
    Biased both ways, which the fitted cut trades: each squared sample autocorrelation carries a noise floor
    of about 1 / N (nu too small for broad records: white noise of N = 400 reads about 200), and correlation
    beyond the cut is lost (nu too large for records correlated longer)."""
    x = np.asarray(z, dtype=float)
    x = x - np.mean(x)
    n = len(x)
    if n < 4:
        return 1.0
    m = max(2, min(n, int(max_lag_fraction * n)))
    spec = np.fft.rfft(x, 2 * n)                              # zero-padded: the linear, not circular, lags
    c = np.fft.irfft(spec * np.conj(spec), 2 * n)[:m] / n    # biased autocovariance, lags 0 .. m - 1
    if not c[0] > 0.0:
        return 1.0
    k = np.arange(1, m)
    s = 1.0 + 2.0 * float(np.sum((c[1:] / c[0]) ** 2 / (1.0 - k / n)))
    return float(n / s)


def young_peak(x, s, q: int = 4) -> float:
    """Young's (1995) weighted-integral peak: int x S^q dx / int S^q dx."""
    x = np.asarray(x, dtype=float)
    w = np.asarray(s, dtype=float) ** q
    den = np.trapezoid(w, x) if len(x) > 1 else 0.0
    if not den > 0.0:
        return float(x[int(np.argmax(s))]) if len(x) else math.nan
    return float(np.trapezoid(w * x, x) / den)


def welch_kwargs(fs: float, nperseg: int) -> dict:
    """The estimator's Welch / CSD / spectrogram set-up (module docstring, 2): Hann segments of ``nperseg``
    samples at ``fs`` [Hz], half overlapping, zero-padded to 4 nperseg, linear detrend."""
    return dict(fs=fs, nperseg=nperseg, noverlap=nperseg // 2, nfft=4 * nperseg, window='hann', detrend='linear')


def peak_jackknife_sigma(x, segment_spectra, q: int = 4) -> float:
    """Jackknife standard error of Young's peak (young_peak) over the Welch segments [the unit of x].

    ``segment_spectra``: (n_seg, len(x)), each segment's periodogram (their mean is the Welch spectrum).
    The n leave-one-segment-out means give peaks p_i; the variance is (n - 1) / n sum (p_i - mean p)^2
    (Thomson & Chave 1991, "Jackknifed error estimates for spectra, coherences, and transfer functions", in
    Advances in Spectrum Analysis and Array Processing, ch. 2). Unlike the resolution term it sees the sea
    sample's own scatter: a short record of a real sea moves its peak by more than a bin. 0 with one segment."""
    sx = np.asarray(segment_spectra, dtype=float)
    n = sx.shape[0] if sx.ndim == 2 else 0
    if n < 2:
        return 0.0
    total = np.sum(sx, axis=0)
    peaks = np.array([young_peak(x, (total - sx[i]) / (n - 1), q) for i in range(n)])
    return float(math.sqrt((n - 1) / n * np.sum((peaks - np.mean(peaks)) ** 2)))


def doppler_roots(omega_e: float, u_along: float, g: float = GRAVITY) -> List[tuple]:
    """Positive roots omega of omega - omega^2 U / g = omega_e, as (omega, root_sign)."""
    if abs(u_along) < 1e-6:
        return [(omega_e, 1)] if omega_e > 0.0 else []
    a = u_along / g
    disc = 1.0 - 4.0 * a * omega_e
    if disc < 0.0:
        return []
    out = []
    for sgn in (1, -1):
        w = (1.0 - sgn * math.sqrt(disc)) / (2.0 * a)
        if w > 1e-6 and all(abs(w - o) > 1e-9 for o, _ in out):
            out.append((w, sgn))
    return out


def map_to_true_frequency(omega_e, u_along: float, sign: int, root: int, g: float = GRAVITY):
    """omega on the chosen Doppler branch for each encounter frequency (nan where none)."""
    we = sign * np.asarray(omega_e, dtype=float)
    if abs(u_along) < 1e-6:
        return np.where(we > 0.0, we, np.nan)
    a = u_along / g
    disc = 1.0 - 4.0 * a * we
    with np.errstate(invalid='ignore'):
        w = (1.0 - root * np.sqrt(disc)) / (2.0 * a)
    return np.where((disc >= 0.0) & (w > 0.0), w, np.nan)


def roll_response(omega, omega_e, p: SeaEstimatorParams):
    """G_r = (measured transverse slope) / (wave's transverse slope), complex, of a craft whose hull
    lateral force acts ``craft_lateral_force_depth`` z_h below G (module docstring, 4a), for a
    wave of intrinsic frequency omega [rad/s] met at the signed encounter frequency omega_e
    [rad/s] (representation exp(i omega_e t) along the track).

    Sway: (m + A_22) dv/dt = m dv_w/dt + A_22 Dv_w/Dt + D_v (v_w - v), with the Froude-Krylov
    force m dv_w/dt = -m g dzeta/dy taken at the fixed point (the fluid's acceleration: i omega V)
    and the diffraction force A_22 Dv_w/Dt along the craft's path (i omega_e V; the plant's
    waves.long_wave_loads), V = i (g / omega) dzeta/dy the orbital sway velocity, so
    v - V = i V m (omega - omega_e) / (D_v + i omega_e (m + A_22)): a craft meeting the wave at
    omega_e != omega does not drift with the water. The relative sway velocity's damping force
    acts at z_h: K = z_h D_v (v - V). Roll:
    (C_44 - I_44' omega_e^2 + i omega_e B_44) phi = -C_44 dzeta/dy + K, C_44 = m g GM_T, so
    G_r = [C_44 + z_h D_v (g / omega) m (omega - omega_e) / (D_v + i omega_e (m + A_22))]
          / (C_44 - I_44' omega_e^2 + i omega_e B_44).
    Bow sea Tp 9 s at 5 m/s (omega 0.70, omega_e 0.87 rad/s): 0.94 (measured on the plant's
    regular wave 0.96, tests/test_waves_on_plant.py); beam (omega_e = omega): the roll resonance
    alone. (Before the plant's diffraction terms the numerator had omega m - omega_e (m + A_22):
    0.65 in that bow sea.)"""
    w = np.asarray(omega, dtype=float)
    we = np.asarray(omega_e, dtype=float)
    m = p.craft_mass
    m2 = m + p.craft_sway_added_mass
    c44 = m * p.g * p.craft_gm_t
    dv = p.craft_sway_damping
    with np.errstate(divide='ignore', invalid='ignore'):
        k = p.craft_lateral_force_depth * dv * (p.g / w) * m * (w - we) / (dv + 1j * we * m2)
    return (c44 + k) / (c44 - p.craft_roll_inertia * we * we + 1j * we * p.craft_roll_damping)


def pitch_response(omega_e, p: SeaEstimatorParams):
    """H_p = theta / (the pitch's forcing in slope units), complex: the pitch resonance with the
    pitch damping, added inertia and Froude-Krylov inertia on the pitch relative to the wave slope (the plant's
    waves.long_wave_loads), (C_55 - J omega_e^2 + i omega_e B_55) / (C_55 - I_55' omega_e^2 + i omega_e B_55),
    C_55 = m g GM_L, J = ``craft_pitch_wave_inertia`` (module docstring, 4a). The planing stiffness K_pl(U)
    (12,000-58,000 N m/rad at 4-8 m/s) is left out: it adds to C_55 above and below and brings H_p nearer 1."""
    we = np.asarray(omega_e, dtype=float)
    c55 = p.craft_mass * p.g * p.craft_gm_l
    b55 = 1j * we * p.craft_pitch_damping
    return (c55 - p.craft_pitch_wave_inertia * we * we + b55) / (c55 - p.craft_pitch_inertia * we * we + b55)


def munk_coefficient(u: float, p: SeaEstimatorParams) -> float:
    """mu = (A_11 - A_33) u / C_55 [s]: the pitch the Munk moment -(A_11 - A_33) u w adds per unit
    of d zeta / dt at the fixed point (w = -d zeta / dt for a craft riding the surface at surge
    speed u; module docstring, 4a), A_11 - A_33 = ``craft_munk_mass``: 0 for the plant, whose Munk
    moment acts on the heave relative to the water (a craft riding the surface meets none)."""
    return p.craft_munk_mass * u / (p.craft_mass * p.g * p.craft_gm_l)


def heave_step_acceleration(tau, natural_frequency: float, damping_ratio: float):
    """Vertical acceleration after a unit step of the force per mass at tau = 0 [-] of the heave
    second-order system (heave_response): exp(-z w tau) (cos w_d tau - z w / w_d sin w_d tau)
    for tau >= 0 (1 at the step, then the hull's ringing), 0 before."""
    tau = np.asarray(tau, dtype=float)
    z, w = damping_ratio, natural_frequency
    wd = w * math.sqrt(max(1.0 - z * z, 1e-9))
    ts = np.maximum(tau, 0.0)
    g = np.exp(-z * w * ts) * (np.cos(wd * ts) - z * w / wd * np.sin(wd * ts))
    return np.where(tau >= 0.0, g, 0.0)


def step_of_mean(t, y, t0: float, dt: float, natural_frequency: float, damping_ratio: float) -> float:
    """Step [units of y] near t0 of the vertical acceleration sampled as means over (t_i - dt, t_i]
    (the IMU's integrate-and-dump specific force): least squares of
    y = c0 + c1 s + c2 s^2 + D g_i + E h1_i + F h2_i, s = t_i - dt/2 - t_on, with g_i the interval
    mean of the hull's response to a unit step at t_on (heave_step_acceleration: the push's own
    ringing, which a bare step reads 8 % high) and h1, h2 the interval means of max(t - t_on, 0)
    and its square / 2 (the slope and curvature the other motions add after the onset: at speed
    the pitch the hit starts drives the hull's body heave velocity and its damping, 6 % low in a
    head sea without them). The onset t_on is searched within a sample of t0 (the tracker's
    two-sample centroid is a bare step's) for the smallest residual; returns D there."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    sub = (np.arange(16) + 0.5) / 16.0                   # midpoints of 16 sub-intervals
    best = (math.inf, 0.0)
    for t_on in t0 + dt * np.linspace(-1.0, 1.0, 41):
        g = np.mean(heave_step_acceleration(t[:, None] - dt * (1.0 - sub[None, :]) - t_on,
                                            natural_frequency, damping_ratio), axis=1)
        s = t - 0.5 * dt - t_on
        a = np.maximum(t - dt - t_on, 0.0)
        b = np.maximum(t - t_on, 0.0)
        x = np.column_stack([np.ones_like(t), s, s * s, g, (b * b - a * a) / (2.0 * dt),
                             (b ** 3 - a ** 3) / (6.0 * dt)])
        coef, *_ = np.linalg.lstsq(x, y, rcond=None)
        res = float(np.sum((x @ coef - y) ** 2))
        if res < best[0]:
            best = (res, float(coef[3]))
    return best[1]


def slope_step(t, y, t0: float) -> float:
    """Step of the slope dy/dt at t0 [units of y / s] of a signal sampled at instants t (the gyro's
    rates: an angular-acceleration step is a kink in the rate): least squares of
    y = c0 + c1 s + c2 s^2 + c3 s^3 + D max(s, 0), s = t - t0; returns D."""
    s = np.asarray(t, dtype=float) - t0
    x = np.column_stack([np.ones_like(s), s, s * s, s ** 3, np.maximum(s, 0.0)])
    return float(np.linalg.lstsq(x, np.asarray(y, dtype=float), rcond=None)[0][4])


def pulse_sea_from_steps(d_fz: float, d_pdot: float, d_qdot: float, p: SeaEstimatorParams) -> Optional[dict]:
    """The pulse's loads from the steps at an onset (module docstring, 8): the vertical specific
    force step d_fz [m/s^2] and the FLU roll and pitch angular-acceleration steps d_pdot, d_qdot
    [rad/s^2]. V = (m + A_33) d_fz [N]; the relative travel direction gamma (FRD, beta - psi in
    NED, PulseWaves) from K = K0 sin(gamma) = I_44' d_pdot and M = -M0 cos(gamma) = -I_55' d_qdot
    (FLU pitch is minus FRD's), M0 / K0 = GM_L / GM_T. None unless the craft was pushed up."""
    v = (p.craft_mass + p.craft_heave_added_mass) * d_fz
    if not v > 0.0:
        return None
    gamma = math.atan2(d_pdot * p.craft_roll_inertia, d_qdot * p.craft_pitch_inertia * p.craft_gm_t / p.craft_gm_l)
    return {'vertical_force': v, 'gamma': gamma}


def pulse_height(vertical_force: float, omega0: float, p: SeaEstimatorParams) -> float:
    """Hs [m] of the slope-scaled pulse (docs/plant.md "Pulse force") that pushes with V
    [N] at wave frequency omega0 [rad/s]: K0 = V l = m g GM_T k Hs / 2, k = omega0^2 / g, so
    Hs = 2 V l / (m GM_T omega0^2)."""
    return 2.0 * vertical_force * p.pulse_lever / (p.craft_mass * p.craft_gm_t * omega0 * omega0)


class SeaStateEstimator:
    """The estimator's state: sample buffers, counters, the last estimate. See the module docstring."""

    REASONS = ('imu_nonfinite', 'imu_out_of_range', 'imu_bad_orientation', 'imu_stamp_backwards',
               'imu_gap', 'imu_off_surface', 'odom_nonfinite', 'odom_stamp_backwards')

    def __init__(self, params: SeaEstimatorParams = SeaEstimatorParams()):
        _signal()                   # import scipy.signal now (node start-up), not at the first analysis
        self.params = params
        self.rejected: Dict[str, int] = {r: 0 for r in self.REASONS}
        self._imu = deque()         # (t, a_up, slope_e, slope_n, roll rate p, pitch rate q (FLU))
        self._odom = deque()        # (t, v_east, v_north, yaw, east, north): position integrated from the velocity
        self._pos = (0.0, 0.0)      # (east, north) [m] of the last odom sample, dead-reckoned (trapezoid)
        self._wave_warp = None      # (k / omega_0, beta ENU, Doppler candidates) of the last published pulse sea
        self._last_imu_t: Optional[float] = None
        self._off_surface_until = -math.inf   # slopes dropped until then (the heel after a sample past max_tilt)
        self._last_odom_t: Optional[float] = None
        self._next_update = -math.inf
        self.estimate: Optional[SeaEstimate] = None
        self._phase_model = None    # (omega_e, phi0, offset) with crest phase = omega_e t + phi0 + offset
        self._phase_warp = None     # None: the phase model runs on t; else _wave_warp: on the wave's time
        self._pulse_sea = None      # the pulse measurement model's sea of the last update (dict) or None
        self.updates = 0

    # -- inputs ------------------------------------------------------------------------
    def add_imu(self, t, orientation, angular_velocity, specific_force) -> Optional[str]:
        """One sensor_msgs/Imu sample: orientation (x, y, z, w) map ENU, FLU rates and specific force.
        Returns the rejection reason, or None when accepted."""
        p = self.params
        vals = (t,) + tuple(orientation) + tuple(angular_velocity) + tuple(specific_force)
        if not all(math.isfinite(v) for v in vals):
            return self._reject('imu_nonfinite')
        if (max(abs(v) for v in specific_force) > p.max_specific_force
                or max(abs(v) for v in angular_velocity) > p.max_angular_rate):
            return self._reject('imu_out_of_range')
        qx, qy, qz, qw = orientation
        nq = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        if abs(nq - 1.0) > 0.05:
            return self._reject('imu_bad_orientation')
        if self._last_imu_t is not None and t <= self._last_imu_t:
            return self._reject('imu_stamp_backwards')
        if self._last_imu_t is not None and t - self._last_imu_t > p.max_gap:
            self._reject('imu_gap')
            self._imu.clear()
            self._phase_model = None
            self._wave_warp = None
        self._last_imu_t = t
        qx, qy, qz, qw = qx / nq, qy / nq, qz / nq, qw / nq
        # rows of R (body -> map): third column is the body z axis in map, third row maps to up
        r20 = 2.0 * (qx * qz - qw * qy)
        r21 = 2.0 * (qy * qz + qw * qx)
        r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
        fx, fy, fz = specific_force
        a_up = r20 * fx + r21 * fy + r22 * fz - p.g
        n_e = 2.0 * (qx * qz + qw * qy)          # R[0, 2]
        n_n = 2.0 * (qy * qz - qw * qx)          # R[1, 2]
        n_u = r22
        off_surface = n_u < math.cos(p.max_tilt)
        if off_surface:
            # heeled past any wave's slope (broaching, capsizing): the up axis is not the surface normal,
            # so the slopes are dropped (the analysis interpolates across them); the heave is kept, since
            # the double integration needs every sample (a hole bridged by interpolation loses the
            # velocity the craft gained in it and reads metres of heave at a 20 s period)
            self._reject('imu_off_surface')
            s_e = s_n = math.nan
            self._off_surface_until = t + p.off_surface_margin
            # and the heel's build-up before it, already in the window
            for i in range(len(self._imu) - 1, -1, -1):
                row = self._imu[i]
                if row[0] < t - p.off_surface_margin:
                    break
                if not math.isnan(row[2]):
                    self._imu[i] = (row[0], row[1], math.nan, math.nan) + row[4:]
        elif t < self._off_surface_until:
            s_e = s_n = math.nan                 # the heel's decay after it
        else:
            s_e, s_n = -n_e / n_u, -n_n / n_u
        self._imu.append((t, a_up, s_e, s_n, float(angular_velocity[0]), float(angular_velocity[1])))
        while self._imu and self._imu[0][0] < t - p.window:
            self._imu.popleft()
        return 'imu_off_surface' if off_surface else None

    def add_odom(self, t, u, v, yaw) -> Optional[str]:
        """pwc/odom: body surge / sway over ground (FLU) and ENU yaw."""
        if not all(math.isfinite(x) for x in (t, u, v, yaw)):
            return self._reject('odom_nonfinite')
        if self._last_odom_t is not None and t <= self._last_odom_t:
            return self._reject('odom_stamp_backwards')
        self._last_odom_t = t
        c, s = math.cos(yaw), math.sin(yaw)
        ve, vn = c * u - s * v, s * u + c * v
        if self._odom:
            t0, ve0, vn0 = self._odom[-1][:3]
            self._pos = (self._pos[0] + 0.5 * (ve + ve0) * (t - t0), self._pos[1] + 0.5 * (vn + vn0) * (t - t0))
        self._odom.append((t, ve, vn, yaw) + self._pos)
        while self._odom and self._odom[0][0] < t - self.params.window:
            self._odom.popleft()
        return None

    def _reject(self, reason: str) -> str:
        self.rejected[reason] += 1
        return reason

    # -- state -------------------------------------------------------------------------
    def stale(self, now: float) -> bool:
        """No valid IMU sample for hold_time: the estimate is no longer published."""
        return self._last_imu_t is None or now - self._last_imu_t > self.params.hold_time

    def data_span(self) -> float:
        return self._imu[-1][0] - self._imu[0][0] if len(self._imu) > 1 else 0.0

    def due(self, now: float) -> bool:
        return now >= self._next_update

    # -- outputs -------------------------------------------------------------------------
    def current(self, now: float) -> Optional[SeaEstimate]:
        """The estimate to publish at now (None: nothing, stale or not yet)."""
        if self.estimate is None or self.stale(now):
            return None
        return self.estimate

    def phase(self, now: float) -> Optional[float]:
        """Encounter phase r in [0, 1) at now (0 at a hit), or None."""
        est = self.current(now)
        if est is None or not est.phase_ok or self._phase_model is None:
            return None
        if self._last_imu_t is None or now - self._last_imu_t > self.params.phase_max_age:
            return None
        w, phi0 = self._phase_model
        return float(((w * self._wave_time(now) + phi0) / TWO_PI) % 1.0)

    def _wave_time(self, t):
        """The time the phase model runs on: t itself, or in the wave's frame (module docstring, 7)
        tau = t - (k / omega_0) xi(t), xi the craft's dead-reckoned position along the travel
        direction (extrapolated with the last velocity past the last odom sample)."""
        warp = self._phase_warp
        if warp is None:
            return t
        kw, beta = warp[:2]
        ce, cn = math.cos(beta), math.sin(beta)
        last = self._odom[-1]
        if np.ndim(t) == 0 and t >= last[0]:                 # the phase now: no array of the window
            return float(t - kw * (last[4] * ce + last[5] * cn + (last[1] * ce + last[2] * cn) * (t - last[0])))
        od = np.asarray(self._odom, dtype=float)
        xi = od[:, 4] * ce + od[:, 5] * cn
        t = np.asarray(t, dtype=float)
        xi_t = np.interp(t, od[:, 0], xi)
        past = t > od[-1, 0]
        xi_t = np.where(past, xi[-1] + (od[-1, 1] * ce + od[-1, 2] * cn) * (t - od[-1, 0]), xi_t)
        out = t - kw * xi_t
        return float(out) if out.ndim == 0 else out

    def update(self, now: float) -> Optional[SeaEstimate]:
        """Recompute the spectra (call when due(now)); returns the new estimate or None."""
        p = self.params
        self._next_update = now + p.update_period
        if self.stale(now):
            self._phase_model = None
            return None
        if self.data_span() < p.min_window or len(self._odom) < 2:
            return None
        self.updates += 1
        try:
            est = self._analyse(now)
        except (ValueError, FloatingPointError, np.linalg.LinAlgError) as e:  # pragma: no cover
            est = SeaEstimate(now, status=f'analysis failed: {e}')
        self.estimate = est
        return est

    # -- analysis ------------------------------------------------------------------------
    def _series(self):
        signal = _signal()
        p = self.params
        arr = np.asarray(self._imu, dtype=float)
        self._raw = arr
        t = arr[:, 0]
        dt_med = float(np.median(np.diff(t)))
        fs_in = 1.0 / dt_med
        q = max(1, int(round(fs_in / p.analysis_rate)))
        fs_in = q * p.analysis_rate                     # resample onto the grid the decimation needs
        tu = np.arange(t[0], t[-1], 1.0 / fs_in)
        cols = [np.interp(tu, t, arr[:, 1])]
        for i in (2, 3):                                # slopes: across the samples off the surface
            ok = np.isfinite(arr[:, i])
            cols.append(np.interp(tu, t[ok], arr[ok, i]) if np.count_nonzero(ok) > 1 else np.zeros_like(tu))
        if q > 1:
            sos = decimation_filter(q)
            cols = [signal.sosfiltfilt(sos, c)[::q] for c in cols]
            tu = tu[::q][:len(cols[0])]
        return tu, cols, fs_in / q

    def _analyse(self, now: float) -> SeaEstimate:
        signal = _signal()
        p = self.params
        t, (a_up, s_e, s_n), fs = self._series()
        est = SeaEstimate(now)
        z = self._heave(a_up, fs)
        nper = int(min(p.segment * fs, len(t)))
        kw = welch_kwargs(fs, nper)
        f, s_zz = signal.welch(z, **kw)
        _, c_ze_all = signal.csd(z, s_e, **kw)
        _, c_zn_all = signal.csd(z, s_n, **kw)
        _, s_ee = signal.welch(s_e, **kw)
        _, s_nn = signal.welch(s_n, **kw)
        _, s_en_all = signal.csd(s_e, s_n, **kw)
        band = (f >= p.low_cut) & (f <= p.high_cut)
        if np.count_nonzero(band) < 3:
            est.status = 'window too short for the band'
            return est
        fb = f[band]
        we = TWO_PI * fb
        s_z = s_zz[band]                                                 # m^2 / Hz
        # Hs = 4 sigma of the band-limited heave (over the untapered 80 % of the window): the
        # Welch band would cut the Hann leakage of long encounter periods below low_cut
        n = len(z)
        z_mid = z[n // 10: n - n // 10]
        m0 = float(np.var(z_mid))
        hs = 4.0 * math.sqrt(max(m0, 0.0))
        n_seg = max(1, (len(t) - nper) // (nper - nper // 2) + 1)
        dof_bin = 2.0 * n_seg * (1.0 if n_seg == 1 else 0.9)             # Hann, 50 % overlap
        # independent resolution cells in the band: its equivalent bandwidth (sum S)^2 / sum S^2 in bins of
        # 1 / (4 segment) (nfft = 4 nperseg), over the Hann window's equivalent noise bandwidth of 1.5 / segment
        # (Harris 1978, Proc. IEEE 66(1), table 1), i.e. 6 bins; dof = 2 T B_eff as for a Gaussian record
        dof = dof_bin * float(np.sum(s_z) ** 2 / max(np.sum(s_z ** 2), 1e-300)) / (4.0 * HANN_ENBW_BINS)
        est.wave_height = hs
        # Hs = 4 sqrt(m0): its relative sigma is half m0's, sqrt(2 / nu) (the record's own autocorrelation, not the
        # Welch cells above: those cannot see an envelope slower than a segment, height_degrees_of_freedom)
        est.wave_height_sigma = hs * 0.5 * math.sqrt(2.0 / max(height_degrees_of_freedom(z_mid,
                                                                                          p.height_sigma_max_lag), 1.0))
        m0 = float(np.trapezoid(s_z, fb))
        m1 = float(np.trapezoid(s_z * we, fb))
        m2 = float(np.trapezoid(s_z * we * we, fb))
        if m0 > 0 and m1 > 0:
            est.narrowness = math.sqrt(max(m0 * m2 / (m1 * m1) - 1.0, 0.0))
        # encounter peak (Young) and the peak region
        we_p = young_peak(we, s_z)
        est.encounter_period = TWO_PI / we_p
        if hs < p.calm_height:
            # too small a sea for a period or a direction; a strong periodic heave (the thesis's
            # pulse seas) still has a phase to track
            self._track_phase(t, a_up, fs, self._fundamental(fb, s_z), est)
            est.status = 'calm'
            self._apply_pulse_sea(est)
            return est
        pk = (we >= we_p * (1.0 - p.peak_band)) & (we <= we_p * (1.0 + p.peak_band))
        if np.count_nonzero(pk) < 1:
            pk = np.abs(we - we_p) == np.min(np.abs(we - we_p))
        # pitch-roll buoy: quadrature spectra of the wave's heave with the slopes, in the frame of
        # the craft's mean heading (forward f, left l), where its attitude response is undone (4a)
        od = np.asarray(self._odom, dtype=float)
        ve, vn = float(np.mean(od[:, 1])), float(np.mean(od[:, 2]))
        psi = math.atan2(float(np.mean(np.sin(od[:, 3]))), float(np.mean(np.cos(od[:, 3]))))
        cp, sp = math.cos(psi), math.sin(psi)
        u_fwd = ve * cp + vn * sp
        c_ze, c_zn = c_ze_all[band][pk], c_zn_all[band][pk]
        c_zf0, c_zl0 = cp * c_ze + sp * c_zn, -sp * c_ze + cp * c_zn
        see, snn, sen = s_ee[band][pk], s_nn[band][pk], np.real(s_en_all[band][pk])
        s_ff0 = cp * cp * see + sp * sp * snn + 2.0 * cp * sp * sen
        s_ll0 = sp * sp * see + cp * cp * snn - 2.0 * cp * sp * sen
        s_zp = s_z[pk]
        szz = float(np.sum(s_zp))
        we_pk = we[pk]

        def quadratures(best):
            """(q_e, q_n, sum of the slope spectra) over the peak, with the craft's roll and pitch
            response undone on best's Doppler branch (None: as measured)."""
            c_zf, c_zl, s_ff, s_ll = c_zf0, c_zl0, s_ff0, s_ll0
            if best is not None and p.attitude_correction:
                u_b = ve * math.cos(best.direction) + vn * math.sin(best.direction)
                w_pk = map_to_true_frequency(we_pk, u_b, best.sign, best.root, p.g)
                ok = np.isfinite(w_pk)
                w_pk = np.where(ok, w_pk, 1.0)
                g_r = roll_response(w_pk, best.sign * we_pk, p)
                g_r = np.where(ok, g_r if best.sign > 0 else np.conj(g_r), 1.0)
                a = np.where(ok, 1.0 / pitch_response(we_pk, p), 1.0)
                b = np.where(ok, -1j * best.sign * munk_coefficient(u_fwd, p) * w_pk, 0.0)
                c_zf = a * c_zf0 + b * s_zp
                s_ff = (np.abs(a) ** 2 * s_ff0 + np.abs(b) ** 2 * s_zp
                        + 2.0 * np.real(np.conj(a) * b * np.conj(c_zf0)))
                c_zl = c_zl0 / g_r
                s_ll = s_ll0 / np.abs(g_r) ** 2
            q_f = -float(np.sum(np.imag(c_zf)))
            q_l = -float(np.sum(np.imag(c_zl)))
            return cp * q_f - sp * q_l, sp * q_f + cp * q_l, float(np.sum(s_ff + s_ll))

        def candidates(q_e, q_n, k_meas):
            beta_a = math.atan2(q_n, q_e)
            out = []
            for sign, beta in ((1, beta_a), (-1, beta_a + math.pi)):
                u_al = ve * math.cos(beta) + vn * math.sin(beta)
                for w, root in doppler_roots(sign * we_p, u_al, p.g):
                    k = w * w / p.g
                    out.append(Candidate(math.atan2(math.sin(beta), math.cos(beta)), w, sign, root,
                                         abs(math.log(k / k_meas))))
            out.sort(key=lambda c: c.mismatch)
            return out

        best, cands, k_meas = None, [], math.nan
        q_e, q_n, sss = quadratures(None)
        for _ in range(3 if p.attitude_correction else 1):
            # the response depends on the branch the direction picks: a fixed point, 3 passes
            # (a pass without a slope signal or a Doppler solution keeps the one before)
            q = (q_e, q_n, sss) if best is None else quadratures(best)
            if not (szz > 0 and q[2] > 0):
                break
            km = math.sqrt(q[2] / szz)
            cs = candidates(q[0], q[1], km)
            if not cs:
                break
            (q_e, q_n, sss), cands, k_meas, best = q, cs, km, cs[0]
        if szz > 0 and sss > 0:
            a1, b1 = q_e / math.sqrt(szz * sss), q_n / math.sqrt(szz * sss)
            r1 = min(math.hypot(a1, b1), 1.0)
            est.spreading = math.sqrt(2.0 * (1.0 - r1))
        else:
            # no direction from the slopes; a pulse train still has its phase and its sea (8)
            self._track_phase(t, a_up, fs, self._fundamental(fb, s_z), est)
            est.status = 'no slope signal'
            self._apply_pulse_sea(est)
            return est
        est.candidates = len(cands)
        if not cands:
            est.status = 'no Doppler solution'
            return est
        best = cands[0]
        est.ambiguous = len(cands) > 1 and cands[1].mismatch - best.mismatch < math.log(p.ambiguity_ratio)
        est.check_factor = k_meas / (best.omega ** 2 / p.g)
        u_al = ve * math.cos(best.direction) + vn * math.sin(best.direction)
        # the encounter peak mapped through the chosen Doppler root (mapping the whole spectrum
        # weights it by |d omega_e / d omega|, which vanishes at the following-sea fold and skews
        # the peak there)
        tp = TWO_PI / best.omega
        est.wave_period = tp
        # uncertainty, both through the Doppler slope: the encounter bin width over sqrt(dof), and the jackknife
        # of the encounter peak over the Welch segments (the sea sample's own scatter), in quadrature
        dwe = TWO_PI * 4.0 * (f[1] - f[0]) if len(f) > 1 else we_p          # resolution 1 / segment
        slope = max(abs(1.0 - 2.0 * best.omega * u_al / p.g), 0.2)
        _, _, seg = signal.spectrogram(z, **kw, scaling='density', mode='psd')   # (n_f, n_seg), Welch's segments
        we_jack = peak_jackknife_sigma(we, seg[band].T)
        est.wave_period_sigma = tp / best.omega * math.hypot(2.0 * dwe / math.sqrt(max(dof, 1.0)), we_jack) / slope
        est.wave_direction = best.direction
        est.wave_direction_sigma = (est.spreading or 0.0) / math.sqrt(max(dof / 2.0, 1.0))
        self._track_phase(t, a_up, fs, self._fundamental(fb, s_z), est)
        est.status = 'ambiguous' if est.ambiguous else 'ok'
        self._apply_pulse_sea(est)
        return est

    def _heave(self, a_up, fs):
        """The wave's heave [m] from the vertical acceleration: double integration in the frequency
        domain, Z = A / (-omega^2 H(omega)) between low_cut and high_cut (cosine-tapered over the
        lowest and highest 20 % of the band), over the whole window (Tukey-tapered, 10 %)."""
        signal = _signal()
        p = self.params
        n = len(a_up)
        x = signal.detrend(a_up) * signal.windows.tukey(n, 0.1)
        spec = np.fft.rfft(x)
        f = np.fft.rfftfreq(n, 1.0 / fs)
        w = TWO_PI * np.maximum(f, 1e-9)
        gain = np.zeros(len(f))
        lo, hi = p.low_cut, p.high_cut
        inside = (f >= lo) & (f <= hi)
        gain[inside] = 1.0
        ramp_lo = (f >= 0.8 * lo) & (f < lo)
        gain[ramp_lo] = 0.5 - 0.5 * np.cos(math.pi * (f[ramp_lo] - 0.8 * lo) / (0.2 * lo))
        ramp_hi = (f > hi) & (f <= 1.2 * hi)
        gain[ramp_hi] = 0.5 + 0.5 * np.cos(math.pi * (f[ramp_hi] - hi) / (0.2 * hi))
        h = heave_response(w, p.heave_natural_frequency, p.heave_damping_ratio, p.heave_wave_inertia_ratio)
        return np.fft.irfft(spec * gain / (-(w ** 2) * h), n)

    def _fundamental(self, fb, s_z) -> float:
        """Encounter fundamental [rad/s] for the phase tracker: the harmonic-sum maximum of the heave
        spectrum above phase_low_cut (a pulse train's harmonics carry as much heave as its
        fundamental; a wave's spectrum has one peak, which this finds too)."""
        p = self.params
        cand = fb[(fb >= p.phase_low_cut) & (fb <= fb[-1])]
        if len(cand) == 0:
            return TWO_PI * float(fb[int(np.argmax(s_z))])
        hs = np.zeros(len(cand))
        for h in range(1, int(p.phase_harmonics) + 1):
            hs += np.interp(h * cand, fb, s_z, right=0.0)
        # the fundamental is a strong line itself (a broad sea's subharmonics are not)
        hs[np.interp(cand, fb, s_z) < 0.3 * float(np.max(s_z))] = 0.0
        f0 = float(cand[int(np.argmax(hs))])

        def hsum(f):
            return sum(float(np.interp(h * f, fb, s_z, right=0.0)) for h in range(1, int(p.phase_harmonics) + 1))
        # octave check: a subharmonic sums the same harmonics; prefer the multiple that holds the sum
        for m in (3, 2):
            if m * f0 <= fb[-1] and hsum(m * f0) >= 0.8 * hsum(f0):
                f0 = m * f0
                break
        return TWO_PI * f0

    def _track_phase(self, t, a_up, fs, we_p, est: SeaEstimate) -> None:
        """Band-pass + per-cycle demodulation phase-locked fit over the last phase_cycles periods (module docstring, 6)."""
        signal = _signal()
        p = self.params
        self._phase_model = None
        self._phase_warp = None
        self._pulse_sea = None
        if self._wave_warp is not None:
            # a pulse sea read: its onsets are regular in the wave's frame whatever the craft does
            # (a rough-sea mode slows it or turns it, and the train no longer repeats at one
            # encounter period; module docstring, 7)
            self._phase_warp = self._wave_warp
            if self._track_pulse(est):
                return
            self._phase_warp = self._wave_warp = None
        if self._track_pulse(est):
            return
        te = TWO_PI / we_p
        n_fit = int(p.phase_cycles * te * fs)
        n_edge = int(1.5 * te * fs)
        if n_fit + 2 * n_edge > len(t):
            est.phase_reason = 'window shorter than the phase fit'
            return
        f0 = we_p / TWO_PI
        lo, hi = 0.6 * f0, min(1.5 * f0, 0.45 * fs)
        if not 0.0 < lo < hi:
            est.phase_reason = 'band outside the analysis rate'
            return
        sos = signal.butter(4, [lo, hi], btype='bandpass', fs=fs, output='sos')
        x = signal.sosfiltfilt(sos, a_up - np.mean(a_up))
        # complex demodulation per encounter cycle (a lock-in): c_j = mean x exp(-i w t) over cycle j
        n_cyc = max(2, int(p.phase_cycles))
        per = te * fs
        end = len(t) - n_edge
        cs, tc = [], []
        for j in range(n_cyc):
            a, b = int(round(end - (j + 1) * per)), int(round(end - j * per))
            if a < 0:
                break
            tt = t[a:b]
            cs.append(2.0 * np.mean(x[a:b] * np.exp(-1j * we_p * tt)))
            tc.append(0.5 * (tt[0] + tt[-1]))
        cs, tc = np.array(cs[::-1]), np.array(tc[::-1])
        ph = np.unwrap(np.angle(cs))
        coef = np.polyfit(tc - tc[-1], ph, 1)                 # phase drift = frequency offset
        resid = ph - np.polyval(coef, tc - tc[-1])
        w_fit = we_p + float(coef[0])
        env = np.abs(cs)
        est.phase_residual = float(np.sqrt(np.mean(resid ** 2)))
        est.envelope_cv = float(np.std(env) / max(np.mean(env), 1e-12))
        amp = float(np.mean(env))
        if amp < p.phase_min_acceleration:
            est.phase_reason = 'too calm'
            return
        if est.phase_residual > p.phase_max_residual or est.envelope_cv > p.phase_max_envelope_cv:
            est.phase_reason = 'too irregular'
            return
        if not 0.5 * we_p < w_fit < 1.5 * we_p:
            est.phase_reason = 'tracker lost lock'
            return
        # a = A cos(phi): heave z = -a / (w^2 H) peaks at phi = pi + arg H, the crest of the wave there
        h = heave_response(w_fit, p.heave_natural_frequency, p.heave_damping_ratio, p.heave_wave_inertia_ratio)
        # x ~ Re(c exp(i w t)): phase at t is w t + arg c; intercept at tc[-1] is arg c(tc[-1]) with w_fit
        phi_end = float(coef[1]) + we_p * tc[-1]
        phi0 = phi_end - w_fit * tc[-1] + math.pi - float(np.angle(h)) + TWO_PI * p.hit_lead
        self._phase_model = (w_fit, phi0)
        est.encounter_period = TWO_PI / w_fit
        est.phase_ok = True
        est.phase_reason = 'regular'

    def _track_pulse(self, est: SeaEstimate) -> bool:
        """Pulse-train onset tracker on the raw IMU series (module docstring, 7); True: it holds a phase.

        The chain is ``pulse_cycles`` + 1 onsets, so a pulse sea is read at the first update after
        the onset of hit pulse_cycles + 1. Its line t_n = t_0 + n T_e through n onsets leaves n - 2
        degrees of freedom to the residual gate (``pulse_max_residual``, 0.02 of a period rms), the
        only test that the onsets repeat: with 2 onsets the line passes through both and nothing is
        tested; with 3 only that the two intervals agree (rms |t_2 - 2 t_1 + t_0| / sqrt(18): any
        three onsets whose intervals differ by under 0.085 T pass); each further onset adds one
        independent check (a single onset displaced by more than 0.04-0.09 T, the interior ones
        least, fails at any n from 3 to 6: what a longer chain buys is not a finer test but more
        of them, all of which a chance-regular stretch of a train must pass at once).
        The steps' sharpness (``pulse_min_sharpness``) is what keeps the smooth irregular sea out;
        the residual is what keeps out a train of real steps that does not repeat. Default 5 (6
        onsets), by measurement (docs/sea_state_estimator.md "How many onsets"): the pure pulse
        table (head and beam, Hs 0.8-1.5 m, T 5-8 s) meets Hs 15 %, T 10 %, 20 deg and the phase
        0.1 of a period at 2, 3 and 5 periods alike, and calm water raises nothing at any; but in
        the 45 irregular seas of the batch (every update) 2 periods lock a pulse phase in 12 seas
        and 3 periods in 1 (head, Hs 1.2 m, Tp 4 s), and on pulse trains jittered by +-20 %
        (tests/test_sea_estimator.py, seeds 5-10, 75 updates each) 2, 3 and 4 periods lock 19-39,
        6-20 and 0-6 updates, 5 periods none."""
        p = self.params
        raw = getattr(self, '_raw', None)
        if raw is None or len(raw) < 10:
            return False
        t_all = raw[:, 0]
        sel = t_all >= t_all[-1] - p.pulse_search
        t, a = t_all[sel], raw[sel, 1]
        if len(t) < 10:
            return False
        dt = float(np.median(np.diff(t)))
        tu = np.arange(t[0], t[-1] + 0.5 * dt, dt)
        au = np.interp(tu, t, a)
        jerk = np.diff(au)                                   # step per sample [m/s^2]
        jump = jerk[:-1] + jerk[1:]                          # step over two samples: a step's whole jump
        t_min = 1.0 / p.high_cut                             # shortest encounter period tracked [s]
        t_max = 1.0 / p.phase_low_cut                        # longest [s]
        if tu[-1] - tu[0] < 2.0 * t_min:
            return False
        idx, props = _signal().find_peaks(jump, height=0.0, distance=max(1, int(0.5 * t_min / dt)))
        if len(idx) < 3:
            est.phase_reason = 'no pulse train'
            return False
        h = props['peak_heights']
        keep = h >= p.pulse_threshold * float(np.max(h))
        idx = idx[keep]
        if len(idx) < 3:
            est.phase_reason = 'no pulse train'
            return False
        # onset: centroid of the two-sample jump; jerk[i] = au[i+1] - au[i] sits at tu[i], where the
        # interval averaged by sample i+1 begins (a step at tu[i] + x, 0 < x <= dt, splits (dt - x) : x)
        j0, j1 = np.maximum(jerk[idx], 0.0), np.maximum(jerk[idx + 1], 0.0)
        tk = (j0 * tu[idx] + j1 * tu[idx + 1]) / np.maximum(j0 + j1, 1e-300)
        hk = j0 + j1                                          # the step of a_up [m/s^2]
        t_onset = tk
        if self._phase_warp is not None:
            tk = self._wave_time(tk)                          # onset times in the wave's frame
            if np.any(np.diff(tk) <= 0.0):
                est.phase_reason = 'no pulse train'
                return False
        # encounter period: the shortest lag at which the onsets' height-weighted autocorrelation is
        # within pulse_lag_ratio of its largest (the hits repeat at T_e and its multiples; the
        # craft's own ringing after a hit correlates with the hit only at fractions of T_e)
        ii, jj = np.triu_indices(len(tk), 1)
        lag = tk[jj] - tk[ii]
        m = (lag >= t_min) & (lag <= t_max)
        if np.count_nonzero(m) < 2:
            est.phase_reason = 'no pulse train'
            return False
        lag, wgt = lag[m], (hk[ii] * hk[jj])[m]
        o = np.argsort(lag)
        lag, wgt = lag[o], wgt[o]
        tol = 2.0 * dt + 0.02 * lag                          # onset timing and slow period change [s]
        cw = np.r_[0.0, np.cumsum(wgt)]
        score = cw[np.searchsorted(lag, lag + tol, 'right')] - cw[np.searchsorted(lag, lag - tol, 'left')]
        k0 = int(np.argmax(score >= p.pulse_lag_ratio * float(np.max(score))))
        near = np.abs(lag - lag[k0]) <= tol[k0]
        k0 = int(np.nonzero(near)[0][int(np.argmax(score[near]))])     # the best lag of that cluster
        near = np.abs(lag - lag[k0]) <= tol[k0]
        te = float(np.sum(lag[near] * wgt[near]) / np.sum(wgt[near]))
        # the strongest onset of each cycle, walking back from the strongest of the last period, each
        # one searched within a quarter period of where the one after it says (follows a slow drift)
        k = int(np.argmax(np.where(tk >= tk[-1] - te, hk, -1.0)))
        chain = [k]
        for _ in range(max(2, p.pulse_cycles)):
            near = np.nonzero(np.abs(tk - (tk[k] - te)) <= 0.25 * te)[0]
            if len(near) == 0:
                est.phase_reason = 'pulse train incomplete'
                return False
            k_new = int(near[int(np.argmax(hk[near]))])
            te = float(tk[k] - tk[k_new])
            k = k_new
            chain.append(k)
        sel_k = np.array(chain[::-1])
        nn = np.arange(len(sel_k), dtype=float)
        tt, hh = tk[sel_k], hk[sel_k]
        coef = np.polyfit(nn, tt, 1)                          # t_n = t_0 + n T_e
        te_fit = float(coef[0])
        resid = tt - np.polyval(coef, nn)
        res_cyc = float(np.sqrt(np.mean(resid ** 2))) / te_fit
        height_cv = float(np.std(hh) / max(np.mean(hh), 1e-12))
        # each onset a step: its jump over the rms jerk within 0.3 s around it (the jump's samples out)
        w = max(2, int(round(0.3 / dt)))
        sharp = []
        for i in idx[sel_k]:
            ring = np.r_[jerk[max(0, i - w):max(0, i - 1)], jerk[i + 3:i + 3 + w]]
            sharp.append(float(jump[i]) /
                         max(float(np.sqrt(np.mean(ring ** 2))) if len(ring) else 0.0, 1e-12))
        est.phase_residual = TWO_PI * res_cyc
        est.envelope_cv = height_cv
        if float(np.min(hh)) < p.pulse_min_jump:
            est.phase_reason = 'pulse too small'
            return False
        if min(sharp) < p.pulse_min_sharpness:
            est.phase_reason = 'no pulse train'
            return False
        if (res_cyc > p.pulse_max_residual or height_cv > p.pulse_max_height_cv
                or not t_min <= te_fit <= t_max):
            est.phase_reason = 'pulse train irregular'
            return False
        w_fit = TWO_PI / te_fit
        self._phase_model = (w_fit, -w_fit * float(np.polyval(coef, nn[-1])))
        est.phase_ok = True
        est.phase_reason = 'pulse train'
        if self._phase_warp is None:
            est.encounter_period = te_fit
        else:
            # te_fit is the wave's own period; the encounter period is the last one met
            est.encounter_period = float(t_onset[sel_k][-1] - t_onset[sel_k][-2])
        self._pulse_sea = self._measure_pulse_sea(t_onset[sel_k], te_fit, res_cyc)
        return True

    def _measure_pulse_sea(self, t_on, te: float, res_cyc: float) -> Optional[dict]:
        """The pulse measurement model (module docstring, 8): Hs, T and the ENU travel direction of
        the thesis's pulse sea from the steps at the onsets ``t_on`` [s] of a locked train of
        encounter period ``te`` [s]. None where the steps do not give a sea."""
        p = self.params
        raw = self._raw
        t_all = raw[:, 0]
        dt = float(np.median(np.diff(t_all)))
        d_f, d_p, d_q, t_used = [], [], [], []
        for t0 in t_on:
            sel = (t_all >= t0 - p.pulse_fit_span) & (t_all <= t0 + p.pulse_fit_span + dt)
            ts = t_all[sel]
            if len(ts) < 8:
                continue
            d_f.append(step_of_mean(ts, raw[sel, 1], t0, dt, p.heave_natural_frequency, p.heave_damping_ratio))
            d_p.append(slope_step(ts, raw[sel, 4], t0))
            d_q.append(slope_step(ts, raw[sel, 5], t0))
            t_used.append(t0)
        if len(d_f) < 3:
            return None
        d_f, d_p, d_q = np.array(d_f), np.array(d_p), np.array(d_q)
        sea = pulse_sea_from_steps(float(np.median(d_f)), float(np.median(d_p)), float(np.median(d_q)), p)
        if sea is None:
            return None
        gam = np.arctan2(d_p * p.craft_roll_inertia,
                         d_q * p.craft_pitch_inertia * p.craft_gm_t / p.craft_gm_l)
        n = len(d_f)
        sea['direction_sigma'] = float(np.sqrt(-2.0 * np.log(max(float(np.abs(np.mean(np.exp(1j * gam)))),
                                                                   1e-12)))) / math.sqrt(n)
        sea['force_step_cv'] = float(np.std(d_f) / max(abs(float(np.median(d_f))), 1e-12))
        sea.update(n=n, te=te, te_sigma=te * res_cyc / math.sqrt(n), t_on=np.asarray(t_used), gammas=gam)
        return sea

    def _apply_pulse_sea(self, est: SeaEstimate) -> None:
        """Publish the pulse measurement model's sea (module docstring, 8) in est when the onset
        tracker holds a pulse train and the spectral Hs is below the pulse model's."""
        p = self.params
        sea = self._pulse_sea
        if sea is None or not est.phase_ok:
            return
        od = np.asarray(self._odom, dtype=float)
        psi = np.unwrap(od[:, 3])
        psi_on = np.interp(sea['t_on'], od[:, 0], psi)
        # per onset (the craft may turn between them): FRD gamma = beta_NED - psi_NED = psi_ENU - beta_ENU
        b_on = psi_on - sea['gammas']
        beta = math.atan2(float(np.mean(np.sin(b_on))), float(np.mean(np.cos(b_on))))
        if self._phase_warp is not None:
            # the wave-frame tracker's period is the wave's own: no Doppler to undo (but a
            # following-sea root chosen when the sea was first read stays as ambiguous as it was)
            w0 = TWO_PI / sea['te']
            cands = [(w0, 1)] * self._phase_warp[2]
        else:
            span = (od[:, 0] >= sea['t_on'][0]) & (od[:, 0] <= sea['t_on'][-1])
            vel = od[span] if np.count_nonzero(span) >= 2 else od          # over the onsets' span
            ve, vn = float(np.mean(vel[:, 1])), float(np.mean(vel[:, 2]))
            u_al = ve * math.cos(beta) + vn * math.sin(beta)
            we = TWO_PI / sea['te']
            # the spectral path's candidates in its order (met: both Doppler roots, then overtaken);
            # the pulse model has no wavenumber to choose between them, so the first is taken (8)
            cands = [(w, sign) for sign in (1, -1) for w, _root in doppler_roots(sign * we, u_al, p.g)]
            if not cands:
                return
            w0, _sign = cands[0]

        hs = pulse_height(sea['vertical_force'], w0, p)
        if est.wave_height is not None and est.wave_height >= hs:
            return
        if self._phase_warp is not None:
            w_sigma = w0 * sea['te_sigma'] / sea['te']
        else:
            w_sigma = we * (sea['te_sigma'] / sea['te']) / max(abs(1.0 - 2.0 * w0 * u_al / p.g), 0.2)
        est.wave_height = hs
        est.wave_height_sigma = hs * math.sqrt(sea['force_step_cv'] ** 2 / sea['n'] + (2.0 * w_sigma / w0) ** 2)
        est.wave_period = TWO_PI / w0
        est.wave_period_sigma = est.wave_period * w_sigma / w0
        est.wave_direction = beta
        est.wave_direction_sigma = sea['direction_sigma']
        est.candidates = len(cands)
        est.ambiguous = len(cands) > 1
        est.spreading = est.check_factor = None
        est.status = 'pulse ambiguous' if est.ambiguous else 'pulse'
        self._wave_warp = (w0 / p.g, beta, len(cands))        # k / omega_0 = omega_0 / g

    def diagnostics(self, now: float) -> dict:
        """Key values for /diagnostics (uncertainties included)."""
        e = self.current(now)
        d = {f'rejected_{k}': v for k, v in self.rejected.items()}
        d['stale'] = self.stale(now)
        d['data_span_s'] = round(self.data_span(), 1)
        d['updates'] = self.updates
        if e is not None:
            for k in ('wave_height', 'wave_height_sigma', 'wave_period', 'wave_period_sigma',
                      'wave_direction', 'wave_direction_sigma', 'encounter_period', 'spreading',
                      'check_factor', 'narrowness', 'phase_residual', 'envelope_cv'):
                v = getattr(e, k)
                d[k] = None if v is None else round(float(v), 4)
            d['ambiguous'] = e.ambiguous
            d['candidates'] = e.candidates
            d['phase_published'] = e.phase_ok
            d['phase_reason'] = e.phase_reason
            d['status'] = e.status
        return d
