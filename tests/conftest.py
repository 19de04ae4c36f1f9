import fcntl
import os
import shutil
import tempfile
import uuid
from pathlib import Path

import pytest

from ros_harness import RosGraph


@pytest.fixture
def graph():
    g = RosGraph()
    try:
        yield g
    finally:
        g.close()


def _order(item) -> int:
    """Where a test goes in the run: wall_clock ones first, then the slow ones, then the rest.

    With pytest-xdist (`make test`: `-n 2 --maxschedchunk 1`, tests handed out one at a time in
    this order) the longest tests start early, so the run does not end with one worker on a
    two-minute scenario while the other has nothing left (longest-first list scheduling); the
    wall_clock tests come first so that the one switch between them and the rest costs at most
    one wall_clock test (see _ClassLock). The order within each part is the collection order;
    every test builds its own graph and files, so none depends on another having run first."""
    if item.get_closest_marker('wall_clock') is not None:
        return 0
    if item.get_closest_marker('slow') is not None:
        return 1
    return 2


def pytest_collection_modifyitems(config, items):
    """DDS tests run on a machine shared with other work: one rerun for a test marked `ros`
    (pytest-rerunfailures). The assertions are unchanged; a test that fails twice fails. The
    lockstep ones are load-proof; the rest depend on discovery and wall-time scheduling.

    The order is _order's (a stable sort: the same on every xdist worker, as xdist requires)."""
    for item in items:
        if item.get_closest_marker('ros') is not None and item.get_closest_marker('flaky') is None:
            item.add_marker(pytest.mark.flaky(reruns=1, reruns_delay=2))
    items.sort(key=_order)


class _ClassLock:
    """Under pytest-xdist: a wall_clock test never runs beside any other kind of test.

    wall_clock tests (marker, setup.cfg) assert on what arrives within wall-clock time (answer
    times, counts over a 20 s stream, a latency), so a CPU-heavy neighbour (a lockstep scenario,
    a pure closed-loop mission, a colcon build) could starve their nodes. Two wall_clock tests may
    run side by side: their nodes mostly sleep between 2-50 Hz timers. A two-class lock over
    flock(2) on files of this run (one directory per xdist testrunuid): a test of class C holds a
    shared lock on file C while it runs; to start, it first takes the turnstile, then an exclusive
    lock on the other class's file (it waits there until no test of that class runs), takes its
    own shared lock and lets both go. The turnstile keeps a stream of one class from starving
    the other. The kernel drops the locks of a worker that dies."""

    CLASSES = ('wall_clock', 'other')

    def __init__(self, directory: Path):
        self.dir = directory
        self.dir.mkdir(parents=True, exist_ok=True)

    def _open(self, name: str) -> int:
        return os.open(self.dir / name, os.O_CREAT | os.O_RDWR, 0o644)

    def enter(self, cls: str) -> int:
        other = self.CLASSES[1 - self.CLASSES.index(cls)]
        turn = self._open('turnstile')
        try:
            fcntl.flock(turn, fcntl.LOCK_EX)
            fence = self._open(other)
            try:
                fcntl.flock(fence, fcntl.LOCK_EX)     # no test of the other class runs now
                held = self._open(cls)
                fcntl.flock(held, fcntl.LOCK_SH)
            finally:
                os.close(fence)
        finally:
            os.close(turn)
        return held

    @staticmethod
    def leave(held: int) -> None:
        os.close(held)                                # drops the shared lock


def _lock_dir(uid: str) -> Path:
    return Path(tempfile.gettempdir()) / f'pwc-suite-{uid}'


def pytest_configure(config):
    if hasattr(config, 'workerinput'):                # an xdist worker: the lock is taken per test
        config._pwc_class_lock = _ClassLock(_lock_dir(config.workerinput['testrunuid']))
    elif getattr(config.option, 'numprocesses', None):
        # the xdist controller: fix the run's id here (xdist passes it to every worker) so that
        # the lock directory can be removed at the end
        if getattr(config.option, 'testrunuid', None) is None:
            config.option.testrunuid = uuid.uuid4().hex
        config._pwc_lock_dir = _lock_dir(config.option.testrunuid)


def pytest_unconfigure(config):
    d = getattr(config, '_pwc_lock_dir', None)
    if d is not None:
        shutil.rmtree(d, ignore_errors=True)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """Around the whole protocol (set-up, call, tear-down and pytest-rerunfailures' rerun)."""
    lock = getattr(item.config, '_pwc_class_lock', None)
    if lock is None:
        yield
        return
    held = lock.enter('wall_clock' if item.get_closest_marker('wall_clock') is not None else 'other')
    try:
        yield
    finally:
        lock.leave(held)
