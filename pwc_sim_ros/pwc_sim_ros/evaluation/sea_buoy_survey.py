"""The sea-state estimator on a perfect buoy: the plant's sea, no craft dynamics, over many seeds.

    python -m pwc_sim_ros.evaluation.sea_buoy_survey [--cases 2:9 2:6.5 1.2:4] [--headings beam head]
        [--seeds 1 40] [--speed 5] [--duration 120] [--gaussian] [--craft N]

A point moves at ``speed`` East on a straight through the plant's irregular sea
(physics.waves.IrregularWaves: JONSWAP gamma 3.3, cos-2s spreading s = 10, 80 components, the
batch's and the plant node's defaults) and is a buoy that follows the surface exactly: its
vertical acceleration is the surface's at the point, d^2 zeta / dt^2 along the track (each
component's encounter frequency omega_i - k_i U cos(beta_i - psi)), and its up axis the surface
normal (roll and pitch from the two slopes). These samples, at the IMU's 50 Hz and noise-free,
feed the pure SeaStateEstimator as the node feeds it, with the odometry of the straight; the
estimate at ``duration`` is compared with the nominal sea and with ``Hs at CG``, 4 sigma of the
surface at the point over the estimator's window (as sea_estimator_batch defines it).

What the buoy removes is everything of the craft: its heave, roll and pitch response (so the
estimator reads it with ``attitude_correction`` off, BUOY_PARAMS), the AHRS error,
the horizontal accelerations, the controllers. Whatever error is left is the method's (the
100 s window, the Welch spectra, Young's peak, the Doppler map) and the sea's sample's. Per
case the mean and standard deviation over the seeds of: Hs against the nominal, Hs at CG
against the nominal, Hs against Hs at CG, the encounter peak period T_e (Young), Tp against the
nominal and the direction error; how many seeds meet issue 13's bounds (Hs 15 %, Tp 10 %,
direction 20 deg); and the median over the seeds of |Hs - nominal| and |Tp - nominal| over the
sigma the estimator published with them (about 0.67 where that sigma is honest, far above 1 where
it claims more than the sample holds). docs/sea_state_estimator.md "Beam seas of Tp 9 s" has the figures.
"""
from __future__ import annotations

import argparse
import math
import sys
from typing import Optional

import numpy as np

from pwc_msgs_py.frames import enu_yaw_to_ned_yaw, quaternion_from_euler, wrap_angle

from pwc_autopilot_ros.sea.estimator import SeaEstimatorParams, SeaStateEstimator
from pwc_sim_ros.evaluation.sea_estimator_batch import HEADINGS, run_case
from pwc_sim_ros.physics.imu import ImuParameters
from pwc_sim_ros.physics.waves import IrregularWaves

# the buoy lies in the surface: it has no roll / pitch response of a craft under way to undo
# (estimator module docstring, 4a), so the estimator reads it with attitude_correction off
BUOY_PARAMS = SeaEstimatorParams(attitude_correction=False)


def gaussian_amplitudes(amplitude: np.ndarray, seed: int) -> np.ndarray:
    """The plant's component amplitudes [m] made Rayleigh-distributed with the same mean energy: a_i sqrt(E_i),
    E_i ~ Exp(1) (a Gaussian sea: each component's in-phase and quadrature parts normal). The plant draws only
    the phases (deterministic amplitudes), which makes a short record of its sea less variable than a real one
    (Tucker, Challenor & Carter 1984, Appl. Ocean Res. 6(2)); the uncertainty a real craft must publish is the
    Gaussian sea's. Drawn from default_rng(10,000 + seed), apart from the plant's own draws."""
    rng = np.random.default_rng(10_000 + seed)
    return np.asarray(amplitude, dtype=float) * np.sqrt(rng.exponential(1.0, len(amplitude)))


def buoy_run(height: float, period: float, gamma_deg: float, seed: int, speed: float = 5.0,
             duration: float = 120.0, params: SeaEstimatorParams = BUOY_PARAMS, gaussian: bool = False) -> dict:
    """One perfect-buoy run (module docstring) heading East at ``speed`` [m/s] in the sea of
    nominal Hs ``height`` [m], Tp ``period`` [s] travelling ``gamma_deg`` [deg] left of the heading
    (sea_estimator_batch.HEADINGS); ``gaussian``: the sea's amplitudes Rayleigh (gaussian_amplitudes).
    Returns the final estimate and the truth."""
    beta_enu = math.radians(gamma_deg)                       # course 0 (East): beta - psi = gamma
    sea = IrregularWaves(1, height, period, enu_yaw_to_ned_yaw(beta_enu), seed=seed)
    amplitude = gaussian_amplitudes(sea.amplitude, seed) if gaussian else sea.amplitude
    rate = ImuParameters().rate                              # Hz: the simulated SBG Ellipse2-D's rate
    t = np.arange(0.0, duration + 0.5 / rate, 1.0 / rate)
    north, east = np.zeros_like(t), speed * t                # NED position of the point [m]
    kn = sea.wave_number * np.cos(sea.component_direction)   # NED wavenumber components [rad/m]
    ke = sea.wave_number * np.sin(sea.component_direction)
    arg = np.outer(t, sea.omega) - np.outer(north, kn) - np.outer(east, ke) + sea.phase_offset
    zeta = np.cos(arg) @ amplitude                           # surface elevation, up [m]
    dz_dn = np.sin(arg) @ (amplitude * kn)                   # slopes d zeta / d north, d east [-]
    dz_de = np.sin(arg) @ (amplitude * ke)
    w_e = sea.omega - ke * speed                             # encounter frequency of each component [rad/s]
    acc = -(np.cos(arg) @ (amplitude * w_e ** 2))            # d^2 zeta / dt^2 along the track [m/s^2]
    est = SeaStateEstimator(params)
    for ti, a_i, sn, se in zip(t, acc, dz_dn, dz_de):
        # heading East (ENU yaw 0, FLU x East, y North): the up axis is the surface normal
        # (-dzeta/dE, -dzeta/dN, 1) when pitch = -atan(dzeta/dE) and roll = atan(dzeta/dN)
        roll, pitch = math.atan(sn), -math.atan(se)
        f_up = a_i + params.g                                # specific force along map up [m/s^2]
        # body components of (0, 0, f_up): the third row of R = Rz(0) Ry(pitch) Rx(roll)
        f_body = (-math.sin(pitch) * f_up, math.sin(roll) * math.cos(pitch) * f_up,
                  math.cos(roll) * math.cos(pitch) * f_up)
        est.add_imu(float(ti), quaternion_from_euler(roll, pitch, 0.0), (0.0, 0.0, 0.0), f_body)
        est.add_odom(float(ti), speed, 0.0, 0.0)
    e = est.update(duration)
    win = t >= duration - params.window
    out = {'hs_true': height, 'tp_true': period, 'gamma_deg': gamma_deg, 'seed': seed,
           'hs_at_cg': 4.0 * float(np.std(zeta[win]))}
    for k in ('wave_height', 'wave_period', 'wave_direction', 'encounter_period', 'wave_height_sigma',
              'wave_period_sigma'):
        out[k] = None if e is None else getattr(e, k)
    return out


def _median(x) -> Optional[float]:
    """Median of ``x``, None when empty: of |error| / the published sigma, about 0.67 for an honest
    Gaussian uncertainty (its 50 % quantile is 0.674 sigma)."""
    return float(np.median(x)) if len(x) else None


def _stats(x) -> Optional[tuple]:
    x = [v for v in x if v is not None]
    return (float(np.mean(x)), float(np.std(x))) if x else None


def survey(height: float, period: float, gamma_deg: float, seeds, speed: float = 5.0,
           duration: float = 120.0, params: SeaEstimatorParams = BUOY_PARAMS, gaussian: bool = False) -> dict:
    """buoy_run over ``seeds``: mean and standard deviation of the errors (module docstring)."""
    rows = [buoy_run(height, period, gamma_deg, s, speed, duration, params, gaussian) for s in seeds]
    ok = [r for r in rows if None not in (r['wave_height'], r['wave_period'], r['wave_direction'])]
    hs = [r['wave_height'] / height - 1.0 for r in ok]
    cg = [r['hs_at_cg'] / height - 1.0 for r in rows]
    vs_cg = [r['wave_height'] / r['hs_at_cg'] - 1.0 for r in ok]
    tp = [r['wave_period'] / period - 1.0 for r in ok]
    de = [math.degrees(wrap_angle(r['wave_direction'] - math.radians(gamma_deg))) for r in ok]
    return {'height': height, 'period': period, 'gamma_deg': gamma_deg, 'seeds': len(rows), 'estimated': len(ok),
            'hs_err': _stats(hs), 'hs_at_cg_err': _stats(cg), 'hs_err_cg': _stats(vs_cg),
            'encounter_period': _stats([r['encounter_period'] for r in ok]), 'tp_err': _stats(tp),
            'dir_err_deg': _stats(de),
            'hs_err_over_sigma': _median([abs(r['wave_height'] - height) / r['wave_height_sigma'] for r in ok
                                          if r.get('wave_height_sigma')]),
            'tp_err_over_sigma': _median([abs(r['wave_period'] - period) / r['wave_period_sigma'] for r in ok
                                          if r.get('wave_period_sigma')]),
            'hs_within_15pct': sum(1 for v in hs if abs(v) <= 0.15),
            'tp_within_10pct': sum(1 for v in tp if abs(v) <= 0.10),
            'dir_within_20deg': sum(1 for v in de if abs(v) <= 20.0), 'rows': rows}


def craft_vs_buoy(height: float, period: float, gamma_deg: float, seeds, speed: float = 5.0,
                  duration: float = 120.0) -> dict:
    """The craft in the plant (run_case, course East as buoy_run's track) against the perfect buoy
    on the same seeds: mean and standard deviation of Hs_craft / Hs_buoy - 1, Tp_craft / Tp_buoy - 1
    and the direction difference [deg], over the seeds where both estimated all three."""
    hs, tp, de = [], [], []
    for s in seeds:
        b = buoy_run(height, period, gamma_deg, s, speed, duration)
        c = run_case('irregular', height, period, gamma_deg, duration=duration, speed=speed, seed=s)
        keys = ('wave_height', 'wave_period', 'wave_direction')
        if any(b.get(k) is None or c.get(k) is None for k in keys):
            continue
        hs.append(c['wave_height'] / b['wave_height'] - 1.0)
        tp.append(c['wave_period'] / b['wave_period'] - 1.0)
        de.append(math.degrees(wrap_angle(c['wave_direction'] - b['wave_direction'])))
    return {'seeds': len(list(seeds)), 'compared': len(hs), 'hs_ratio': _stats(hs), 'tp_ratio': _stats(tp),
            'dir_diff_deg': _stats(de)}


def _num(x, spec='.2f') -> str:
    return '—' if x is None else format(x, spec)


def _pm(s, scale=100.0, spec='+.1f') -> str:
    return '—' if s is None else f'{format(scale * s[0], spec)} ± {scale * s[1]:.1f}'


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='python -m pwc_sim_ros.evaluation.sea_buoy_survey',
                                 description=__doc__.split('\n')[0])
    ap.add_argument('--cases', nargs='+', default=['2:9'], metavar='HS:TP')
    ap.add_argument('--headings', nargs='+', default=['beam'], choices=list(HEADINGS))
    ap.add_argument('--seeds', nargs=2, type=int, default=[1, 41], metavar=('FIRST', 'END'),
                    help='seeds FIRST .. END - 1')
    ap.add_argument('--speed', type=float, default=5.0)
    ap.add_argument('--duration', type=float, default=120.0)
    ap.add_argument('--gaussian', action='store_true',
                    help="the buoy's sea with Rayleigh amplitudes (a Gaussian sea; gaussian_amplitudes)")
    ap.add_argument('--craft', type=int, default=0, metavar='N',
                    help='also the craft in the plant on the first N seeds, against the buoy')
    a = ap.parse_args(argv)
    print('| heading | Hs [m] | Tp [s] | seeds | Hs err [%] | Hs at CG err [%] | err vs CG [%] | T_e [s] | '
          'Tp err [%] | dir err [deg] | Hs / Tp / dir within | median abs Hs / Tp err over its sigma |')
    print('|---|---|---|---|---|---|---|---|---|---|---|---|')
    for name in a.headings:
        for c in a.cases:
            hs, tp = (float(x) for x in c.split(':'))
            r = survey(hs, tp, HEADINGS[name], range(*a.seeds), a.speed, a.duration, gaussian=a.gaussian)
            print(f'| {name} | {hs:.1f} | {tp:.1f} | {r["seeds"]} | {_pm(r["hs_err"])} | {_pm(r["hs_at_cg_err"])} | '
                  f'{_pm(r["hs_err_cg"])} | {_pm(r["encounter_period"], 1.0, ".2f")} | {_pm(r["tp_err"])} | '
                  f'{_pm(r["dir_err_deg"], 1.0)} | {r["hs_within_15pct"]} / {r["tp_within_10pct"]} / '
                  f'{r["dir_within_20deg"]} | {_num(r["hs_err_over_sigma"])} / {_num(r["tp_err_over_sigma"])} |',
                  flush=True)
    if a.craft > 0:
        seeds = range(a.seeds[0], a.seeds[0] + a.craft)
        print('\n| heading | Hs [m] | Tp [s] | seeds compared | craft / buoy Hs [%] | craft / buoy Tp [%] | '
              'craft - buoy direction [deg] |')
        print('|---|---|---|---|---|---|---|')
        for name in a.headings:
            for c in a.cases:
                hs, tp = (float(x) for x in c.split(':'))
                r = craft_vs_buoy(hs, tp, HEADINGS[name], seeds, a.speed, a.duration)
                print(f'| {name} | {hs:.1f} | {tp:.1f} | {r["compared"]} of {r["seeds"]} | {_pm(r["hs_ratio"])} | '
                      f'{_pm(r["tp_ratio"])} | {_pm(r["dir_diff_deg"], 1.0)} |', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
