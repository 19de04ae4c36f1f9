"""The suite's two-class lock (tests/conftest.py, used under pytest-xdist): while a wall_clock test
runs in one worker, no other kind of test starts in another; two of the same class run side by side,
and a test of the other class that waits goes next (a third wall_clock test queues behind it).
The other worker is a separate process here, as an xdist worker is (flock(2) locks are per open file)."""
import queue
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

from conftest import _ClassLock

# another process: prints "ready" (imported, about to ask), takes the class lock `cls`, prints "in",
# holds it until its stdin closes
_OTHER = textwrap.dedent("""
    import sys
    sys.path.insert(0, {tests!r})
    from pathlib import Path
    from conftest import _ClassLock
    lock = _ClassLock(Path({d!r}))
    print('ready', flush=True)
    held = lock.enter({cls!r})
    print('in', flush=True)
    sys.stdin.read()
    _ClassLock.leave(held)
""")


def _start(d: Path, cls: str) -> subprocess.Popen:
    src = _OTHER.format(tests=str(Path(__file__).parent), d=str(d), cls=cls)
    p = subprocess.Popen([sys.executable, '-c', src], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         text=True)
    p.lines = queue.Queue()                          # its stdout lines, read by a thread (no buffering race)
    threading.Thread(target=lambda: [p.lines.put(line.strip()) for line in p.stdout], daemon=True).start()
    assert p.lines.get(timeout=60) == 'ready'        # so a "not in yet" below is the lock, not a slow start
    return p


def _entered_within(p: subprocess.Popen, seconds: float) -> bool:
    """True once the process has printed "in" (waited for: the answer "not yet" is what is tested)."""
    try:
        return p.lines.get(timeout=seconds) == 'in'
    except queue.Empty:
        return False


def _end(p: subprocess.Popen) -> None:
    """Let the process leave the lock and exit (killed if it is still waiting for the lock)."""
    p.stdin.close()
    try:
        p.wait(10)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait(10)


def test_a_wall_clock_test_keeps_other_tests_out_and_lets_its_own_class_in(tmp_path):
    lock = _ClassLock(tmp_path)
    held = lock.enter('wall_clock')
    other = same = queued = None
    try:
        same = _start(tmp_path, 'wall_clock')
        assert _entered_within(same, 20.0)              # wall_clock beside wall_clock
        other = _start(tmp_path, 'other')
        assert not _entered_within(other, 1.0)          # nothing else while one runs
        queued = _start(tmp_path, 'wall_clock')
        assert not _entered_within(queued, 1.0)         # behind the waiting one: no starvation
        _ClassLock.leave(held)
        held = None
        assert not _entered_within(other, 1.0)          # the second wall_clock test still runs
        _end(same)
        same = None
        assert _entered_within(other, 20.0)             # the last one left: the other class goes in
        assert not _entered_within(queued, 1.0)
        third = _start(tmp_path, 'wall_clock')
        try:
            assert not _entered_within(third, 1.0)      # and now keeps wall_clock out in turn
            _end(other)
            other = None
            assert _entered_within(third, 20.0) and _entered_within(queued, 20.0)
        finally:
            _end(third)
    finally:
        if held is not None:
            _ClassLock.leave(held)
        for p in (same, other, queued):
            if p is not None:
                _end(p)
