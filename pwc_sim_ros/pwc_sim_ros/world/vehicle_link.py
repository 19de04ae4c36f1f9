"""The simulated craft behind its MAVLink endpoint, as the node `mavlink_vehicle` runs it:
the flight controller's parameters (VEHICLE_SPECS, vehicle_setup), the pymavlink connection
(open_connection, read_connection, drain_connection) and one step of the I/O thread, or in
lockstep one tick of the clock master (VehicleLoop).

No rclpy: the node hands VehicleLoop its publishers as callbacks. Times: the flight
controller's clock is simulated time [s]; the wall clock is time.monotonic() [s].
"""
from __future__ import annotations

import os

os.environ['MAVLINK20'] = '1'   # before pymavlink is imported

import select  # noqa: E402
import time  # noqa: E402
from typing import Callable, Dict, List, Optional, Tuple  # noqa: E402

from pwc_msgs_py.params import ParameterError, ParamSpec  # noqa: E402

from pwc_autopilot_ros.mavlink.signing import SigningKeyError, load_key  # noqa: E402

from pwc_sim_ros.world.mavlink_vehicle import RcChannel, VehicleConfig  # noqa: E402

#: INITIAL_MODE -> Rover mode number (ArduPilot Rover: MANUAL 0, HOLD 4).
MODE_NUMBERS = {'MANUAL': 0, 'HOLD': 4}

#: control_log entries kept before the log is cleared (the node publishes each once).
CONTROL_LOG_KEEP = 5000

VEHICLE_SPECS = (
    ParamSpec('url', 'udpout:127.0.0.1:14550', 'pymavlink connection string of the vehicle end',
              dynamic=False),
    ParamSpec('baud', 115200, 'serial baud rate (serial URLs only)', 'bit/s', min=1200, max=4000000,
              dynamic=False),
    ParamSpec('signing_key_file', '', 'path to the 32-byte MAVLink 2 signing key; empty = signing off',
              dynamic=False),
    ParamSpec('signing_link_id', 0, 'signing link id of the vehicle', min=0, max=255, dynamic=False),
    ParamSpec('system_id', 1, 'SYSID_THISMAV', min=1, max=255, dynamic=False),
    ParamSpec('component_id', 1, 'component id (MAV_COMP_ID_AUTOPILOT1)', min=1, max=255, dynamic=False),
    ParamSpec('gcs_system_id', 255, 'SYSID_MYGCS: control is accepted only from this system', min=1, max=255,
              dynamic=False),
    ParamSpec('override_timeout', 3.0, 'RC_OVERRIDE_TIME: an override lapses this long after its last update',
              's', min=0.1, max=120.0, dynamic=False),
    ParamSpec('arm_on_start', False, 'start armed', dynamic=False),
    ParamSpec('arming_delay', 0.0, 'arming is refused for this long after start (ArduPilot needs ~25 s)', 's',
              min=0.0, max=120.0, dynamic=False),
    ParamSpec('fs_gcs_enable', True, 'FS_GCS_ENABLE: GCS failsafe (HOLD) when the GCS goes silent',
              dynamic=False),
    ParamSpec('fs_gcs_timeout', 5.0, 'FS_GCS_TIMEOUT: GCS silent this long -> failsafe event', 's', min=0.1,
              max=120.0, dynamic=False),
    ParamSpec('fs_timeout', 1.5, 'FS_TIMEOUT: a failsafe event lasting this long triggers the action (HOLD)',
              's', min=0.0, max=60.0, dynamic=False),
    ParamSpec('initial_mode', 'MANUAL', 'INITIAL_MODE: mode at boot', choices=('MANUAL', 'HOLD'),
              dynamic=False),
    ParamSpec('gcs_sysid_param', 'MAV_GCS_SYSID', 'name of the GCS sysid parameter (SYSID_MYGCS in older '
              'ArduPilot releases)', choices=('MAV_GCS_SYSID', 'SYSID_MYGCS'), dynamic=False),
    ParamSpec('reboot_duration', 2.0, 'a simulated reboot keeps the vehicle silent this long', 's', min=0.1,
              max=60.0, dynamic=False),
    ParamSpec('steer_channel', 1, 'RCMAP_ROLL', min=1, max=18, dynamic=False),
    ParamSpec('throttle_channel', 3, 'RCMAP_THROTTLE', min=1, max=18, dynamic=False),
    ParamSpec('steer_pwm_min', 1000, 'RCn_MIN of steering', 'us', min=800, max=2200, dynamic=False),
    ParamSpec('steer_pwm_trim', 1500, 'RCn_TRIM of steering', 'us', min=800, max=2200, dynamic=False),
    ParamSpec('steer_pwm_max', 2000, 'RCn_MAX of steering', 'us', min=800, max=2200, dynamic=False),
    ParamSpec('steer_reversed', False, 'RCn_REVERSED of steering', dynamic=False),
    ParamSpec('steer_pwm_dz', 30, 'RCn_DZ of steering (Rover default, Rover/radio.cpp)', 'us', min=0, max=200,
              dynamic=False),
    ParamSpec('throttle_pwm_min', 1000, 'RCn_MIN of throttle', 'us', min=800, max=2200, dynamic=False),
    ParamSpec('throttle_pwm_trim', 1500, 'RCn_TRIM of throttle', 'us', min=800, max=2200, dynamic=False),
    ParamSpec('throttle_pwm_max', 2000, 'RCn_MAX of throttle', 'us', min=800, max=2200, dynamic=False),
    ParamSpec('throttle_reversed', False, 'RCn_REVERSED of throttle', dynamic=False),
    ParamSpec('throttle_pwm_dz', 30, 'RCn_DZ of throttle (Rover default, Rover/radio.cpp)', 'us', min=0,
              max=200, dynamic=False),
    ParamSpec('truth_rate', 20.0, 'rate of sim/truth/odom and sim/mavlink/actuators', 'Hz', min=1.0,
              max=100.0,
              dynamic=False),
    ParamSpec('sea_truth_rate', 50.0, 'rate of pwc/jet_ventilated and sea/wave_phase, simulated time (the '
              "plant's publish_rate)", 'Hz', min=1.0, max=200.0, dynamic=False),
    ParamSpec('io_period', 0.005, 'longest wait of the I/O thread for incoming bytes between plant steps (in '
              'lockstep: the period of the steady timer that checks the real-time-factor ceiling and late '
              'participants)',
              's (wall)', min=0.001, max=0.05, dynamic=False),
)


def _channel(p: Dict[str, object], ch: str) -> RcChannel:
    return RcChannel(p[f'{ch}_channel'], p[f'{ch}_pwm_min'], p[f'{ch}_pwm_trim'], p[f'{ch}_pwm_max'],
                     p[f'{ch}_reversed'], p[f'{ch}_pwm_dz'])


def vehicle_setup(p: Dict[str, object]) -> Tuple[VehicleConfig, Optional[bytes]]:
    """(the flight controller's configuration, the signing key or None) from the node's values;
    ParameterError names the first parameter refused (channels that coincide, PWM not
    min < trim < max, an unreadable key file, a dead zone as wide as half the range)."""
    if p['steer_channel'] == p['throttle_channel']:
        raise ParameterError('throttle_channel', 'must differ from steer_channel')
    for ch in ('steer', 'throttle'):
        if not p[f'{ch}_pwm_min'] < p[f'{ch}_pwm_trim'] < p[f'{ch}_pwm_max']:
            raise ParameterError(f'{ch}_pwm_trim', 'need min < trim < max')
    key = None
    if p['signing_key_file']:
        try:
            key = load_key(p['signing_key_file'])
        except SigningKeyError as e:
            raise ParameterError('signing_key_file', str(e)) from None
    for ch in ('steer', 'throttle'):
        dz = p[f'{ch}_pwm_dz']
        if dz >= min(p[f'{ch}_pwm_max'] - p[f'{ch}_pwm_trim'], p[f'{ch}_pwm_trim'] - p[f'{ch}_pwm_min']):
            raise ParameterError(f'{ch}_pwm_dz', 'must be smaller than both halves of min..max')
    cfg = VehicleConfig(
        system_id=p['system_id'], component_id=p['component_id'], gcs_system_id=p['gcs_system_id'],
        steer=_channel(p, 'steer'), throttle=_channel(p, 'throttle'),
        override_timeout=p['override_timeout'], arm_on_start=p['arm_on_start'],
        arming_delay=p['arming_delay'], fs_gcs_enable=p['fs_gcs_enable'],
        fs_gcs_timeout=p['fs_gcs_timeout'], fs_timeout=p['fs_timeout'],
        initial_mode=MODE_NUMBERS[p['initial_mode']], gcs_sysid_param=p['gcs_sysid_param'])
    return cfg, key


def open_connection(p: Dict[str, object]):
    """The vehicle end's pymavlink connection on p['url'] (baud for a serial URL)."""
    from pymavlink import mavutil
    kwargs = dict(source_system=p['system_id'], source_component=p['component_id'])
    if not p['url'].startswith(('udp', 'tcp')):
        kwargs['baud'] = p['baud']
    return mavutil.mavlink_connection(p['url'], **kwargs)


def read_connection(conn, timeout: float) -> bytes:
    """The bytes waiting on a pymavlink connection, after at most timeout [s] (wall) of waiting.

    A TCP server end (mavtcpin) accepts one client at a time and listens again when it
    goes; EOF of a TCP client end raises ConnectionError."""
    name = type(conn).__name__
    if name == 'mavtcpin':
        if conn.port is None:
            r, _, _ = select.select([conn.listen], [], [], timeout)
            if r:
                try:
                    conn.port, _addr = conn.listen.accept()
                    conn.port.setblocking(False)
                    conn.fd = conn.port.fileno()
                except OSError:
                    conn.port = None
            return b''
        r, _, _ = select.select([conn.port], [], [], timeout)
        if not r:
            return b''
        try:
            data = conn.port.recv(4096)
        except OSError:
            data = b''
        if not data:
            try:
                conn.port.close()
            except OSError:
                pass
            conn.port = None
            conn.fd = conn.listen.fileno()
        return data
    fd = getattr(conn, 'port', None)
    fd = fd.fileno() if fd is not None and hasattr(fd, 'fileno') else conn.fd
    r, _, _ = select.select([fd], [], [], timeout)
    if not r:
        return b''
    if name == 'mavtcp':
        data = conn.port.recv(4096)
        if not data:
            raise ConnectionError('EOF')
        return data
    if name == 'mavudp':
        return conn.recv() or b''
    data = conn.recv(4096)
    return data if isinstance(data, (bytes, bytearray)) else b''


#: most reads of one drain_connection (a datagram each on UDP): far more than a tick brings
DRAIN_MAX_READS = 1000


def drain_connection(conn) -> bytes:
    """Every byte waiting on a pymavlink connection now, without waiting (lockstep: what the
    bridge sent before it acknowledged the last tick)."""
    out = bytearray()
    for _ in range(DRAIN_MAX_READS):
        data = read_connection(conn, 0.0)
        if not data:
            break
        out.extend(data)
    return bytes(out)


class VehicleLoop:
    """One step of the I/O thread: the bytes received go to the flight controller, the plant
    steps to the simulated time due now, and what is due is sent or published.

    craft: physics.plant_setup.SimulatedCraft; vehicle: world.mavlink_vehicle.SimulatedRover;
    sim_time: world.sim_time.SimulatedTime. Callbacks: on_sea_state() when the sea turns rough,
    on_state_truth() every sea_period [s] of simulated time, on_time(t) after every step
    (the /clock publisher, or None), warn(text). The caller holds its lock around advance().
    """

    def __init__(self, craft, vehicle, sim_time, sea_period: float, on_sea_state: Callable[[], None],
                 on_state_truth: Callable[[], None], on_time: Optional[Callable[[float], None]],
                 subscriber_count: Callable[[], int], warn: Callable[[str], None]):
        self.craft, self.vehicle, self.sim_time = craft, vehicle, sim_time
        self.sea_period = sea_period
        self.on_sea_state, self.on_state_truth, self.on_time = on_sea_state, on_state_truth, on_time
        self.subscriber_count = subscriber_count
        self.warn = warn
        self.vehicle_now = 0.0          # the flight controller's clock [s of simulated time]
        self._next_sea_truth = 0.0
        self._controls_seen = 0

    def advance(self, data: bytes) -> bytes:
        """Handle data, step the plant to the simulated time due now; the bytes to send."""
        st = self.sim_time
        craft = self.craft
        held = st.waiting
        target = st.target(time.monotonic(), self.subscriber_count, sim_now=craft.time)
        if held and target is not None and st.started_without_subscribers:
            self.warn('clock_wait_subscribers not reached; starting simulated time anyway')
        dt = craft.dt
        # the flight controller's clock: simulated time (held where it is while waiting)
        now = max(self.vehicle_now, target if target is not None else craft.time)
        self.vehicle_now = now
        if data:
            self.vehicle.receive(data, now)
        was_active = craft.waves_active
        out = self.vehicle.update(now, now if target is not None else craft.time)
        if target is not None and craft.time + 0.5 * dt <= target:
            # could not keep up (max_steps_per_update): simulated time falls behind rather than runs away
            # (the flight controller's clock stays where it is until the plant is there again)
            st.slip(time.monotonic(), craft.time)
        t = craft.time
        if craft.waves_active and not was_active:
            self.on_sea_state()   # waves.start_time reached: the sea turns rough now
        if t + 0.5 * dt >= self._next_sea_truth:
            self._next_sea_truth = t + self.sea_period
            self.on_state_truth()
        if self.on_time is not None:
            self.on_time(t)
        return out

    def step_to(self, target: float, data: bytes) -> bytes:
        """Lockstep (docs/lockstep.md): data (what the bridge sent up to the last tick) reaches the flight
        controller at the last tick's time, the plant steps to target [s of simulated time] with the
        actuators that gives, and the telemetry due at target (the state at target) is returned."""
        craft = self.craft
        if data:
            self.vehicle.receive(data, self.vehicle_now)
        self.vehicle_now = max(self.vehicle_now, float(target))
        was_active = craft.waves_active
        out = self.vehicle.update(self.vehicle_now, self.vehicle_now)
        t = craft.time
        if craft.waves_active and not was_active:
            self.on_sea_state()
        if t + 0.5 * craft.dt >= self._next_sea_truth:
            self._next_sea_truth = t + self.sea_period
            self.on_state_truth()
        if self.on_time is not None:
            self.on_time(t)
        return out

    def new_controls(self) -> List[Tuple[float, str, int, int]]:
        """The control messages accepted since the last call, (now, kind, steer, throttle); the
        vehicle's log is cleared once it holds more than CONTROL_LOG_KEEP."""
        log = self.vehicle.control_log
        new = log[self._controls_seen:]
        if len(log) > CONTROL_LOG_KEEP:
            log.clear()
            self._controls_seen = 0
        else:
            self._controls_seen = len(log)
        return new

    def status_values(self) -> Dict[str, object]:
        """The diagnostics values: armed, mode, muted, GCS heartbeat age [s], GCS failsafe, sim time [s]."""
        v = self.vehicle
        now = self.vehicle_now
        gcs = v.last_gcs_heartbeat
        return {'armed': v.armed, 'mode': v.mode, 'muted': v.muted,
                'gcs_heartbeat_age': float('inf') if gcs is None else now - gcs,
                'fs_gcs': 'triggered' if v.fs_gcs_triggered else 'event' if v.fs_gcs_since is not None else 'none',
                'sim_time': round(now, 3)}
