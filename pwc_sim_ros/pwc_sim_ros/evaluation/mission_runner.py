"""Run a scenario: its nodes as separate processes on a private ROS graph, recorded to MCAP.

What happens (`run_mission`):
1. A fresh ROS_DOMAIN_ID (random), localhost-only discovery, logs under
   OUT/log. One params file per node in OUT/params/ (the node's default
   config/<node>.yaml is passed first, the scenario's values second).
2. The recorder (an rclpy node in this process, on simulated time) subscribes
   to every contract topic and writes OUT/<name>.mcap.
3. The nodes start as `python -m <module> --ros-args --params-file ...`, the
   same thing `ros2 run` starts; every node but the plant uses simulated time.
   The plant (with --via-mavlink: the simulated MAVLink craft) starts last,
   once the other nodes are in the graph, and then publishes /clock.
   Lockstep (docs/lockstep.md, every run but --free-running): the nodes get
   PWC_LOCKSTEP=1, the plant (or the simulated MAVLink craft) gets lockstep on
   and the list of participants (every other node, the MAVLink bridge among
   them, and this runner, which publishes the events at their
   simulated times and holds the world at the scenario's duration); the
   real-time factor is then a ceiling. Free-running otherwise: /clock at the
   real-time factor.
4. Until the scenario's duration (simulated) has passed: operator events at
   their simulated times, a live progress line on a terminal, and a check
   that every node is alive. A node that exits ends the run with a failure.
5. Every node gets SIGINT (then SIGKILL after a grace period); the recording
   is closed; the caller computes metrics from the recorder's messages.

With the scenario's `namespace`, every node runs under it (`-r __ns:=/NS`) and
so does the recorder. With a `convoy`, each following craft's plant and four
autopilot nodes run under its own namespace, its lead_ingest's `lead/fix`
remapped to the craft ahead's `pwc/fix`, its plant on the lead craft's /clock;
one more recorder per craft writes OUT/<name>.<ns>.mcap, with the craft ahead's
`pwc/odom` recorded as its `lead/odom` (the truth its metrics measure against).
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Dict, List, Optional

from pwc_sim_ros.evaluation.graph_processes import (EXECUTABLES, PACKAGE_OF, NodeProcess, free_domain,
                                                   module_available, release_domain, ros_env)
from pwc_sim_ros.evaluation.scenario_config import Scenario, convoy_parameters, node_parameters, params_file_text

START_TIMEOUT = 30.0     # wall s for all nodes to appear and /clock to start


@dataclass
class MissionResult:
    ok: bool
    reason: str
    sim_time: float
    wall_time: float
    mcap_path: Path
    recorder: object = None
    exit_codes: Dict[str, Optional[int]] = field(default_factory=dict)
    logs: Dict[str, Path] = field(default_factory=dict)
    topic_counts: Dict[str, int] = field(default_factory=dict)
    lockstep: Optional[dict] = None
    published: Dict[str, int] = field(default_factory=dict)
    convoy: Dict[str, object] = field(default_factory=dict)     # namespace -> its recorder


def _ros_args_ns(namespace: str, remaps=()) -> List[str]:
    """`-r __ns:=/NS` (nothing for the root namespace) and `-r from:=to` for each remapping."""
    args = ['-r', f'__ns:=/{namespace}'] if namespace else []
    for a, b in remaps:
        args += ['-r', f'{a}:={b}']
    return args


def graph_names(node) -> set:
    """Node names on the graph, bare and as NS/name (a convoy has the same names in two namespaces)."""
    out = set()
    for n, ns in node.get_node_names_and_namespaces():
        out.add(n)
        out.add(f'{ns.strip("/")}/{n}'.lstrip('/'))
    return out


def only_namespace(messages, namespace: str):
    """Recorded (topic, t, msg) with /diagnostics cut to the statuses of one craft's namespace."""
    for topic, t, msg in messages:
        if topic == '/diagnostics':
            kept = [st for st in msg.status if (st.name.rsplit('/', 1)[0] if '/' in st.name else '') == namespace]
            if not kept:
                continue
            msg.status = kept
        yield topic, t, msg


def recorded_as_contract(messages, namespace: str, follows: Optional[str] = None):
    """Messages read back from a namespaced MCAP (topics 'NS/pwc/odom') under their contract names.

    follows: for a convoy craft, the namespace of the craft ahead, whose pwc/odom the
    recording holds as this craft's lead/odom. /diagnostics is cut to the namespace.
    """
    prefix = f'{namespace}/' if namespace else ''
    ahead = None if follows is None else (f'{follows}/pwc/odom' if follows else 'pwc/odom')
    def renamed():
        for topic, t, msg in messages:
            if ahead is not None and topic == ahead:
                topic = 'lead/odom'
            elif prefix and topic.startswith(prefix):
                topic = topic[len(prefix):]
            yield topic, t, msg
    return only_namespace(renamed(), namespace)


def config_dir() -> Path:
    here = Path(__file__).resolve()
    src = here.parents[3] / 'config'
    if src.is_dir():
        return src
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        p = Path(prefix) / 'share' / 'pwc_sim_ros' / 'config'
        if prefix and p.is_dir():
            return p
    return src


def _free_udp_port() -> int:
    import socket
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Progress:
    """One status line, rewritten in place on a terminal; silent otherwise."""

    def __init__(self, enabled: bool, stream=sys.stderr):
        self.enabled = enabled
        self.stream = stream
        self._len = 0

    def show(self, text: str) -> None:
        if not self.enabled:
            return
        pad = max(0, self._len - len(text))
        self.stream.write('\r' + text + ' ' * pad)
        self.stream.flush()
        self._len = len(text)

    def done(self) -> None:
        if self.enabled and self._len:
            self.stream.write('\n')
            self.stream.flush()
            self._len = 0


def _diag_values(msg) -> Dict[str, Dict[str, str]]:
    return {st.name.split('/')[-1]: {kv.key: kv.value for kv in st.values} for st in msg.status}


def run_mission(sc: Scenario, out_dir, real_time_factor: Optional[float] = None, via_mavlink: bool = False,
                progress: Optional[bool] = None, nodes_override: Optional[List[str]] = None,
                log=print, lockstep: Optional[bool] = None) -> MissionResult:
    """Run one scenario end to end; returns when every process it started has stopped."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    import threading
    from std_msgs.msg import Bool, Float64
    from std_srvs.srv import SetBool
    from pwc_msgs_py import topics
    from pwc_msgs_py.qos import latched_qos, data_publisher_qos, volatile_reliable_qos
    from pwc_sim_ros.evaluation.recorder import McapRecorder

    out = Path(out_dir)
    (out / 'params').mkdir(parents=True, exist_ok=True)
    (out / 'log').mkdir(exist_ok=True)
    rtf = float(real_time_factor if real_time_factor is not None else sc.real_time_factor)
    if nodes_override:
        sc = replace(sc, nodes=tuple(nodes_override))
    params = node_parameters(sc, rtf, via_mavlink)
    if via_mavlink:
        port = _free_udp_port()
        params['mavlink_bridge'].setdefault('url', f'udpin:127.0.0.1:{port}')
        params['mavlink_vehicle'].setdefault('url', f'udpout:127.0.0.1:{port}')
        # The simulated link as fast as the direct chain: telemetry (pwc/odom) at the plant's 50 Hz and
        # commands at 50 Hz (the bridge's defaults, 10 Hz telemetry and 20 Hz commands, are what a
        # radio link carries; resampling the controllers' 20 Hz at 20 Hz adds up to a period of lag),
        # the vehicle's I/O thread polling at 2 ms wall (8 ms simulated at factor 4).
        params['mavlink_bridge'].setdefault('telemetry_rate_hz', 50.0)
        params['mavlink_bridge'].setdefault('rate_hz', 50.0)
        params['mavlink_vehicle'].setdefault('io_period', 0.002)
    missing = [n for n in params if not module_available(EXECUTABLES[(PACKAGE_OF[n], n)])]
    if missing:
        raise RuntimeError(f'node(s) not available in this tree: {", ".join(missing)} '
                           f'(run with --nodes to choose a subset)')
    # Either simulator is the lockstep clock master (docs/lockstep.md); via MAVLink the bridge takes part.
    lockstep = True if lockstep is None else bool(lockstep)
    domain = free_domain()
    env = ros_env(domain, str(out / 'log'))
    recorder_name = f'scenario_recorder_{os.getpid()}'
    if lockstep:
        from pwc_msgs_py.node_support import LOCKSTEP_ENV
        env[LOCKSTEP_ENV] = "1"
    # this process joins the same private graph
    for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_LOG_DIR', 'ROS_HOME'):
        os.environ[k] = env[k]
    os.environ.pop('RMW_IMPLEMENTATION', None)

    sim_name = 'mavlink_vehicle' if 'mavlink_vehicle' in params else 'plant'
    followers = {c.namespace: (c, convoy_parameters(sc, c, rtf)) for c in sc.convoy}
    # simulated time starts once every other node (and the recorder) listens to /clock
    # (both simulators, the plant and the simulated MAVLink craft, hold it until then)
    params[sim_name].setdefault('clock_wait_subscribers',
                                len(params) + sum(len(fp) + 1 for _, fp in followers.values()))
    if lockstep:
        pre = f'/{sc.namespace}' if sc.namespace else ''
        params[sim_name]['lockstep'] = True
        params[sim_name]['lockstep_participants'] = ([f'{pre}/{n}' for n in params if n != sim_name]
                                                     + [f'{pre}/{recorder_name}'])
    cfg = config_dir()
    argvs: Dict[str, List[str]] = {}
    for name, values in params.items():
        f = out / 'params' / f'{name}.yaml'
        f.write_text(params_file_text('/**', values))   # '/**': holds under a namespace too
        argv = [sys.executable, '-m', EXECUTABLES[(PACKAGE_OF[name], name)], '--ros-args']
        argv += _ros_args_ns(sc.namespace)
        base = cfg / f'{name}.yaml'
        if base.is_file():
            argv += ['--params-file', str(base)]
        argv += ['--params-file', str(f)]
        argvs[name] = argv
    convoy_argvs: Dict[str, List[str]] = {}
    for ns, (craft, fparams) in followers.items():
        for name, values in fparams.items():
            f = out / 'params' / f'{ns}.{name}.yaml'
            f.write_text(params_file_text('/**', values))
            remaps = [('lead/fix', craft.lead_fix_topic)] if name == 'lead_ingest' else []
            argv = [sys.executable, '-m', EXECUTABLES[(PACKAGE_OF[name], name)], '--ros-args']
            argv += _ros_args_ns(ns, remaps)
            base = cfg / f'{name}.yaml'
            if base.is_file():
                argv += ['--params-file', str(base)]
            convoy_argvs[f'{ns}/{name}'] = argv + ['--params-file', str(f)]

    mcap_path = out / f'{sc.name}.mcap'
    if mcap_path.exists():
        mcap_path.unlink()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node(recorder_name, context=context, namespace='/' + sc.namespace,
                             parameter_overrides=[Parameter('use_sim_time', Parameter.Type.BOOL, True)])
    recorder = McapRecorder(node, mcap_path)
    convoy_recorders = {}
    for ns, (craft, _) in followers.items():
        cnode = rclpy.create_node(f'scenario_recorder_{os.getpid()}', context=context, namespace='/' + ns,
                                  cli_args=['--ros-args', '-r', f'lead/odom:={craft.lead_odom_topic}'],
                                  parameter_overrides=[Parameter('use_sim_time', Parameter.Type.BOOL, True)])
        convoy_recorders[ns] = McapRecorder(cnode, out / f'{sc.name}.{ns}.mcap')
    estop_pub = node.create_publisher(Bool, topics.ESTOP, latched_qos())
    lift_pub = node.create_publisher(Float64, topics.SIM_JET_LIFT, data_publisher_qos())
    engage = node.create_client(SetBool, topics.SRV_ENGAGE)
    show = Progress(sys.stderr.isatty() if progress is None else progress)
    pending = list(sc.events)

    def fire_due(sim_t: float) -> None:
        while pending and pending[0].t <= sim_t + 1e-9:
            ev = pending.pop(0)
            if ev.kind == 'estop':
                estop_pub.publish(Bool(data=bool(ev.value)))
            elif ev.kind == 'jet_lift':
                lift_pub.publish(Float64(data=float(ev.value)))
            elif ev.kind == 'engage':
                if engage.service_is_ready():
                    engage.call_async(SetBool.Request(data=bool(ev.value)))
                else:
                    log(f'[scenario] t = {sim_t:.1f} s: {topics.SRV_ENGAGE} not available; event skipped')
            if not show.enabled:
                log(f'[scenario] t = {sim_t:.1f} s: event {ev.kind} = {ev.value}')

    duration_ns = int(round(sc.duration * 1e9))
    participant = None
    plant_state: Dict[str, str] = {}
    if lockstep:
        from pwc_msgs_py.node_support import LockstepParticipant
        # the runner's events happen at their simulated times, and the world stops at the duration;
        # the recorder's readers (1,000 deep, latched ones too) are read once per tick, as every
        # node's are: not one executor wake-up per recorded message (~11 a round)
        participant = LockstepParticipant(
            node, take_at_tick=True,
            next_wakeup=lambda ns: min([int(round(e.t * 1e9)) for e in pending if e.t * 1e9 > ns] + [duration_ns]),
            hold=lambda ns: ns >= duration_ns, on_tick=lambda ns: fire_due(ns * 1e-9))
    from diagnostic_msgs.msg import DiagnosticArray

    def on_diag(msg):   # not held back by a lockstep participant: the runner watches the plant's state
        for st in msg.status:
            if st.name.split('/')[-1] == sim_name:
                plant_state.clear()
                plant_state.update({kv.key: kv.value for kv in st.values})
    node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, on_diag, volatile_reliable_qos(100))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    for r in convoy_recorders.values():
        executor.add_node(r.node)
    stop_spin = threading.Event()
    errors: List[BaseException] = []

    def spin():
        while not stop_spin.is_set() and context.ok():
            try:
                executor.spin_once(timeout_sec=0.05)
            except Exception as e:  # noqa: BLE001
                if stop_spin.is_set():
                    return
                errors.append(e)
                if len(errors) == 1:
                    import traceback
                    log('[scenario] error in the recorder\'s callbacks:\n' + traceback.format_exc())
    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()

    procs: Dict[str, NodeProcess] = {}
    wall0 = time.monotonic()
    ok, reason = True, 'finished'
    sim_t = 0.0

    def died() -> Optional[str]:
        for n, p in procs.items():
            if p.returncode is not None:
                return n
        return None

    def sim_now() -> float:
        return node.get_clock().now().nanoseconds * 1e-9

    try:
        for name in params:
            if name != sim_name:
                procs[name] = NodeProcess(argvs[name], env, out / 'log' / f'{name}.log', label=name)
        for label, argv in convoy_argvs.items():
            procs[label] = NodeProcess(argv, env, out / 'log' / f'{label.replace("/", ".")}.log', label=label)
        deadline = time.monotonic() + START_TIMEOUT
        want = set(procs)
        while time.monotonic() < deadline:
            if died():
                break
            have = graph_names(node)
            if want <= have:
                break
            time.sleep(0.1)
        d = died()
        if d:
            ok, reason = False, f'node {d} exited during start-up (code {procs[d].returncode})'
        elif not want <= graph_names(node):
            ok, reason = False, f'nodes did not appear in {START_TIMEOUT:.0f} s: ' \
                                f'{sorted(want - graph_names(node))}'
        if ok:
            procs[sim_name] = NodeProcess(argvs[sim_name], env, out / 'log' / f'{sim_name}.log', label=sim_name)
            deadline = time.monotonic() + START_TIMEOUT
            while time.monotonic() < deadline and sim_now() <= 0.0 and not died():
                time.sleep(0.05)
            d = died()
            if d:
                ok, reason = False, f'node {d} exited during start-up (code {procs[d].returncode})'
            elif sim_now() <= 0.0:
                ok, reason = False, f'no /clock from {sim_name} within {START_TIMEOUT:.0f} s'
        if ok:
            log(f'[scenario] {sc.name}: {len(procs)} nodes up on ROS_DOMAIN_ID {domain} '
                f'after {time.monotonic() - wall0:.1f} s; running {sc.duration:.0f} s simulated at '
                f'real-time factor {rtf:g}')
        wall_limit = time.monotonic() + sc.duration / rtf * 3.0 + 60.0
        stall_limit = 60.0           # wall s without simulated progress (lockstep: a participant is gone)
        last_progress, last_t = time.monotonic(), -1.0
        last_show = 0.0
        while ok:
            sim_t = sim_now()
            if sim_t >= sc.duration:
                if lockstep:   # the world is held at the duration: wait for the plant's final counts
                    held_deadline = time.monotonic() + 15.0
                    while plant_state.get('lockstep_state') != 'held' and time.monotonic() < held_deadline \
                            and not died():
                        time.sleep(0.05)
                break
            d = died()
            if d:
                ok, reason = False, f'node {d} died at t = {sim_t:.1f} s (exit code {procs[d].returncode})'
                break
            now = time.monotonic()
            if sim_t > last_t:
                last_t, last_progress = sim_t, now
            if (not lockstep and now > wall_limit) or now - last_progress > stall_limit:
                ok, reason = False, f'simulated time stalled at {sim_t:.1f} s (wall limit reached)'
                break
            if not lockstep:
                fire_due(sim_t)
            if show.enabled and now - last_show > 0.25:
                last_show = now
                show.show(_progress_text(recorder, sim_t, sc.duration, now - wall0))
            time.sleep(0.05)
    except KeyboardInterrupt:
        ok, reason = False, 'interrupted'
    finally:
        show.done()
        sim_t = max(sim_t, sim_now()) if context.ok() else sim_t
        d = died()
        if ok and d:
            ok, reason = False, f'node {d} died (exit code {procs[d].returncode})'
        for p in procs.values():
            p.interrupt()
        stop_spin.set()
        spinner.join(2.0)
        if participant is not None:
            participant.flush()      # what arrived after the last tick, the world being held
        codes = {n: p.stop(timeout=8.0) for n, p in procs.items()}
        recorder.close()
        for r in convoy_recorders.values():
            r.close()
        try:
            executor.shutdown(timeout_sec=1.0)
            node.destroy_node()
            for r in convoy_recorders.values():
                r.node.destroy_node()
        except Exception:
            pass
        rclpy.try_shutdown(context=context)
        release_domain(domain)
    published = {}
    if lockstep:
        late = {k[len('lockstep_late_'):]: int(v) for k, v in plant_state.items() if k.startswith('lockstep_late_')}
        ls_info = {'on': True, 'held_at_end': plant_state.get('lockstep_state') == 'held',
                   'rounds': int(plant_state.get('lockstep_rounds', 0) or 0),
                   'late_events': int(plant_state.get('lockstep_late', 0) or 0), 'late_by_node': late,
                   'clock_masters': int(plant_state.get('lockstep_clock_masters', 1) or 1)}
        for key, topic in (('odom_published', topics.PWC_ODOM), ('fix_published', topics.PWC_FIX)):
            if key in plant_state:
                published[topic] = int(plant_state[key])
    else:
        # free-running: the simulator still reports a second /clock publisher (another graph)
        ls_info = {'on': False, 'clock_masters': int(plant_state.get('clock_masters', 1) or 1)}
    return MissionResult(ok=ok, reason=reason, sim_time=sim_t, wall_time=time.monotonic() - wall0,
                         mcap_path=mcap_path, recorder=recorder, exit_codes=codes,
                         logs={n: p.log_path for n, p in procs.items()}, topic_counts=dict(recorder.counts),
                         lockstep=ls_info, published=published, convoy=convoy_recorders)


def _progress_text(recorder, sim_t: float, duration: float, wall: float) -> str:
    from pwc_msgs_py.topics import DIAGNOSTICS, LEAD_ODOM, PWC_ODOM, SEA_MODE
    parts = [f't {sim_t:6.1f}/{duration:.0f} s', f'wall {wall:5.1f} s']
    craft = recorder.latest_message(PWC_ODOM)
    lead = recorder.latest_message(LEAD_ODOM)
    diag_gap = diag_xte = None
    vals = recorder.latest_diagnostics('reference_generator')
    if vals:
        diag_gap, diag_xte = vals.get('gap'), vals.get('cross_track_error')
    if diag_gap is not None:
        parts.append(f'gap {diag_gap} m')
    elif craft is not None and lead is not None:
        a, b = craft.pose.pose.position, lead.pose.pose.position
        parts.append(f'dist {math.hypot(a.x - b.x, a.y - b.y):5.1f} m')
    if diag_xte is not None:
        parts.append(f'xte {diag_xte} m')
    mode = recorder.latest_message(SEA_MODE)
    if mode is not None:
        parts.append(f'mode {mode.data}')
    if craft is not None:
        q = craft.pose.pose.orientation
        roll = math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x * q.x + q.y * q.y))
        parts.append(f'u {craft.twist.twist.linear.x:4.1f} m/s')
        parts.append(f'roll {math.degrees(roll):5.1f} deg')
    return ' | '.join(parts)
