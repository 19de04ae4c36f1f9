"""The bridge's services, hand-over and effect checks against the simulated ArduPilot stand-in, over DDS.

- Every service (arm, set_manual, set_hold, release, engage) answers within 2 s, with the vehicle and
  with no vehicle at all; afterwards a throttle of 0.5 reaches ch3 within 0.5 s.
- Dead zone: throttle 0.5 gives 50 % +- 1 % of the vehicle's output range (RCn_DZ read from it).
- Reboot of the vehicle: the mode is applied again, the bridge does not arm by itself.
- Controllers stop: neutral, then after release_timeout no override and no HEARTBEAT leave the
  bridge, and the vehicle goes to HOLD by its own GCS failsafe.
- A signing mismatch and a wrong source_system give ERROR diagnostics naming them within 3 s.
Short timeouts are set through parameters so that each test stays short.
"""
import socket
import time

import pytest

from test_ros_mavlink import Driver, actuator, call_service, diag_status, diag_values, free_port

pytestmark = [pytest.mark.ros, pytest.mark.wall_clock]

KEY_HEX = bytes(range(7, 39)).hex()
OTHER_KEY_HEX = bytes(range(40, 72)).hex()
THROTTLE_PWM_HALF = round(1530 + 0.5 * 470)      # RC3 1000/1500/2000, dz 30: 0.5 of the output range


def _latency_to_ch3(graph, drv, rc, pwm, timeout=3.0, tries=3):
    """Throttle 0 -> 0.5; wall seconds until the vehicle accepts an override with ch3 == pwm.

    The best of up to `tries` steps: one scheduling stall of the shared test machine is not the bridge
    (a blocked node never passes any).
    """
    best = None
    for _ in range(tries):
        drv.throttle = 0.0
        assert graph.wait_for(lambda: rc.last is not None and rc.last.data[2] != pwm, timeout)
        rc.clear()
        t0 = time.monotonic()
        drv.throttle = 0.5
        ok = graph.wait_for(lambda: any(m.data[2] == pwm for m in rc.snapshot()[0]), timeout, interval=0.01)
        assert ok, [m.data for m in rc.snapshot()[0]][-5:]
        msgs, times = rc.snapshot()
        lat = next(t for m, t in zip(msgs, times) if m.data[2] == pwm) - t0
        best = lat if best is None else min(best, lat)
        if best <= 0.5:
            break
    return best


def test_services_answer_deadzone_and_reboot(graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64MultiArray, Int32MultiArray
    from std_srvs.srv import SetBool, Trigger
    from pwc_msgs_py import topics

    port = free_port()
    rc = graph.subscribe('sim/mavlink/rc_in', Int32MultiArray)
    act = graph.subscribe('sim/mavlink/actuators', Float64MultiArray)
    imu = graph.subscribe('pwc/imu', Imu)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    graph.start('pwc_sim_ros', 'mavlink_vehicle', {'url': f'udpin:127.0.0.1:{port}', 'initial_mode': 'HOLD',
                                                   'reboot_duration': 1.0})
    graph.start('pwc_autopilot_ros', 'mavlink_bridge', {
        'url': f'udpout:127.0.0.1:{port}', 'throttle_ramp_rate': 100.0, 'start_retry_period': 0.5})
    drv = Driver(graph)
    try:
        drv.throttle = 0.0
        assert graph.wait_for(lambda: (actuator(act) or [0, 0, 0, -1])[3] == 0, 20, what='MANUAL at start')
        # pwc/imu of the craft at rest: specific force +g up in base_link (REP-145), no rotation
        assert graph.wait_for(lambda: len(imu) >= 5, 5)
        m = imu.last
        assert m.header.frame_id == 'base_link'
        assert m.linear_acceleration.z == pytest.approx(9.80665, abs=0.1)
        assert abs(m.linear_acceleration.x) < 0.1 and abs(m.angular_velocity.z) < 0.01
        answers = {}
        for name, srv, req in (('mavlink_bridge/arm', SetBool, SetBool.Request(data=True)),
                               ('mavlink_bridge/set_hold', Trigger, None),
                               ('mavlink_bridge/set_manual', Trigger, None),
                               ('mavlink_bridge/release', Trigger, None),
                               ('mavlink_bridge/engage', Trigger, None)):
            drv.throttle = 0.0
            resp, dt = call_service(graph, srv, name, req)
            answers[name] = dt
            assert resp is not None and dt <= 2.0, (name, dt)
            assert resp.success, (name, resp.message)
            if name == 'mavlink_bridge/set_hold':
                assert graph.wait_for(lambda: actuator(act)[3] == 4, 2)
                continue
            if name == 'mavlink_bridge/release':
                # handed over: the release values arrive, then nothing reaches the vehicle any more
                assert graph.wait_for(lambda: sum(list(m.data[1:]) == [0, 0] for m in rc.snapshot()[0]) >= 3,
                                      1.0)     # release_repeats (3) command cycles
                rc.clear()
                drv.throttle = 0.5
                time.sleep(0.5)
                assert len(rc) == 0
                continue
            lat = _latency_to_ch3(graph, drv, rc, THROTTLE_PWM_HALF)
            assert lat <= 0.5, (name, lat)
        print('service answer times [s]:', {k: round(v, 3) for k, v in answers.items()})
        # -- dead zone: 0.5 is half of the output range at the plant and on SERVO3 ------------
        assert graph.wait_for(lambda: abs(actuator(act)[0] - 0.5) <= 0.01, 3), actuator(act)
        def servo3():
            return int(diag_values(diag, 'mavlink_bridge').get('servo_out', '0,0').split(',')[1])
        assert graph.wait_for(lambda: abs(servo3() - 1750) <= 5, 3), servo3()   # 1 % of SERVO3 1500..2000
        d = diag_values(diag, 'mavlink_bridge')
        assert d['channel_source'] == 'steer vehicle, throttle vehicle', d['channel_source']
        assert 'dz 30' in d['channels']
        # -- reboot: mode applied again, never armed by the bridge -----------------------------
        resp, _ = call_service(graph, Trigger, 'sim/mavlink/reboot')
        assert resp.success
        assert graph.wait_for(lambda: actuator(act)[2] == 0.0 and actuator(act)[3] == 4, 5), actuator(act)
        assert graph.wait_for(lambda: actuator(act)[3] == 0, 8, what='MANUAL re-applied'), actuator(act)
        assert graph.wait_for(lambda: int(diag_values(diag, 'mavlink_bridge').get(
            'vehicle_reboots_detected', 0)) >= 1, 3)
        time.sleep(1.0)
        assert actuator(act)[2] == 0.0            # still disarmed: no arming by itself
    finally:
        drv.close()


def test_services_answer_without_vehicle_then_drive(graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import Int32MultiArray
    from std_srvs.srv import SetBool, Trigger
    from pwc_msgs_py import topics

    port = free_port()
    rc = graph.subscribe('sim/mavlink/rc_in', Int32MultiArray)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    graph.start('pwc_autopilot_ros', 'mavlink_bridge', {'url': f'udpout:127.0.0.1:{port}',
                                                         'throttle_ramp_rate': 100.0})
    drv = Driver(graph)
    try:
        assert graph.wait_for(lambda: diag_status(diag, 'mavlink_bridge')[0] is not None, 15)
        n_diag = len(diag)
        for name, srv, req in (('mavlink_bridge/arm', SetBool, SetBool.Request(data=True)),
                               ('mavlink_bridge/set_manual', Trigger, None),
                               ('mavlink_bridge/set_hold', Trigger, None),
                               ('mavlink_bridge/engage', Trigger, None),
                               ('mavlink_bridge/release', Trigger, None)):
            resp, dt = call_service(graph, srv, name, req)
            assert resp is not None and dt <= 2.0, (name, dt)
            if name != 'mavlink_bridge/release':
                assert not resp.success and resp.message, (name, resp.message)
        assert graph.wait_for(lambda: len(diag) > n_diag, 2.5)     # diagnostics keep flowing
        # the node still takes commands: a vehicle appears, engage, throttle 0.5 reaches ch3
        graph.start('pwc_sim_ros', 'mavlink_vehicle', {'url': f'udpin:127.0.0.1:{port}', 'arm_on_start': True})
        assert graph.wait_for(lambda: diag_values(diag, 'mavlink_bridge').get('link') == 'up', 15)
        resp, dt = call_service(graph, Trigger, 'mavlink_bridge/engage')
        assert resp.success and dt <= 2.0, resp.message
        assert _latency_to_ch3(graph, drv, rc, THROTTLE_PWM_HALF, 5.0) <= 0.5
        # an RC pilot takes the sticks (the vehicle set to ignore overrides, as an RC_OVERRIDE_ENABLE
        # switch does): seen in RC_CHANNELS, reported, the bridge hands over
        pilot = graph.publisher('sim/mavlink/rc_pilot', Int32MultiArray)
        with graph.lock:
            pilot.publish(Int32MultiArray(data=[1800, 1500, 1]))
        assert graph.wait_for(lambda: diag_values(diag, 'mavlink_bridge').get('authority_reason') == 'rc_pilot', 3)
        assert int(diag_values(diag, 'mavlink_bridge').get('rc_pilot_takeovers', 0)) == 1
    finally:
        drv.close()


def test_controllers_stop_hand_over_to_the_vehicle_failsafe(graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import Float64MultiArray, Int32MultiArray
    from pwc_msgs_py import topics

    port = free_port(socket.SOCK_STREAM)
    rc = graph.subscribe('sim/mavlink/rc_in', Int32MultiArray)
    act = graph.subscribe('sim/mavlink/actuators', Float64MultiArray)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    graph.start('pwc_sim_ros', 'mavlink_vehicle', {'url': f'tcpin:127.0.0.1:{port}', 'arm_on_start': True,
                                                   'fs_gcs_timeout': 1.0, 'fs_timeout': 0.5})
    graph.start('pwc_autopilot_ros', 'mavlink_bridge', {'url': f'tcp:127.0.0.1:{port}', 'release_timeout': 1.5,
                                                         'throttle_ramp_rate': 100.0})
    drv = Driver(graph)
    try:
        drv.throttle = 0.3
        assert graph.wait_for(lambda: (actuator(act) or [0])[0] > 0.25, 20, what='driving')
        rc.clear()
        drv.active = False
        t_stop = time.monotonic()
        assert graph.wait_for(lambda: actuator(act)[0] == 0.0, 2)
        t_neutral = time.monotonic() - t_stop
        # the release values arrive, then nothing more
        assert graph.wait_for(lambda: any(list(m.data[1:]) == [0, 0] for m in rc.snapshot()[0]), 4)
        msgs, times = rc.snapshot()
        t_release = next(t for m, t in zip(msgs, times) if list(m.data[1:]) == [0, 0]) - t_stop
        assert 1.5 - 0.3 <= t_release <= 1.5 + 1.0, t_release
        assert graph.wait_for(lambda: actuator(act)[3] == 4, 1.0 + 0.5 + 3.0, what='HOLD by FS_GCS')
        t_hold = time.monotonic() - t_stop
        msgs, times = rc.snapshot()
        after = [list(m.data) for m, t in zip(msgs, times) if t - t_stop > t_release + 0.3]
        assert after == [], after                  # no override after the release
        # no HEARTBEAT either: the vehicle has not seen its GCS since the release values
        assert graph.wait_for(lambda: float(diag_values(diag, 'mavlink_vehicle').get('gcs_heartbeat_age', 0))
                              > 1.0 and int(diag_values(diag, 'mavlink_vehicle').get('fs_gcs_triggered', 0)) >= 1, 3)
        b = diag_values(diag, 'mavlink_bridge')
        assert b['authority'] == 'released' and b['authority_reason'] == 'controllers_stale'
        print(f'neutral {t_neutral:.2f} s, release {t_release:.2f} s, HOLD {t_hold:.2f} s after the stop')
        # fresh commands alone do not take the craft back
        rc.clear()
        drv.active = True
        time.sleep(1.0)
        assert len(rc) == 0
    finally:
        drv.close()


def test_signing_mismatch_and_wrong_sysid_are_errors(graph, tmp_path):
    """Three vehicle / bridge pairs; the unsigned bridge also answers a service the vehicle never acks."""
    import sys
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from std_srvs.srv import Trigger
    from pwc_msgs_py import topics
    from ros_harness import EXECUTABLES

    key = tmp_path / 'v.key'
    key.write_text(KEY_HEX)
    other = tmp_path / 'o.key'
    other.write_text(OTHER_KEY_HEX)
    for k in (key, other):
        k.chmod(0o600)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    # (vehicle params, bridge params, namespace, expected text); the namespaced bridges keep their
    # services apart from the unsigned one's
    cases = {'bridge_unsigned': ({'signing_key_file': str(key)}, {}, '', 'signing mismatch'),
             'bridge_other_key': ({'signing_key_file': str(key)}, {'signing_key_file': str(other)}, 'k',
                                  'signing mismatch'),
             'bridge_sysid': ({}, {'source_system': 254}, 's', 'source_system 254 is not the vehicle GCS sysid')}
    module = EXECUTABLES[('pwc_autopilot_ros', 'mavlink_bridge')]
    for name, (vp, bp, ns, _) in cases.items():
        port = free_port()
        graph.start('pwc_sim_ros', 'mavlink_vehicle', dict(vp, url=f'udpin:127.0.0.1:{port}', arm_on_start=True),
                    name=f'vehicle_{name}')
        argv = [sys.executable, '-m', module] + (['--ros-args', '-r', f'__ns:=/{ns}'] if ns else [])
        graph.start('pwc_autopilot_ros', 'mavlink_bridge', dict(bp, url=f'udpout:127.0.0.1:{port}'), name=name,
                    argv=argv)
    full = {name: (f'{ns}/{name}' if ns else name) for name, (_v, _b, ns, _t) in cases.items()}
    drv = Driver(graph)
    try:
        drv.throttle = 0.3
        starts = {}
        for name in cases:     # from when both ends of the pair are up
            assert graph.wait_for(lambda: diag_status(diag, full[name])[0] is not None
                                  and diag_status(diag, f'vehicle_{name}')[0] is not None, 20), name
            starts[name] = time.monotonic()
        for name, (_vp, _bp, _ns, text) in cases.items():
            assert graph.wait_for(lambda: diag_status(diag, full[name])[0] == DiagnosticStatus.ERROR
                                  and text in diag_status(diag, full[name])[1], 3.0), \
                (name, diag_status(diag, full[name]))
            print(name, f'{time.monotonic() - starts[name]:.2f} s:', diag_status(diag, full[name])[1])
        # a service whose command the vehicle drops: false with the reason within 2 s, diagnostics go on
        n = len(diag)
        resp, dt = call_service(graph, Trigger, 'mavlink_bridge/set_manual')
        assert resp is not None and dt <= 2.0 and not resp.success and 'no ' in resp.message, (dt, resp)
        assert len(diag) > n
        print(f'set_manual without ack: {dt:.2f} s, {resp.message!r}')
    finally:
        drv.close()
