"""Link supervision of the MAVLink bridge: what is safe to send, and what came in (no rclpy).

Three pieces, each driven with explicit times so tests need no clock (the
bridge passes its node clock: simulated time under use_sim_time, else the
steady clock; every timeout and rate below is in seconds of that clock):

- FrameReceiver: the bridge's whole parse path. Bytes in, accepted messages
  out. Garbage bytes, truncated frames, CRC errors, unknown message ids,
  unsigned or wrongly signed packets (when signing is on) and packets from
  any system other than the target are counted and dropped; no input raises.
- SequenceTracker: packet loss from the MAVLink sequence numbers, per
  (system, component).
- LinkSupervisor: decides the command actually sent. Any doubt gives neutral
  steer and zero throttle, never "release to RC":
    * no vehicle HEARTBEAT for link_timeout -> link lost: nothing is forwarded
      (the craft's own RC-override timeout, 3 s on ArduPilot, then applies);
    * pwc/estop true -> zero throttle, neutral steer;
    * a controller command older than cmd_timeout (or none yet) -> same;
    * telemetry (the bridge's own pwc/odom source) older than odom_timeout -> same;
    * after any of these clears, throttle ramps up from zero at ramp_rate (1/s).
  The bridge's own HEARTBEAT goes out only while the controllers' commands are
  fresh and, with the link up, telemetry is fresh (so a flight controller's GCS
  failsafe sees a silent bridge when its inputs die).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Dict, List, Optional, Tuple

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from pwc_autopilot_ros.mavlink.signing import SignatureVerifier, Verdict

# -------------------------------------------------------------------------------------------
# Receiving


class Counters(dict):
    """Monotonic event counters by name."""

    def count(self, key: str, n: int = 1) -> None:
        self[key] = self.get(key, 0) + n


class SequenceTracker:
    """Packets received and lost per (system, component), from the 8-bit sequence numbers.

    A forward jump of less than 128 counts the skipped numbers as lost; a jump
    backwards (or of 128 or more) is a duplicate, a reordering or a restart of
    the sender: counted as out-of-order, nothing lost.
    """

    def __init__(self):
        self.last: Dict[Tuple[int, int], int] = {}
        self.received = 0
        self.lost = 0
        self.out_of_order = 0

    def update(self, system: int, component: int, seq: int) -> int:
        """Record one packet; return how many were lost just before it."""
        key = (system, component)
        self.received += 1
        prev = self.last.get(key)
        self.last[key] = seq
        if prev is None:
            return 0
        gap = (seq - prev - 1) % 256
        if gap == 0:
            return 0
        if gap < 128:
            self.lost += gap
            return gap
        self.out_of_order += 1
        return 0

    @property
    def loss_fraction(self) -> float:
        total = self.received + self.lost
        return self.lost / total if total else 0.0


class FrameReceiver:
    """Bytes -> accepted MAVLink messages from (target_system, target_component).

    counters keys: bytes, frames, garbage (bytes before no valid start), bad_crc,
    bad_frame (other decode errors), truncated, unknown_msgid, unsigned,
    bad_signature, replay, old_stream, wrong_system, other_component, parser_reset.
    HEARTBEATs of other components of the target system are returned too
    (for information) only if accept_other_components is True.
    """

    def __init__(self, target_system: int = 1, target_component: int = 1,
                 verifier: Optional[SignatureVerifier] = None, accept_other_components: bool = False):
        self.target_system = target_system
        self.target_component = target_component
        self.verifier = verifier
        self.accept_other_components = accept_other_components
        self.counters = Counters()
        self.sequence = SequenceTracker()
        self._new_parser()

    def _new_parser(self):
        self._mav = mavlink2.MAVLink(None, 0, 0)
        self._mav.robust_parsing = True

    def feed(self, data: bytes, datagram: bool = False) -> List[object]:
        """Parse data; return the accepted messages. datagram=True: a partial frame left
        at the end is dropped, and so is one left by an earlier stream feed before this
        datagram is parsed (MAVLink over UDP carries whole frames per datagram)."""
        out: List[object] = []
        if not data:
            return out
        self.counters.count('bytes', len(data))
        if datagram:
            self._drop_partial()    # a datagram starts on a frame boundary: no stream leftover joins it
        try:
            msgs = self._mav.parse_buffer(bytes(data)) or []
        except Exception:  # pymavlink raises on some inputs even with robust parsing
            self.counters.count('bad_frame')
            self.counters.count('parser_reset')
            self._new_parser()
            msgs = []
        for m in msgs:
            try:
                accepted = self._accept(m)
            except Exception:
                self.counters.count('bad_frame')
                accepted = None
            if accepted is not None:
                out.append(accepted)
        if datagram:
            self._drop_partial()
        return out

    def _drop_partial(self) -> None:
        """A partial frame waiting in the parser is dropped and counted truncated."""
        try:
            if self._mav.buf_len() > 0:
                self.counters.count('truncated')
                self._new_parser()
        except Exception:
            self._new_parser()

    def _accept(self, m):
        c = self.counters
        if isinstance(m, mavlink2.MAVLink_bad_data):
            reason = str(getattr(m, 'reason', ''))
            if 'prefix' in reason:
                c.count('garbage', len(m.data))
            elif 'CRC' in reason:
                c.count('bad_crc')
            else:
                c.count('bad_frame')
            return None
        if isinstance(m, mavlink2.MAVLink_unknown):
            c.count('unknown_msgid')
            return None
        frame = bytes(m.get_msgbuf())
        if self.verifier is not None:
            verdict = self.verifier.check(frame)
            if not verdict.accepted:
                c.count({Verdict.REJECT_UNSIGNED: 'unsigned', Verdict.REJECT_BAD_SIGNATURE: 'bad_signature',
                         Verdict.REJECT_REPLAY: 'replay', Verdict.REJECT_OLD_STREAM: 'old_stream'}
                        .get(verdict, 'bad_frame'))
                return None
        c.count('frames')
        if m.get_srcSystem() != self.target_system:
            c.count('wrong_system')
            return None
        if m.get_srcComponent() != self.target_component and not self.accept_other_components:
            c.count('other_component')
            return None
        self.sequence.update(m.get_srcSystem(), m.get_srcComponent(), m.get_seq())
        return m


# -------------------------------------------------------------------------------------------
# Deciding what to send


class Failsafe(str, Enum):
    NONE = 'none'
    LINK_LOST = 'link_lost'
    ESTOP = 'estop'
    CMD_TIMEOUT = 'cmd_timeout'
    ODOM_STALE = 'odom_stale'


@dataclass(frozen=True)
class LinkConfig:
    cmd_timeout: float = 0.5       # s
    link_timeout: float = 2.0      # s
    odom_timeout: float = 1.0      # s
    ramp_rate: float = 0.5         # throttle fraction per s after a failsafe clears

    def __post_init__(self):
        for k in ('cmd_timeout', 'link_timeout', 'odom_timeout', 'ramp_rate'):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f'{k} must be positive')


@dataclass(frozen=True)
class Command:
    """The command the bridge puts on the wire now (forward False: nothing is sent)."""

    throttle: float
    steer: float
    forward: bool
    failsafe: Failsafe


@dataclass
class LinkSupervisor:
    config: LinkConfig = field(default_factory=LinkConfig)

    def __post_init__(self):
        self.counters = Counters()
        self._hb_time: Optional[float] = None
        self._throttle: Optional[Tuple[float, float]] = None   # (t, value)
        self._steer: Optional[Tuple[float, float]] = None
        self._odom_time: Optional[float] = None
        self.estop = False
        self.link_up = False
        self._ramp_limit = 0.0
        self._ramp_time: Optional[float] = None
        self.failsafe = Failsafe.LINK_LOST

    # -- inputs ------------------------------------------------------------------------
    def on_vehicle_heartbeat(self, t: float) -> None:
        self._hb_time = t

    def on_throttle(self, t: float, value: float) -> bool:
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            self.counters.count('rejected_throttle')
            return False
        self._throttle = (t, min(1.0, max(0.0, float(value))))
        return True

    def on_steer(self, t: float, value: float) -> bool:
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            self.counters.count('rejected_steer')
            return False
        self._steer = (t, float(value))
        return True

    def on_estop(self, active: bool) -> None:
        if active and not self.estop:
            self.counters.count('estop_events')
        self.estop = bool(active)

    def on_telemetry(self, t: float) -> None:
        """A position/attitude update that feeds pwc/odom arrived."""
        self._odom_time = t

    def on_clock_reset(self) -> None:
        """The clock went backwards: forget every input time (failsafe until fresh inputs arrive)."""
        self._hb_time = None
        self._throttle = None
        self._steer = None
        self._odom_time = None
        self._ramp_limit = 0.0
        self._ramp_time = None
        self.counters.count('clock_resets')

    # -- state -------------------------------------------------------------------------
    def heartbeat_age(self, t: float) -> float:
        return math.inf if self._hb_time is None else t - self._hb_time

    def commands_fresh(self, t: float) -> bool:
        to = self.config.cmd_timeout
        return (self._throttle is not None and self._steer is not None
                and t - self._throttle[0] <= to and t - self._steer[0] <= to)

    def command_age(self, t: float) -> float:
        """s since the older of the last throttle and steer commands (inf before both arrived)."""
        if self._throttle is None or self._steer is None:
            return math.inf
        return t - min(self._throttle[0], self._steer[0])

    def reset_ramp(self, t: float) -> None:
        """Throttle ramps from zero from t on (after the bridge engages again)."""
        self._ramp_limit = 0.0
        self._ramp_time = t

    def telemetry_fresh(self, t: float) -> bool:
        return self._odom_time is not None and t - self._odom_time <= self.config.odom_timeout

    def update_link(self, t: float) -> bool:
        """Recompute link_up; count transitions. Returns link_up."""
        up = self.heartbeat_age(t) <= self.config.link_timeout
        if up and not self.link_up:
            self.counters.count('link_up_events')
        elif self.link_up and not up:
            self.counters.count('link_lost_events')
        self.link_up = up
        return up

    def command(self, t: float) -> Command:
        """The command to send at time t (call at the send rate)."""
        self.update_link(t)
        if not self.link_up:
            fs = Failsafe.LINK_LOST
        elif self.estop:
            fs = Failsafe.ESTOP
        elif not self.commands_fresh(t):
            fs = Failsafe.CMD_TIMEOUT
        elif not self.telemetry_fresh(t):
            fs = Failsafe.ODOM_STALE
        else:
            fs = Failsafe.NONE
        if fs is not self.failsafe:
            if fs is not Failsafe.NONE:
                self.counters.count(f'failsafe_{fs.value}')
            self.failsafe = fs
        if fs is not Failsafe.NONE:
            self._ramp_limit = 0.0
            self._ramp_time = t
            return Command(0.0, 0.0, fs is not Failsafe.LINK_LOST, fs)
        if self._ramp_time is not None and self._ramp_limit < 1.0:
            rise = self.config.ramp_rate * max(0.0, t - self._ramp_time)
            self._ramp_limit = min(1.0, self._ramp_limit + rise)
        self._ramp_time = t
        throttle = min(self._throttle[1], self._ramp_limit)
        return Command(throttle, self._steer[1], True, fs)

    def heartbeat_allowed(self, t: float) -> bool:
        """Send our GCS HEARTBEAT now? Only while the controllers are alive (and telemetry, if linked)."""
        if not self.commands_fresh(t):
            return False
        if self.update_link(t) and not self.telemetry_fresh(t):
            return False
        return True
