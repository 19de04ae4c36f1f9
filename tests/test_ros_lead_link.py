"""The lead link over DDS and loopback UDP: lead_wire + lead_ingest + reference_generator.

With a key: a signed 2 Hz stream (RMC + GGA + VTG, signed like lead_signer does) and, on the same port, an
injector at 20 Hz (unsigned lines 100 m East of the lead, lines signed with another key, replays of the
captured signed lines): >= 95 % of the stream's fixes reach lead/fix, no injected one does, every refusal
is counted under its reason, leash/lead keeps following the true lead, and the reference generator (fed a
craft 30 m behind the lead on pwc/odom) keeps steering after it, never lead_lost.
Without a key: a spoofer that starts on the lead and drifts East at 2 m/s (GGA lines at 20 Hz) while the lead
reports its velocity (RMC, VTG) is flagged and rejected before it is 20 m (10 s) away; /diagnostics says the link is open.
"""
import math
import socket
import threading
import time

import pytest

from ros_harness import REPO
from test_lead_wire_node import counter, diag_values, epoch, free_udp_port, knots_north

from pwc_autopilot_ros.lead.authentication import SentenceSigner, generate_key_file, initial_counter
from pwc_autopilot_ros.lead.drift_check import _radii

pytestmark = [pytest.mark.ros, pytest.mark.wall_clock]

LAT0, LON0 = 57.6003, 11.6
DLAT = 2e-5                                  # deg per 0.5 s epoch: 4.45 m/s due North
SOG_KN = round(knots_north(DLAT / 0.5, LAT0), 2)
M, N = _radii(LAT0)
EAST_M_PER_DEG = math.radians(1.0) * N * math.cos(math.radians(LAT0))
NORTH_M_PER_DEG = math.radians(1.0) * M


def utc_of(k, offset=0.0):
    return 36000.0 + 0.5 * k + offset


def spoofed_gga(utc_s, lat, lon):
    """A GGA at (lat, lon), HDOP 0.8: a spoofer's position line (the lead's RMC/VTG report its velocity)."""
    return epoch(utc_s, lat, lon, SOG_KN, 0.0, hdop=0.8)[1]


def test_signed_link_refuses_injection_and_drift_is_flagged_without_key(graph, tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import NavSatFix
    from std_msgs.msg import Float64, String
    from pwc_msgs_py import topics
    from pwc_msgs_py.geodesy import LocalTangentPlane
    from pwc_msgs_py.messages import CraftState, odometry

    key_path = tmp_path / 'lead.key'
    generate_key_file(str(key_path))
    key = bytes.fromhex(key_path.read_text().strip())
    port = free_udp_port()
    fixes = graph.subscribe(topics.LEAD_FIX, NavSatFix)
    leash = graph.subscribe(topics.LEASH_LEAD, Odometry)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    wire = graph.start('pwc_autopilot_ros', 'lead_wire', {'url': f'udp:127.0.0.1:{port}',
                                                          'auth_key_file': str(key_path)},
                       params_file=str(REPO / 'config' / 'lead_wire.yaml'))
    graph.start('pwc_autopilot_ros', 'lead_ingest', params_file=str(REPO / 'config' / 'lead_ingest.yaml'))
    graph.start('pwc_autopilot_ros', 'reference_generator', {'autostart': True},
                params_file=str(REPO / 'config' / 'reference_generator.yaml'))
    heading = graph.subscribe(topics.REF_HEADING, Float64)
    mode = graph.subscribe(topics.SEA_MODE, String)
    odom_pub = graph.publisher(topics.PWC_ODOM, Odometry)
    ltp = LocalTangentPlane(57.6, 11.6)
    dest = ('127.0.0.1', port)
    lead_tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    inj_tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    signer = SentenceSigner(key, initial_counter(0, time.time()))
    other = SentenceSigner(bytes(range(1, 33)), initial_counter(0, time.time()) + 10 ** 6)
    captured, sent = [], []          # signed lines; (send time, k, lat) of each epoch
    lock = threading.Lock()
    stop = threading.Event()
    injected = {'unsigned': 0, 'other_key': 0, 'replay': 0}

    def inject():
        j = 0
        while not stop.wait(0.05):                            # 20 Hz
            with lock:
                last = sent[-1] if sent else (0.0, 0, LAT0)
                old = captured[-1 - (j % 24)] if len(captured) > 24 else None
            _, k, lat = last
            spoof = epoch(utc_of(k, 0.25), lat, LON0 + 100.0 / EAST_M_PER_DEG, SOG_KN, 0.0)[1]
            kind = j % 3
            if kind == 0:
                inj_tx.sendto((spoof + '\r\n').encode(), dest)
                injected['unsigned'] += 1
            elif kind == 1:
                inj_tx.sendto((other.sign(spoof, time.time()) + '\r\n').encode(), dest)
                injected['other_key'] += 1
            elif old is not None:
                inj_tx.sendto((old + '\r\n').encode(), dest)
                injected['replay'] += 1
            j += 1

    def send_epoch(k):
        lat = LAT0 + DLAT * k
        lines = [signer.sign(s, time.time()) for s in epoch(utc_of(k), lat, LON0, SOG_KN, 0.0, hdop=0.8)]
        with lock:
            captured.extend(lines)
            sent.append((time.monotonic(), k, lat))
        lead_tx.sendto(''.join(s + '\r\n' for s in lines).encode(), dest)
        return lat

    speed = DLAT / 0.5 * NORTH_M_PER_DEG

    def craft():
        """A craft 30 m behind the true lead, following it at its speed (pwc/odom at 20 Hz)."""
        while not stop.wait(0.05):
            with lock:
                last = sent[-1] if sent else None
            if last is None:
                continue
            ts, _, lat = last
            e, n, _ = ltp.to_enu(lat, LON0)
            n += speed * (time.monotonic() - ts) - 30.0
            odom_pub.publish(odometry(CraftState(time.time(), e, n, yaw=math.pi / 2, u=speed)))

    injector = threading.Thread(target=inject, daemon=True)
    craft_thread = threading.Thread(target=craft, daemon=True)
    craft_thread.start()
    try:
        # -- with the key: stream until the node is up, then 20 s (40 epochs) of stream + injector ----------
        k = 0
        deadline = time.monotonic() + 30.0
        def following():
            # the leash is up once the reference generator is in its wake mode (lead_lost until the lead
            # filter has enough fixes for a velocity): the injection starts on an established leash
            msgs = mode.snapshot()[0]
            return len(fixes) > 0 and bool(msgs) and msgs[-1].data == 'wake'

        while time.monotonic() < deadline and not following():
            send_epoch(k)
            k += 1
            time.sleep(0.5)
            assert wire.alive(), wire.output()[-2000:]
        assert following(), (wire.output()[-2000:], [m.data for m in mode.snapshot()[0]][-5:])
        injector.start()
        fixes.clear()
        leash.clear()
        t_injection = time.monotonic()
        first_k = k
        for _ in range(40):
            send_epoch(k)
            k += 1
            time.sleep(0.5)
        stream_lats = {round(lat, 7) for _, kk, lat in sent if kk >= first_k}
        assert graph.wait_for(lambda: any(abs(m.latitude - (LAT0 + DLAT * (k - 1))) < 1e-7
                                          for m in fixes.snapshot()[0]), 5)
        stop.set()
        injector.join(2)
        got = fixes.snapshot()[0]
        got_stream = [m for m in got if round(m.latitude, 7) in stream_lats]
        ratio = len({round(m.latitude, 7) for m in got_stream}) / len(stream_lats)
        print(f'signed 2 Hz stream: {ratio * 100:.1f} % of {len(stream_lats)} fixes on lead/fix; '
              f'injected {injected}')
        assert ratio >= 0.95
        early = {round(LAT0 + DLAT * kk, 7) for kk in range(first_k)}
        assert all(round(m.latitude, 7) in stream_lats | early for m in got)      # nothing injected
        assert all(abs(m.longitude - LON0) < 1e-7 for m in got)
        assert len(got) == len({round(m.latitude, 7) for m in got})              # no replay came through
        # the counters come with the node's 1 Hz /diagnostics: wait for every reason's count to come in
        # (a snapshot taken as soon as two of them had could be a report older than the last replays)
        assert graph.wait_for(lambda: counter(diag, 'rejected_unsigned') >= injected['unsigned'] * 0.9
                              and counter(diag, 'rejected_bad_mac') >= injected['other_key'] * 0.9
                              and (counter(diag, 'rejected_replayed') + counter(diag, 'rejected_stale')
                                   + counter(diag, 'rejected_reordered')) >= injected['replay'] * 0.9, 5), \
            (diag_values(diag), injected)
        d = diag_values(diag)
        assert int(d.get('rejected_replayed', 0)) > 0 and int(d.get('rejected_stale', 0)) > 0, d
        assert (int(d.get('rejected_replayed', 0)) + int(d.get('rejected_stale', 0))
                + int(d.get('rejected_reordered', 0))) >= injected['replay'] * 0.9, (d, injected)
        assert d.get('authentication') == 'on'
        # leash/lead follows the true lead (100 m West of the injected positions) all along
        lmsgs, ltimes = leash.snapshot()
        assert len(lmsgs) > 100
        with lock:
            track = [(ts, lat) for ts, _, lat in sent]
        errors = []
        for m, tr in zip(lmsgs, ltimes):
            if tr < track[first_k][0] + 3.0:
                continue
            lat_true = next(lat for ts, lat in reversed(track) if ts <= tr)
            e_true, n_true, _ = ltp.to_enu(lat_true, LON0)
            p = m.pose.pose.position
            errors.append(math.hypot(p.x - e_true, p.y - n_true))
        print(f'leash/lead vs the true lead: max {max(errors):.1f} m over {len(errors)} messages')
        assert max(errors) < 10.0
        # the reference generator steers after the true lead (due North), not the injected one (ENE)
        hmsgs, htimes = heading.snapshot()
        steer = [m.data for m, tr in zip(hmsgs, htimes) if tr > t_injection + 5.0]
        mode_log = [(round(tr - t_injection, 2), m.data) for m, tr in zip(*mode.snapshot()) if tr > t_injection]
        modes = {m for _, m in mode_log}
        print(f'reference heading during the injection: {min(steer):.3f}..{max(steer):.3f} rad '
              f'(true lead {math.pi / 2:.3f}, injected {math.atan2(30.0, 100.0):.3f}); modes {sorted(modes)}')
        assert len(steer) > 100 and all(abs(h - math.pi / 2) < 0.3 for h in steer)
        assert modes and 'lead_lost' not in modes and 'disengaged' not in modes, \
            [e for i, e in enumerate(mode_log) if i == 0 or e[1] != mode_log[i - 1][1]]
        assert wire.stop() == 0 and 'Traceback' not in wire.output()
        assert key.hex() not in wire.output()

        # -- without a key: a spoofer drifting East at 2 m/s from the lead, which reports its velocity ------
        port2 = free_udp_port()
        dest2 = ('127.0.0.1', port2)
        fixes.clear()
        diag.clear()
        open_wire = graph.start('pwc_autopilot_ros', 'lead_wire', {'url': f'udp:127.0.0.1:{port2}'},
                                params_file=str(REPO / 'config' / 'lead_wire.yaml'), name='lead_wire_open')

        def plain_epoch(k):
            lat = LAT0 + DLAT * k
            lead_tx.sendto(''.join(s + '\r\n' for s in epoch(utc_of(k), lat, LON0, SOG_KN, 0.0, hdop=0.8))
                           .encode(), dest2)
            return lat

        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and len(fixes) < 8:      # 4 s of the true lead first
            plain_epoch(k)
            k += 1
            time.sleep(0.5)
        assert len(fixes) >= 8, open_wire.output()[-2000:]
        k_spoof = k
        for _ in range(28):                                         # 14 s: the spoofer reaches 28 m
            lat = plain_epoch(k)
            for j in range(10):                                     # 20 Hz of spoofed GGA
                dt = 0.5 * (k - k_spoof) + 0.05 * j
                east = 2.0 * dt
                inj_tx.sendto((spoofed_gga(utc_of(k, 0.05 * j + 0.025), lat + DLAT * 0.1 * j,
                                           LON0 + east / EAST_M_PER_DEG) + '\r\n').encode(), dest2)
                time.sleep(0.05)
            k += 1
        ok = graph.wait_for(lambda: int(diag_values(diag, 'lead_wire_open').get('rejected_drift', 0)) > 0
                            and int(diag_values(diag, 'lead_wire_open').get('drift_flagged', 0)) > 0, 5)
        assert ok, ' '.join(f'{k}={v}' for k, v in sorted(diag_values(diag, 'lead_wire_open').items()))
        spoof_east = [(m.longitude - LON0) * EAST_M_PER_DEG for m in fixes.snapshot()[0]]
        print(f'drift spoofer: furthest spoofed fix on lead/fix {max(spoof_east):.1f} m East '
              f'(= {max(spoof_east) / 2.0:.1f} s of drift at 2 m/s)')
        assert max(spoof_east) <= 20.0
        genuine_lats = {round(LAT0 + DLAT * kk, 7) for kk in range(k_spoof, k)}
        got_genuine = {round(m.latitude, 7) for m in fixes.snapshot()[0] if abs(m.longitude - LON0) < 1e-9}
        assert len(genuine_lats & got_genuine) >= 0.95 * len(genuine_lats)    # the true lead kept coming through
        d = diag_values(diag, 'lead_wire_open')
        assert d.get('authentication') == 'off'
        st = [s for msg in diag.snapshot()[0] for s in msg.status if s.name == 'lead_wire_open'][-1]
        assert st.level == bytes([1]) and 'NOT authenticated' in st.message
        assert open_wire.stop() == 0
    finally:
        stop.set()
        craft_thread.join(2)
        lead_tx.close()
        inj_tx.close()
