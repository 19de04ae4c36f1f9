"""The lead filter's fixed-lag RTS smoother (lead/smoother.py) and the breadcrumbs it lays.

A position-only lead at 1 Hz with 3 m noise: on a 60 deg turn the CV filter's estimate runs
outside the turn; the smoothed position 4 s back stays on the lead's track. On a straight line
the smoother is also the less noisy of the two. The reference generator lays a position-only
lead's breadcrumbs from the smoothed fixes, in time order, and falls back to its moving mean
when they stop coming.
"""
import dataclasses
import math

import numpy as np
import pytest

from pwc_autopilot_ros.lead.filter import LeadEstimate, LeadFilter, LeadFilterParams
from pwc_autopilot_ros.lead.smoother import FixedLagSmoother
from pwc_autopilot_ros.reference.generator import ReferenceGenerator, ReferenceGeneratorParams

U, TURN_RATE, T_TURN = 5.0, 0.3, 20.0          # m/s, rad/s (the lead boat model's limit), s
FIX_SIGMA = 3.0
COV = ((FIX_SIGMA ** 2 / 4.0, 0.0), (0.0, FIX_SIGMA ** 2 / 4.0))    # reported 1.5 m: misreported by 2


def turning_lead(t):
    """East at U until T_TURN, a 60 deg turn to port at TURN_RATE, then straight on."""
    dur, radius = (math.pi / 3) / TURN_RATE, U / TURN_RATE
    if t <= T_TURN:
        return U * t, 0.0
    if t <= T_TURN + dur:
        a = TURN_RATE * (t - T_TURN)
        return U * T_TURN + radius * math.sin(a), radius * (1 - math.cos(a))
    a = math.pi / 3
    x0, y0 = U * T_TURN + radius * math.sin(a), radius * (1 - math.cos(a))
    return x0 + U * (t - T_TURN - dur) * math.cos(a), y0 + U * (t - T_TURN - dur) * math.sin(a)


TRACK = np.array([turning_lead(t) for t in np.linspace(0.0, 60.0, 6001)])


def off_track(x, y):
    return float(np.min(np.hypot(TRACK[:, 0] - x, TRACK[:, 1] - y)))


def run(truth, seeds, t_from, t_to, off=off_track):
    """Distances from the true track of the filtered (at each fix) and the smoothed positions (at
    their own, 4 s earlier, times) over [t_from, t_to]."""
    filtered, smoothed = [], []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        f = LeadFilter(LeadFilterParams())
        assert f.params.smoother_lag == 4.0
        for k in range(50):
            t = float(k)
            x, y = truth(t)
            f.update_position(t, x + rng.normal(0.0, FIX_SIGMA), y + rng.normal(0.0, FIX_SIGMA), COV)
            s = f.smoothed()
            if t_from <= t <= t_to:
                filtered.append(off(f.x[0], f.x[1]))
            if s is not None and t_from <= s.t <= t_to:
                assert t - 7.0 <= s.t <= t - 4.0    # the newest accepted fix at least the lag back
                smoothed.append(off(s.x, s.y))
    rms = lambda v: float(np.sqrt(np.mean(np.square(v))))   # noqa: E731
    return rms(filtered), rms(smoothed), len(smoothed)


def test_smoothed_lead_stays_on_a_turn_the_filter_runs_outside_of():
    filtered, smoothed, n = run(turning_lead, range(1, 11), 22.0, 34.0)
    print(f'60 deg turn, 1 Hz / 3 m: filtered {filtered:.2f} m RMS off the track, smoothed (4 s) {smoothed:.2f} m')
    assert n >= 120
    assert filtered > 3.0                       # the CV filter's lag at the turn is real
    assert smoothed < 2.5 and smoothed < 0.65 * filtered


def test_smoothed_lead_is_less_noisy_on_a_straight_line():
    filtered, smoothed, _ = run(lambda t: (U * t, 0.0), range(1, 11), 10.0, 45.0, off=lambda x, y: abs(y))
    print(f'straight line: filtered {filtered:.2f} m RMS, smoothed {smoothed:.2f} m')
    assert smoothed < 0.8 * filtered


def test_no_smoothing_across_a_reinitialisation_nor_without_a_lag():
    f = LeadFilter(LeadFilterParams(gate_reinit_count=3))
    for k in range(10):
        f.update_position(float(k), U * k, 0.0, COV)
    assert f.smoothed() is not None and f.smoothed().t == pytest.approx(5.0)
    for k in range(10, 13):                     # the lead "jumps" 400 m North: the filter re-initialises
        f.update_position(float(k), U * k, 400.0, COV)
    assert f.reinitialisations == 1
    assert f.smoothed() is None                  # nothing smoothed across the jump
    for k in range(13, 17):
        f.update_position(float(k), U * k, 400.0, COV)
    s = f.smoothed()
    assert s is not None and s.t >= 12.0 and abs(s.y - 400.0) < 3.0
    off = LeadFilter(LeadFilterParams(smoother_lag=0.0))
    for k in range(10):
        off.update_position(float(k), U * k, 0.0, COV)
    assert off.smoothed() is None


def test_smoother_history_is_bounded_by_the_lag():
    sm = FixedLagSmoother(keep=6.0)
    x, p = np.zeros(4), np.eye(4)
    sm.reset(0.0, x, p)
    for k in range(1, 200):
        sm.record(float(k), x, p * 2.0, np.eye(4), x, p)
    assert len(sm._steps) <= 8


def uncertain_estimate(t, x, y):
    """A leash/lead estimate with a position-only lead's speed sigma (1.5 m/s)."""
    cov = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 2.25, 0.0), (0.0, 0.0, 0.0, 2.25))
    return LeadEstimate(t=t, x=x, y=y, vx=U, vy=0.0, speed=U, course=0.0, covariance=cov, age=0.0,
                        lost=False, course_frozen=False)


def test_generator_lays_a_position_only_leads_breadcrumbs_from_the_smoothed_fixes_in_time_order():
    params = ReferenceGeneratorParams(autostart=True)
    assert 1.5 > params.leash.uncertain_lead_sigma
    rg = ReferenceGenerator(params)
    laid = []
    t = 0.0
    for k in range(400):                        # 20 s at 20 Hz
        t = 0.05 * k
        # the estimate runs 5 m North of the track (a CV filter outside a turn); the smoothed fixes are on it
        rg.update_lead(uncertain_estimate(t, 40.0 + U * t, 5.0), received=t)
        rg.update_craft(t, U * t, 0.0, 0.0, U)
        if k % 20 == 0 and t >= 4.0:
            rg.update_lead_smoothed(t - 4.0, 40.0 + U * (t - 4.0), 0.0, received=t)
            rg.update_lead_smoothed(t - 6.0, 0.0, 99.0, received=t)     # older than one laid: ignored
        rg.step(t)
        laid = rg.track.points.copy() if hasattr(rg.track, 'points') else np.array(rg.track._pts)
    smoothed_era = laid[laid[:, 0] >= 40.0]
    assert len(smoothed_era) >= 10
    assert np.all(np.abs(smoothed_era[:, 1]) < 1e-9)                 # the smoothed fixes, not the estimate
    assert np.all(np.diff(smoothed_era[:, 0]) > 0.0)                 # in time (and track) order
    # the smoothed fixes stop: after lead_timeout the moving mean of the estimate takes over again
    n_before = len(laid)
    for k in range(400, 600):
        t = 0.05 * k
        rg.update_lead(uncertain_estimate(t, 40.0 + U * t, 5.0), received=t)
        rg.update_craft(t, U * t, 0.0, 0.0, U)
        rg.step(t)
    laid = np.array(rg.track._pts)
    assert len(laid) > n_before
    assert np.any(np.abs(laid[n_before:, 1] - 5.0) < 1e-6)            # the estimate's mean again
    assert np.all(np.diff(laid[:, 0]) > 0.0)


def test_smoothed_is_recomputed_only_when_a_step_is_recorded_or_the_lag_changes(monkeypatch):
    """lead_ingest asks at every leash/lead publish (20 Hz) but the steps change with the fixes:
    between two records the answer is the one already computed, and after a record, a
    re-initialisation or a new lag it is that of a smoother that never answered before."""
    rng = np.random.default_rng(3)
    f = LeadFilter(LeadFilterParams())
    inversions = []
    real_inv = np.linalg.inv
    monkeypatch.setattr(np.linalg, 'inv', lambda a: inversions.append(1) or real_inv(a))
    answers = []
    for k in range(30):
        x, y = turning_lead(float(k))
        f.update_position(float(k), x + rng.normal(0.0, FIX_SIGMA), y + rng.normal(0.0, FIX_SIGMA), COV)
        before = len(inversions)
        s = [f.smoothed() for _ in range(20)]                # twenty publishes per fix
        if s[0] is not None:
            assert len(inversions) - before <= len(f.smoother._steps)   # one recursion, not twenty
            assert all(si == s[0] for si in s)
            fresh = FixedLagSmoother(f.smoother.keep)
            fresh._steps = f.smoother._steps
            assert fresh.smoothed(f.params.smoother_lag) == s[0]
            answers.append(s[0])
    assert len(answers) >= 20 and len({a.t for a in answers}) == len(answers)   # a new answer per fix
    f.params = dataclasses.replace(f.params, smoother_lag=2.0)    # a runtime set of the lag
    assert f.smoothed().t > answers[-1].t
