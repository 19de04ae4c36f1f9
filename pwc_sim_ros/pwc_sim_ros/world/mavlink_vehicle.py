"""A simulated ArduPilot-Rover-like flight controller around the plant (pure: no rclpy).

It stands in for the craft's autopilot so that the MAVLink bridge can be
tested end to end without hardware. What it imitates of ArduPilot Rover
(FRAME_CLASS 2, boat), and nothing more:

- HEARTBEAT at 1 Hz as MAV_TYPE_SURFACE_BOAT / MAV_AUTOPILOT_ARDUPILOTMEGA,
  custom_mode = the Rover mode number (MANUAL 0, HOLD 4), base_mode with
  CUSTOM_MODE_ENABLED and SAFETY_ARMED when armed.
- GLOBAL_POSITION_INT, ATTITUDE, VFR_HUD at 10 Hz, GPS_RAW_INT and SYS_STATUS
  at 1 Hz; MAV_CMD_SET_MESSAGE_INTERVAL changes a rate (answered by COMMAND_ACK).
- RC_CHANNELS_OVERRIDE and MANUAL_CONTROL (y steer, z throttle, -1000..1000
  onto the channel's min..max) accepted only from the GCS system id
  (SYSID_MYGCS, 255) and aimed at this system; each overridden channel times
  out RC_OVERRIDE_TIME (3 s) after its last override; UINT16_MAX = no change,
  0 = release (channels 1-8). With no override the channel sits at trim.
- MAV_CMD_COMPONENT_ARM_DISARM, MAV_CMD_DO_SET_MODE and SET_MODE (MANUAL, HOLD).
  Disarmed or in HOLD: no throttle, nozzle centred.
- Dead zones (RCn_DZ): channel input read as ArduPilot's
  RC_Channel::pwm_to_angle_dz_trim does (default 30 us, Rover/radio.cpp).
- GCS failsafe as Rover::gcs_failsafe_check and Rover::failsafe_trigger: a
  HEARTBEAT, RC_CHANNELS_OVERRIDE or MANUAL_CONTROL from the GCS sysid is "GCS
  seen" (GCS_Common.cpp sysid_mygcs_seen); never seen -> no failsafe; unseen
  for FS_GCS_TIMEOUT, then FS_TIMEOUT more -> overrides cleared, HOLD (unless
  already in HOLD).
- PARAM_REQUEST_READ by name -> PARAM_VALUE for RCn_MIN/TRIM/MAX/DZ/REVERSED of
  the two channels, the GCS sysid (MAV_GCS_SYSID + MAV_GCS_SYSID_HI, or
  SYSID_MYGCS as older releases name it), FS_GCS_ENABLE, FS_GCS_TIMEOUT,
  RC_OVERRIDE_TIME, INITIAL_MODE; unknown names get no answer.
- RC_CHANNELS (what the vehicle uses as RC input: the override while in force,
  else the simulated RC pilot's sticks, trim when idle; with ignore_overrides
  set, as RC_OPTIONS bit 1 or an RC_OVERRIDE_ENABLE switch, always the sticks),
  SERVO_OUTPUT_RAW (SERVOn 1000/1500/2000) and SCALED_IMU (specific force of
  the plant, mG, FRD; gyro mrad/s) when requested by SET_MESSAGE_INTERVAL.
- A reboot (test hook): silent for a while, then time_boot_ms from 0, mode
  INITIAL_MODE, disarmed (or armed with arm_on_start), default stream rates, no
  overrides, GCS never seen.
- MAVLink 2 signing when a key is given (pymavlink's implementation, not the
  bridge's, so the bridge is checked against an independent one; with the
  signature verified before the stream timestamp is recorded, as the MAVLink C
  library that ArduPilot runs does): unsigned and wrongly signed (or replayed)
  packets are dropped and counted; RADIO_STATUS may be unsigned.

Actuators: throttle = the throttle channel's fraction above trim (no reverse
on the jet craft), nozzle (model sign, + = starboard) = steering fraction
times steer_limit. Positions come from the plant state through
pwc_msgs_py.geodesy about the datum; velocities are the plant's body
velocities rotated into NED.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from pwc_msgs_py.frames import steer_model_to_topic
from pwc_msgs_py.geodesy import LocalTangentPlane

MODE_MANUAL = 0
MODE_HOLD = 4
SUPPORTED_MODES = {MODE_MANUAL: 'MANUAL', MODE_HOLD: 'HOLD'}
MSG_ID_RADIO_STATUS = 109
DEFAULT_INTERVALS = {                      # s; inf = not sent until requested
    mavlink2.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
    mavlink2.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 0.1,
    mavlink2.MAVLINK_MSG_ID_ATTITUDE: 0.1,
    mavlink2.MAVLINK_MSG_ID_VFR_HUD: 0.1,
    mavlink2.MAVLINK_MSG_ID_GPS_RAW_INT: 1.0,
    mavlink2.MAVLINK_MSG_ID_SYS_STATUS: 1.0,
    mavlink2.MAVLINK_MSG_ID_RC_CHANNELS: math.inf,
    mavlink2.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW: math.inf,
    mavlink2.MAVLINK_MSG_ID_SCALED_IMU: math.inf,
}
GRAVITY_MSS = 9.80665      # m/s^2, ArduPilot's GRAVITY_MSS
#: s: a message is due at its send time less this (the send times add up intervals in floating point, so
#: 0.02 s steps reach 0.06000000000000001 where a lockstep tick is at 0.06; 1 ns is the resolution of /clock)
SEND_TIME_TOLERANCE = 1e-9


@dataclass(frozen=True)
class RcChannel:
    """RCn_MIN / RCn_TRIM / RCn_MAX / RCn_REVERSED of the simulated flight controller."""

    number: int
    pwm_min: int = 1000
    pwm_trim: int = 1500
    pwm_max: int = 2000
    reversed: bool = False
    dead_zone: int = 30          # RCn_DZ, us (Rover's default)

    def fraction(self, pwm: int) -> float:
        """RC_Channel::pwm_to_angle_dz_trim / high_in: the dead zone about trim reads as 0."""
        hi, lo = self.pwm_trim + self.dead_zone, self.pwm_trim - self.dead_zone
        p = max(self.pwm_min, min(self.pwm_max, pwm))
        if p > hi and self.pwm_max != hi:
            f = (p - hi) / (self.pwm_max - hi)
        elif p < lo and lo != self.pwm_min:
            f = (p - lo) / (lo - self.pwm_min)
        else:
            f = 0.0
        return -f if self.reversed else f

    def pwm_from_axis(self, value: int) -> int:
        """GCS_MAVLINK::manual_override with offset 1000, scaler 2000."""
        return int(self.pwm_min + (self.pwm_max - self.pwm_min) * (value + 1000) / 2000)


@dataclass(frozen=True)
class VehicleConfig:
    system_id: int = 1
    component_id: int = 1
    gcs_system_id: int = 255
    steer: RcChannel = RcChannel(1)
    throttle: RcChannel = RcChannel(3)
    override_timeout: float = 3.0        # RC_OVERRIDE_TIME, s
    arm_on_start: bool = False
    arming_delay: float = 0.0            # s after start before arming is allowed
    max_steps_per_update: int = 200
    fs_gcs_enable: bool = True           # FS_GCS_ENABLE (the craft's setup, docs/ardupilot.md)
    fs_gcs_timeout: float = 5.0          # FS_GCS_TIMEOUT, s (Rover default)
    fs_timeout: float = 1.5              # FS_TIMEOUT, s (Rover default)
    initial_mode: int = MODE_MANUAL      # INITIAL_MODE
    gcs_sysid_param: str = 'MAV_GCS_SYSID'   # or 'SYSID_MYGCS' (older ArduPilot)


class _MAVLink(mavlink2.MAVLink):
    """pymavlink's MAVLink with the signature checked before the stream timestamp is recorded.

    pymavlink's check_signature stores a stream's timestamp before it verifies the
    signature, so a forged packet with a future timestamp would lock the genuine GCS
    out. The MAVLink C library (what ArduPilot runs) verifies first; so do we.
    """

    def check_signature(self, msgbuf, srcSystem, srcComponent):
        import hashlib
        import hmac
        s = self.signing
        h = hashlib.sha256(s.secret_key + bytes(msgbuf[:-6])).digest()[:6]
        if not hmac.compare_digest(h, bytes(msgbuf[-6:])):
            return False
        link_id = msgbuf[-13]
        timestamp = int.from_bytes(bytes(msgbuf[-12:-6]), 'little')
        key = (link_id, srcSystem, srcComponent)
        last = s.stream_timestamps.get(key)
        if last is not None and timestamp <= last:
            return False
        if last is None and timestamp + 6000 * 1000 < s.timestamp:
            return False
        s.stream_timestamps[key] = timestamp
        s.timestamp = max(s.timestamp, timestamp)
        return True


class _Sink:
    """pymavlink's 'file': collects the bytes to send."""

    def __init__(self):
        self.buf = bytearray()

    def write(self, data):
        self.buf.extend(data)


class Counters(dict):
    def count(self, key: str, n: int = 1) -> None:
        self[key] = self.get(key, 0) + n


class SimulatedRover:
    """The flight controller. receive(bytes, now) -> None; update(now, sim_time) -> bytes to send.

    craft: plant_setup.SimulatedCraft (or anything with step(throttle, steer_model),
    dt, time, steer_limit and plant.eta / plant.nu of shape (1, 6), NED/FRD).
    now: the controller's own clock (monotonic seconds), for rates and timeouts.
    """

    def __init__(self, craft, datum_lat: float, datum_lon: float, config: VehicleConfig = VehicleConfig(),
                 signing_key: Optional[bytes] = None, link_id: int = 0, start_time: float = 0.0,
                 signing_timestamp: Optional[int] = None):
        self.craft = craft
        self.cfg = config
        self.plane = LocalTangentPlane(datum_lat, datum_lon)
        self._sink = _Sink()
        self.mav = _MAVLink(self._sink, config.system_id, config.component_id)
        self.mav.robust_parsing = True
        self.signing = signing_key is not None
        if signing_key is not None:
            if len(signing_key) != 32:
                raise ValueError('signing key must be 32 bytes')
            s = self.mav.signing
            s.secret_key = bytes(signing_key)
            s.sign_outgoing = True
            s.allow_unsigned_callback = lambda _mav, msg_id: msg_id == MSG_ID_RADIO_STATUS
            s.link_id = link_id
            if signing_timestamp is None:
                import time as _time
                signing_timestamp = int((max(_time.time(), 1420070400) - 1420070400) * 100_000)
            s.timestamp = signing_timestamp
        self.counters = Counters()
        self.start_time = start_time
        self.armed = bool(config.arm_on_start)
        self.intervals: Dict[int, float] = dict(DEFAULT_INTERVALS)
        self._next_send: Dict[int, float] = {k: start_time for k in self.intervals}
        self.overrides: Dict[int, Tuple[int, float]] = {}     # channel -> (pwm, time)
        self._expired_counted: Dict[int, bool] = {}
        self.last_gcs_heartbeat: Optional[float] = None   # last "GCS seen" (any message ArduPilot counts)
        self.fs_gcs_since: Optional[float] = None
        self.fs_gcs_triggered = False
        self.mode = config.initial_mode
        self.pilot_sticks: Dict[int, int] = {}
        self.ignore_overrides = False
        self.off_until: Optional[float] = None
        self.reboots = 0
        self._v_ned_prev: Optional[Tuple[float, float, float]] = None
        self._acc_ned = (0.0, 0.0, 0.0)
        self.muted = False
        self.control_log: List[Tuple[float, str, int, int]] = []   # (now, kind, steer value, throttle value)
        self.control_log_max = 10000
        self.throttle = 0.0
        self.steer_model = 0.0

    # -- receiving ---------------------------------------------------------------------
    def receive(self, data: bytes, now: float) -> None:
        if not data:
            return
        if self.off_until is not None and now < self.off_until:
            self.counters.count('bytes_while_rebooting', len(data))
            return
        s = self.mav.signing
        before = (s.badsig_count, s.reject_count)
        try:
            msgs = self.mav.parse_buffer(bytes(data)) or []
        except Exception:
            self.counters.count('parse_errors')
            self.mav.buf = bytearray()
            self.mav.buf_index = 0
            msgs = []
        for m in msgs:
            try:
                self._handle(m, now)
            except Exception:
                self.counters.count('handler_errors')
        bad_sig = s.badsig_count - before[0]
        unsigned = s.reject_count - before[1] - bad_sig
        if bad_sig > 0:
            self.counters.count('rejected_bad_signature', bad_sig)
        if unsigned > 0:
            self.counters.count('rejected_unsigned', unsigned)

    def _handle(self, m, now: float) -> None:
        c = self.counters
        if isinstance(m, mavlink2.MAVLink_bad_data):
            reason = str(getattr(m, 'reason', ''))
            c.count('signing_rejections' if 'signature' in reason else
                    'garbage' if 'prefix' in reason else 'bad_crc' if 'CRC' in reason else 'bad_frame')
            return
        if isinstance(m, mavlink2.MAVLink_unknown):
            c.count('unknown_msgid')
            return
        mid = m.get_msgId()
        sysid = m.get_srcSystem()
        if mid == mavlink2.MAVLINK_MSG_ID_HEARTBEAT:
            if sysid == self.cfg.gcs_system_id:
                self._gcs_seen(now)
            return
        if mid == mavlink2.MAVLINK_MSG_ID_PARAM_REQUEST_READ:
            if m.target_system == self.cfg.system_id:
                self._param_read(m)
            return
        if mid == mavlink2.MAVLINK_MSG_ID_RC_CHANNELS_OVERRIDE:
            if not self._control_allowed(sysid, m.target_system, 'rc_override'):
                return
            values = [getattr(m, f'chan{i}_raw') for i in range(1, 19)]
            for i, v in enumerate(values):
                ch = i + 1
                if i < 8:
                    if v == 65535:
                        continue
                    if v == 0:
                        self.overrides.pop(ch, None)
                        continue
                else:
                    if v in (0, 65535):
                        continue
                    if v == 65534:
                        self.overrides.pop(ch, None)
                        continue
                self.overrides[ch] = (int(v), now)
                self._expired_counted[ch] = False
            self._gcs_seen(now)
            self._log(now, 'rc_override', values[self.cfg.steer.number - 1],
                      values[self.cfg.throttle.number - 1])
            c.count('rc_override_accepted')
            return
        if mid == mavlink2.MAVLINK_MSG_ID_MANUAL_CONTROL:
            if not self._control_allowed(sysid, m.target, 'manual_control'):
                return
            for ch, v in ((self.cfg.steer, m.y), (self.cfg.throttle, m.z)):
                if v == 32767:
                    self.overrides.pop(ch.number, None)
                else:
                    self.overrides[ch.number] = (ch.pwm_from_axis(max(-1000, min(1000, v))), now)
                    self._expired_counted[ch.number] = False
            self._gcs_seen(now)     # ArduPilot counts it as a GCS heartbeat
            self._log(now, 'manual_control', m.y, m.z)
            c.count('manual_control_accepted')
            return
        if mid == mavlink2.MAVLINK_MSG_ID_COMMAND_LONG:
            if m.target_system not in (0, self.cfg.system_id):
                c.count('command_wrong_target')
                return
            self._command_long(m, now)
            return
        if mid == mavlink2.MAVLINK_MSG_ID_SET_MODE:
            if m.target_system != self.cfg.system_id:
                return
            ok = self._set_mode(m.custom_mode) if m.base_mode & 1 else False
            self.mav.command_ack_send(mavlink2.MAVLINK_MSG_ID_SET_MODE,
                                      mavlink2.MAV_RESULT_ACCEPTED if ok else mavlink2.MAV_RESULT_DENIED)
            return
        c.count('ignored_messages')

    def _gcs_seen(self, now: float) -> None:
        self.last_gcs_heartbeat = now
        if self.fs_gcs_since is not None:
            self.fs_gcs_since = None
            self.fs_gcs_triggered = False
            self.counters.count('fs_gcs_cleared')

    def params(self) -> Dict[str, float]:
        """The parameters PARAM_REQUEST_READ answers (module docstring)."""
        out: Dict[str, float] = {}
        for ch in (self.cfg.steer, self.cfg.throttle):
            n = ch.number
            out.update({f'RC{n}_MIN': ch.pwm_min, f'RC{n}_TRIM': ch.pwm_trim, f'RC{n}_MAX': ch.pwm_max,
                        f'RC{n}_DZ': ch.dead_zone, f'RC{n}_REVERSED': 1 if ch.reversed else 0})
        if self.cfg.gcs_sysid_param == 'SYSID_MYGCS':
            out['SYSID_MYGCS'] = self.cfg.gcs_system_id
        else:
            out['MAV_GCS_SYSID'] = self.cfg.gcs_system_id
            out['MAV_GCS_SYSID_HI'] = 0
        out.update({'FS_GCS_ENABLE': 1 if self.cfg.fs_gcs_enable else 0, 'FS_GCS_TIMEOUT': self.cfg.fs_gcs_timeout,
                    'FS_TIMEOUT': self.cfg.fs_timeout, 'RC_OVERRIDE_TIME': self.cfg.override_timeout,
                    'INITIAL_MODE': self.cfg.initial_mode})
        return out

    def _param_read(self, m) -> None:
        name = m.param_id if isinstance(m.param_id, str) else m.param_id.decode('ascii', 'replace')
        name = name.rstrip('\x00')
        table = self.params()
        names = sorted(table)
        if name not in table:
            self.counters.count('param_unknown')
            return
        self.counters.count('param_reads')
        self.mav.param_value_send(name.encode('ascii'), float(table[name]), mavlink2.MAV_PARAM_TYPE_REAL32,
                                  len(names), names.index(name))

    def reboot(self, now: float, duration: float) -> None:
        """Simulated restart (test hook): silent for duration, then a fresh boot (module docstring)."""
        self.reboots += 1
        self.counters.count('reboots')
        self.off_until = now + duration
        self.start_time = now + duration
        self.armed = bool(self.cfg.arm_on_start)
        self.mode = self.cfg.initial_mode
        self.intervals = dict(DEFAULT_INTERVALS)
        self._next_send = {k: self.start_time for k in self.intervals}
        self.overrides.clear()
        self.last_gcs_heartbeat = None
        self.fs_gcs_since = None
        self.fs_gcs_triggered = False

    def _failsafe(self, now: float) -> None:
        """Rover::gcs_failsafe_check + failsafe_trigger (GCS event, FS_ACTION Hold)."""
        cfg = self.cfg
        if not cfg.fs_gcs_enable or self.last_gcs_heartbeat is None:
            return
        if now - self.last_gcs_heartbeat < cfg.fs_gcs_timeout:
            return
        if self.fs_gcs_since is None:
            self.fs_gcs_since = now
            self.counters.count('fs_gcs_events')
        if (not self.fs_gcs_triggered and now - self.fs_gcs_since > cfg.fs_timeout
                and self.mode != MODE_HOLD):
            self.fs_gcs_triggered = True
            self.overrides.clear()
            self.mode = MODE_HOLD
            self.counters.count('fs_gcs_triggered')
            self.mav.statustext_send(mavlink2.MAV_SEVERITY_WARNING, b'GCS Failsafe')

    def _control_allowed(self, sysid: int, target: int, kind: str) -> bool:
        if sysid != self.cfg.gcs_system_id:
            self.counters.count(f'{kind}_wrong_sysid')
            return False
        if target != self.cfg.system_id:
            self.counters.count(f'{kind}_wrong_target')
            return False
        return True

    def _log(self, now, kind, steer_value, throttle_value):
        if len(self.control_log) < self.control_log_max:
            self.control_log.append((now, kind, int(steer_value), int(throttle_value)))

    def _command_long(self, m, now: float) -> None:
        cmd = m.command
        result = mavlink2.MAV_RESULT_UNSUPPORTED
        if cmd == mavlink2.MAV_CMD_SET_MESSAGE_INTERVAL:
            mid = int(m.param1)
            interval_us = m.param2
            if mid in DEFAULT_INTERVALS:
                if interval_us == 0:
                    self.intervals[mid] = DEFAULT_INTERVALS[mid]
                elif interval_us < 0:
                    self.intervals[mid] = math.inf
                else:
                    self.intervals[mid] = max(0.01, interval_us * 1e-6)
                self._next_send[mid] = now
                result = mavlink2.MAV_RESULT_ACCEPTED
            else:
                result = mavlink2.MAV_RESULT_DENIED
        elif cmd == mavlink2.MAV_CMD_COMPONENT_ARM_DISARM:
            if m.param1 == 1.0:
                if now - self.start_time < self.cfg.arming_delay:
                    result = mavlink2.MAV_RESULT_TEMPORARILY_REJECTED
                else:
                    self.armed = True
                    result = mavlink2.MAV_RESULT_ACCEPTED
            elif m.param1 == 0.0:
                self.armed = False
                result = mavlink2.MAV_RESULT_ACCEPTED
            else:
                result = mavlink2.MAV_RESULT_DENIED
        elif cmd == mavlink2.MAV_CMD_DO_SET_MODE:
            ok = int(m.param1) & 1 and self._set_mode(int(m.param2))
            result = mavlink2.MAV_RESULT_ACCEPTED if ok else mavlink2.MAV_RESULT_DENIED
        self.counters.count('commands')
        self.mav.command_ack_send(cmd, result, 0, 0, m.get_srcSystem(), m.get_srcComponent())

    def _set_mode(self, custom_mode: int) -> bool:
        if custom_mode in SUPPORTED_MODES:
            self.mode = custom_mode
            return True
        return False

    # -- actuators ---------------------------------------------------------------------
    def channel_pwm(self, ch: RcChannel, now: float) -> int:
        """The channel's input as RC_Channel::update takes it: override in force, else the RC sticks."""
        stick = self.pilot_sticks.get(ch.number, ch.pwm_trim)
        if self.ignore_overrides:
            return stick
        ov = self.overrides.get(ch.number)
        if ov is None:
            return stick
        if now - ov[1] > self.cfg.override_timeout:
            if not self._expired_counted.get(ch.number):
                self.counters.count('override_timeouts')
                self._expired_counted[ch.number] = True
            return stick
        return ov[0]

    def override_active(self, now: float) -> bool:
        return any(now - t <= self.cfg.override_timeout for _, t in self.overrides.values())

    def actuator_commands(self, now: float) -> Tuple[float, float]:
        """(throttle [0, 1], nozzle angle, model sign (+ = starboard), rad)."""
        if not self.armed or self.mode != MODE_MANUAL:
            return 0.0, 0.0
        throttle = max(0.0, self.cfg.throttle.fraction(self.channel_pwm(self.cfg.throttle, now)))
        steer = self.cfg.steer.fraction(self.channel_pwm(self.cfg.steer, now)) * self.craft.steer_limit
        return throttle, steer

    @property
    def steer_topic(self) -> float:
        """The applied nozzle angle in the topic sign (+ = port)."""
        return float(steer_model_to_topic(self.steer_model))

    # -- time --------------------------------------------------------------------------
    def update(self, now: float, sim_time: Optional[float] = None) -> bytes:
        """Step the plant to sim_time (default: now - start_time), emit due telemetry; return the bytes."""
        target = (now - self.start_time) if sim_time is None else sim_time
        booting = self.off_until is not None and now < self.off_until
        if not booting:
            self._failsafe(now)
        self.throttle, self.steer_model = (0.0, 0.0) if booting else self.actuator_commands(now)
        dt = self.craft.dt
        n = 0
        while self.craft.time + 0.5 * dt <= target and n < self.cfg.max_steps_per_update:
            self.craft.step(self.throttle, self.steer_model)
            self._track_acceleration(dt)
            n += 1
        if n >= self.cfg.max_steps_per_update:
            self.counters.count('overruns')
        if booting:
            self._sink.buf.clear()
            return b''
        self._telemetry(now)
        return self.take_output()

    def _track_acceleration(self, dt: float) -> None:
        """NED acceleration of the plant from its velocity change over one step (for SCALED_IMU)."""
        eta = [float(v) for v in self.craft.plant.eta[0]]
        nu = [float(v) for v in self.craft.plant.nu[0]]
        v = _frd_to_ned(nu[0], nu[1], nu[2], eta[3], eta[4], eta[5])
        if self._v_ned_prev is not None and dt > 0.0:
            self._acc_ned = tuple((a - b) / dt for a, b in zip(v, self._v_ned_prev))
        self._v_ned_prev = v

    def specific_force_frd(self) -> Tuple[float, float, float]:
        """What an accelerometer on the craft reads, m/s^2 in FRD: R_nb^T (a_ned - g_ned), g_ned = (0, 0, g)."""
        eta = [float(v) for v in self.craft.plant.eta[0]]
        an, ae, ad = self._acc_ned
        f = (an, ae, ad - GRAVITY_MSS)
        roll, pitch, yaw = eta[3], eta[4], eta[5]
        cr, sr = math.cos(roll), math.sin(roll)
        cp, sp = math.cos(pitch), math.sin(pitch)
        cy, sy = math.cos(yaw), math.sin(yaw)
        r = ((cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * cr * sp),
             (sy * cp, cy * cr + sr * sp * sy, -cy * sr + sp * sy * cr),
             (-sp, cp * sr, cp * cr))
        return tuple(r[0][i] * f[0] + r[1][i] * f[1] + r[2][i] * f[2] for i in range(3))

    def servo_outputs(self, now: float) -> Tuple[int, int]:
        """SERVOn (1000/1500/2000) of steering and throttle: the output fractions the plant gets."""
        steer_f = self.steer_model / self.craft.steer_limit if self.craft.steer_limit else 0.0
        return int(round(1500 + 500 * max(-1.0, min(1.0, steer_f)))), int(round(1500 + 500 * self.throttle))

    def take_output(self) -> bytes:
        out = bytes(self._sink.buf)
        self._sink.buf.clear()
        if self.muted:
            if out:
                self.counters.count('muted_bytes', len(out))
            return b''
        return out

    def _telemetry(self, now: float) -> None:
        for mid, interval in self.intervals.items():
            if not math.isfinite(interval) or now + SEND_TIME_TOLERANCE < self._next_send[mid]:
                continue
            nxt = self._next_send[mid] + interval
            self._next_send[mid] = nxt if nxt > now else now + interval
            self._send(mid, now)

    def _send(self, mid: int, now: float) -> None:
        eta = [float(v) for v in self.craft.plant.eta[0]]
        nu = [float(v) for v in self.craft.plant.nu[0]]
        boot_ms = int(max(0.0, now - self.start_time) * 1000) & 0xFFFFFFFF
        north, east, down, roll, pitch, yaw = eta
        if mid == mavlink2.MAVLINK_MSG_ID_HEARTBEAT:
            base = mavlink2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            if self.armed:
                base |= mavlink2.MAV_MODE_FLAG_SAFETY_ARMED
            if self.mode == MODE_MANUAL:
                base |= mavlink2.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
            state = mavlink2.MAV_STATE_ACTIVE if self.armed else mavlink2.MAV_STATE_STANDBY
            self.mav.heartbeat_send(mavlink2.MAV_TYPE_SURFACE_BOAT, mavlink2.MAV_AUTOPILOT_ARDUPILOTMEGA,
                                    base, self.mode, state)
            return
        lat, lon, alt = self.plane.to_geodetic(east, north, -down)
        vn, ve, vd = _frd_to_ned(nu[0], nu[1], nu[2], roll, pitch, yaw)
        hdg_deg = math.degrees(yaw) % 360.0
        if mid == mavlink2.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            self.mav.global_position_int_send(boot_ms, _i32(lat * 1e7), _i32(lon * 1e7), _i32(alt * 1000),
                                              _i32(alt * 1000), _i16(vn * 100), _i16(ve * 100),
                                              _i16(vd * 100),
                                              int(round(hdg_deg * 100)) % 36000)
        elif mid == mavlink2.MAVLINK_MSG_ID_ATTITUDE:
            self.mav.attitude_send(boot_ms, roll, pitch, math.atan2(math.sin(yaw), math.cos(yaw)),
                                   nu[3], nu[4], nu[5])
        elif mid == mavlink2.MAVLINK_MSG_ID_VFR_HUD:
            gs = math.hypot(vn, ve)
            self.mav.vfr_hud_send(gs, gs, int(round(hdg_deg)) % 360, int(round(self.throttle * 100)), alt,
                                  -vd)
        elif mid == mavlink2.MAVLINK_MSG_ID_GPS_RAW_INT:
            cog = math.degrees(math.atan2(ve, vn)) % 360.0
            self.mav.gps_raw_int_send(int(now * 1e6) & 0xFFFFFFFFFFFFFFFF, 3, _i32(lat * 1e7),
                                      _i32(lon * 1e7),
                                      _i32(alt * 1000), 80, 120, int(min(65534, math.hypot(vn, ve) * 100)),
                                      int(round(cog * 100)) % 36000, 14, 0, 500, 800, 100, 0, 0)
        elif mid == mavlink2.MAVLINK_MSG_ID_RC_CHANNELS:
            vals = []
            for ch in range(1, 19):
                rc = (self.cfg.steer if ch == self.cfg.steer.number else
                      self.cfg.throttle if ch == self.cfg.throttle.number else None)
                if rc is not None:
                    vals.append(self.channel_pwm(rc, now))
                elif ch <= 8:
                    vals.append(self.overrides.get(ch, (self.pilot_sticks.get(ch, 1500), 0))[0])
                else:
                    vals.append(0)
            self.mav.rc_channels_send(boot_ms, 8, *vals, 255)
        elif mid == mavlink2.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW:
            servo = [0] * 16
            s1, s3 = self.servo_outputs(now)
            servo[self.cfg.steer.number - 1] = s1
            servo[self.cfg.throttle.number - 1] = s3
            self.mav.servo_output_raw_send(int(boot_ms * 1000) & 0xFFFFFFFF, 0, *servo)
        elif mid == mavlink2.MAVLINK_MSG_ID_SCALED_IMU:
            fx, fy, fz = self.specific_force_frd()
            mg = 1000.0 / GRAVITY_MSS
            self.mav.scaled_imu_send(boot_ms, _i16(fx * mg), _i16(fy * mg), _i16(fz * mg),
                                     _i16(nu[3] * 1000), _i16(nu[4] * 1000), _i16(nu[5] * 1000), 0, 0, 0, 0)
        elif mid == mavlink2.MAVLINK_MSG_ID_SYS_STATUS:
            self.mav.sys_status_send(0, 0, 0, 100, 12600, 500, 90, 0, 0, 0, 0, 0, 0)


def _frd_to_ned(u, v, w, roll, pitch, yaw):
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    vn = cy * cp * u + (-sy * cr + cy * sp * sr) * v + (sy * sr + cy * cr * sp) * w
    ve = sy * cp * u + (cy * cr + sr * sp * sy) * v + (-cy * sr + sp * sy * cr) * w
    vd = -sp * u + cp * sr * v + cp * cr * w
    return vn, ve, vd


def _i32(x: float) -> int:
    return max(-2 ** 31, min(2 ** 31 - 1, int(round(x))))


def _i16(x: float) -> int:
    return max(-32768, min(32767, int(round(x))))
