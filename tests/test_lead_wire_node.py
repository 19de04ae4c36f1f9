"""The `lead_wire` adaptor: lines off the lead boat's wire -> lead/fix and lead/velocity.

Pure: line assembly (CR/LF, partial datagrams, lost line ends, oversized garbage),
line -> message values (status, covariance, ENU velocity, knots), one fix and one
velocity per receiver epoch, the format filter, the url grammar.
DDS: the node on a free loopback UDP port gets real-format NMEA (RMC+GGA+VTG at 2 Hz
near the datum) and Chalmers lines, then garbage: lead/fix and lead/velocity carry the
right values, every bad line is counted in /diagnostics, the node stays up, and valid
lines after the garbage still come through.
"""
import math
import random
import socket
import time

import pytest
from ros_harness import REPO

from pwc_autopilot_ros.lead.wire import KNOT, with_checksum
from pwc_autopilot_ros.lead.wire_adaptor import (STATUS_FIX, STATUS_GBAS_FIX, STATUS_SBAS_FIX, AdaptorConfig,
                                                 LeadWireAdaptor, LineAssembler, SourceKind, WireFormat,
                                                 check_url, parse_source)

RMC = '$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A'
GGA = '$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47'
VTG = '$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48'


def ddmm(deg, lat=True):
    d = int(abs(deg))
    m = (abs(deg) - d) * 60.0
    if lat:
        return f'{d:02d}{m:07.4f}', 'N' if deg >= 0 else 'S'
    return f'{d:03d}{m:07.4f}', 'E' if deg >= 0 else 'W'


def epoch(utc_s, lat, lon, sog_kn, cog_deg, hdop=1.2, quality=1):
    """RMC, GGA, VTG of one receiver epoch, as a u-blox / Garmin sends them."""
    hh, mm, ss = int(utc_s // 3600), int(utc_s % 3600 // 60), utc_s % 60
    t = f'{hh:02d}{mm:02d}{ss:05.2f}'
    la, ns = ddmm(lat)
    lo, ew = ddmm(lon, lat=False)
    return [with_checksum(f'GPRMC,{t},A,{la},{ns},{lo},{ew},{sog_kn:.2f},{cog_deg:.1f},150624,,,A'),
            with_checksum(f'GPGGA,{t},{la},{ns},{lo},{ew},{quality},09,{hdop:.1f},2.5,M,38.1,M,,'),
            with_checksum(f'GPVTG,{cog_deg:.1f},T,,M,{sog_kn:.2f},N,{sog_kn * 1.852:.2f},K,A')]


def knots_north(dlat_per_s, lat):
    """The speed over ground [kn] of a lead moving due North by dlat_per_s [deg/s] (the drift check needs
    positions that agree with the reported velocity)."""
    from pwc_autopilot_ros.lead.drift_check import _radii
    return math.radians(dlat_per_s) * _radii(lat)[0] / KNOT


def chalmers(utc_s, lat, lon):
    """The Chalmers lead-boat firmware's line: RMC fields 1, 3 and 5 without its first digit."""
    hh, mm, ss = int(utc_s // 3600), int(utc_s % 3600 // 60), utc_s % 60
    return f'C,{hh:02d}{mm:02d}{ss:05.2f},{ddmm(lat)[0]},{ddmm(lon, lat=False)[0][1:]}'


# ------------------------------------------------------------------------------------------
# pure

def test_line_to_fix_values_gga_hdop_and_quality():
    a = LeadWireAdaptor(AdaptorConfig(uere=4.0))
    out = a.line(GGA + '\r\n', 100.0)
    f = out.fix
    assert f is not None and out.rejected is None
    assert f.lat == pytest.approx(48 + 7.038 / 60) and f.lon == pytest.approx(11 + 31.0 / 60)
    assert f.sigma == pytest.approx(0.9 * 4.0) and f.alt == pytest.approx(545.4)
    assert f.status == STATUS_FIX and f.t == 100.0 and f.sentence == 'GGA'
    for q, st in ((2, STATUS_SBAS_FIX), (4, STATUS_GBAS_FIX), (5, STATUS_GBAS_FIX)):
        lines = epoch(3600 + q, 57.6, 11.6, 0.0, 0.0, quality=q)
        assert a.line(lines[1], 101.0 + q).fix.status == st


def test_rmc_fix_and_enu_velocity_in_m_per_s():
    a = LeadWireAdaptor(AdaptorConfig(position_sigma=2.0, latency=0.2))
    out = a.line(RMC, 50.0)
    assert out.fix.sigma == 2.0 and out.fix.sentence == 'RMC' and out.fix.t == pytest.approx(49.8)
    v = out.velocity
    sog, cog = 22.4 * KNOT, math.radians(84.4)
    assert v.vx == pytest.approx(sog * math.sin(cog)) and v.vy == pytest.approx(sog * math.cos(cog))
    assert v.t == pytest.approx(49.8)
    # course due North / East / South-West in ENU
    for cog_deg, (ex, ey) in ((0.0, (0, 1)), (90.0, (1, 0)), (225.0, (-0.7071, -0.7071))):
        b = LeadWireAdaptor()
        v = b.line(epoch(7200, 57.6, 11.6, 10.0, cog_deg)[0], 1.0).velocity
        assert v.vx == pytest.approx(ex * 10 * KNOT, abs=1e-3)
        assert v.vy == pytest.approx(ey * 10 * KNOT, abs=1e-3)


def test_one_fix_and_one_velocity_per_epoch():
    a = LeadWireAdaptor()
    fixes, vels = [], []
    for k in range(10):
        for line in epoch(36000 + 0.5 * k, 57.6 + 1e-5 * k, 11.6, 8.0, 45.0):
            out = a.line(line, 10.0 + 0.5 * k)
            fixes += [out.fix] if out.fix else []
            vels += [out.velocity] if out.velocity else []
    assert len(fixes) == 10 and len(vels) == 10
    assert {f.sentence for f in fixes[1:]} == {'GGA'}       # GGA wins once it is known
    assert {v.sentence for v in vels} == {'RMC'}
    # a receiver that sends only RMC: every RMC is a fix
    b = LeadWireAdaptor()
    assert all(b.line(epoch(100 + k, 57.6, 11.6, 1.0, 10.0)[0], float(k)).fix for k in range(5))
    # only VTG for velocity: VTG is used
    c = LeadWireAdaptor()
    v = c.line(VTG, 1.0).velocity
    assert v.sentence == 'VTG' and math.hypot(v.vx, v.vy) == pytest.approx(5.5 * KNOT)


def test_speed_without_course():
    a = LeadWireAdaptor()
    still = a.line(with_checksum('GPRMC,000001,A,5736.000,N,01136.000,E,0.0,,150624,,'), 1.0)
    assert (still.velocity.vx, still.velocity.vy) == (0.0, 0.0)
    moving = a.line(with_checksum('GPRMC,000002,A,5736.000,N,01136.000,E,3.0,,150624,,'), 2.0)
    assert moving.fix is not None and moving.velocity is None


def test_chalmers_line_and_format_filter():
    a = LeadWireAdaptor()
    f = a.line(chalmers(40000, 57.6012, 11.6021), 3.0).fix
    assert f.sentence == 'C'
    assert f.lat == pytest.approx(57.6012, abs=1e-6) and f.lon == pytest.approx(11.6021, abs=1e-6)
    nmea_only = LeadWireAdaptor(AdaptorConfig(wire_format=WireFormat.NMEA))
    assert nmea_only.line(chalmers(40000, 57.6, 11.6), 1.0).rejected == 'rejected_wrong_format'
    ch_only = LeadWireAdaptor(AdaptorConfig(wire_format=WireFormat.CHALMERS))
    assert ch_only.line(RMC, 1.0).rejected == 'rejected_wrong_format'
    assert ch_only.counters['rejected_wrong_format'] == 1


def test_bad_lines_counted_under_their_reason():
    a = LeadWireAdaptor()
    bad = {RMC[:-2] + '00': 'rejected_bad_checksum', RMC[:40]: 'rejected_no_checksum',
           with_checksum('GPRMC,123519,A,4807'): 'rejected_truncated', 'C,123519': 'rejected_truncated',
           b'\xff\xfe\x00abc': 'rejected_not_text', with_checksum('GPGSV,3,1,11,03,03,111,00'):
           'rejected_unsupported', with_checksum('GPRMC,123519,V,,,,,,,230394,,'): 'rejected_no_fix'}
    for line, key in bad.items():
        out = a.line(line, 1.0)
        assert out.fix is None and out.velocity is None and out.rejected == key, (line, out)
    assert all(a.counters[k] >= 1 for k in bad.values())
    assert a.counters['lines'] == len(bad)
    rng = random.Random(3)
    for _ in range(2000):
        a.line(bytes(rng.randrange(256) for _ in range(rng.randint(0, 90))), 2.0)
    assert a.line(GGA, 3.0).fix is not None


def test_line_assembler_cr_lf_partial_and_garbage():
    la = LineAssembler(partial_timeout=0.2)
    assert la.feed((RMC + '\r\n' + GGA[:30]).encode(), 0.0) == [RMC.encode()]
    assert la.feed(GGA[30:].encode(), 0.05) == [GGA.encode()]          # ends in a valid checksum: no wait
    assert la.feed(VTG[:10].encode(), 0.1) == []
    assert la.feed(VTG[10:].encode() + b'\n', 0.15) == [VTG.encode()]   # sentence split over datagrams
    # lost line end: the next '$' starts a new sentence
    assert la.feed((RMC[:25] + GGA).encode(), 1.0) == [RMC[:25].encode(), GGA.encode()]
    # a Chalmers line without line end comes out after partial_timeout of silence
    c = chalmers(40000, 57.6, 11.6)
    assert la.feed(c.encode(), 2.0) == []
    assert la.poll(2.1) == [] and la.poll(2.25) == [c.encode()]
    # oversized garbage without line ends: bounded, counted, and the next line is fine
    la.feed(bytes(random.Random(1).randrange(65, 90) for _ in range(100000)), 3.0)
    assert la.pending <= 200
    assert la.feed(b'\n' + RMC.encode() + b'\r\n', 3.1) == [RMC.encode()] and la.overlong == 1


def test_url_grammar():
    s = parse_source('udp:127.0.0.1:10110')
    assert (s.kind, s.host, s.port) == (SourceKind.UDP, '127.0.0.1', 10110)
    assert parse_source('udp::10110').host == '127.0.0.1' and parse_source('udp:10110').port == 10110
    assert parse_source('tcp:192.168.1.5:2000').kind is SourceKind.TCP
    s = parse_source('serial:/dev/ttyUSB0:38400')
    assert (s.kind, s.device, s.baud) == (SourceKind.SERIAL, '/dev/ttyUSB0', 38400)
    assert parse_source('serial:/dev/ttyUSB0').baud == 4800
    for bad in ('ftp:x:1', 'udp:host:port', 'tcp::2000', 'udp:1.2.3.4:70000', 'serial:', 'nothing'):
        assert check_url(bad), bad


# ------------------------------------------------------------------------------------------
# DDS

def free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


def diag_values(rec, name='lead_wire'):
    for msg in reversed(rec.snapshot()[0]):
        for st in msg.status:
            if st.name == name:
                return {kv.key: kv.value for kv in st.values}
    return {}


def counter(rec, key):
    return int(diag_values(rec).get(key, 0))


@pytest.mark.ros
@pytest.mark.wall_clock
def test_node_over_udp_nmea_chalmers_and_garbage(graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import NavSatFix
    from pwc_msgs_py import topics

    port = free_udp_port()
    fixes = graph.subscribe(topics.LEAD_FIX, NavSatFix)
    vels = graph.subscribe(topics.LEAD_VELOCITY, TwistStamped)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    # drift_check off: this test of the formats jumps from a moving NMEA lead to a Chalmers position 300 m
    # away, which the drift check rightly refuses (tests/test_lead_drift_check.py, test_ros_lead_link.py)
    node = graph.start('pwc_autopilot_ros', 'lead_wire', {'url': f'udp:127.0.0.1:{port}', 'uere': 2.0,
                                                          'drift_check': False},
                       params_file=str(REPO / 'config' / 'lead_wire.yaml'))
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    dest = ('127.0.0.1', port)
    sog_kn, cog_deg = round(knots_north(2e-5 / 0.5, 57.6), 2), 0.0      # 4.5 m/s due North
    k = [0]

    def send_epoch(extra_noise=False):
        i = k[0]
        k[0] += 1
        lat, lon = 57.60 + 2e-5 * i, 11.60
        lines = epoch(43200 + 0.5 * i, lat, lon, sog_kn, cog_deg, hdop=0.8)
        if i % 2:
            tx.sendto(''.join(s + '\r\n' for s in lines).encode(), dest)     # one datagram per epoch
        else:
            for s in lines:                                                  # one datagram per sentence
                tx.sendto(s.encode(), dest)                                  # (no CR/LF, as some bridges do)
        return lat, lon

    try:
        # -- NMEA at 2 Hz until fixes and velocities come through ------------------------
        last = None
        deadline = time.monotonic() + 25.0
        while time.monotonic() < deadline and not (len(fixes) >= 4 and len(vels) >= 4):
            last = send_epoch()
            time.sleep(0.5)
            assert node.alive(), node.output()[-2000:]
        assert len(fixes) >= 4 and len(vels) >= 4, node.output()[-2000:]
        f = fixes.last
        ve = sog_kn * KNOT * math.sin(math.radians(cog_deg))
        vn = sog_kn * KNOT * math.cos(math.radians(cog_deg))
        assert graph.wait_for(lambda: abs(fixes.last.latitude - last[0]) < 1e-6, 3)
        f = fixes.last
        assert f.longitude == pytest.approx(last[1], abs=1e-6)
        assert f.altitude == pytest.approx(2.5)
        assert f.position_covariance[0] == pytest.approx((0.8 * 2.0) ** 2)
        assert f.status.status == STATUS_FIX
        v = vels.last
        assert v.header.frame_id == 'map'
        assert v.twist.linear.x == pytest.approx(ve, abs=1e-3)
        assert v.twist.linear.y == pytest.approx(vn, abs=1e-3)
        # one fix per epoch, not one per sentence
        n_fix, n_epochs = len(fixes), k[0]
        assert n_fix <= n_epochs + 1
        # -- Chalmers lines -----------------------------------------------------------
        fixes.clear()
        for i in range(4):
            tx.sendto((chalmers(50000 + 0.5 * i, 57.6031, 11.6042 + 1e-5 * i) + '\n').encode(), dest)
            time.sleep(0.2)
        assert graph.wait_for(lambda: len(fixes) >= 4, 10)
        assert fixes.last.latitude == pytest.approx(57.6031, abs=1e-6)
        assert fixes.last.longitude == pytest.approx(11.6042 + 3e-5, abs=1e-6)
        # -- garbage: bad checksums, truncated lines, random bytes ---------------------
        assert graph.wait_for(lambda: counter(diag, 'fixes') >= 8, 5)
        rng = random.Random(11)
        good = epoch(60000, 57.61, 11.61, 1.0, 0.0)
        for i in range(60):
            bad = good[i % 3]
            wrong = '00' if bad[-2:] != '00' else '11'
            tx.sendto((bad[:-2] + wrong + '\r\n').encode(), dest)                    # bad checksum
            tx.sendto((bad[:rng.randint(5, len(bad) - 4)] + '\r\n').encode(), dest)  # truncated
            tx.sendto(bytes(rng.randrange(256) for _ in range(rng.randint(1, 400))), dest)          # random
        tx.sendto(b'X' * 5000 + b'\n', dest)                                         # oversized
        assert graph.wait_for(lambda: counter(diag, 'rejected_bad_checksum') >= 60
                              and counter(diag, 'rejected_truncated')
                              + counter(diag, 'rejected_no_checksum') >= 30
                              and counter(diag, 'rejected_too_long') >= 1, 10), diag_values(diag)
        assert node.alive()
        # -- valid lines after the garbage still come through --------------------------
        fixes.clear()
        vels.clear()
        for _ in range(3):
            last = send_epoch()
            time.sleep(0.5)
        assert graph.wait_for(lambda: len(fixes) >= 2 and len(vels) >= 2, 10)
        assert graph.wait_for(lambda: abs(fixes.last.latitude - last[0]) < 1e-6, 3)
        d = diag_values(diag)
        assert d.get('connected') == 'True' and d.get('talker') == 'GP'
        assert node.alive()
    finally:
        tx.close()
    assert node.stop() == 0
    assert 'Traceback' not in node.output()



@pytest.mark.ros
@pytest.mark.wall_clock
def test_node_over_tcp_client_and_serial_port(graph):
    """The same lines from a TCP server (arbitrary chunks, one reconnect) and from a serial port (a pty)."""
    import os
    import threading
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import NavSatFix
    from pwc_msgs_py import topics
    pytest.importorskip('serial')

    fixes = graph.subscribe(topics.LEAD_FIX, NavSatFix)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(('127.0.0.1', 0))
    server.listen(1)
    server.settimeout(20.0)
    master, slave = os.openpty()
    pty_name = os.ttyname(slave)
    tcp = graph.start('pwc_autopilot_ros', 'lead_wire', {'url': f'tcp:127.0.0.1:{server.getsockname()[1]}',
                                                         'format': 'nmea', 'reconnect_period': 0.2},
                      name='lead_wire_tcp')
    ser = graph.start('pwc_autopilot_ros', 'lead_wire',
                      {'url': f'serial:{pty_name}:4800', 'format': 'chalmers'},
                      name='lead_wire_serial')
    stop = threading.Event()

    def serve():
        rng = random.Random(4)
        i = 0
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except OSError:
                return
            with conn:
                for _ in range(6):                 # 3 s of a 2 Hz receiver, then hang up
                    if stop.is_set():
                        return
                    lines = epoch(30000 + 0.5 * i, 57.61, 11.61, 2.0, 90.0)
                    data = ''.join(s + '\r\n' for s in lines).encode()
                    i += 1
                    while data:                    # a byte stream: cut anywhere
                        n = rng.randint(1, 40)
                        conn.sendall(data[:n])
                        data = data[n:]
                        time.sleep(0.002)
                    time.sleep(0.5)

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    try:
        def lat_seen(lat):
            return any(abs(m.latitude - lat) < 1e-6 for m in fixes.snapshot()[0])
        assert graph.wait_for(lambda: diag_values(diag, 'lead_wire_serial').get('connected') == 'True', 20)
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and not lat_seen(57.62):
            os.write(master, (chalmers(30000, 57.62, 11.62) + '\r\n').encode())
            os.write(master, (RMC + '\r\n').encode())          # NMEA on a Chalmers-only port: refused
            time.sleep(0.5)
        assert lat_seen(57.62), ser.output()[-2000:]
        assert graph.wait_for(lambda: lat_seen(57.61), 20), tcp.output()[-2000:]
        assert graph.wait_for(lambda: int(diag_values(diag, 'lead_wire_tcp').get('disconnects', 0)) >= 1, 15)
        fixes.clear()
        assert graph.wait_for(lambda: lat_seen(57.61), 15)                     # reconnected
        assert graph.wait_for(
            lambda: int(diag_values(diag, 'lead_wire_serial').get('rejected_wrong_format', 0)) >= 1, 5)
        assert int(diag_values(diag, 'lead_wire_tcp').get('rejected_bad_checksum', 0)) == 0
        assert not lat_seen(48 + 7.038 / 60)
    finally:
        stop.set()
        server.close()
        th.join(5)
        for p in (tcp, ser):
            assert p.stop() == 0, p.output()[-2000:]
        os.close(master)
        os.close(slave)


def test_serial_without_pyserial_is_one_clear_line(tmp_path):
    """Without pyserial, a serial url stops the node at start with one line naming `url`."""
    import os
    import subprocess
    import sys
    from ros_harness import PKG_PATHS
    shim = tmp_path / 'shim' / 'serial'
    shim.mkdir(parents=True)
    (shim / '__init__.py').write_text('raise ImportError("no pyserial here")\n')
    env = dict(os.environ, ROS_LOG_DIR=str(tmp_path), ROS_DOMAIN_ID='0',
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONPATH=os.pathsep.join([str(tmp_path / 'shim')] + PKG_PATHS))
    r = subprocess.run([sys.executable, '-m', 'pwc_autopilot_ros.nodes.lead_wire', '--ros-args', '-p',
                        'url:=serial:/dev/ttyUSB0:4800'], env=env, capture_output=True, text=True, timeout=60)
    err = [line for line in r.stderr.splitlines() if line.strip()]
    assert r.returncode == 2, r.stderr
    assert len(err) == 1 and "invalid parameter 'url'" in err[0] and 'pyserial' in err[0], r.stderr
