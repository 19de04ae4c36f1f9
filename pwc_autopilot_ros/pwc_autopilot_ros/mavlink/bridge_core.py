"""The MAVLink bridge's I/O loop (no rclpy): one thread owns the pymavlink connection.

The ROS node (nodes/mavlink_bridge.py) only feeds `inbox` and publishes what
comes back through the callbacks; every decision is taken here, with the pure
modules:
- commands: PWM / MANUAL_CONTROL mapping, the vehicle's dead zones;
- link: parse path (FrameReceiver) and the command failsafes (LinkSupervisor);
- handover: who drives (STANDBY / ENGAGED / RELEASED), RC pilot detection;
- vehicle_state: PARAM_REQUEST_READ of RCn_* and the GCS sysid, reboot
  detection, the checks that commands take effect (EffectMonitor);
- telemetry: telemetry -> CraftState / Fix / Imu sample, the datum guard.

Loop: send commands at rate_hz, our HEARTBEAT at 1 Hz only while engaged and
healthy, read and check every incoming byte, ask for telemetry rates with
MAV_CMD_SET_MESSAGE_INTERVAL (checking the COMMAND_ACK), publish pwc/odom,
pwc/fix and pwc/imu. Requests from the node (arm, modes, release, engage)
are answered through a callback from this thread; a link without vehicle
answers at once.

Time: everything that concerns the vehicle and the controllers is judged on
the node's clock (`clock`): cmd_timeout, link_timeout, odom_timeout,
release_timeout, the throttle ramp, the command rate, our 1 Hz HEARTBEAT,
command_ack_timeout, the start-up retries and the effect checks. Under
use_sim_time that is simulated time, else the steady clock. If the node clock
goes backwards (a simulator restarted), every input is forgotten: the failsafe
holds until fresh commands, telemetry and a vehicle HEARTBEAT arrive. Only
what concerns the local socket stays on the steady wall clock:
reconnect_period, the "poke" of a silent peer, the signing timestamp (wall
time by the MAVLink spec) and its saving.

Lockstep (docs/lockstep.md, `lockstep=True`): the thread's clock is the last
/clock tick the node put in the inbox (`('tick', ns)`, after the commands
delivered at that tick). It does a tick's work only then: it takes the inbox,
reads every datagram waiting on the socket (the simulated craft sent its
telemetry of the tick before publishing the tick), publishes pwc/odom stamped
with the tick, runs the command cycle (the RC override from the commands the
controllers published at the previous tick) and then calls on_tick_done(ns),
after which the node acknowledges the tick. next_wakeup_ns() is the next command
time, so the clock master gives the bridge a tick at every command.
"""
from __future__ import annotations

import collections
import math
import queue
import select
import threading
import time
from typing import Callable, Dict, List, Optional

from pwc_msgs_py.params import ParamSpec, datum_specs

from pwc_autopilot_ros.mavlink.commands import (ChannelConfig, CommandConfig, CommandMode, manual_control_axes,
                                                rc_override_channels, release_channels)
from pwc_autopilot_ros.mavlink.handover import (Action, Authority, Handover, HandoverConfig, PilotConfig,
                                                RcPilotDetector)
from pwc_autopilot_ros.mavlink.link import Failsafe, FrameReceiver, LinkConfig, LinkSupervisor
from pwc_autopilot_ros.mavlink.signing import (SignatureVerifier, TimestampStore, allow_radio_status_only,
                                               default_timestamp_path, initial_timestamp, is_signed_frame,
                                               load_key, timestamp_now)
from pwc_autopilot_ros.mavlink.telemetry import (ROVER_MODE_NUMBERS, ImuAssembler, TelemetryAssembler,
                                                 great_circle_distance)
from pwc_autopilot_ros.mavlink.vehicle_state import (GCS_SYSID_NAMES, EffectInputs, EffectMonitor, ParamReader,
                                                     RebootDetector, channel_from_params, channel_param_names,
                                                     gcs_sysid_range)


def _pwm(name, default, desc):
    return ParamSpec(name, default, desc, 'us', min=800, max=2200, dynamic=False)


def _dz(name, desc):
    return ParamSpec(name, 30, desc + ' (ArduPilot Rover default 30, Rover/radio.cpp)', 'us', min=0, max=200,
                     dynamic=False)


PARAMS = datum_specs() + (
    ParamSpec('url', 'udpin:0.0.0.0:14550', 'pymavlink connection string (udpin:, udpout:, tcp:, tcpin:, '
              'serial device)', dynamic=False),
    ParamSpec('baud', 115200, 'serial baud rate (serial URLs only)', 'bit/s', min=1200, max=4000000,
              dynamic=False),
    ParamSpec('command_mode', 'rc_override', 'how commands are sent',
              choices=tuple(m.value for m in CommandMode), dynamic=False),
    ParamSpec('target_system', 1, 'system id of the flight controller', min=1, max=255, dynamic=False),
    ParamSpec('target_component', 1, 'component id of the flight controller', min=0, max=255, dynamic=False),
    ParamSpec('source_system', 255, 'our system id (ArduPilot takes control only from MAV_GCS_SYSID, '
              'SYSID_MYGCS on older releases)', min=1, max=255, dynamic=False),
    ParamSpec('source_component', 190, 'our component id (MAV_COMP_ID_MISSIONPLANNER)', min=1, max=255,
              dynamic=False),
    ParamSpec('signing_key_file', '', 'path to the 32-byte MAVLink 2 signing key; empty = signing off',
              dynamic=False),
    ParamSpec('signing_link_id', 1, 'MAVLink 2 signing link id of this link', min=0, max=255, dynamic=False),
    ParamSpec('signing_timestamp_file', '', 'where the signing timestamp persists; empty = '
              '<signing_key_file>.timestamp', dynamic=False),
    ParamSpec('signing_timestamp_save_period', 10.0, 'how often the signing timestamp is saved', 's',
              min=0.5, max=600.0, dynamic=False),
    ParamSpec('rate_hz', 20.0, 'command send rate', 'Hz', min=1.0, max=50.0, dynamic=False),
    ParamSpec('cmd_timeout', 0.5, 'controller command older than this -> zero throttle, neutral steer', 's',
              min=0.05, max=5.0, dynamic=False),
    ParamSpec('release_timeout', 3.0, 'controller commands older than this -> hand the craft over (release '
              'values, then no override, no MANUAL_CONTROL, no HEARTBEAT: the vehicle FS_GCS and RC pilot '
              'take over); docs/handover.md', 's', min=0.1, max=5.0, dynamic=False),
    ParamSpec('release_repeats', 3, 'command cycles that carry the release values', min=1, max=20,
              dynamic=False),
    ParamSpec('link_timeout', 2.0, 'no vehicle HEARTBEAT for this long -> link lost', 's', min=0.5, max=30.0,
              dynamic=False),
    ParamSpec('odom_timeout', 1.0, 'telemetry (pwc/odom source) older than this -> zero throttle', 's',
              min=0.1, max=10.0, dynamic=False),
    ParamSpec('throttle_ramp_rate', 0.5, 'throttle rise per second after a failsafe clears (reconnect)',
              '1/s', min=0.01, max=100.0, dynamic=False),
    ParamSpec('steer_limit_deg', 24.0, 'nozzle travel: +-steer_limit maps to the full steering channel',
              'deg', min=1.0, max=45.0, dynamic=False),
    ParamSpec('steer_channel', 1, 'RC channel of steering (ArduPilot RCMAP_ROLL)', min=1, max=18,
              dynamic=False),
    ParamSpec('throttle_channel', 3, 'RC channel of throttle (ArduPilot RCMAP_THROTTLE)', min=1, max=18,
              dynamic=False),
    _pwm('steer_pwm_min', 1000, 'steering channel RCn_MIN (fallback until read from the vehicle)'),
    _pwm('steer_pwm_trim', 1500, 'steering channel RCn_TRIM (nozzle centred; fallback)'),
    _pwm('steer_pwm_max', 2000, 'steering channel RCn_MAX (fallback)'),
    _dz('steer_pwm_dz', 'steering channel RCn_DZ (fallback)'),
    ParamSpec('steer_reversed', False, 'steering channel RCn_REVERSED (fallback)', dynamic=False),
    _pwm('throttle_pwm_min', 1000, 'throttle channel RCn_MIN (fallback)'),
    _pwm('throttle_pwm_trim', 1500, 'throttle channel RCn_TRIM (no throttle; fallback)'),
    _pwm('throttle_pwm_max', 2000, 'throttle channel RCn_MAX (full throttle; fallback)'),
    _dz('throttle_pwm_dz', 'throttle channel RCn_DZ (fallback)'),
    ParamSpec('throttle_reversed', False, 'throttle channel RCn_REVERSED (fallback)', dynamic=False),
    ParamSpec('read_vehicle_params', True, 'read RCn_MIN/TRIM/MAX/DZ/REVERSED and the GCS sysid from the '
              'vehicle (PARAM_REQUEST_READ); the parameters above are the fallback', dynamic=False),
    ParamSpec('param_retry_period', 1.0, 'wait between PARAM_REQUEST_READ attempts', 's', min=0.1, max=30.0,
              dynamic=False),
    ParamSpec('param_attempts', 3, 'PARAM_REQUEST_READ attempts per parameter before giving up (logged)',
              min=1, max=50, dynamic=False),
    ParamSpec('arm_on_start', False, 'arm the craft when the link first comes up', dynamic=False),
    ParamSpec('rearm_after_reboot', False, 'arm again after a vehicle reboot (else never arms by itself)',
              dynamic=False),
    ParamSpec('mode_on_start', 'MANUAL', 'mode to set when the link first comes up and after a vehicle '
              'reboot (empty = leave it)', choices=('', 'MANUAL', 'HOLD'), dynamic=False),
    ParamSpec('telemetry_rate_hz', 10.0, 'requested rate of GLOBAL_POSITION_INT, ATTITUDE, VFR_HUD', 'Hz',
              min=1.0, max=50.0, dynamic=False),
    ParamSpec('status_rate_hz', 1.0, 'requested rate of GPS_RAW_INT, SYS_STATUS', 'Hz', min=0.1, max=10.0,
              dynamic=False),
    ParamSpec('effect_rate_hz', 5.0, 'requested rate of RC_CHANNELS and SERVO_OUTPUT_RAW (effect checks)',
              'Hz', min=0.5, max=50.0, dynamic=False),
    ParamSpec('imu_rate_hz', 20.0, 'requested rate of SCALED_IMU (pwc/imu)', 'Hz', min=1.0, max=100.0,
              dynamic=False),
    ParamSpec('effect_grace', 1.0, 'a reason that commands do not take effect must last this long before the '
              'diagnostics go ERROR', 's', min=0.1, max=10.0, dynamic=False),
    ParamSpec('rc_pilot_tolerance', 10, 'RC_CHANNELS within this of a value sent counts as our override', 'us',
              min=1, max=200, dynamic=False),
    ParamSpec('rc_pilot_hold', 0.3, 'an RC pilot deflection must last this long before the bridge releases',
              's', min=0.05, max=5.0, dynamic=False),
    ParamSpec('datum_max_distance', 50000.0, 'a first vehicle fix farther than this from the datum -> ERROR, '
              'the bridge does not drive', 'm', min=100.0, max=2.0e7, dynamic=False),
    ParamSpec('command_ack_timeout', 1.0, 'wait this long for a COMMAND_ACK before resending', 's',
              min=0.1, max=10.0, dynamic=False),
    ParamSpec('command_retries', 3, 'resends of a COMMAND_LONG without ACK', min=0, max=20, dynamic=False),
    ParamSpec('start_retry_period', 2.0, 'period of the start-up mode/arm attempts (arming may be refused '
              'for a while after the flight controller boots)', 's', min=0.2, max=30.0, dynamic=False),
    ParamSpec('start_attempts', 30, 'how many start-up mode/arm attempts', min=1, max=1000, dynamic=False),
    ParamSpec('reconnect_period', 1.0, 'wait between attempts to (re)open the connection', 's',
              min=0.1, max=30.0, dynamic=False),
    ParamSpec('service_timeout', 1.5, 'longest wait of a service for the vehicle (answers within 2 s, '
              'contract)', 's (wall)', min=0.1, max=1.9, dynamic=False),
)

MAV_RESULT_ACCEPTED = 0
CMD_ARM = 400
CMD_DO_SET_MODE = 176
CMD_SET_MESSAGE_INTERVAL = 511
MAV_TYPE_GCS = 6
#: message ids whose rates we set, by group
MSG_GLOBAL_POSITION_INT, MSG_ATTITUDE, MSG_VFR_HUD, MSG_GPS_RAW_INT, MSG_SYS_STATUS = 33, 30, 74, 24, 1
MSG_RC_CHANNELS, MSG_SERVO_OUTPUT_RAW, MSG_SCALED_IMU = 65, 36, 26
RECENT = 2.0    # s (node clock): how far back 'recently' reaches for the signing check


def command_config(p: Dict[str, object], steer: Optional[ChannelConfig] = None,
                   throttle: Optional[ChannelConfig] = None) -> CommandConfig:
    """The CommandConfig of the node parameters (channels from the vehicle where given)."""
    return CommandConfig(
        steer=steer or ChannelConfig(p['steer_channel'], p['steer_pwm_min'], p['steer_pwm_trim'],
                                     p['steer_pwm_max'], p['steer_reversed'], p['steer_pwm_dz']),
        throttle=throttle or ChannelConfig(p['throttle_channel'], p['throttle_pwm_min'], p['throttle_pwm_trim'],
                                           p['throttle_pwm_max'], p['throttle_reversed'], p['throttle_pwm_dz']),
        steer_limit=math.radians(p['steer_limit_deg']),
        mode=CommandMode(p['command_mode']))


class _Pending:
    """A COMMAND_LONG waiting for its ACK."""

    def __init__(self, command: int, params: List[float], on_done: Optional[Callable[[bool, str], None]],
                 retries: int, what: str):
        self.command = command
        self.params = params
        self.on_done = on_done
        self.retries_left = retries
        self.what = what
        self.deadline = 0.0
        self.confirmation = 0


class LinkThread(threading.Thread):
    """Owns the pymavlink connection; everything MAVLink happens here."""

    def __init__(self, p: Dict[str, object], publish_state: Callable, publish_fix: Callable, log,
                 clock: Callable[[], float] = time.monotonic, sim_time: bool = False,
                 publish_imu: Optional[Callable] = None, lockstep: bool = False,
                 on_tick_done: Optional[Callable[[int], None]] = None):
        super().__init__(name='mavlink_io', daemon=True)
        self.p = p
        self.lockstep = bool(lockstep)
        self.on_tick_done = on_tick_done
        self.tick_ns = 0                # lockstep: the tick being (or last) processed [ns of simulated time]
        self.tick_done_ns = -1          # lockstep: the last tick whose work is done
        self._tick_drained: Optional[int] = None
        self.clock = self._tick_clock if self.lockstep else clock
        # longest wait for bytes (wall s): short under simulated time, where a wait computed in
        # simulated seconds would be too long in wall seconds at a real-time factor above 1
        self.max_wait = 0.002 if sim_time else 0.02
        self._last_now: Optional[float] = None
        self.publish_state = publish_state
        self.publish_fix = publish_fix
        self.publish_imu = publish_imu
        self.log = log
        self.ros_clock: Callable[[], float] = time.time
        self.inbox: 'queue.Queue' = queue.Queue()
        self._stop_event = threading.Event()   # not _stop: threading.Thread has a method of that name
        self.lock = threading.Lock()
        self._snapshot: Dict[str, object] = {}
        self.fallback_cfg = command_config(p)
        self.cmd_cfg = self.fallback_cfg
        self.channel_source = 'parameters'
        self.sup = LinkSupervisor(LinkConfig(p['cmd_timeout'], p['link_timeout'], p['odom_timeout'],
                                             p['throttle_ramp_rate']))
        self.handover = Handover(HandoverConfig(p['release_timeout'], p['release_repeats']))
        self.pilot = RcPilotDetector(PilotConfig(p['rc_pilot_tolerance'], 0.6, p['rc_pilot_hold']))
        self.effect = EffectMonitor(p['effect_grace'])
        self.reboot = RebootDetector(gap=p['link_timeout'])
        names = (channel_param_names(p['steer_channel']) + channel_param_names(p['throttle_channel'])
                 + GCS_SYSID_NAMES)
        self.params_reader = ParamReader(names if p['read_vehicle_params'] else (), p['param_retry_period'],
                                         p['param_attempts'])
        self.telemetry = TelemetryAssembler(p['datum_lat'], p['datum_lon'])
        self.imu = ImuAssembler()
        self.key: Optional[bytes] = None
        self.ts_store: Optional[TimestampStore] = None
        verifier = None
        if p['signing_key_file']:
            self.key = load_key(p['signing_key_file'])    # raises SigningKeyError (no key material in it)
            self.ts_store = TimestampStore(p['signing_timestamp_file']
                                           or default_timestamp_path(p['signing_key_file']))
            verifier = SignatureVerifier(self.key, initial_timestamp(self.ts_store.load()))
        self.receiver = FrameReceiver(p['target_system'], p['target_component'], verifier)
        self.conn = None
        self._datagram_source = None   # sender of the datagram being parsed (udp)
        self.is_datagram = False
        self.pending: List[_Pending] = []
        self.counters = collections.Counter()
        self.last_sent = (0.0, 0.0)
        self.last_channels: Optional[List[int]] = None
        self.servo_out: Dict[int, int] = {}
        self.rc_in: Dict[int, int] = {}
        self.datum_error: Optional[str] = None
        self._datum_checked = False
        self.vehicle_signs = False
        self.vehicle_hears_us = False      # an ACK or PARAM_VALUE answered one of our requests
        self._last_accept: Optional[float] = None
        self._last_sig_reject: Optional[float] = None
        self._sig_rejects_seen = 0
        self.desired_mode: str = p['mode_on_start']
        self._estop_prev = False
        self._was_up = False
        self._ever_up = False
        self._pos_new = False
        self._att_new = False
        self._last_odom_stamp: Optional[float] = None
        self._next_open = 0.0        # steady clock
        self._next_poke = 0.0        # steady clock
        self._next_ts_save = 0.0     # steady clock
        self._next_report = 0.0      # steady clock
        self._next_cmd = 0.0         # node clock
        self._next_hb = 0.0          # node clock
        self._next_start_action = 0.0
        self._start_attempts = 0
        self._start_todo: List[str] = []

    # -- API for the node (any thread) -------------------------------------------------
    def put(self, item) -> None:
        self.inbox.put(item)

    def _tick_clock(self) -> float:
        return self.tick_ns * 1e-9

    def tick_done(self, ns: int) -> bool:
        """Lockstep: True once the work of the tick at ns [simulated ns] is done (any thread)."""
        return self.tick_done_ns >= ns

    def next_wakeup_ns(self, now_ns: int) -> Optional[int]:
        """Lockstep: the next simulated time [ns] the thread needs a tick for (its next command)."""
        return int(round(self._next_cmd * 1e9))

    def stop(self, timeout: float = 3.0) -> None:
        self._stop_event.set()
        self.join(timeout)

    def snapshot(self) -> Dict[str, object]:
        with self.lock:
            return dict(self._snapshot)

    # -- connection --------------------------------------------------------------------
    def _open(self, now: float) -> None:
        from pymavlink import mavutil
        url = self.p['url']
        try:
            kwargs = dict(source_system=self.p['source_system'], source_component=self.p['source_component'],
                          autoreconnect=False, retries=0, reconnect_delay=0.1, robust_parsing=True)
            if not url.startswith(('udp', 'tcp')):
                kwargs['baud'] = self.p['baud']
            conn = mavutil.mavlink_connection(url, **kwargs)
        except Exception as e:
            self.counters['connect_failures'] += 1
            n = self.counters['connect_failures']
            if n in (1, 10, 100) or n % 1000 == 0:
                self.log.warning(f'cannot open {url}: {type(e).__name__}: {e}')
            self._next_open = now + self.p['reconnect_period']
            return
        self.conn = conn
        self.is_datagram = url.startswith(('udp', 'mcast'))
        if self.key is not None:
            ts = max(self.receiver.verifier.timestamp, timestamp_now())
            conn.setup_signing(self.key, sign_outgoing=True, allow_unsigned_callback=allow_radio_status_only,
                               initial_timestamp=ts, link_id=self.p['signing_link_id'])
        self.counters['connections_opened'] += 1
        self.log.info(f'MAVLink connection open on {url}'
                      f'{" (signed)" if self.key is not None else ""}')

    def _drop_connection(self) -> None:
        """Close the connection, if there is one (a failing close is not an error: it is gone)."""
        if self.conn is not None:
            try:
                self.conn.close()
            except Exception:
                pass
        self.conn = None

    def _close(self, why: str) -> None:
        self._drop_connection()
        self.counters['disconnects'] += 1
        self.log.warning(f'MAVLink connection closed: {why}')
        self._next_open = time.monotonic() + self.p['reconnect_period']

    def _fd(self):
        conn = self.conn
        port = getattr(conn, 'port', None)
        if port is not None and hasattr(port, 'fileno'):
            try:
                return port.fileno()
            except Exception:
                return None
        return getattr(conn, 'fd', None)

    def _read(self, timeout: float) -> bytes:
        conn = self.conn
        fd = self._fd()
        if fd is None or fd < 0:
            time.sleep(timeout)
            return conn.recv(4096) if conn is not None and hasattr(conn, 'recv') else b''
        r, _, _ = select.select([fd], [], [], max(0.0, timeout))
        if not r:
            return b''
        name = type(conn).__name__
        if name == 'mavtcp':
            data = conn.port.recv(4096)
            if not data:
                raise ConnectionError('EOF on TCP socket')
            return data
        if name == 'mavudp':
            # Read the socket ourselves: pymavlink's recv() adds every sender to the
            # set of peers it writes to, so a stranger on the port would receive our
            # commands. A peer is added only once it has sent an accepted frame.
            try:
                data, self._datagram_source = conn.port.recvfrom(65535)
            except BlockingIOError:
                return b''
            return data
        data = conn.recv(4096)
        return data if isinstance(data, (bytes, bytearray)) else (data.encode('latin-1') if data else b'')

    def _send(self, fn, *args) -> None:
        if self.conn is None:
            return
        try:
            fn(*args)
        except (OSError, ConnectionError) as e:
            self._close(f'send failed: {e}')

    # -- the loop ----------------------------------------------------------------------
    def _now(self) -> float:
        """The node clock; a backwards jump (simulator restart) forgets every input and schedule."""
        now = self.clock()
        last = self._last_now
        self._last_now = now
        if last is not None and now < last - 1e-3:
            self.counters['clock_jumps_back'] += 1
            self.log.warning(f'node clock went back {last - now:.3f} s: inputs forgotten, failsafe until fresh')
            self.sup.on_clock_reset()
            self.reboot.on_clock_reset()
            self.pilot.reset()
            self._next_cmd = self._next_hb = self._next_start_action = now
            self._last_accept = self._last_sig_reject = None
            for pd in self.pending:
                pd.deadline = now
        return now

    def run(self) -> None:
        if self.lockstep:
            self._run_lockstep()
            return
        period = 1.0 / self.p['rate_hz']
        while not self._stop_event.is_set():
            try:
                now = self._now()
                steady = time.monotonic()
                if self.conn is None and steady >= self._next_open:
                    self._open(steady)
                self._drain_inbox(now)
                wait = max(0.0, min(self._next_cmd - now, self.max_wait))
                if self.conn is None:
                    time.sleep(min(wait if wait > 0 else 0.02, 0.02))
                    data = b''
                else:
                    data = self._read(wait)
                if data:
                    self._on_bytes(data, self._now())
                self._periodic(self._now(), period)
            except Exception as e:  # noqa: BLE001
                if not self._loop_error(e):
                    time.sleep(0.01)
        self._shutdown()

    def _loop_error(self, e: Exception) -> bool:
        """An exception in the loop: a socket error closes the connection (True), anything else is counted
        and logged (False); the I/O thread never dies."""
        if isinstance(e, (OSError, ConnectionError)):
            self._close(f'{type(e).__name__}: {e}')
            return True
        self.counters['loop_errors'] += 1
        if self.counters['loop_errors'] <= 5:
            self.log.error(f'I/O loop error: {type(e).__name__}: {e}')
        return False

    def _run_lockstep(self) -> None:
        """The loop in lockstep (module docstring): a tick's work when the node hands it a tick."""
        period = 1.0 / self.p['rate_hz']
        while not self._stop_event.is_set():
            try:
                item = self.inbox.get(timeout=0.1)
            except queue.Empty:
                continue
            tick = self._tick_drained = None
            try:
                tick = self._drain_inbox(self._now(), first=item)
                if tick is None:
                    continue
                steady = time.monotonic()
                if self.conn is None and steady >= self._next_open:
                    self._open(steady)
                now = self._now()
                while self.conn is not None:
                    data = self._read(0.0)
                    if not data:
                        break
                    self._on_bytes(data, now)
                self._periodic(now, period)
            except Exception as e:  # noqa: BLE001
                self._loop_error(e)
                tick = self._tick_drained
            if tick is not None:      # done, or failed and counted: the world goes on (no late tick)
                self.tick_done_ns = tick
                if self.on_tick_done is not None:
                    self.on_tick_done(tick)
        self._shutdown()

    def _shutdown(self) -> None:
        # Leave the craft with a real neutral / zero command, if we were driving it.
        try:
            if self.conn is not None and self.sup.link_up and self.handover.state is Authority.ENGAGED:
                for _ in range(3):
                    self._send_command(0.0, 0.0)
        except Exception:
            pass
        self._save_timestamp()
        self._drop_connection()

    def _drain_inbox(self, now: float, first=None) -> Optional[int]:
        """Handle first (an item already taken) and every item waiting; the last lockstep tick among
        them [ns], or None."""
        tick = None
        while True:
            if first is not None:
                item, first = first, None
            else:
                try:
                    item = self.inbox.get_nowait()
                except queue.Empty:
                    return tick
            kind = item[0]
            if kind == 'tick':
                self.tick_ns = tick = self._tick_drained = int(item[1])
                now = self._now()
            elif kind == 'throttle':
                self.sup.on_throttle(item[1], item[2])
            elif kind == 'steer':
                self.sup.on_steer(item[1], item[2])
            elif kind == 'estop':
                self._on_estop(bool(item[1]), now)
            elif kind == 'sea_mode':
                self._on_sea_mode(str(item[1]))
            elif kind == 'command':
                _, command, params, on_done, what = item
                if not self.sup.update_link(now):
                    on_done(False, f'{what}: no vehicle (no HEARTBEAT within link_timeout)')
                    continue
                self._queue_command(command, params, self._mode_tracker(command, params, on_done), what, now)
            elif kind == 'release':
                self._release('release_service', now)
                on_done = item[1]
                on_done(True, f'released: no override, no HEARTBEAT; vehicle failsafes and RC pilot in '
                              f'charge ({self.handover.reason})')
            elif kind == 'engage':
                ok, text = self.handover.request_engage(self.sup.commands_fresh(now), self._blocker(now))
                item[1](ok, text)

    def _mode_tracker(self, command, params, on_done):
        """Remember the mode a service set successfully: it is the one re-applied after a reboot."""
        if command != CMD_DO_SET_MODE:
            return on_done
        name = next((k for k, v in ROVER_MODE_NUMBERS.items() if v == int(params[1])), '')

        def done(ok, text):
            if ok and name in ('MANUAL', 'HOLD'):
                self.desired_mode = name
            on_done(ok, text)
        return done

    def _blocker(self, now: float) -> Optional[str]:
        if self.datum_error:
            return 'datum_guard'
        if self.sup.estop:
            return 'estop'
        if not self.sup.update_link(now):
            return 'link_lost'
        return None

    def _on_estop(self, active: bool, now: float) -> None:
        self.sup.on_estop(active)
        if active and not self._estop_prev and self.sup.update_link(now):
            self.log.warning('estop: neutral, HOLD commanded')
            self._queue_command(CMD_DO_SET_MODE, [1, ROVER_MODE_NUMBERS['HOLD']],
                                self._log_result('estop HOLD'), 'estop HOLD', now)
        self._estop_prev = active

    def _log_result(self, what: str):
        def done(ok, text):
            (self.log.info if ok else self.log.error)(f'{what}: {"accepted" if ok else text}')
        return done

    def _on_sea_mode(self, value: str) -> None:
        before = self.handover.state
        self.handover.on_sea_mode(value)
        if before is Authority.ENGAGED and self.handover.state is Authority.RELEASED:
            self.log.warning('pwc/sea_mode disengaged: craft handed over (release values sent)')

    def _release(self, why: str, now: float) -> None:
        if self.handover.release(why):
            self.log.warning(f'hand-over ({why}): release values sent; no override, no HEARTBEAT from now')
        self.pilot.reset()

    def _queue_command(self, command, params, on_done, what, now) -> None:
        params = list(params) + [0.0] * (7 - len(params))
        pd = _Pending(command, params, on_done, self.p['command_retries'], what)
        self.pending.append(pd)
        self._send_long(pd, now)

    def _send_long(self, pd: _Pending, now: float) -> None:
        pd.deadline = now + self.p['command_ack_timeout']
        if self.conn is None or not self.sup.link_up:
            return
        self._send(self.conn.mav.command_long_send, self.p['target_system'], self.p['target_component'],
                   pd.command, pd.confirmation, *pd.params)
        pd.confirmation = min(255, pd.confirmation + 1)

    def _on_bytes(self, data: bytes, now: float) -> None:
        accepted = False
        for m in self.receiver.feed(data, datagram=self.is_datagram):
            accepted = True
            if is_signed_frame(bytes(m.get_msgbuf())):
                self.vehicle_signs = True
            self._dispatch(m, now)
        rc = self.receiver.counters
        rejects = sum(rc.get(k, 0) for k in ('unsigned', 'bad_signature', 'replay', 'old_stream'))
        if rejects > self._sig_rejects_seen:
            self._last_sig_reject = now
        self._sig_rejects_seen = rejects
        if accepted:
            self._last_accept = now
        source, self._datagram_source = self._datagram_source, None
        if accepted and source is not None and getattr(self.conn, 'udp_server', False):
            # the sender of a frame from the target system (signed, when signing is on)
            self.conn.clients.add(source)
            self.conn.clients_last_alive[source] = time.time()

    def _dispatch(self, m, now: float) -> None:
        t = m.get_type()
        tel = self.telemetry
        if t == 'HEARTBEAT':
            if m.type == MAV_TYPE_GCS:   # another GCS on the target system id: not the vehicle
                self.counters['gcs_heartbeats_ignored'] += 1
                return
            if self.reboot.on_heartbeat(now):
                self._on_reboot(now, 'HEARTBEAT back after a gap')
            self.sup.on_vehicle_heartbeat(now)
            tel.on_heartbeat(m)
        elif t == 'GLOBAL_POSITION_INT':
            self._boot_ms(m.time_boot_ms, now)
            if tel.on_global_position_int(m):
                self._check_datum()
                self._pos_new = True
                self._publish_if_paired(now)
        elif t == 'ATTITUDE':
            self._boot_ms(m.time_boot_ms, now)
            if tel.on_attitude(m):
                self.imu.on_attitude(m)
                self._att_new = True
                self._publish_if_paired(now)
        elif t in ('SCALED_IMU', 'HIGHRES_IMU', 'RAW_IMU'):
            sample = self.imu.on_imu(m)
            if sample is not None and self.publish_imu is not None and not self.datum_error:
                self.publish_imu(self._ros_now(), sample)
                self.counters['imu_published'] += 1
        elif t == 'VFR_HUD':
            tel.on_vfr_hud(m)
        elif t == 'GPS_RAW_INT':
            tel.on_gps_raw_int(m)
        elif t == 'SYS_STATUS':
            tel.on_sys_status(m)
        elif t == 'COMMAND_ACK':
            self._on_ack(m)
        elif t == 'PARAM_VALUE':
            self._on_param(m)
        elif t == 'RC_CHANNELS':
            self._on_rc_channels(m, now)
        elif t == 'SERVO_OUTPUT_RAW':
            self.servo_out = {i: getattr(m, f'servo{i}_raw', 0) for i in range(1, 17)}
        elif t == 'STATUSTEXT':
            self.counters['statustext'] += 1

    def _boot_ms(self, boot_ms: int, now: float) -> None:
        if self.reboot.on_boot_ms(boot_ms):
            self._on_reboot(now, 'time_boot_ms went back')

    def _on_reboot(self, now: float, why: str) -> None:
        """The vehicle restarted (or came back after a gap): streams, parameters and mode again; never arm
        unless rearm_after_reboot."""
        self.counters['vehicle_reboots_detected'] += 1
        self.log.warning(f'vehicle reboot detected ({why}): stream rates, parameters and mode applied again')
        for pd in self.pending:      # their ACKs will not come from the new boot
            if pd.on_done is not None:
                pd.on_done(False, f'{pd.what}: vehicle rebooted')
        self.pending = []
        self.params_reader.reset()
        self.cmd_cfg, self.channel_source = self.fallback_cfg, 'parameters'
        self.pilot.reset()
        self.vehicle_hears_us = False
        self._request_streams(now)
        todo = []
        if self.desired_mode and self.handover.state is not Authority.RELEASED:
            todo.append('mode')
        if self.p['rearm_after_reboot']:
            todo.append('arm')
        self._start_todo = todo
        self._start_attempts = 0
        self._next_start_action = now

    def _check_datum(self) -> None:
        if self._datum_checked:
            return
        self._datum_checked = True
        lat, lon = self.telemetry.position_lat_lon
        d = great_circle_distance(self.p['datum_lat'], self.p['datum_lon'], lat, lon)
        if d > self.p['datum_max_distance']:
            self.datum_error = (f'datum guard: vehicle fix {lat:.6f}, {lon:.6f} is {d / 1000:.1f} km from the '
                                f'datum {self.p["datum_lat"]:.6f}, {self.p["datum_lon"]:.6f} (datum_max_distance '
                                f'{self.p["datum_max_distance"] / 1000:g} km): not driving, no pwc/odom')
            self.log.error(self.datum_error)

    def _on_param(self, m) -> None:
        name = m.param_id if isinstance(m.param_id, str) else m.param_id.decode('ascii', 'replace')
        if not self.params_reader.on_param_value(name, m.param_value):
            return
        self.vehicle_hears_us = True
        self.counters['params_read'] += 1
        vals = self.params_reader.values
        steer, s_src = channel_from_params(self.fallback_cfg.steer, vals)
        thr, t_src = channel_from_params(self.fallback_cfg.throttle, vals)
        try:
            cfg = command_config(self.p, steer, thr)
        except ValueError as e:
            cfg, s_src, t_src = self.fallback_cfg, f'parameters ({e})', f'parameters ({e})'
        src = f'steer {s_src}, throttle {t_src}'
        if cfg != self.cmd_cfg or src != self.channel_source:
            self.cmd_cfg, self.channel_source = cfg, src
            self.log.info(f'channels: steer ch{cfg.steer.number} {cfg.steer.pwm_min}/{cfg.steer.pwm_trim}/'
                          f'{cfg.steer.pwm_max} dz {cfg.steer.dead_zone}, throttle ch{cfg.throttle.number} '
                          f'{cfg.throttle.pwm_min}/{cfg.throttle.pwm_trim}/{cfg.throttle.pwm_max} dz '
                          f'{cfg.throttle.dead_zone} ({src})')

    def _on_rc_channels(self, m, now: float) -> None:
        self.rc_in = {i: getattr(m, f'chan{i}_raw', 0) for i in range(1, 19)}
        if self.handover.state is not Authority.ENGAGED:
            return
        cfg = self.cmd_cfg
        trims = {cfg.steer.number: (cfg.steer.pwm_trim, cfg.steer.dead_zone),
                 cfg.throttle.number: (cfg.throttle.pwm_trim, cfg.throttle.dead_zone)}
        if self.pilot.on_rc_channels(now, self.rc_in, trims) == 'pilot':
            vals = ', '.join(f'ch{c} {self.rc_in.get(c)}' for c in trims)
            self.log.warning(f'RC pilot on the sticks ({vals}, not what we override): handing over')
            self.counters['rc_pilot_takeovers'] += 1
            self._release('rc_pilot', now)

    def _publish_if_paired(self, now: float) -> None:
        """Publish pwc/odom once a position and an attitude newer than the last odom are in.

        The flight controller samples both in the same cycle; pairing them keeps the
        attitude from lagging the position by one telemetry period.
        """
        if not (self._pos_new and self._att_new):
            return
        self._pos_new = self._att_new = False
        self.sup.on_telemetry(now)
        if self.datum_error:
            return
        stamp = self._ros_now()
        if self._last_odom_stamp is not None and abs(stamp - self._last_odom_stamp) < 1e-9:
            # the same ROS-clock instant as the last one (simulated time held at its start while the
            # stream requests are answered): no two pwc/odom with one stamp
            self.counters['odom_same_stamp_skipped'] += 1
            return
        self._last_odom_stamp = stamp
        state = self.telemetry.craft_state(stamp)
        if state is not None:
            self.publish_state(state)
            self.counters['odom_published'] += 1
        fix = self.telemetry.fix(stamp)
        if fix is not None:
            self.publish_fix(fix)

    def _on_ack(self, m) -> None:
        for pd in self.pending:
            if pd.command == m.command:
                self.pending.remove(pd)
                ok = m.result == MAV_RESULT_ACCEPTED
                self.vehicle_hears_us = True
                self.counters[f'ack_{"ok" if ok else "refused"}'] += 1
                if pd.on_done is not None:
                    pd.on_done(ok, f'{pd.what}: {"accepted" if ok else "refused, MAV_RESULT " + str(m.result)}')
                return
        self.counters['ack_unexpected'] += 1

    def _periodic(self, now: float, period: float) -> None:
        up = self.sup.update_link(now)
        if up and not self._was_up:
            self.log.info('vehicle heartbeat: link up')
            self._request_streams(now)
            if not self._ever_up:
                self._ever_up = True
                self._start_todo = (['mode'] if self.p['mode_on_start'] else []) + \
                    (['arm'] if self.p['arm_on_start'] else [])
            self._next_start_action = now
        elif self._was_up and not up:
            self.log.warning('vehicle heartbeat lost: link lost')
        self._was_up = up
        # commands at the fixed rate
        if now >= self._next_cmd:
            self._next_cmd += period
            if self._next_cmd < now:
                self._next_cmd = now + period
            if self.lockstep:     # on the nanosecond grid of /clock, so that a tick at it is >= it
                self._next_cmd = round(self._next_cmd * 1e9) * 1e-9
            self._command_cycle(now)
        # our heartbeat, 1 Hz (node clock), only while engaged and healthy
        steady = time.monotonic()
        if now >= self._next_hb:
            self._next_hb = now + 1.0
            if (self.conn is not None and self.handover.state is Authority.ENGAGED
                    and self.sup.heartbeat_allowed(now)):
                self._send(self.conn.mav.heartbeat_send, MAV_TYPE_GCS, 8, 0, 0, 4)
                self.counters['heartbeats_sent'] += 1
                self._next_poke = steady + 1.0
        if self.conn is not None and not self.sup.link_up and steady >= self._next_poke:
            # nothing heard: poke the peer (a COMMAND_LONG, which ArduPilot does not count as GCS
            # traffic) so that a udpin peer learns our address (1 Hz of the steady clock)
            self._next_poke = steady + 1.0
            self._request_streams(now, only_poke=True)
            self.counters['pokes_sent'] += 1
        # command retries; every give-up is logged
        for pd in list(self.pending):
            if now >= pd.deadline:
                if pd.retries_left > 0 and self.sup.link_up:
                    pd.retries_left -= 1
                    self.counters['command_resends'] += 1
                    self._send_long(pd, now)
                else:
                    self.pending.remove(pd)
                    self.counters['ack_timeouts'] += 1
                    self.log.warning(f'{pd.what}: no COMMAND_ACK after {self.p["command_retries"] + 1} '
                                     f'attempt(s); given up')
                    if pd.on_done is not None:
                        pd.on_done(False, f'{pd.what}: no COMMAND_ACK')
        if up:
            self._start_actions(now)
            self._param_requests(now)
        if steady >= self._next_report:
            # effect checks and the node's snapshot at 10 Hz of the steady clock: far finer than the
            # 1 s grace and the diagnostics, and cheap next to the loop's own rate
            self._next_report = steady + 0.1
            self._update_effect(now)
            self._update_snapshot(now)
        # signing timestamp: keep it tied to the wall clock, persist it
        if self.key is not None and self.conn is not None:
            s = self.conn.mav.signing
            s.timestamp = max(s.timestamp, timestamp_now(), self.receiver.verifier.timestamp)
            self.receiver.verifier.advance(s.timestamp)
            if steady >= self._next_ts_save:
                self._next_ts_save = steady + self.p['signing_timestamp_save_period']
                self._save_timestamp()

    def _command_cycle(self, now: float) -> None:
        cmd = self.sup.command(now)
        action = self.handover.step(self.sup.command_age(now), self.sup.commands_fresh(now),
                                    'datum_guard' if self.datum_error else None)
        if self.handover.take_just_engaged():
            self.sup.reset_ramp(now)
            self.log.info(f'engaged ({self.handover.reason}): overriding the craft')
            cmd = self.sup.command(now)
        if self.handover.state is Authority.RELEASED and action is Action.RELEASE \
                and self.handover.reason == 'controllers_stale':
            if self.counters['release_logged'] < self.handover.counters.get('release_controllers_stale', 0):
                self.counters['release_logged'] += 1
                self.log.warning(f'controllers silent for release_timeout ({self.p["release_timeout"]:g} s): '
                                 f'craft handed over')
        if self.conn is None or not self.sup.link_up:
            return
        if action is Action.COMMAND and cmd.forward:
            self._send_command(cmd.throttle, cmd.steer, now)
        elif action is Action.RELEASE:
            tgt_s, tgt_c = self.p['target_system'], self.p['target_component']
            self._send(self.conn.mav.rc_channels_override_send, tgt_s, tgt_c, *release_channels(self.cmd_cfg))
            self.counters['release_sent'] += 1
            self.last_channels = None

    def _send_command(self, throttle: float, steer: float, now: Optional[float] = None) -> None:
        tgt_s, tgt_c = self.p['target_system'], self.p['target_component']
        cfg = self.cmd_cfg
        ch = rc_override_channels(throttle, steer, cfg)
        if cfg.mode is CommandMode.RC_OVERRIDE:
            self._send(self.conn.mav.rc_channels_override_send, tgt_s, tgt_c, *ch)
        else:
            x, y, z, r = manual_control_axes(throttle, steer, cfg)
            self._send(self.conn.mav.manual_control_send, tgt_s, x, y, z, r, 0)
        self.last_channels = ch
        if now is not None:
            self.pilot.on_sent(now, {cfg.steer.number: ch[cfg.steer.number - 1],
                                     cfg.throttle.number: ch[cfg.throttle.number - 1]})
        self.last_sent = (throttle, steer)
        self.counters['commands_sent'] += 1

    def _request_streams(self, now: float, only_poke: bool = False) -> None:
        fast = 1e6 / self.p['telemetry_rate_hz']
        slow = 1e6 / self.p['status_rate_hz']
        eff = 1e6 / self.p['effect_rate_hz']
        imu = 1e6 / self.p['imu_rate_hz']
        wanted = ((MSG_GLOBAL_POSITION_INT, fast), (MSG_ATTITUDE, fast), (MSG_VFR_HUD, fast),
                  (MSG_GPS_RAW_INT, slow), (MSG_SYS_STATUS, slow), (MSG_RC_CHANNELS, eff),
                  (MSG_SERVO_OUTPUT_RAW, eff), (MSG_SCALED_IMU, imu))
        if only_poke:
            if self.conn is not None:
                self._send(self.conn.mav.command_long_send, self.p['target_system'],
                           self.p['target_component'], CMD_SET_MESSAGE_INTERVAL, 0, MSG_GLOBAL_POSITION_INT,
                           fast, 0, 0, 0, 0, 0)
            return
        for msg_id, interval in wanted:
            def done(ok, text, msg_id=msg_id):
                self.counters['stream_ack_ok' if ok else 'stream_ack_failed'] += 1
            self._queue_command(CMD_SET_MESSAGE_INTERVAL, [msg_id, interval], done, f'interval {msg_id}',
                                now)

    def _param_requests(self, now: float) -> None:
        ask, gave_up = self.params_reader.due(now)
        for name in ask:
            self._send(self.conn.mav.param_request_read_send, self.p['target_system'],
                       self.p['target_component'], name.encode('ascii'), -1)
            self.counters['param_requests'] += 1
        for name in gave_up:
            alias = name in GCS_SYSID_NAMES
            (self.log.info if alias else self.log.warning)(
                f'parameter {name}: no PARAM_VALUE after {self.p["param_attempts"]} request(s); given up'
                + (' (other firmware releases name it differently)' if alias else ', using the node parameter'))
        if gave_up and all(n in self.params_reader.gave_up for n in GCS_SYSID_NAMES):
            self.log.warning('the vehicle GCS sysid is unknown (no MAV_GCS_SYSID, SYSID_MYGCS)')

    def _start_actions(self, now: float) -> None:
        if not self._start_todo or now < self._next_start_action:
            return
        if any(pd.what.startswith('start') for pd in self.pending):
            return
        if self._start_attempts >= self.p['start_attempts']:
            self.log.error(f'start-up {", ".join(self._start_todo)} not accepted after {self._start_attempts} '
                           f'attempts; given up')
            self.counters['start_given_up'] += 1
            self._start_todo = []
            return
        self._start_attempts += 1
        self._next_start_action = now + self.p['start_retry_period']
        item = self._start_todo[0]

        def done(ok, text, item=item):
            if ok and item in self._start_todo:
                self._start_todo.remove(item)
                self._next_start_action = 0.0
                self.log.info(f'start-up {item} accepted')

        if item == 'mode':
            self._queue_command(CMD_DO_SET_MODE, [1, ROVER_MODE_NUMBERS[self.desired_mode or 'MANUAL']], done,
                                f'start mode {self.desired_mode}', now)
        else:
            self._queue_command(CMD_ARM, [1], done, 'start arm', now)

    def _update_effect(self, now: float) -> None:
        st = self.telemetry.status
        recent_reject = self._last_sig_reject is not None and now - self._last_sig_reject <= RECENT
        recent_accept = self._last_accept is not None and now - self._last_accept <= RECENT
        rc_status = self.pilot.status
        if self.vehicle_hears_us and rc_status != 'ignored':
            rc_status = 'match'     # the vehicle answers our requests: it does take our frames
        x = EffectInputs(
            driving=self.handover.state is Authority.ENGAGED and self.sup.failsafe is Failsafe.NONE,
            mode=st.mode_name if st.custom_mode is not None else None, armed=st.armed,
            signing_on=self.key is not None, vehicle_signs=self.vehicle_signs,
            signature_rejects=recent_reject, accepted_recently=recent_accept,
            gcs_range=gcs_sysid_range(self.params_reader.values), source_system=self.p['source_system'],
            rc_status=rc_status)
        before = set(self.effect.texts)
        errors = self.effect.update(now, x)
        for k in set(errors) - before:
            self.log.error(errors[k])

    def _save_timestamp(self) -> None:
        if self.ts_store is None:
            return
        ts = self.receiver.verifier.timestamp
        if self.conn is not None:
            ts = max(ts, self.conn.mav.signing.timestamp)
        self.ts_store.save(ts)

    def _ros_now(self) -> float:
        return self.ros_clock()

    def _update_snapshot(self, now: float) -> None:
        st = self.telemetry.status
        rc = self.receiver.counters
        seq = self.receiver.sequence
        cfg = self.cmd_cfg
        snap = {
            'link': 'up' if self.sup.link_up else 'lost',
            'failsafe': self.sup.failsafe.value,
            'authority': self.handover.state.value,
            'authority_reason': self.handover.reason,
            'heartbeat_age': self.sup.heartbeat_age(now),
            'packet_loss': seq.loss_fraction,
            'mode': st.mode_name,
            'armed': st.armed,
            'gps_fix_type': st.gps_fix_type,
            'satellites': st.satellites,
            'battery_voltage': st.battery_voltage,
            'throttle_sent': self.last_sent[0],
            'steer_sent': self.last_sent[1],
            'channels_sent': ('' if self.last_channels is None else
                              ','.join(str(v) for v in self.last_channels if v != 65535)),
            'rc_in': ','.join(f'{self.rc_in.get(c.number, 0)}' for c in (cfg.steer, cfg.throttle)),
            'servo_out': ','.join(f'{self.servo_out.get(c.number, 0)}' for c in (cfg.steer, cfg.throttle)),
            'rc_status': self.pilot.status,
            'channels': (f'steer ch{cfg.steer.number} {cfg.steer.pwm_min}/{cfg.steer.pwm_trim}/{cfg.steer.pwm_max}'
                         f' dz {cfg.steer.dead_zone}, throttle ch{cfg.throttle.number} {cfg.throttle.pwm_min}/'
                         f'{cfg.throttle.pwm_trim}/{cfg.throttle.pwm_max} dz {cfg.throttle.dead_zone}'),
            'channel_source': self.channel_source,
            'gcs_sysid': ('unknown' if gcs_sysid_range(self.params_reader.values) is None else
                          '{0}..{1} ({2})'.format(*gcs_sysid_range(self.params_reader.values))),
            'command_mode': cfg.mode.value,
            'signing': 'on' if self.key is not None else 'off',
            'vehicle_signs': self.vehicle_signs,
            'connected': self.conn is not None,
            'effect_errors': dict(self.effect.texts),
            'datum_error': self.datum_error or '',
            'counters': dict(self.counters),
            'rx_counters': dict(rc),
            'sup_counters': dict(self.sup.counters),
            'handover_counters': dict(self.handover.counters),
            'packets_received': seq.received,
            'packets_lost': seq.lost,
            'packets_out_of_order': seq.out_of_order,
        }
        with self.lock:
            self._snapshot = snap
