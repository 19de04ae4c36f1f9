"""Pure tests of the hand-over, the effect checks, the vehicle parameters, the dead zones and the IMU sample;
and the bridge's I/O object driven on explicit times against a fake connection (no sockets, no ROS)."""
import math
import os

os.environ['MAVLINK20'] = '1'

import pytest  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mavlink2  # noqa: E402

from pwc_autopilot_ros.mavlink.commands import (ChannelConfig, CommandConfig, CommandMode,  # noqa: E402
                                                manual_control_axes, pwm_from_manual_axis, release_channels)
from pwc_autopilot_ros.mavlink.handover import (Action, Authority, Handover, HandoverConfig,  # noqa: E402
                                                RcPilotDetector)
from pwc_autopilot_ros.mavlink.telemetry import GRAVITY_MSS, ImuAssembler, great_circle_distance  # noqa: E402
from pwc_autopilot_ros.mavlink.vehicle_state import (EffectInputs, EffectMonitor, ParamReader,  # noqa: E402
                                                     RebootDetector, channel_from_params, gcs_sysid_range)


def ardupilot_angle_dz(pwm, ch: ChannelConfig):
    """RC_Channel::pwm_to_angle_dz_trim / high_in, transcribed from ArduPilot (RC_Channel.cpp)."""
    hi, lo = ch.pwm_trim + ch.dead_zone, ch.pwm_trim - ch.dead_zone
    r = max(ch.pwm_min, min(ch.pwm_max, pwm))
    if r > hi and ch.pwm_max != hi:
        return (r - hi) / (ch.pwm_max - hi)
    if r < lo and lo != ch.pwm_min:
        return (r - lo) / (lo - ch.pwm_min)
    return 0.0


@pytest.mark.parametrize('dz', [0, 30, 80])
def test_dead_zone_mapping_gives_the_fraction_of_the_output_range(dz):
    ch = ChannelConfig(3, 1100, 1500, 1900, dead_zone=dz)
    for f in (-1.0, -0.5, -0.01, 0.01, 0.25, 0.5, 0.9, 1.0):
        assert ardupilot_angle_dz(ch.pwm_from_fraction(f), ch) == pytest.approx(f, abs=1.0 / (400 - dz) + 1e-9)
        assert ch.fraction_from_pwm(ch.pwm_from_fraction(f)) == pytest.approx(f, abs=1.0 / (400 - dz) + 1e-9)
    assert ch.pwm_from_fraction(0.0) == 1500
    # the SITL figures: RC3 1000/1500/2000 dz 30, throttle 0.5 -> 1765 (SERVO3 1750), not 1750 (1734)
    rc3 = ChannelConfig(3, dead_zone=30)
    assert rc3.pwm_from_fraction(0.5) == 1765
    assert ardupilot_angle_dz(1750, rc3) == pytest.approx(0.468, abs=1e-3)


def test_manual_control_lands_on_the_dead_zone_pwm_through_ardupilots_manual_override():
    cfg = CommandConfig(ChannelConfig(1, dead_zone=30), ChannelConfig(3, dead_zone=30),
                        mode=CommandMode.MANUAL_CONTROL)
    _x, y, z, _r = manual_control_axes(0.5, 0.0, cfg)
    assert abs(pwm_from_manual_axis(z, cfg.throttle) - 1765) <= 1
    assert y == 0


def test_release_values_follow_the_mavlink_spec():
    ch = release_channels(CommandConfig())
    assert ch[:8] == [0] * 8 and ch[8:] == [65535] * 10
    ch = release_channels(CommandConfig(ChannelConfig(1), ChannelConfig(10)))
    assert ch[9] == 65534 and ch[8] == 65535


def test_handover_engages_at_start_releases_when_stale_and_needs_an_explicit_engage():
    h = Handover(HandoverConfig(release_timeout=3.0, release_repeats=2))
    assert h.step(math.inf, False) is Action.SILENT and h.state is Authority.STANDBY
    assert h.step(0.0, True) is Action.COMMAND and h.state is Authority.ENGAGED
    assert h.step(2.9, False) is Action.COMMAND            # stale but not for release_timeout: neutral
    assert h.step(3.0, False) is Action.RELEASE
    assert h.step(3.1, False) is Action.RELEASE
    assert h.step(3.2, False) is Action.SILENT
    assert h.reason == 'controllers_stale'
    assert h.step(0.0, True) is Action.SILENT              # fresh commands alone do not take over
    ok, text = h.request_engage(False)
    assert not ok and 'fresh' in text
    assert h.request_engage(True)[0]
    assert h.step(0.0, True) is Action.COMMAND and h.take_just_engaged()


def test_handover_sea_mode_estop_and_blockers():
    h = Handover()
    h.step(0.0, True)
    h.on_sea_mode('wake')
    assert h.state is Authority.ENGAGED                    # other modes change nothing
    h.on_sea_mode('disengaged')
    assert h.state is Authority.RELEASED and h.reason == 'leash_disengaged'
    assert h.step(0.0, True) is Action.RELEASE
    h.on_sea_mode('wake')                                  # the leash engaged again: explicit engage
    for _ in range(5):
        a = h.step(0.0, True)
    assert a is Action.COMMAND and h.reason == 'leash_engaged'
    h.release('rc_pilot')
    h.on_sea_mode('disengaged')
    h.on_sea_mode('wake')
    assert h.step(0.0, True) is not Action.COMMAND        # after an RC pilot only the engage service
    # no pwc/sea_mode at all never releases; a blocker (datum guard) does not let it engage
    h2 = Handover()
    assert h2.step(0.0, True, blocker='datum_guard') is Action.SILENT and h2.state is Authority.STANDBY
    assert not h2.request_engage(True, 'datum_guard')[0]


def test_rc_pilot_detector_tells_a_pilot_from_an_ignored_override():
    d = RcPilotDetector()
    trims = {1: (1500, 30), 3: (1500, 30)}
    for i in range(10):
        t = i * 0.05
        d.on_sent(t, {1: 1500, 3: 1700})
        status = d.on_rc_channels(t, {1: 1500, 3: 1700}, trims)
    assert status == 'match'
    for i in range(10, 30):
        t = i * 0.05
        d.on_sent(t, {1: 1500, 3: 1700})
        status = d.on_rc_channels(t, {1: 1800, 3: 1700}, trims)   # steer stick deflected by a pilot
    assert status == 'pilot'
    d.reset()
    for i in range(30):
        t = 2 + i * 0.05
        d.on_sent(t, {1: 1500, 3: 1700})
        status = d.on_rc_channels(t, {1: 1500, 3: 1500}, trims)   # sticks centred, our 1700 not used
    assert status == 'ignored'


def test_effect_monitor_names_each_reason_after_the_grace():
    m = EffectMonitor(grace=1.0)
    base = dict(driving=True, mode='MANUAL', armed=True, signing_on=False, vehicle_signs=False,
                signature_rejects=False, accepted_recently=True, gcs_range=(255, 255, 'MAV_GCS_SYSID'),
                source_system=255, rc_status='match')
    assert m.update(0.0, EffectInputs(**base)) == {}
    cases = {'signing_mismatch': dict(vehicle_signs=True, rc_status='unknown'),
             'gcs_sysid_mismatch': dict(source_system=254),
             'wrong_mode': dict(mode='HOLD'), 'not_armed': dict(armed=False),
             'override_ignored': dict(rc_status='ignored')}
    for reason, change in cases.items():
        m = EffectMonitor(grace=1.0)
        x = EffectInputs(**dict(base, **change))
        assert m.update(10.0, x) == {}
        errors = m.update(11.0, x)
        assert list(errors) == [reason], (reason, errors)
    m = EffectMonitor(grace=0.5)
    x = EffectInputs(**dict(base, signing_on=True, signature_rejects=True, accepted_recently=False))
    m.update(0.0, x)
    assert 'signing_mismatch' in m.update(0.6, x)
    # not driving: mode and arming are not errors (the craft is parked in HOLD by design)
    m = EffectMonitor(grace=0.0)
    assert m.update(0.0, EffectInputs(**dict(base, driving=False, mode='HOLD', armed=False))) == {}


def test_param_reader_retries_then_gives_up_once_and_builds_channels():
    r = ParamReader(['RC3_MIN', 'RC3_TRIM', 'RC3_MAX', 'RC3_DZ', 'SYSID_MYGCS'], retry_period=1.0, attempts=2)
    ask, gave = r.due(0.0)
    assert len(ask) == 5 and gave == []
    assert r.due(0.5) == ([], [])
    for k, v in (('RC3_MIN', 1100), ('RC3_TRIM', 1500), ('RC3_MAX', 1900), ('RC3_DZ', 40)):
        assert r.on_param_value(k + '\x00', v)
    assert r.due(1.0) == (['SYSID_MYGCS'], [])
    assert r.due(2.0) == ([], ['SYSID_MYGCS'])
    assert r.due(3.0) == ([], [])
    cfg, src = channel_from_params(ChannelConfig(3), r.values)
    assert src == 'vehicle' and (cfg.pwm_min, cfg.pwm_max, cfg.dead_zone) == (1100, 1900, 40)
    cfg, src = channel_from_params(ChannelConfig(3), dict(r.values, RC3_DZ=900))
    assert cfg == ChannelConfig(3) and src.startswith('parameters')
    assert gcs_sysid_range({'MAV_GCS_SYSID': 250, 'MAV_GCS_SYSID_HI': 255}) == (250, 255, 'MAV_GCS_SYSID')
    assert gcs_sysid_range({'MAV_GCS_SYSID': 255, 'MAV_GCS_SYSID_HI': 0}) == (255, 255, 'MAV_GCS_SYSID')
    assert gcs_sysid_range({'SYSID_MYGCS': 200}) == (200, 200, 'SYSID_MYGCS')
    assert gcs_sysid_range({}) is None


def test_reboot_detector():
    d = RebootDetector(gap=2.0)
    assert not d.on_boot_ms(10_000) and not d.on_boot_ms(10_500)
    assert not d.on_boot_ms(10_100)        # a reordered sample is not a reboot
    assert d.on_boot_ms(300)
    assert not d.on_heartbeat(0.0) and not d.on_heartbeat(1.1)
    assert d.on_heartbeat(4.0)


class _Imu:
    def __init__(self, kind, **kw):
        self._kind = kind
        self.__dict__.update(kw)

    def get_type(self):
        return self._kind


def test_imu_sample_level_and_still_is_plus_g_up_in_flu():
    a = ImuAssembler()
    assert a.on_imu(_Imu('SCALED_IMU', xacc=0, yacc=0, zacc=-1000, xgyro=0, ygyro=0, zgyro=0)) is None
    a.on_attitude(_Imu('ATTITUDE', roll=0.0, pitch=0.0, yaw=0.0))          # heading north
    s = a.on_imu(_Imu('SCALED_IMU', xacc=100, yacc=50, zacc=-1000, xgyro=0, ygyro=0, zgyro=200))
    assert s.linear_acceleration == pytest.approx((0.1 * GRAVITY_MSS, -0.05 * GRAVITY_MSS, GRAVITY_MSS))
    assert s.angular_velocity == pytest.approx((0.0, 0.0, -0.2))            # turning to starboard: -z in FLU
    # north in ENU is yaw +90 deg: quaternion (0, 0, sin 45, cos 45)
    assert s.orientation == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))
    h = a.on_imu(_Imu('HIGHRES_IMU', xacc=0.0, yacc=0.0, zacc=-9.8, xgyro=0.0, ygyro=0.0, zgyro=0.0))
    assert h.linear_acceleration[2] == pytest.approx(9.8)


def test_great_circle_distance():
    assert great_circle_distance(57.6, 11.6, 57.6, 11.6) == 0.0
    assert great_circle_distance(57.6, 11.6, 58.6, 11.6) == pytest.approx(111_195, rel=1e-3)
    assert great_circle_distance(57.6, 11.6, -35.36, 149.17) > 1.0e7


# -------------------------------------------------------------------------------------------
# The I/O object on explicit times, with a fake connection that records what leaves the bridge


class _Sink:
    def __init__(self):
        self.buf = bytearray()

    def write(self, data):
        self.buf.extend(data)


class FakeConn:
    def __init__(self):
        self.sink = _Sink()
        self.mav = mavlink2.MAVLink(self.sink, 255, 190)

    def sent(self):
        parser = mavlink2.MAVLink(None)
        msgs = parser.parse_buffer(bytes(self.sink.buf)) or []
        self.sink.buf.clear()
        return msgs


class Vehicle:
    """Frames as ArduPilot would send them."""

    def __init__(self):
        self.sink = _Sink()
        self.mav = mavlink2.MAVLink(self.sink, 1, 1)

    def take(self):
        out = bytes(self.sink.buf)
        self.sink.buf.clear()
        return out


class Log:
    def __init__(self):
        self.lines = []

    def info(self, m):
        self.lines.append(('info', m))

    def warning(self, m):
        self.lines.append(('warning', m))

    def error(self, m):
        self.lines.append(('error', m))


def _io(**over):
    from pwc_autopilot_ros.mavlink.bridge_core import PARAMS, LinkThread
    p = {s.name: s.default for s in PARAMS}
    p.update(over)
    log = Log()
    states = []
    io = LinkThread(p, states.append, lambda f: None, log, clock=lambda: 0.0)
    io.conn = FakeConn()
    return io, log, states


def _vehicle_tick(io, v, t, boot_ms, lat=57.6, lon=11.6, mode=0, armed=True):
    v.mav.heartbeat_send(11, 3, 129 if armed else 1, mode, 4)
    v.mav.global_position_int_send(boot_ms, int(lat * 1e7), int(lon * 1e7), 0, 0, 0, 0, 0, 0)
    v.mav.attitude_send(boot_ms, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    io._on_bytes(v.take(), t)


def test_io_hands_over_after_release_timeout_no_override_no_heartbeat():
    io, log, _ = _io(release_timeout=1.0, cmd_timeout=0.5)
    v = Vehicle()
    period = 1.0 / io.p['rate_hz']
    t = 0.0
    kinds_after = []
    while t < 4.0:
        if t < 1.0:
            io.sup.on_throttle(t, 0.4)
            io.sup.on_steer(t, 0.0)
        if abs(t / 0.1 - round(t / 0.1)) < 1e-6:
            _vehicle_tick(io, v, t, int(t * 1000) + 1000)
        io._periodic(t, period)
        msgs = io.conn.sent()
        if t > 1.0 + 1.0 + 0.2:
            kinds_after += [m.get_type() for m in msgs]
        t = round(t + period / 2, 6)
    assert 'RC_CHANNELS_OVERRIDE' not in kinds_after and 'HEARTBEAT' not in kinds_after, set(kinds_after)
    assert 'MANUAL_CONTROL' not in kinds_after
    assert io.handover.state is Authority.RELEASED and io.counters['release_sent'] == 3
    assert any('handed over' in m for _, m in log.lines)


def test_io_datum_guard_names_both_and_does_not_drive():
    io, log, states = _io()
    v = Vehicle()
    t = 0.0
    for i in range(40):
        io.sup.on_throttle(t, 0.5)
        io.sup.on_steer(t, 0.0)
        _vehicle_tick(io, v, t, 1000 + i * 50, lat=-35.363261, lon=149.165230)
        io._periodic(t, 0.05)
        kinds = [m.get_type() for m in io.conn.sent()]
        assert 'RC_CHANNELS_OVERRIDE' not in kinds and 'HEARTBEAT' not in kinds
        t += 0.05
    assert states == []                                    # no pwc/odom 14,000 km off the map
    err = io.snapshot()['datum_error']
    assert '-35.363261, 149.165230' in err and '57.600000, 11.600000' in err
    assert any(k == 'error' and 'datum guard' in m for k, m in log.lines)


def test_io_reboot_applies_mode_again_and_does_not_arm():
    io, log, _ = _io()
    v = Vehicle()
    t = 0.0
    for i in range(20):
        _vehicle_tick(io, v, t, 20_000 + i * 100)
        io._periodic(t, 0.05)
        io.conn.sent()
        t += 0.1
    io._start_todo = []
    _vehicle_tick(io, v, t, 50, mode=4, armed=False)          # boot time went back: a reboot
    io._periodic(t, 0.05)
    sent = io.conn.sent()
    longs = [(m.command, m.param2) for m in sent if m.get_type() == 'COMMAND_LONG']
    assert (176, 0.0) in longs                               # DO_SET_MODE MANUAL again
    assert not any(c == 400 for c, _ in longs)               # no arming
    assert sum(1 for c, _ in longs if c == 511) >= 5          # stream intervals again
    assert sum(1 for m in sent if m.get_type() == 'PARAM_REQUEST_READ') >= 5
    assert io.counters['vehicle_reboots_detected'] == 1


def test_io_thread_stop_ends_the_thread_and_returns():
    """stop() ends the running I/O thread and returns, twice in a row: the bridge's shutdown goes on
    to stop its services thread (a stop() that raised once the thread had ended left that thread
    inside rclpy at interpreter exit, and the process aborted with exit -6)."""
    io, _, _ = _io()
    io.conn = None
    io._next_open = math.inf    # never opens its connection: no socket
    io.start()
    io.stop(timeout=5.0)
    assert not io.is_alive()
    io.stop(timeout=5.0)
