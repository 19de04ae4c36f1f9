"""leash/status over DDS and back to the lead boat over its radio link (issue 14).

reference_generator publishes leash/status (diagnostic_msgs/DiagnosticStatus) at start-up
(disengaged: the leash does not hold, no lead speed can be followed); lead_wire, listening
for the lead boat's NMEA on a loopback UDP port, writes each status back to the address the
lead's lines came from as $PPWCS with a valid checksum. A status published by the test
(a beam sea where the craft can follow 2.4 m/s) comes back with its own fields.
"""
import socket
import time

import pytest
from ros_harness import REPO

from pwc_autopilot_ros.lead.status_sentence import parse_status_sentence
from pwc_autopilot_ros.lead.wire import with_checksum


def _free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


@pytest.mark.ros
@pytest.mark.wall_clock
def test_status_goes_back_to_the_lead_boat_as_ppwcs(graph):
    from diagnostic_msgs.msg import DiagnosticStatus
    from pwc_msgs_py import topics
    from pwc_msgs_py.messages import LeashStatusValues, leash_status

    port = _free_udp_port()
    graph.start('pwc_autopilot_ros', 'lead_wire', {'url': f'udp:127.0.0.1:{port}'},
                params_file=str(REPO / 'config' / 'lead_wire.yaml'))
    graph.start('pwc_autopilot_ros', 'reference_generator', {},
                params_file=str(REPO / 'config' / 'reference_generator.yaml'))
    statuses = graph.subscribe(topics.LEASH_STATUS, DiagnosticStatus)
    pub = graph.publisher(topics.LEASH_STATUS, DiagnosticStatus)
    lead = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)     # the lead boat's radio
    lead.bind(('127.0.0.1', 0))
    lead.settimeout(0.2)
    rmc = with_checksum('GPRMC,120000,A,5736.000,N,01136.000,E,9.7,090.0,150624,,') + '\r\n'
    got = []

    def receive(pred, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            lead.sendto(rmc.encode(), ('127.0.0.1', port))          # the lead keeps sending its fixes
            try:
                data, _ = lead.recvfrom(4096)
            except socket.timeout:
                continue
            for line in data.decode('ascii').splitlines():
                s = parse_status_sentence(line)                    # raises on a bad checksum
                got.append(s)
                if pred(s):
                    return s
        return None

    try:
        def disengaged():
            for m in statuses.snapshot()[0]:
                kv = {k.key: k.value for k in m.values}
                if m.name == 'leash' and kv.get('mode') == 'disengaged':
                    return kv
            return None
        assert graph.wait_for(lambda: disengaged() is not None, 20), 'no leash/status from reference_generator'
        kv = disengaged()
        assert kv['leash_holds'] == 'false' and float(kv['max_lead_speed']) == 0.0 and kv['gap'] == ''
        s = receive(lambda s: s.mode == 'disengaged', 20)
        assert s is not None, f'no $PPWCS back: {got}'
        assert not s.holds and s.gap is None and s.max_lead_speed == 0.0
        msg = leash_status(LeashStatusValues(0.0, 'beam', 31.24, False, 2.4, 5.0))
        deadline = time.monotonic() + 20
        s = None
        while s is None and time.monotonic() < deadline:
            pub.publish(msg)
            s = receive(lambda s: s.mode == 'beam', 1.0)
        assert s is not None, f'own status not sent back: {got}'
        assert s.gap == pytest.approx(31.2) and not s.holds and s.max_lead_speed == pytest.approx(2.4)
    finally:
        lead.close()
