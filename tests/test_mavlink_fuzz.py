"""Fuzz the bridge's parse path: random bytes and mutated valid frames never crash it,
the counters rise, and valid traffic after the garbage still decodes and reaches pwc/odom."""
import os
import random
import time

os.environ['MAVLINK20'] = '1'

import pytest  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402

from pwc_autopilot_ros.mavlink.link import FrameReceiver  # noqa: E402
from pwc_autopilot_ros.mavlink.signing import SignatureVerifier  # noqa: E402

FUZZ_ROUNDS = 20000      # a fixed count, not a wall-time budget: the same inputs on any machine


class _Sink:
    def __init__(self):
        self.buf = bytearray()

    def write(self, b):
        self.buf.extend(b)


def vehicle_frames(n=20, sysid=1, compid=1, key=None, seq0=0):
    """Valid frames as the flight controller sends them."""
    sink = _Sink()
    mav = mavlink2.MAVLink(sink, sysid, compid)
    mav.seq = seq0
    if key is not None:
        mav.signing.secret_key = key
        mav.signing.sign_outgoing = True
        mav.signing.link_id = 3
        mav.signing.timestamp = 10 ** 12
    frames = []
    for i in range(n):
        start = len(sink.buf)
        k = i % 3
        if k == 0:
            mav.heartbeat_send(11, 3, 129, 0, 4)
        elif k == 1:
            mav.global_position_int_send(i * 100, 576000000 + i, 116000000 + i, 0, 0, 100, 0, 0, 9000)
        else:
            mav.attitude_send(i * 100, 0.01, -0.02, 1.0, 0.0, 0.0, 0.1)
        frames.append(bytes(sink.buf[start:]))
    return frames


def mutate(rng, frame: bytes) -> bytes:
    b = bytearray(frame)
    op = rng.random()
    if op < 0.3:
        for _ in range(rng.randint(1, 3)):
            b[rng.randrange(len(b))] = rng.randrange(256)
    elif op < 0.5:
        b = b[:rng.randrange(1, len(b))]                      # truncated
    elif op < 0.65:
        b[1] = rng.randrange(256)                             # length byte
    elif op < 0.8:
        b[2] |= rng.choice((0x01, 0x02, 0x80))                # incompat flags (signed / unknown)
    elif op < 0.9:
        b = b + bytes(rng.randrange(256) for _ in range(rng.randint(1, 20)))
    else:
        i = rng.randrange(len(b))
        b = b[:i] + b[i + 1:]
    return bytes(b)


def test_receiver_survives_random_and_mutated_input_and_recovers():
    rng = random.Random(12345)
    rx = FrameReceiver(1, 1)
    good = vehicle_frames(60)
    for _ in range(FUZZ_ROUNDS):
        if rng.random() < 0.5:
            junk = bytes(rng.randrange(256) for _ in range(rng.randint(1, 300)))
            if rng.random() < 0.3:
                junk = junk.replace(b'\x00', b'\xfd')         # many false frame starts
        else:
            junk = mutate(rng, rng.choice(good))
        rx.feed(junk, datagram=rng.random() < 0.5)
    c = rx.counters
    assert c.get('garbage', 0) > 0
    assert c.get('bad_crc', 0) > 0
    assert c.get('truncated', 0) > 0
    # a stream feed that ends mid-frame, then a datagram: the datagram still decodes whole
    rx.feed(good[1][:9])
    # after the garbage: a datagram of valid frames decodes completely
    before = c.get('frames', 0)
    fresh = vehicle_frames(30, seq0=100)
    out = rx.feed(b''.join(fresh), datagram=True)
    assert len(out) == 30
    assert [m.get_type() for m in out[:3]] == ['HEARTBEAT', 'GLOBAL_POSITION_INT', 'ATTITUDE']
    assert c['frames'] - before == 30
    # and on a byte stream (TCP), after one last truncated frame, traffic resumes
    rx.feed(fresh[1][:7])
    out = rx.feed(b''.join(vehicle_frames(10, seq0=200)))
    assert len(out) >= 8


def test_wrong_system_and_component_ignored_and_counted():
    rx = FrameReceiver(1, 1)
    assert rx.feed(b''.join(vehicle_frames(5, sysid=42))) == []
    assert rx.counters['wrong_system'] == 5
    assert rx.feed(b''.join(vehicle_frames(4, compid=154))) == []
    assert rx.counters['other_component'] == 4
    assert len(rx.feed(b''.join(vehicle_frames(3)))) == 3


def test_sequence_gaps_become_packet_loss():
    rx = FrameReceiver(1, 1)
    frames = vehicle_frames(50)
    kept = [f for i, f in enumerate(frames) if i % 5 != 4]      # drop every 5th
    rx.feed(b''.join(kept))
    assert rx.sequence.lost == 10 - 1 or rx.sequence.lost == 10     # the last drop may be at the end
    assert 0.15 <= rx.sequence.loss_fraction <= 0.25


def test_signed_receiver_under_fuzz():
    key = bytes(range(32))
    rx = FrameReceiver(1, 1, SignatureVerifier(key, timestamp=10 ** 12))
    rng = random.Random(7)
    good = vehicle_frames(30, key=key)
    assert len(rx.feed(b''.join(good), datagram=True)) == 30       # authentic traffic first
    for _ in range(3000):
        rx.feed(mutate(rng, rng.choice(good)), datagram=True)
    assert rx.counters.get('bad_signature', 0) + rx.counters.get('bad_crc', 0) > 0
    unsigned = vehicle_frames(5, seq0=50)
    assert rx.feed(b''.join(unsigned), datagram=True) == []
    assert rx.counters['unsigned'] >= 5
    fresh = vehicle_frames(6, key=key, seq0=60)
    # a fresh signer's timestamps restart at 10**12: same stream, so not newer -> replays
    assert rx.feed(b''.join(fresh), datagram=True) == []
    sink = _Sink()
    mav = mavlink2.MAVLink(sink, 1, 1)
    mav.signing.secret_key, mav.signing.sign_outgoing = key, True
    mav.signing.link_id, mav.signing.timestamp = 3, 10 ** 12 + 10 ** 6
    mav.heartbeat_send(11, 3, 129, 0, 4)
    out = rx.feed(bytes(sink.buf), datagram=True)
    assert len(out) == 1 and out[0].get_type() == 'HEARTBEAT'


def test_bridge_io_parse_path_publishes_odom_after_garbage():
    """The bridge's own I/O object (not started: no sockets) fed with garbage, then telemetry."""
    pytest.importorskip('rclpy')
    from pwc_autopilot_ros.nodes.mavlink_bridge import PARAMS, LinkThread

    class Log:
        def info(self, *a):
            pass
        warning = error = info

    states, fixes = [], []
    p = {s.name: s.default for s in PARAMS}
    io = LinkThread(p, states.append, fixes.append, Log())
    rng = random.Random(99)
    good = vehicle_frames(30)
    t0 = time.monotonic()
    for i in range(5000):
        data = bytes(rng.randrange(256) for _ in range(rng.randint(1, 120))) if i % 2 else \
            mutate(rng, rng.choice(good))
        io._on_bytes(data, t0 + i * 1e-4)
    n_before = len(states)
    for f in vehicle_frames(30, seq0=77):
        io._on_bytes(f, time.monotonic())
    assert len(states) > n_before
    s = states[-1]
    assert abs(s.x) < 100 and abs(s.y) < 100                    # about the datum (57.6, 11.6)
    assert io.sup.link_up or io.sup.heartbeat_age(time.monotonic()) < 1.0
    assert io.receiver.counters.get('garbage', 0) > 0
