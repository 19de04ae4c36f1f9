"""Fuzz the RUNNING mavlink_bridge through DDS and loopback UDP.

The bridge listens (udpin:127.0.0.1:PORT, target system 1) and the simulated craft
(mavlink_vehicle) sends it telemetry. A third socket throws random bytes and mutated
valid MAVLink 2 frames at the bridge's port for a bounded time: flipped bytes,
truncated frames, bad CRCs, frames of other system ids. The bridge stays alive, its
/diagnostics counters (garbage, bad_crc, truncated, wrong_system) rise, pwc/odom keeps
coming from the craft during and after the fuzz, and afterwards pwc/odom agrees with
the craft's own state again.
"""
import os
import random
import socket
import time

import pytest

os.environ['MAVLINK20'] = '1'

from test_mavlink_fuzz import mutate, vehicle_frames  # noqa: E402
from test_ros_mavlink import compare_odom_with_truth, diag_values, free_port  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.wall_clock]

FUZZ_SECONDS = 5.0
MAX_DATAGRAMS = 15000


def bad_crc(rng, frame: bytes) -> bytes:
    b = bytearray(frame)
    b[-1 - rng.randrange(2)] ^= 1 << rng.randrange(8)     # MAVLink 2 unsigned: CRC = last 2 bytes
    return bytes(b)


def fuzz_datagrams(rng, good, foreign):
    """An endless mix of what a hostile or broken link puts on the wire."""
    while True:
        r = rng.random()
        if r < 0.25:
            yield bytes(rng.randrange(256) for _ in range(rng.randint(1, 300)))      # random bytes
        elif r < 0.35:
            junk = bytes(rng.randrange(256) for _ in range(rng.randint(10, 200)))
            yield junk.replace(b'\x00', b'\xfd')                                     # false frame starts
        elif r < 0.60:
            yield mutate(rng, rng.choice(good))                                      # flipped / cut / length
        elif r < 0.75:
            yield bad_crc(rng, rng.choice(good))
        elif r < 0.85:
            f = rng.choice(good)
            yield f[:rng.randrange(1, len(f))]                                       # truncated
        else:
            yield b''.join(rng.sample(foreign, rng.randint(1, 3)))                   # other system ids


def rx(diag, key):
    return int(diag_values(diag, 'mavlink_bridge').get(key, 0))


def test_running_bridge_survives_fuzz_and_telemetry_still_flows(graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from pwc_msgs_py import topics

    port = free_port()
    odom = graph.subscribe(topics.PWC_ODOM, Odometry)
    truth = graph.subscribe('sim/truth/odom', Odometry)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    bridge = graph.start('pwc_autopilot_ros', 'mavlink_bridge', {'url': f'udpin:127.0.0.1:{port}',
                                                                 'target_system': 1})
    vehicle = graph.start('pwc_sim_ros', 'mavlink_vehicle', {'url': f'udpout:127.0.0.1:{port}'})
    assert graph.wait_for(lambda: len(odom) > 10 and diag_values(diag, 'mavlink_bridge').get('link') == 'up',
                          30, what='telemetry through the bridge'), bridge.output()[-2000:]
    base = {k: rx(diag, k) for k in ('garbage', 'bad_crc', 'truncated', 'wrong_system')}

    rng = random.Random(2024)
    good = vehicle_frames(60, seq0=rng.randrange(256))
    foreign = vehicle_frames(30, sysid=42) + vehicle_frames(30, sysid=200, compid=1)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx.setblocking(False)
    dest = ('127.0.0.1', port)
    sent = 0
    odom_before = len(odom)
    t_start = time.monotonic()
    try:
        gen = fuzz_datagrams(rng, good, foreign)
        while time.monotonic() - t_start < FUZZ_SECONDS and sent < MAX_DATAGRAMS:
            for _ in range(20):
                try:
                    tx.sendto(next(gen), dest)
                    sent += 1
                except BlockingIOError:
                    pass
            try:                                    # the bridge answers every client: drain them
                while tx.recv(65535):
                    pass
            except (BlockingIOError, OSError):
                pass
            time.sleep(0.005)
            assert bridge.alive() and vehicle.alive()
        t_end = time.monotonic()
    finally:
        tx.close()
    _msgs, times = odom.snapshot()
    during = sum(1 for t in times if t_start <= t <= t_end)
    assert sent > 1000
    assert during >= 10, (during, len(odom) - odom_before)          # the craft's telemetry kept coming

    # -- counters rose, under the bridge's own names -----------------------------------
    def risen():
        return all(rx(diag, k) > base[k] for k in base)
    assert graph.wait_for(risen, 5), (base, diag_values(diag, 'mavlink_bridge'))
    assert rx(diag, 'wrong_system') - base['wrong_system'] >= 100
    assert rx(diag, 'garbage') - base['garbage'] >= 1000

    # -- after the fuzz: alive, link up, pwc/odom is the craft's own state again ----------
    odom.clear()
    truth.clear()
    assert graph.wait_for(lambda: len(odom) > 30 and len(truth) > 30, 15)
    pos_err, yaw_err, n = compare_odom_with_truth(odom, truth)
    assert n >= 10 and pos_err < 0.5, (pos_err, n)
    assert graph.wait_for(lambda: diag_values(diag, 'mavlink_bridge').get('link') == 'up', 5)
    assert bridge.alive() and vehicle.alive()
    assert 'Traceback' not in bridge.output(), bridge.output()[-3000:]
    assert bridge.stop() == 0


def test_bridge_sends_nothing_to_a_stranger_on_its_port(graph):
    """udpin: a sender of garbage and of other systems' frames never becomes a peer, so our
    commands are not sent to it (pymavlink alone would add every sender to its peers)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from pwc_msgs_py import topics

    port = free_port()
    odom = graph.subscribe(topics.PWC_ODOM, Odometry)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    bridge = graph.start('pwc_autopilot_ros', 'mavlink_bridge', {'url': f'udpin:127.0.0.1:{port}',
                                                                 'target_system': 1})
    graph.start('pwc_sim_ros', 'mavlink_vehicle', {'url': f'udpout:127.0.0.1:{port}'})
    assert graph.wait_for(lambda: len(odom) > 10 and diag_values(diag, 'mavlink_bridge').get('link') == 'up',
                          30), bridge.output()[-2000:]
    rng = random.Random(7)
    foreign = vehicle_frames(30, sysid=42) + vehicle_frames(30, sysid=200, compid=1)
    stranger = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    stranger.bind(('127.0.0.1', 0))
    stranger.settimeout(0.05)
    received = 0
    try:
        t_end = time.monotonic() + 3.0
        while time.monotonic() < t_end:
            stranger.sendto(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 80))), ('127.0.0.1', port))
            stranger.sendto(rng.choice(foreign), ('127.0.0.1', port))
            try:
                received += len(stranger.recv(65535))
            except socket.timeout:
                pass
    finally:
        stranger.close()
    assert received == 0
    assert bridge.alive()
