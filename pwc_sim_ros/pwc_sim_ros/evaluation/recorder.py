"""Record every contract topic to an MCAP file (ros2msg schemas, CDR payloads).

The recorder is an rclpy node on its own context, living in the scenario
runner's process. It subscribes to each topic of
`pwc_msgs_py.topics.CONTRACT_TOPICS` with raw=True (the serialized CDR bytes
as they came off the wire) and writes them unchanged with `mcap.writer.Writer`,
with the message definitions as `ros2msg` schemas (main definition, then each
nested type after a line of 80 '=' and `MSG: pkg/Type`), i.e. the layout that
rosbag2's MCAP storage writes, so Foxglove Studio, `ros2 bag` and
`mcap_ros2.reader` open it. Log and publish times are the recorder's clock,
which runs on the plant's /clock (simulated time).

Nothing is lost: every subscription is reliable (a reliable writer resends
what the reader missed) and deep (1,000 messages, the latched ones too); the scenario runner compares
the recorded count of each topic with its publisher's own count (metrics.json
`recording`). Each channel carries, as rosbag2 Jazzy writes it, the QoS its
publishers offered (`offered_qos_profiles`, a YAML list in the channel
metadata, taken from the graph when the topic's first message arrives), so
`ros2 bag play` replays the latched topics (sea/*, pwc/estop) as latched.
A best-effort publisher is not heard by a reliable reader: topics of the
project are all published reliable (pwc_msgs_py.qos).

It also keeps, in memory, the raw messages of the topics the metrics need;
`messages()` deserializes them after the run (no decoding while the mission
runs, so the runner takes little CPU from the nodes).
"""
from __future__ import annotations

import os
import re
import sys
import threading
from pathlib import Path
from typing import Dict, Iterable, Iterator, List, Optional, Tuple

from pwc_msgs_py import topics

_PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
               'uint32', 'int64', 'uint64', 'string', 'wstring'}
_SEPARATOR = '=' * 80

#: Topics kept in memory for the metrics (the rest is only in the MCAP file).
METRIC_TOPICS = frozenset({
    topics.PWC_ODOM, topics.LEAD_ODOM, topics.REF_SPEED, topics.REF_HEADING, topics.SEA_MODE,
    topics.CMD_THROTTLE, topics.CMD_STEER, topics.ESTOP, topics.WAVE_PHASE, topics.WAVE_HEIGHT,
    topics.WAVE_DIRECTION, topics.DIAGNOSTICS, topics.JET_VENTILATED, topics.LEASH_LEAD,
    topics.TRUTH_WAVE_PHASE, topics.TRUTH_WAVE_HEIGHT, topics.TRUTH_WAVE_DIRECTION, topics.TRUTH_WAVE_PERIOD,
    topics.LEASH_STATUS,
})


# -- message definitions ----------------------------------------------------------------
def _share_dirs() -> List[Path]:
    dirs = []
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            dirs.append(Path(prefix) / 'share')
    dirs.append(Path(sys.prefix) / 'share')
    dirs.append(Path(sys.base_prefix) / 'share')
    for p in sys.path:   # wheels that put share/ next to site-packages' parent
        if p.endswith('site-packages'):
            dirs.append(Path(p).parents[2] / 'share')
    return [d for d in dict.fromkeys(dirs) if d.is_dir()]


def find_msg_file(type_name: str) -> Path:
    """'nav_msgs/msg/Odometry' or 'nav_msgs/Odometry' -> path of Odometry.msg."""
    pkg, _, name = _split_type(type_name)
    for d in _share_dirs():
        f = d / pkg / 'msg' / f'{name}.msg'
        if f.is_file():
            return f
    raise FileNotFoundError(f'no definition of {type_name} (looked in share/{pkg}/msg of {_share_dirs()})')


def _split_type(type_name: str) -> Tuple[str, str, str]:
    parts = type_name.split('/')
    if len(parts) == 3:
        return parts[0], parts[1], parts[2]
    if len(parts) == 2:
        return parts[0], 'msg', parts[1]
    raise ValueError(f'bad message type name {type_name!r}')


def message_class(type_name: str):
    """'nav_msgs/msg/Odometry' -> the rclpy message class."""
    import importlib
    pkg, sub, name = _split_type(type_name)
    return getattr(importlib.import_module(f'{pkg}.{sub}'), name)


def _field_types(text: str, pkg: str) -> List[str]:
    """Complex field types named in a .msg text, as 'pkg/Type'."""
    out = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        tok = line.split()[0]
        if '=' in line.split(None, 1)[-1] and len(line.split()) >= 2 and '=' in line.split()[1]:
            continue   # a constant: NAME=value
        base = re.sub(r'\[.*\]$', '', tok)
        base = re.sub(r'<=\d+$', '', base)
        if base in _PRIMITIVES:
            continue
        if '/' in base:
            p, _, t = _split_type(base)
            out.append(f'{p}/{t}')
        elif base == 'Header':
            out.append('std_msgs/Header')
        else:
            out.append(f'{pkg}/{base}')
    return out


def schema_text(type_name: str) -> str:
    """The ros2msg schema of a type: its definition, then every nested definition once."""
    pkg, _, name = _split_type(type_name)
    main = find_msg_file(type_name).read_text()
    parts = [main.rstrip('\n')]
    seen = set()
    queue = _field_types(main, pkg)
    while queue:
        dep = queue.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        dpkg, _, dname = _split_type(dep)
        text = find_msg_file(dep).read_text()
        parts.append(f'{_SEPARATOR}\nMSG: {dpkg}/{dname}\n{text.rstrip(chr(10))}')
        queue.extend(_field_types(text, dpkg))
    return '\n'.join(parts) + '\n'


# -- the recorder -------------------------------------------------------------------------
_INFINITE_NS = 0x7FFFFFFFFFFFFFFF       # RMW_DURATION_INFINITE (rosbag2 writes it as sec 9223372036)
RECORDER_DEPTH = 1000


def _duration_yaml(d) -> Dict[str, int]:
    ns = getattr(d, 'nanoseconds', None)
    if ns is None or ns <= 0 or ns >= _INFINITE_NS:
        ns = _INFINITE_NS
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return {'sec': sec, 'nsec': nsec}


def _policy_name(p) -> str:
    name = getattr(p, 'name', str(p))
    return name.lower()


def offered_qos_yaml(profiles) -> str:
    """rosbag2 (Jazzy, metadata version 9) `offered_qos_profiles`: a YAML list, one mapping per publisher."""
    import yaml
    rows = []
    for q in profiles:
        rows.append({
            'history': _policy_name(q.history), 'depth': int(q.depth),
            'reliability': _policy_name(q.reliability), 'durability': _policy_name(q.durability),
            'deadline': _duration_yaml(q.deadline), 'lifespan': _duration_yaml(q.lifespan),
            'liveliness': _policy_name(q.liveliness),
            'liveliness_lease_duration': _duration_yaml(q.liveliness_lease_duration),
            'avoid_ros_namespace_conventions': bool(q.avoid_ros_namespace_conventions)})
    return yaml.safe_dump(rows, sort_keys=False).strip() if rows else ''


class McapRecorder:
    """Raw subscriptions to every contract topic on `node`, written to `path` as they arrive."""

    def __init__(self, node, path, topic_types: Optional[Dict[str, str]] = None,
                 keep: Iterable[str] = METRIC_TOPICS):
        from mcap.writer import Writer, CompressionType
        from pwc_msgs_py.qos import latched_qos, volatile_reliable_qos
        from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
        self.node = node
        self.path = Path(path)
        self.topic_types = dict(topic_types or topics.RECORDED_TOPICS)
        self.keep = set(keep)
        self._lock = threading.Lock()
        self._file = open(self.path, 'wb')
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library='pwc_sim_ros.evaluation.recorder')
        self._channels: Dict[str, int] = {}
        self._schema_ids: Dict[str, int] = {}
        self._resolved: Dict[str, str] = {}
        self.offered_qos: Dict[str, str] = {}
        self._seq: Dict[str, int] = {}
        self.counts: Dict[str, int] = {}
        self.kept: List[Tuple[str, int, bytes]] = []
        self.latest: Dict[str, bytes] = {}
        self.closed = False
        schema_ids: Dict[str, int] = {}
        self._types = {}
        self._subs = []
        for topic, type_name in self.topic_types.items():
            pkg, _, name = _split_type(type_name)
            if type_name not in schema_ids:
                schema_ids[type_name] = self._writer.register_schema(
                    name=f'{pkg}/msg/{name}', encoding='ros2msg', data=schema_text(type_name).encode())
            self._schema_ids[topic] = schema_ids[type_name]
            self._resolved[topic] = node.resolve_topic_name(topic) if hasattr(node, 'resolve_topic_name') else topic
            self._seq[topic] = 0
            self.counts[topic] = 0
            msg_type = message_class(type_name)
            self._types[topic] = msg_type
            if topic in topics.LATCHED_TOPICS:
                # latched as its writers (transient local), but as deep as the others: in lockstep the
                # runner takes the messages once per tick (LockstepParticipant take_at_tick), and
                # sim/truth/sea/wave_phase comes with every plant state, 2-5 per tick
                qos = latched_qos()
                qos.depth = RECORDER_DEPTH
            else:
                # reliable and deep: a message the reader missed is resent, a burst is not dropped
                qos = QoSProfile(depth=RECORDER_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
            self._subs.append(node.create_subscription(msg_type, topic, self._callback(topic), qos, raw=True))
            if topic == topics.ESTOP:   # also hear an operator that publishes estop volatile
                self._subs.append(node.create_subscription(msg_type, topic, self._callback(topic),
                                                           volatile_reliable_qos(), raw=True))

    def _now_ns(self) -> int:
        return self.node.get_clock().now().nanoseconds

    def _channel(self, topic: str) -> int:
        """The topic's channel, registered with its publishers' offered QoS the first time (lock held)."""
        ch = self._channels.get(topic)
        if ch is None:
            qos = ''
            try:
                qos = offered_qos_yaml([i.qos_profile for i in
                                        self.node.get_publishers_info_by_topic(self._resolved[topic])])
            except Exception:
                pass
            self.offered_qos[topic] = qos
            ch = self._channels[topic] = self._writer.register_channel(
                topic=self._resolved[topic], message_encoding='cdr', schema_id=self._schema_ids[topic],
                metadata={'offered_qos_profiles': qos})
        return ch

    def _callback(self, topic: str):
        keep = topic in self.keep

        def cb(data: bytes):
            t = self._now_ns()
            with self._lock:
                if self.closed:
                    return
                channel = self._channel(topic)
                seq = self._seq[topic]
                self._seq[topic] = seq + 1
                self._writer.add_message(channel_id=channel, log_time=t, data=bytes(data), publish_time=t,
                                         sequence=seq)
                self.counts[topic] += 1
                self.latest[topic] = data
                if keep:
                    self.kept.append((topic, t, bytes(data)))
        return cb

    def latest_message(self, topic: str):
        """The last message of a topic, deserialized (for the progress line), or None."""
        from rclpy.serialization import deserialize_message
        data = self.latest.get(topic)
        return None if data is None else deserialize_message(data, self._types[topic])

    def latest_diagnostics(self, node_name: str, look_back: int = 3000) -> Dict[str, str]:
        """Key values of the last /diagnostics status of `node_name` among the recent messages."""
        from rclpy.serialization import deserialize_message
        tail = self.kept[-look_back:]
        msg_type = self._types[topics.DIAGNOSTICS]
        seen = 0
        for topic, _t, data in reversed(tail):
            if topic != topics.DIAGNOSTICS:
                continue
            seen += 1
            if seen > 30:
                break
            for st in deserialize_message(data, msg_type).status:
                if st.name.split('/')[-1] == node_name:
                    return {kv.key: kv.value for kv in st.values}
        return {}

    def close(self) -> None:
        with self._lock:
            if self.closed:
                return
            self.closed = True
            for topic in self.topic_types:     # a channel for every topic, silent ones included
                self._channel(topic)
            for s in self._subs:
                try:
                    self.node.destroy_subscription(s)
                except Exception:
                    pass
            self._writer.finish()
            self._file.close()

    def messages(self) -> Iterator[Tuple[str, float, object]]:
        """(topic, log time s, message) of the kept topics, in arrival order."""
        from rclpy.serialization import deserialize_message
        for topic, t, data in self.kept:
            yield topic, t * 1e-9, deserialize_message(data, self._types[topic])


def read_mcap_messages(path, only: Optional[Iterable[str]] = None) -> Iterator[Tuple[str, float, object]]:
    """(topic, log time s, decoded message) from an MCAP file, in log-time order.

    Decoded by mcap_ros2 from the schemas in the file (no rclpy needed). Topic
    names come back as recorded (absolute, e.g. '/pwc/odom'); they are yielded
    in the contract's relative form (leading '/' removed, except '/diagnostics'
    and '/clock').
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    wanted = None if only is None else set(only)
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            topic = contract_name(channel.topic)
            if wanted is not None and topic not in wanted:
                continue
            yield topic, message.log_time * 1e-9, decoded


def contract_name(recorded: str) -> str:
    """'/pwc/odom' -> 'pwc/odom'; '/diagnostics' and '/clock' stay absolute."""
    if recorded in (topics.DIAGNOSTICS, topics.CLOCK):
        return recorded
    return recorded[1:] if recorded.startswith('/') else recorded


def mcap_topic_counts(path) -> Dict[str, int]:
    """{contract topic: number of messages} of an MCAP file (from its summary)."""
    from mcap.reader import make_reader
    with open(path, 'rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        counts = summary.statistics.channel_message_counts if summary and summary.statistics else {}
        return {contract_name(ch.topic): int(counts.get(cid, 0)) for cid, ch in summary.channels.items()}
