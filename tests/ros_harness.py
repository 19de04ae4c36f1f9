"""Helpers for tests that talk to nodes over real DDS.

Each RosGraph gets its own ROS_DOMAIN_ID and localhost-only discovery, starts
nodes as separate processes the way `ros2 run` does (an executable with
--ros-args), talks to them from an in-process rclpy node on its own context,
and always stops what it started (SIGINT to the process group, then SIGKILL).
"""
from __future__ import annotations

import itertools
import os
import random
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional

REPO = Path(__file__).resolve().parents[1]
PKG_PATHS = [str(REPO / 'pwc_msgs_py'), str(REPO / 'pwc_autopilot_ros'), str(REPO / 'pwc_sim_ros')]

# (package, executable) -> module with main()
EXECUTABLES = {
    ('pwc_autopilot_ros', 'lead_ingest'): 'pwc_autopilot_ros.lead_ingest_node',
    ('pwc_autopilot_ros', 'reference_generator'): 'pwc_autopilot_ros.reference_generator_node',
    ('pwc_autopilot_ros', 'surge_controller'): 'pwc_autopilot_ros.surge_controller_node',
    ('pwc_autopilot_ros', 'heading_controller'): 'pwc_autopilot_ros.heading_controller_node',
    ('pwc_autopilot_ros', 'mavlink_bridge'): 'pwc_autopilot_ros.mavlink_bridge_node',
    ('pwc_sim_ros', 'plant'): 'pwc_sim_ros.plant_node',
    ('pwc_sim_ros', 'lead_boat'): 'pwc_sim_ros.lead_boat_node',
    ('pwc_sim_ros', 'mavlink_vehicle'): 'pwc_sim_ros.mavlink_vehicle_node',
}

_used_domains = set()


def _free_domain() -> int:
    rng = random.Random(os.getpid() * 7919 + time.time_ns())
    while True:
        d = rng.randint(1, 100)
        if d not in _used_domains:
            _used_domains.add(d)
            return d


def ros_env(domain_id: int, log_dir: str) -> Dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_LOG_DIR'] = log_dir
    env['ROS_HOME'] = log_dir
    env['PYTHONPATH'] = os.pathsep.join(PKG_PATHS + [env.get('PYTHONPATH', '')]).rstrip(os.pathsep)
    env['PYTHONUNBUFFERED'] = '1'
    env.pop('RMW_IMPLEMENTATION', None)
    return env


def param_args(params: Optional[Dict[str, object]] = None, params_file: Optional[str] = None,
               name: Optional[str] = None) -> List[str]:
    args = ['--ros-args']
    if name:
        args += ['-r', f'__node:={name}']
    if params_file:
        args += ['--params-file', str(params_file)]
    for k, v in (params or {}).items():
        args += ['-p', f'{k}:={_yaml_value(v)}']
    return args


def _yaml_value(v) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, (list, tuple)):
        return '[' + ','.join(_yaml_value(x) for x in v) + ']'
    if isinstance(v, float):
        return repr(v)
    return str(v)


class NodeProcess:
    """One node as a child process (own session, so SIGINT reaches only it)."""

    def __init__(self, argv: List[str], env: Dict[str, str], log_path: Path):
        self.argv = argv
        self.log_path = log_path
        self._log = open(log_path, 'wb')
        self.proc = subprocess.Popen(argv, env=env, stdout=self._log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True)

    @property
    def returncode(self):
        return self.proc.poll()

    def alive(self) -> bool:
        return self.proc.poll() is None

    def output(self) -> str:
        self._log.flush()
        try:
            return self.log_path.read_text(errors='replace')
        except OSError:
            return ''

    def stop(self, timeout: float = 10.0) -> int:
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                try:
                    os.killpg(self.proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.proc.wait(5)
        self._log.close()
        return self.proc.returncode


class RosGraph:
    """A private ROS graph: nodes as processes plus an in-process probe node."""

    def __init__(self, name: str = 'probe'):
        self.domain_id = _free_domain()
        self.tmp = tempfile.TemporaryDirectory(prefix='pwc-ros-')
        self.dir = Path(self.tmp.name)
        self.env = ros_env(self.domain_id, str(self.dir / 'log'))
        self.processes: List[NodeProcess] = []
        self._counter = itertools.count()
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.node = rclpy.create_node(f'{name}_{os.getpid()}', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        while not self._stop.is_set():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:
                if self._stop.is_set():
                    return

    # -- processes -------------------------------------------------------------------
    def start(self, package: str, executable: str, params: Optional[Dict[str, object]] = None,
              params_file: Optional[str] = None, name: Optional[str] = None,
              argv: Optional[List[str]] = None) -> NodeProcess:
        """Start an executable of the contract from the source tree (python -m module)."""
        module = EXECUTABLES[(package, executable)]
        cmd = argv or [sys.executable, '-m', module]
        cmd = cmd + param_args(params, params_file, name)
        log = self.dir / f'{executable}-{next(self._counter)}.log'
        p = NodeProcess(cmd, self.env, log)
        self.processes.append(p)
        return p

    def start_argv(self, argv: List[str], label: str = 'proc') -> NodeProcess:
        log = self.dir / f'{label}-{next(self._counter)}.log'
        p = NodeProcess(argv, self.env, log)
        self.processes.append(p)
        return p

    # -- probe -----------------------------------------------------------------------
    def subscribe(self, topic: str, msg_type, qos=None) -> 'Recorder':
        from pwc_msgs_py.qos import latched_qos, volatile_reliable_qos
        from pwc_msgs_py.topics import LATCHED_TOPICS
        if qos is None:
            qos = latched_qos() if topic in LATCHED_TOPICS else volatile_reliable_qos(50)
        rec = Recorder()
        with self.lock:
            rec.sub = self.node.create_subscription(msg_type, topic, rec.add, qos)
        return rec

    def publisher(self, topic: str, msg_type, qos=None):
        from pwc_msgs_py.qos import publisher_qos
        with self.lock:
            return self.node.create_publisher(msg_type, topic, qos or publisher_qos(topic))

    def node_names(self) -> List[str]:
        with self.lock:
            return [n for n, _ns in self.node.get_node_names_and_namespaces()]

    def wait_for(self, predicate: Callable[[], bool], timeout: float, interval: float = 0.05,
                 what: str = 'condition') -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            for p in self.processes:
                if p.returncode not in (None, 0):
                    raise AssertionError(f'{p.argv} died with {p.returncode}:\n{p.output()[-3000:]}')
            time.sleep(interval)
        return predicate()

    def close(self):
        codes = [p.stop() for p in self.processes]
        self._stop.set()
        self._thread.join(2.0)
        try:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        except Exception:
            pass
        import rclpy
        try:
            rclpy.try_shutdown(context=self.context)
        except Exception:
            pass
        self.tmp.cleanup()
        return codes

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Recorder:
    """Collects messages of one subscription, with arrival times (monotonic)."""

    def __init__(self):
        self.messages = []
        self.times = []
        self._lock = threading.Lock()
        self.sub = None

    def add(self, msg):
        with self._lock:
            self.messages.append(msg)
            self.times.append(time.monotonic())

    def __len__(self):
        with self._lock:
            return len(self.messages)

    @property
    def last(self):
        with self._lock:
            return self.messages[-1] if self.messages else None

    def snapshot(self):
        with self._lock:
            return list(self.messages), list(self.times)

    def clear(self):
        with self._lock:
            self.messages.clear()
            self.times.clear()
