"""ROS node `lead_wire`: the lead boat's position as real lead boats send it -> lead/fix, lead/velocity.

Reads NMEA 0183 (RMC, GGA, VTG, HDT) or the Chalmers radio line
`C,<utc>,<lat ddmm.mmmm>,<lon dddmm.mmmm>` from `url`:
- `udp:HOST:PORT`: listens on that address (default 127.0.0.1:10110, the
  IANA NMEA-0183 port; bind 0.0.0.0 only if you ask for it),
- `tcp:HOST:PORT`: connects to a TCP server (a GNSS-to-network bridge, gpsd's
  NMEA port), reconnecting every `reconnect_period`,
- `serial:DEVICE[:BAUD]`: a serial port or radio modem (needs pyserial).

A thin shell over lead/wire.py (parsers), lead/wire_adaptor.py (line
assembly, line -> message values, de-duplication of an epoch's sentences),
lead/authentication.py (signed `$PPWCA` lines), lead/drift_check.py (the
slow-drift spoof check), lead/wire_reader.py (the I/O thread) and
lead/link_health.py (what /diagnostics says); its parameters are
parameters.LEAD_WIRE_PARAMS.
ONE reader thread owns the socket or port, splits lines, converts them and
publishes (rclpy publishers are thread-safe); the executor thread only
publishes /diagnostics. Every malformed line is counted under its rejection
reason (`rejected_bad_checksum`, `rejected_truncated`, ...) and skipped.

Stamp: the receipt time on the node clock minus `latency`. The NMEA time
field is a time of day without a date (GGA, VTG, the Chalmers line) from the
lead's own clock, not ours: it only tells a repeated epoch.

Authentication (`auth_key_file`, docs/lead_link.md): with a key, only lines
signed with it, fresh (`auth_max_age`, `auth_max_ahead` against this
computer's UTC clock, which must be synchronised: NTP or the craft's GNSS)
and with a counter above the last accepted one reach lead/fix and
lead/velocity; every other line is counted under its reason. The key file
must be private (mode 0600) or the node refuses to start; its contents are
never logged. Without a key, /diagnostics stays at WARN and says the link is
not authenticated.

Slow-drift spoof check (`drift_*`, with or without a key): fixes that walk
away from the track integrated from the lead's reported velocity are flagged
(`drift_flagged`, WARN) and, further out, not published (`rejected_drift`).

Bounded work: over UDP each sender address has its own line assembler (a
flood's partial lines never merge into the lead's), at most
`max_lines_per_datagram` lines of one datagram are looked at, and the
verifier refuses unsigned, stale and replayed lines before it computes a
MAC.

Back-channel (write path): send_to_lead(sentence) writes one line to the
lead boat over the same link (serial port, TCP socket, or UDP to the address
the last accepted line came from), signed as `$PPWCB` when a key is set.

The craft's leash status back to the lead boat (``send_status``, default on): every
leash/status message (diagnostic_msgs/DiagnosticStatus, from reference_generator) goes
to the lead through send_to_lead as the proprietary sentence `$PPWCS,...*hh`
(lead/status_sentence.py: gap, mode, whether the leash holds, the highest lead speed
the craft can follow). Counted as `status_sent`, or `status_not_sent` (no link or peer
yet) and `status_not_sent_malformed`.
"""
from __future__ import annotations

import time
from typing import Optional

from rclpy.node import Node
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import NavSatFix

from pwc_msgs_py import topics
from pwc_msgs_py.geodesy import LocalTangentPlane
from pwc_msgs_py.messages import navsatfix, parse_leash_status, twist_stamped
from pwc_msgs_py.node_support import (DiagnosticsPublisher, add_shutdown_hook, declare_parameters,
                                      now_seconds, node_main)
from pwc_msgs_py.params import ParameterError
from pwc_msgs_py.qos import publisher_qos, subscription_qos

from pwc_autopilot_ros.lead.authentication import (RETURN_ADDRESS, AuthWindow, KeyFileError, SentenceSigner,
                                                   SentenceVerifier, initial_counter, load_key)
from pwc_autopilot_ros.lead.link_health import answers_peer, link_status, link_values, reader_counters
from pwc_autopilot_ros.lead.status_sentence import StatusSentence, format_status_sentence
from pwc_autopilot_ros.lead.wire_adaptor import LeadWireAdaptor, SourceKind, parse_source
from pwc_autopilot_ros.lead.wire_reader import WireReader, outgoing_line, serial_module
from pwc_autopilot_ros.parameters import LEAD_WIRE_PARAMS, build_lead_wire

PARAMS = LEAD_WIRE_PARAMS


class LeadWireNode(Node):
    def __init__(self):
        super().__init__('lead_wire')
        self.params = p = declare_parameters(self, PARAMS)
        self.source = parse_source(p['url'])
        if self.source.kind is SourceKind.SERIAL and serial_module() is None:
            raise ParameterError('url', 'a serial source needs pyserial, which is not installed '
                                 '(pip install pyserial, or apt install python3-serial)')
        self.ltp = LocalTangentPlane(p['datum_lat'], p['datum_lon'])
        config = build_lead_wire(p)
        self.key: Optional[bytes] = None
        verifier = None
        self.return_signer: Optional[SentenceSigner] = None
        if p['auth_key_file']:
            try:
                self.key = load_key(p['auth_key_file'])   # refuses a group/world-accessible file
            except KeyFileError as e:
                raise ParameterError('auth_key_file', str(e)) from None
            verifier = SentenceVerifier(self.key, AuthWindow(p['auth_max_age'], p['auth_max_ahead']))
            self.return_signer = SentenceSigner(self.key, initial_counter(0, time.time()), RETURN_ADDRESS)
        self.adaptor = LeadWireAdaptor(config, verifier)
        self.pub_fix = self.create_publisher(NavSatFix, topics.LEAD_FIX, publisher_qos(topics.LEAD_FIX))
        self.pub_vel = self.create_publisher(TwistStamped, topics.LEAD_VELOCITY,
                                             publisher_qos(topics.LEAD_VELOCITY))
        self.diag = DiagnosticsPublisher(self)
        self.diag.set('url', str(self.source))
        self.diag.set('format', p['format'])
        self.diag.set('authentication', 'on' if self.key is not None else 'off')
        self.reader = WireReader(self.source, self._on_line, lambda: now_seconds(self),
                                 lambda n: self.adaptor.count('rejected_too_long', n), self.get_logger(),
                                 p['reconnect_period'], p['partial_timeout'], p['max_lines_per_datagram'])
        self.create_timer(1.0, self._update_diagnostics)
        if p['send_status']:
            self.create_subscription(DiagnosticStatus, topics.LEASH_STATUS, self._on_status,
                                     subscription_qos(topics.LEASH_STATUS))
        add_shutdown_hook(self.on_shutdown)   # runs even if a SIGINT interrupts the rest of __init__
        self.reader.start()
        self.get_logger().info(f'lead_wire: {p["format"]} lines from {self.source} -> '
                               f'{topics.LEAD_FIX}, {topics.LEAD_VELOCITY}; authentication '
                               + ('on' if self.key is not None else 'OFF (auth_key_file empty)'))

    # -- reader thread -----------------------------------------------------------------
    def _on_line(self, line: bytes, t: float, t_wall: float, sender) -> None:
        out = self.adaptor.line(line, t, t_wall)
        if sender is not None and answers_peer(out.authenticated, out.rejected, self.key is not None):
            self.reader.peer = sender          # the back-channel answers the lead, not a flood
        try:
            if out.fix is not None:
                f = out.fix
                self.pub_fix.publish(navsatfix(f.t, f.lat, f.lon, f.alt, sigma=f.sigma, status=f.status))
            if out.velocity is not None:
                v = out.velocity
                self.pub_vel.publish(twist_stamped(v.t, v.vx, v.vy))
        except Exception:   # shutting down
            pass

    # -- write path ----------------------------------------------------------------------
    def send_to_lead(self, sentence: str) -> bool:
        """One NMEA sentence (`$...*hh`) to the lead boat over the same link; signed as $PPWCB with a key.

        Any thread. False when the link is down, there is no known peer (UDP), or the
        sentence cannot be signed (no valid checksum, too long).
        """
        data = outgoing_line(sentence, self.return_signer, time.time())
        if data is None:
            self.adaptor.count('send_refused')
            return False
        return self.reader.send(data)

    # -- executor thread ---------------------------------------------------------------
    def _on_status(self, msg) -> None:
        """leash/status -> $PPWCS to the lead boat."""
        try:
            v = parse_leash_status(msg)
        except ValueError:
            return self.adaptor.count('status_not_sent_malformed')
        line = format_status_sentence(StatusSentence(now_seconds(self), v.gap, v.mode, v.leash_holds,
                                                     v.max_lead_speed))
        self.adaptor.count('status_sent' if self.send_to_lead(line) else 'status_not_sent')

    def _update_diagnostics(self):
        s = self.adaptor.snapshot()
        d = self.diag
        rd = self.reader
        values = link_values(s, rd.connected, rd.bound_port, self.ltp, now_seconds(self))
        d.values.update(values)
        d.counters.update(s['counters'])
        d.counters.update(reader_counters(rd))
        d.status(*link_status(rd.connected, str(self.source), s, values['fix_age'], self.params['fix_timeout'],
                              self.key is not None))

    def on_shutdown(self):
        self.reader.stop()


main = node_main(LeadWireNode)


if __name__ == '__main__':
    main()
