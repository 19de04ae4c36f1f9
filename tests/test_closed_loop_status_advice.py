"""leash/status's advice in rough water, on the current plant (pure closed loop, issue 14).

In a rough head sea the head-sea strategy runs slow, so the craft cannot keep up with a lead
at 5 m/s: leash/status says the leash does not hold and advises a lead speed. A second run with
the lead at that advised speed: the craft keeps up (its way made good toward the lead within
10 % of the lead's speed) and the leash holds. Figures printed as JSON. Two seas:

- an irregular JONSWAP head sea (Hs 1.5 m, Tp 6 s) read by the craft's own sea-state estimator
  (the twin of tests/test_ros_status_advice.py over DDS);
- the thesis's pulse sea (Hs 1.2 m, T 6 s), truth-fed: it barely moves the craft, so the
  estimator (rightly) reads it calm (docs/sea_state_estimator.md).
"""
import json
import math

import numpy as np
import pytest

from pwc_sim_ros.evaluation.closed_loop import MissionConfig, run_mission

GNSS = dict(rate_hz=2.0, noise_sigma=1.5, latency=0.2, seed=3)
SEAS = {
    # sea, sea_state_source, (fast run, its advice window), (advised run, its window)
    'irregular_estimated': ({'waves.model': 'irregular', 'waves.height': 1.5, 'waves.period': 6.0,
                             'waves.direction': math.pi, 'waves.seed': 1}, 'estimator', (120.0, 90.0), (160.0, 80.0)),
    'pulse_truth': ({'waves.model': 'pulse', 'waves.height': 1.2, 'waves.period': 6.0, 'waves.direction': math.pi,
                     'waves.start_time': 20.0}, 'truth', (90.0, 60.0), (150.0, 80.0)),
}


def head_sea(waves, source, lead_speed, duration):
    return run_mission(MissionConfig(lead=dict(path='straight', speed=lead_speed, start_pose=(30.0, 0.0, 0.0)),
                                     gnss=dict(GNSS), plant=dict(waves), duration=duration,
                                     sea_state_source=source))


def made_good(r, t0, t1):
    sel = r.mask(t0, t1)
    t = r.t[sel]
    vx = np.gradient(r.craft['x'][sel], t)
    vy = np.gradient(r.craft['y'][sel], t)
    to = np.column_stack([r.lead['x'][sel] - r.craft['x'][sel], r.lead['y'][sel] - r.craft['y'][sel]])
    return float(np.mean((vx * to[:, 0] + vy * to[:, 1]) / np.hypot(to[:, 0], to[:, 1])))


@pytest.mark.parametrize('sea', sorted(SEAS))
def test_status_advises_a_lead_speed_the_craft_then_keeps_in_a_rough_head_sea(sea):
    waves, source, (d1, w1), (d2, w2) = SEAS[sea]
    fast = head_sea(waves, source, 5.0, d1)
    sel = [d for d, t in zip(fast.diagnostics, fast.t) if w1 <= t <= d1 and 'max_lead_speed' in d]
    advised = float(np.mean([d['max_lead_speed'] for d in sel]))
    holds_fast = float(np.mean([bool(d['leash_holds']) for d in sel]))
    slow = head_sea(waves, source, advised, d2)
    sel2 = [d for d, t in zip(slow.diagnostics, slow.t) if w2 <= t <= d2 and 'leash_holds' in d]
    kept = made_good(slow, w2, d2)
    ok = np.isfinite(slow.gap) & slow.mask(w2, d2)
    out = {'advised_mps': advised, 'holds_at_5mps': holds_fast, 'made_good_at_5mps': made_good(fast, w1, d1),
           'made_good_at_advised': kept, 'kept_fraction': kept / advised,
           'holds_at_advised': float(np.mean([bool(d['leash_holds']) for d in sel2])),
           'gap_at_advised_min': float(np.min(slow.gap[ok])), 'gap_at_advised_max': float(np.max(slow.gap[ok])),
           'modes': sorted({m for m, t in zip(slow.mode, slow.t) if t >= w2})}
    print(json.dumps({'case': f'status_advice_{sea}', **{k: (round(v, 3) if isinstance(v, float) else v)
                                                   for k, v in out.items()}}))
    assert out['modes'] == ['head']
    assert holds_fast < 0.2 and advised < 4.0          # a 5 m/s lead is too fast in this sea, and it is said
    assert kept >= 0.9 * advised                       # the craft keeps the advised speed within 10 %
    assert out['holds_at_advised'] >= 0.5               # mostly says it holds (the margin is the 10 %)
    assert 20.0 <= out['gap_at_advised_min'] and out['gap_at_advised_max'] <= 50.0
