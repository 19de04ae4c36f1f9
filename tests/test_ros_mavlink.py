"""The MAVLink bridge against the simulated MAVLink craft, over loopback UDP and TCP, through DDS.

- UDP, RC override, signing on: commands arrive at rate_hz in the configured channel mapping;
  pwc/odom agrees with the craft's own state (0.5 m, 1 deg); a third process injecting unsigned
  and wrongly signed overrides on the vehicle's port moves nothing; estop and controller silence
  give zero throttle within their timeouts.
- TCP, MANUAL_CONTROL: a dead downlink is seen as link loss, the craft's throttle is zero within
  link_timeout + the craft's 3 s override timeout; after reconnection the throttle ramps from zero.
"""
import bisect
import math
import socket
import sys
import threading
import time

import pytest


pytestmark = [pytest.mark.ros, pytest.mark.wall_clock]

KEY_HEX = bytes(range(101, 133)).hex()
STEER_LIMIT = math.radians(24.0)


def vehicle_mapping():
    """The mapping the bridge reads from the simulated vehicle (RCn_DZ 30, as Rover's default)."""
    from pwc_autopilot_ros.mavlink.commands import ChannelConfig, CommandConfig, CommandMode
    return CommandConfig(ChannelConfig(1, dead_zone=30), ChannelConfig(3, dead_zone=30),
                         mode=CommandMode.MANUAL_CONTROL)


def free_port(kind=socket.SOCK_DGRAM):
    s = socket.socket(socket.AF_INET, kind)
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Driver:
    """Publishes throttle/steer at 20 Hz from a thread (the controllers), optionally estop."""

    def __init__(self, graph):
        from std_msgs.msg import Bool, Float64
        from pwc_msgs_py import topics
        self.Float64, self.Bool = Float64, Bool
        self.pub_t = graph.publisher(topics.CMD_THROTTLE, Float64)
        self.pub_s = graph.publisher(topics.CMD_STEER, Float64)
        self.pub_e = graph.publisher(topics.ESTOP, Bool)
        self.lock = graph.lock
        self.throttle, self.steer, self.active = 0.0, 0.0, True
        self._stop = threading.Event()
        self.t = threading.Thread(target=self._run, daemon=True)
        self.t.start()

    def _run(self):
        while not self._stop.is_set():
            if self.active:
                with self.lock:
                    self.pub_t.publish(self.Float64(data=self.throttle))
                    self.pub_s.publish(self.Float64(data=self.steer))
            time.sleep(0.05)

    def estop(self, on):
        with self.lock:
            self.pub_e.publish(self.Bool(data=on))

    def close(self):
        self._stop.set()
        self.t.join(1)


def call_service(graph, srv_type, name, request=None, timeout=5.0):
    """Call a service from the probe; returns (response or None, wall seconds until the answer)."""
    with graph.lock:
        client = graph.node.create_client(srv_type, name)
    try:
        assert client.wait_for_service(timeout_sec=10.0), f'{name} not offered'
        t0 = time.monotonic()
        with graph.lock:
            fut = client.call_async(request if request is not None else srv_type.Request())
        graph.wait_for(fut.done, timeout)
        return (fut.result() if fut.done() else None), time.monotonic() - t0
    finally:
        with graph.lock:
            graph.node.destroy_client(client)


def diag_status(rec, name):
    """(level, message) of the latest status of node `name` on /diagnostics."""
    for msg in reversed(rec.snapshot()[0]):
        for st in msg.status:
            if st.name == name:
                return st.level, st.message
    return None, ''


def diag_values(rec, name):
    for msg in reversed(rec.snapshot()[0]):
        for st in msg.status:
            if st.name == name:
                return {kv.key: kv.value for kv in st.values}
    return {}


def actuator(rec):
    m = rec.last
    return None if m is None else list(m.data)


def yaw_of(msg):
    from pwc_msgs_py.frames import yaw_from_quaternion
    o = msg.pose.pose.orientation
    return yaw_from_quaternion(o.x, o.y, o.z, o.w)


def compare_odom_with_truth(odom_rec, truth_rec):
    """Interpolate the truth at each odom stamp; return max position and yaw errors."""
    from pwc_msgs_py.frames import wrap_angle
    from pwc_msgs_py.messages import seconds_from_stamp
    truth = [(seconds_from_stamp(m.header.stamp), m) for m in truth_rec.snapshot()[0]]
    truth.sort(key=lambda x: x[0])
    ts = [t for t, _ in truth]
    worst_pos, worst_yaw, n = 0.0, 0.0, 0
    for m in odom_rec.snapshot()[0][-60:]:
        t = seconds_from_stamp(m.header.stamp)
        i = bisect.bisect_left(ts, t)
        if i == 0 or i >= len(ts):
            continue
        (t0, a), (t1, b) = truth[i - 1], truth[i]
        f = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
        pa, pb = a.pose.pose.position, b.pose.pose.position
        x = pa.x + f * (pb.x - pa.x)
        y = pa.y + f * (pb.y - pa.y)
        ya = yaw_of(a) + f * wrap_angle(yaw_of(b) - yaw_of(a))
        p = m.pose.pose.position
        worst_pos = max(worst_pos, math.hypot(p.x - x, p.y - y))
        worst_yaw = max(worst_yaw, abs(wrap_angle(yaw_of(m) - ya)))
        n += 1
    return worst_pos, worst_yaw, n


INJECTOR = r'''
import os, sys, time
os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil
port = int(sys.argv[1])
plain = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, source_component=190)
forged = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, source_component=190)
forged.setup_signing(bytes(32), sign_outgoing=True, link_id=1)
end = time.monotonic() + float(sys.argv[2])
n = 0
while time.monotonic() < end:
    for c in (plain, forged):
        c.mav.rc_channels_override_send(1, 1, 2000, 65535, 2000, 65535, 65535, 65535, 65535, 65535)
    plain.mav.manual_control_send(1, 0, 1000, 1000, 0, 0)
    n += 1
    time.sleep(0.02)
print("sent", n, flush=True)
'''


def test_udp_rc_override_signed(graph, tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64MultiArray, Int32MultiArray
    from pwc_msgs_py import topics

    key = tmp_path / 'mav.key'
    key.write_text(KEY_HEX)
    key.chmod(0o600)
    port = free_port()
    rc = graph.subscribe('sim/mavlink/rc_in', Int32MultiArray)
    act = graph.subscribe('sim/mavlink/actuators', Float64MultiArray)
    truth = graph.subscribe('sim/truth/odom', Odometry)
    odom = graph.subscribe(topics.PWC_ODOM, Odometry)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    graph.start('pwc_sim_ros', 'mavlink_vehicle', {'url': f'udpin:127.0.0.1:{port}',
                                                   'signing_key_file': str(key)})
    graph.start('pwc_autopilot_ros', 'mavlink_bridge', {
        'url': f'udpout:127.0.0.1:{port}', 'signing_key_file': str(key), 'arm_on_start': True,
        'rate_hz': 20.0, 'steer_channel': 1, 'throttle_channel': 3, 'throttle_ramp_rate': 2.0})
    drv = Driver(graph)
    try:
        drv.throttle, drv.steer = 0.4, 0.1
        assert graph.wait_for(lambda: (actuator(act) or [0])[0] > 0.35, 20, what='throttle at the craft')
        # -- rate and mapping ----------------------------------------------------------
        rc.clear()
        time.sleep(2.0)
        msgs, times = rc.snapshot()
        rate = (len(times) - 1) / (times[-1] - times[0])
        assert 12.0 <= rate <= 28.0, rate
        kind, steer_pwm, throttle_pwm = msgs[-1].data
        assert kind == 0
        from pwc_autopilot_ros.mavlink.commands import steer_pwm as to_steer, throttle_pwm as to_throttle
        assert throttle_pwm == to_throttle(0.4, vehicle_mapping()) == round(1530 + 0.4 * 470)
        assert steer_pwm == to_steer(0.1, vehicle_mapping()) < 1470      # port = below trim on ch1
        a = actuator(act)
        assert a[1] == pytest.approx(0.1, abs=0.01)                     # nozzle to port at the plant
        # -- telemetry -> pwc/odom agrees with the craft ----------------------------------
        assert graph.wait_for(lambda: len(odom) > 30 and len(truth) > 30, 10)
        pos_err, yaw_err, n = compare_odom_with_truth(odom, truth)
        assert n >= 10
        assert pos_err < 0.5, pos_err
        assert math.degrees(yaw_err) < 1.0, math.degrees(yaw_err)
        # the craft is moving and turning to port (ENU yaw increasing)
        assert odom.last.twist.twist.linear.x > 0.5 and odom.last.twist.twist.angular.z > 0.0
        # -- a third process injects unsigned / wrongly signed overrides: nothing moves ---
        drv.throttle = 0.0
        assert graph.wait_for(lambda: (actuator(act) or [1])[0] < 0.01, 5)
        act.clear()
        inj = graph.start_argv([sys.executable, '-c', INJECTOR, str(port), '2.0'], 'injector')
        assert graph.wait_for(lambda: inj.returncode is not None, 15)
        assert 'sent' in inj.output()
        assert max(m.data[0] for m in act.snapshot()[0]) < 0.01
        assert max(abs(m.data[1] - 0.1) for m in act.snapshot()[0]) < 0.01   # steer unchanged
        def refused(key):
            return int(diag_values(diag, 'mavlink_vehicle').get(key, 0))
        assert graph.wait_for(lambda: refused('rejected_unsigned') > 50
                              and refused('rejected_bad_signature') > 50, 5)
        # -- estop: zero throttle at once, neutral steer --------------------------------
        drv.throttle = 0.5
        assert graph.wait_for(lambda: (actuator(act) or [0])[0] > 0.45, 10)
        drv.estop(True)
        t0 = time.monotonic()
        assert graph.wait_for(lambda: actuator(act)[0] == 0.0 and abs(actuator(act)[1]) < 1e-6, 3)
        assert time.monotonic() - t0 < 2.0
        assert graph.wait_for(lambda: actuator(act)[3] == 4, 3)                 # estop commands HOLD
        drv.estop(False)
        from std_srvs.srv import Trigger
        resp, _ = call_service(graph, Trigger, 'mavlink_bridge/set_manual')
        assert resp is not None and resp.success, resp
        assert graph.wait_for(lambda: actuator(act)[0] > 0.45, 10)
        # -- controller silence: zero throttle within cmd_timeout -------------------------
        drv.active = False
        t0 = time.monotonic()
        assert graph.wait_for(lambda: actuator(act)[0] == 0.0, 3)
        assert time.monotonic() - t0 < 0.5 + 1.0
        assert graph.wait_for(lambda: diag_values(diag, 'mavlink_bridge').get('failsafe') == 'cmd_timeout', 3)
        d = diag_values(diag, 'mavlink_bridge')
        assert d.get('signing') == 'on' and d.get('link') == 'up' and d.get('armed') == 'True'
        assert int(d.get('stream_ack_ok', 0)) >= 5
    finally:
        drv.close()


def test_tcp_manual_control_link_loss_and_ramp(graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Bool, Float64MultiArray, Int32MultiArray
    from pwc_msgs_py import topics

    port = free_port(socket.SOCK_STREAM)
    rc = graph.subscribe('sim/mavlink/rc_in', Int32MultiArray)
    act = graph.subscribe('sim/mavlink/actuators', Float64MultiArray)
    truth = graph.subscribe('sim/truth/odom', Odometry)
    odom = graph.subscribe(topics.PWC_ODOM, Odometry)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    mute = graph.publisher('sim/mavlink/mute', Bool)
    graph.start('pwc_sim_ros', 'mavlink_vehicle', {'url': f'tcpin:127.0.0.1:{port}', 'arm_on_start': True})
    graph.start('pwc_autopilot_ros', 'mavlink_bridge', {
        'url': f'tcp:127.0.0.1:{port}', 'command_mode': 'manual_control', 'throttle_ramp_rate': 0.5,
        'link_timeout': 2.0})
    drv = Driver(graph)
    try:
        drv.throttle, drv.steer = 0.6, -0.1
        from pwc_autopilot_ros.mavlink.commands import manual_control_axes
        _x, y_want, z_want, _r = manual_control_axes(0.6, -0.1, vehicle_mapping())
        assert graph.wait_for(lambda: rc.last is not None and rc.last.data[2] == z_want, 20,
                              what='full command at the craft')
        kind, y, z = rc.last.data
        assert kind == 1 and z == z_want and y == y_want > 0                      # starboard = +y
        assert actuator(act)[1] == pytest.approx(-0.1, abs=0.01)
        assert graph.wait_for(lambda: len(odom) > 20 and len(truth) > 20, 10)
        pos_err, yaw_err, n = compare_odom_with_truth(odom, truth)
        assert n >= 10 and pos_err < 0.5 and math.degrees(yaw_err) < 1.0, (pos_err, yaw_err)
        # -- the downlink dies: link lost, commands stop, the craft's override lapses ------
        with graph.lock:
            mute.publish(Bool(data=True))
        t0 = time.monotonic()
        assert graph.wait_for(lambda: diag_values(diag, 'mavlink_bridge').get('link') == 'lost', 6)
        assert graph.wait_for(lambda: actuator(act)[0] == 0.0, 2.0 + 3.0 + 3.0)
        assert time.monotonic() - t0 < 2.0 + 3.0 + 2.5
        # -- reconnect: throttle ramps from zero ------------------------------------------
        rc.clear()
        with graph.lock:
            mute.publish(Bool(data=False))
        assert graph.wait_for(lambda: (actuator(act) or [0])[0] > 0.55, 10)
        zs = [m.data[2] for m in rc.snapshot()[0]]
        assert zs[0] <= 100, zs[:5]                       # starts near zero (0.5 /s x 50 ms steps)
        assert sum(1 for z in zs if 100 < z < 550) >= 5    # passes through intermediate values
        assert all(b >= a for a, b in zip(zs, zs[1:]))     # monotonic ramp
        assert int(diag_values(diag, 'mavlink_bridge').get('link_lost_events', 0)) >= 1
    finally:
        drv.close()
