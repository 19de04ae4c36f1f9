"""Wall time and node CPU per lockstep round of one scenario run; prints one JSON object.

    python -m pwc_sim_ros.evaluation.bench_lockstep [config/scenarios/NAME.yaml] [--rtf 50]

Runs `pwc_scenario run FILE --quiet --rtf RTF` (lockstep, every node a process) in a child
process and reports:

- `rounds`: the lockstep rounds of the run (metrics.json, lockstep.rounds);
- `wall_s`, `wall_ms_per_round`: the child's wall time, start-up and metrics included;
- `cpu_s`, `cpu_ms_per_round`: user + system CPU of the runner and of every node process it
  started (getrusage RUSAGE_CHILDREN: the runner waits for its nodes, so their time is in it),
  on all cores together. Start-up (imports, discovery) is in it too: about 1-2 s per process.

The simulated figures of a lockstep run do not depend on the machine's load
(docs/lockstep.md); these wall and CPU figures do, so give the load with them.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pwc_sim_ros.evaluation.graph_processes import PKG_PATHS


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='bench_lockstep')
    ap.add_argument('file', nargs='?', default='config/scenarios/straight_gnss_noise.yaml')
    ap.add_argument('--rtf', type=float, default=50.0,
                    help='real-time factor ceiling (the CLI allows up to 50)')
    ap.add_argument('--out', default=None, help='output folder of the run (default: a temporary one)')
    a = ap.parse_args(argv)
    out = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix='bench_lockstep_'))
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join(PKG_PATHS + [env.get('PYTHONPATH', '')]).rstrip(os.pathsep)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    rc = subprocess.call([sys.executable, '-m', 'pwc_sim_ros.evaluation.scenario', 'run', a.file,
                          '--out', str(out), '--quiet', '--rtf', repr(a.rtf)], env=env)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    try:
        rounds = int(json.loads((out / 'metrics.json').read_text())['lockstep']['rounds'])
    except (OSError, KeyError, TypeError, ValueError):
        rounds = 0
    per = (lambda x: round(1000.0 * x / rounds, 2)) if rounds else (lambda x: None)
    print(json.dumps({'scenario': a.file, 'exit_code': rc, 'rounds': rounds,
                      'wall_s': round(wall, 1), 'wall_ms_per_round': per(wall),
                      'cpu_s': round(cpu, 1), 'cpu_ms_per_round': per(cpu),
                      'load_average_1min': round(os.getloadavg()[0], 2),
                      'metrics': str(out / 'metrics.json')}))
    return 0 if rc == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
