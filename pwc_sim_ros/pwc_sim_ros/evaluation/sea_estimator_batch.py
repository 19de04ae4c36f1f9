"""The sea-state estimator against the plant's truth: a batch over sea states and headings (no DDS).

    python -m pwc_sim_ros.evaluation.sea_estimator_batch [--duration 120] [--speed 5]
        [--heights 0.6 1.2 2.0] [--periods 4 6.5 9] [--out out/sea_estimator]
    python -m pwc_sim_ros.evaluation.sea_estimator_batch --pulse [--heights 0.8 1.5] [--periods 5 8]
        [--headings head beam]

Each case: the plant (SimulatedCraft, the plant node's physics) in an irregular JONSWAP sea
(waves.model irregular), held on a straight course at ``speed`` by the project's surge and
heading controllers on the plant's odometry; the simulated SBG Ellipse2-D (physics.imu) at
50 Hz and the odometry at 50 Hz feed the pure SeaStateEstimator, as the sea_state_estimator
node does. At the end of the run the estimate is compared with the truth (waves.height,
waves.period, waves.direction). Headings to the waves (relative propagation direction
gamma = beta - psi): head 180, bow 135, beam 90, quartering 45, following 0 deg.
``Hs at CG`` is 4 sigma of the simulated surface elevation at the craft's CG over the
estimator's window: what a perfect buoy riding with the craft would have measured (over 100 s
the sea met is itself a sample; a following sea met at a long encounter period is a small one).
``capsized at`` is when the plant's capsize latch tripped, if it did: the craft is then no longer
on the straight the case describes (the controllers here only hold the course and the speed; the
rough-sea modes are not in this loop). Prints a markdown table and one JSON summary line; writes
OUT/table.md and OUT/results.json.

``--pulse``: the plant's pulse sea (waves.model pulse, its default slope scaling) instead; each
row is the published phase at every true hit's start (``phase_errors``: 0 is on time), the
first hit it was published at, how many of the hits after that had none, and the sea the
estimator's pulse measurement model reads from the steps at the onsets (Hs, the wave's own
period T and the travel direction against the truth; docs/sea_state_estimator.md).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Optional

from pwc_msgs_py.frames import quaternion_from_euler, wrap_angle

from pwc_autopilot_ros.control.heading import HeadingController, HeadingControllerParams
from pwc_autopilot_ros.control.surge import SurgeController, SurgeControllerParams
from pwc_autopilot_ros.sea.estimator import SeaEstimatorParams, SeaStateEstimator
from pwc_msgs_py.frames import steer_topic_to_model

from pwc_sim_ros.evaluation.closed_loop import plant_defaults
from pwc_sim_ros.physics.imu import ImuParameters, SimulatedImu
from pwc_sim_ros.physics.plant_setup import SimulatedCraft

HEADINGS = {'head': 180.0, 'bow': 135.0, 'beam': 90.0, 'quartering': 45.0, 'following': 0.0}


def imu_feed(estimator: SeaStateEstimator, s) -> Optional[str]:
    """One ImuSample of craft 0 into the estimator, as the node converts sensor_msgs/Imu."""
    q = quaternion_from_euler(float(s.roll[0]), float(s.pitch[0]), float(s.yaw[0]))
    return estimator.add_imu(s.t, q, tuple(s.angular_velocity[0]), tuple(s.specific_force[0]))


def run_case(model: str, height: float, period: float, gamma_deg: float, duration: float = 120.0,
             speed: float = 5.0, seed: int = 1, course: float = 0.0, imu: Optional[ImuParameters] = None,
             est_params: SeaEstimatorParams = SeaEstimatorParams(), start_time: float = 0.0,
             record_phase: bool = False, plant: Optional[dict] = None) -> dict:
    """One straight run; returns the final estimate and the truth (and, with record_phase,
    the published phase at every true hit). ``plant``: plant parameters over the defaults."""
    v = plant_defaults()
    v.update(plant or {})
    beta = wrap_angle(course + math.radians(gamma_deg))
    v.update({'waves.model': model, 'waves.height': height, 'waves.period': period,
              'waves.direction': beta, 'waves.seed': seed, 'waves.start_time': start_time,
              'initial_pose': [0.0, 0.0, course], 'initial_speed': speed})
    craft = SimulatedCraft(v)
    dt = craft.dt
    imu_dev = SimulatedImu(1, imu if imu is not None else ImuParameters(seed=seed))
    est = SeaStateEstimator(est_params)
    surge, heading = SurgeController(SurgeControllerParams()), HeadingController(HeadingControllerParams())
    n_imu = max(1, round(1.0 / (imu_dev.params.rate * dt)))
    n_ctrl = max(1, round(0.05 / dt))
    thr = st = 0.0
    phase_at_hits = []
    was_hit = False
    elevation = []                      # (t, surface elevation at the CG): the buoy-equivalent truth
    capsized_at = None                  # [s] when the plant's capsize latch tripped (the run is then no straight)
    steps = int(round(duration / dt))
    for k in range(steps + 1):
        now = k * dt
        if k % n_imu == 0:
            smp = imu_dev.sample(now, craft.plant.eta, craft.plant.nu)
            if smp is not None:
                imu_feed(est, smp)
            o = craft.state_enu()
            est.add_odom(now, o.u, o.v, o.yaw)
            if craft.waves_active and hasattr(craft.waves, 'elevation') and model == 'irregular':
                e0 = craft.plant.eta[0]
                elevation.append((now, float(craft.waves.elevation(now, [e0[0]], [e0[1]])[0])))
            if est.due(now):
                est.update(now)
        if k % n_ctrl == 0:
            o = craft.state_enu()
            thr = surge.step(now, speed, now, o.u, now).throttle
            st = heading.step(now, course, now, o.yaw, o.r, o.u, now).steer
        if k == steps:
            break
        craft.step(thr, steer_topic_to_model(st))
        if capsized_at is None and bool(craft.plant.capsized[0]):
            capsized_at = craft.time
        hit = craft.wave_hit
        if record_phase and hit and not was_hit:
            phase_at_hits.append((craft.time, est.phase(craft.time)))
        was_hit = hit
    e = est.current(duration)
    out = {'model': model, 'hs_true': height, 'tp_true': period, 'gamma_deg': gamma_deg,
           'direction_true': beta, 'speed': speed, 'seed': seed, 'capsized_at': capsized_at}
    if e is not None:
        out.update({k: getattr(e, k) for k in ('wave_height', 'wave_height_sigma', 'wave_period',
                                               'wave_period_sigma', 'wave_direction', 'wave_direction_sigma',
                                               'encounter_period', 'spreading', 'check_factor', 'ambiguous',
                                               'narrowness', 'phase_ok', 'phase_residual', 'envelope_cv',
                                               'phase_reason', 'status')})
    win = [z for tz, z in elevation if tz >= duration - est_params.window]
    if len(win) > 10:
        mean = sum(win) / len(win)
        out['hs_at_cg'] = 4.0 * math.sqrt(sum((z - mean) ** 2 for z in win) / len(win))
    out['rejected'] = dict(est.rejected)
    if record_phase:
        out['phase_at_hits'] = phase_at_hits
    return out


def errors(r: dict) -> dict:
    """Relative Hs and Tp errors and the direction error [deg] of a run_case result (None if missing)."""
    out = {'hs_err': None, 'hs_err_cg': None, 'tp_err': None, 'dir_err_deg': None}
    if r.get('wave_height') is not None:
        out['hs_err'] = r['wave_height'] / r['hs_true'] - 1.0
        if r.get('hs_at_cg'):
            out['hs_err_cg'] = r['wave_height'] / r['hs_at_cg'] - 1.0
    if r.get('wave_period') is not None:
        out['tp_err'] = r['wave_period'] / r['tp_true'] - 1.0
    if r.get('wave_direction') is not None:
        out['dir_err_deg'] = math.degrees(wrap_angle(r['wave_direction'] - r['direction_true']))
    return out


def phase_errors(r: dict) -> dict:
    """The published phase at the true hits of a run_case(record_phase=True) result: errors in
    periods (published r wrapped to [-0.5, 0.5); a hit starts at r = 0), the time of the first
    published one and the hits after it without a phase."""
    hits = r['phase_at_hits']
    first = next((i for i, (_t, ph) in enumerate(hits) if ph is not None), None)
    errs = [((ph + 0.5) % 1.0) - 0.5 for _t, ph in hits if ph is not None]
    return {'phase_errors': errs, 'hits': len(hits), 'published': len(errs),
            'first_published_t': None if first is None else hits[first][0],
            'missed_after_first': 0 if first is None else sum(1 for _t, ph in hits[first:] if ph is None),
            'phase_err_max_abs': max((abs(e) for e in errs), default=None),
            'phase_err_mean': sum(errs) / len(errs) if errs else None}


def _pulse_main(a) -> int:
    """--pulse: the phase error at the true hits, per heading x Hs x T."""
    t0 = time.perf_counter()
    rows = []
    lines = ['| heading | Hs [m] | T [s] | T_e [s] | hits | published | first at [s] | missed after | '
             'max abs err [period] | mean err [period] | Hs est [m] | Hs err | T est [s] | T err | dir err [deg] |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for name in a.headings:
        for hs in a.heights:
            for tp in a.periods:
                r = run_case('pulse', hs, tp, HEADINGS[name], a.duration, a.speed, a.seed, record_phase=True)
                r['heading'] = name
                r.update(phase_errors(r))
                r.update(errors(r))
                rows.append(r)
                te = fmt(r.get('encounter_period'), '.2f')
                line = (f'| {name} | {hs:.1f} | {tp:.1f} | {te} | {r["hits"]} | {r["published"]} | '
                        f'{fmt(r["first_published_t"], ".1f")} | {r["missed_after_first"]} | '
                        f'{fmt(r["phase_err_max_abs"], ".3f")} | {fmt(r["phase_err_mean"], "+.3f")} | '
                        f'{fmt(r.get("wave_height"), ".2f")} | '
                        f'{fmt(None if r["hs_err"] is None else 100 * r["hs_err"], "+.0f")} % | '
                        f'{fmt(r.get("wave_period"), ".2f")} | '
                        f'{fmt(None if r["tp_err"] is None else 100 * r["tp_err"], "+.0f")} % | '
                        f'{fmt(r["dir_err_deg"], "+.0f")} |')
                lines.append(line)
                print(line, flush=True)
    summary = {'cases': len(rows), 'published': sum(1 for r in rows if r['published']),
               'within_0.1_period': sum(1 for r in rows if r['published'] and r['phase_err_max_abs'] <= 0.1),
               'phase_err_max_abs': max((r['phase_err_max_abs'] for r in rows if r['published']),
                                        default=None),
               'missed_after_first': sum(r['missed_after_first'] for r in rows),
               'hs_within_15pct': sum(1 for r in rows if r['hs_err'] is not None and abs(r['hs_err']) <= 0.15),
               'tp_within_10pct': sum(1 for r in rows if r['tp_err'] is not None and abs(r['tp_err']) <= 0.10),
               'dir_within_20deg': sum(1 for r in rows if r['dir_err_deg'] is not None
                                       and abs(r['dir_err_deg']) <= 20.0),
               'hs_err_max_abs': max((abs(r['hs_err']) for r in rows if r['hs_err'] is not None), default=None),
               'wall_time_s': round(time.perf_counter() - t0, 1)}
    write_table(a.out, lines, rows, summary, 'pulse_')
    return 0


def write_table(out_dir, lines, rows, summary, prefix: str = '') -> None:
    """A table run's files in out_dir: <prefix>table.md (the markdown lines) and <prefix>results.json
    (summary and rows); the summary is also printed as JSON. Shared with sea_estimator_dds."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / f'{prefix}table.md').write_text('\n'.join(lines) + '\n')
    (out / f'{prefix}results.json').write_text(json.dumps({'summary': summary, 'rows': rows}, indent=1,
                                                          default=str))
    print(json.dumps(summary))


def fmt(x, spec):
    return '—' if x is None else format(x, spec)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='python -m pwc_sim_ros.evaluation.sea_estimator_batch',
                                 description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=120.0)
    ap.add_argument('--speed', type=float, default=5.0)
    ap.add_argument('--heights', type=float, nargs='+', default=[0.6, 1.2, 2.0])
    ap.add_argument('--periods', type=float, nargs='+', default=[4.0, 6.5, 9.0])
    ap.add_argument('--headings', nargs='+', default=list(HEADINGS), choices=list(HEADINGS))
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--cases', nargs='*', default=None, metavar='HS:TP',
                    help='explicit (Hs, Tp) pairs instead of the heights x periods grid, e.g. 0.6:4 2:9')
    ap.add_argument('--out', default='out/sea_estimator')
    ap.add_argument('--pulse', action='store_true',
                    help="the plant's pulse sea: the published phase's error at the true hits")
    a = ap.parse_args(argv)
    if a.pulse:
        return _pulse_main(a)
    t0 = time.perf_counter()
    rows = []
    lines = ['| heading | Hs [m] | Tp [s] | Hs est [m] | Hs err | Hs at CG [m] | err vs CG | Tp est [s] | Tp err | '
             'dir err [deg] | ambiguous | capsized at [s] |', '|---|---|---|---|---|---|---|---|---|---|---|---|']
    pairs = ([tuple(float(x) for x in c.split(':')) for c in a.cases] if a.cases
             else [(hs, tp) for hs in a.heights for tp in a.periods])
    for name in a.headings:
        for hs, tp in pairs:
            if True:
                r = run_case('irregular', hs, tp, HEADINGS[name], a.duration, a.speed, a.seed)
                r['heading'] = name
                r.update(errors(r))
                rows.append(r)
                line = (f'| {name} | {hs:.1f} | {tp:.1f} | {fmt(r.get("wave_height"), ".2f")} | '
                        f'{fmt(None if r["hs_err"] is None else 100 * r["hs_err"], "+.0f")} % | '
                        f'{fmt(r.get("hs_at_cg"), ".2f")} | '
                        f'{fmt(r.get("hs_err_cg") if r.get("hs_err_cg") is None else 100 * r["hs_err_cg"], "+.0f")} % | '
                        f'{fmt(r.get("wave_period"), ".2f")} | '
                        f'{fmt(None if r["tp_err"] is None else 100 * r["tp_err"], "+.0f")} % | '
                        f'{fmt(r["dir_err_deg"], "+.0f")} | {r.get("ambiguous")} | {fmt(r["capsized_at"], ".1f")} |')
                lines.append(line)
                print(line, flush=True)
    ok = [r for r in rows if None not in (r['hs_err'], r['tp_err'], r['dir_err_deg'])]
    summary = {
        'cases': len(rows), 'estimated': len(ok),
        'hs_within_15pct': sum(1 for r in ok if abs(r['hs_err']) <= 0.15),
        'hs_within_15pct_of_cg': sum(1 for r in ok if r['hs_err_cg'] is not None and abs(r['hs_err_cg']) <= 0.15),
        'tp_within_10pct': sum(1 for r in ok if abs(r['tp_err']) <= 0.10),
        'dir_within_20deg': sum(1 for r in ok if abs(r['dir_err_deg']) <= 20.0),
        'capsized': sum(1 for r in rows if r['capsized_at'] is not None),
        'hs_err_max_abs': max((abs(r['hs_err']) for r in ok), default=None),
        'tp_err_max_abs': max((abs(r['tp_err']) for r in ok), default=None),
        'dir_err_max_abs_deg': max((abs(r['dir_err_deg']) for r in ok), default=None),
        'wall_time_s': round(time.perf_counter() - t0, 1),
    }
    write_table(a.out, lines, rows, summary)
    return 0


if __name__ == '__main__':
    sys.exit(main())
