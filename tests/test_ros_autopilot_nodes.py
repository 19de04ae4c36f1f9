"""The four autopilot nodes over DDS, each driven by synthetic inputs from the test (wall time).

lead_ingest: good fixes make leash/lead follow the lead; every kind of bad
input is rejected, counted under its own key on /diagnostics, and does not move
leash/lead; silence for lead_timeout is reported lost and leash/lead stops.
reference_generator: disengaged by default, engaged by leash/engage, estop,
lead lost and the leash_min rule all give speed 0.
surge / heading controllers: fresh inputs give throttle and steer of the right
sign, the steer never exceeds its limit nor the heel limit (which follows the applied throttle),
stale odometry and estop give 0.
"""
import math
import threading
import time

import pytest

from ros_harness import RosGraph  # noqa: F401  (the graph fixture comes from conftest)

pytestmark = [pytest.mark.ros, pytest.mark.wall_clock]

from pwc_msgs_py import topics  # noqa: E402
from pwc_msgs_py.geodesy import LocalTangentPlane  # noqa: E402
from pwc_msgs_py.messages import (CraftState, STATUS_NO_FIX, boolean, float64, navsatfix,  # noqa: E402
                                  odometry, pose_stamped, twist_stamped)


def diag_of(rec, node_name):
    """Key values and level of the latest /diagnostics status of node_name (or None)."""
    msgs, _ = rec.snapshot()
    for arr in reversed(msgs):
        for st in arr.status:
            if st.name.split('/')[-1] == node_name:
                d = {kv.key: kv.value for kv in st.values}
                d['_level'] = st.level[0] if isinstance(st.level, (bytes, bytearray)) else int(st.level)
                return d
    return None


def matched(graph, pubs, timeout=15.0):
    return graph.wait_for(lambda: all(p.get_subscription_count() > 0 for p in pubs), timeout)


class Feeder:
    """Publishes callables' messages at a fixed wall rate from a thread, while `on`."""

    def __init__(self, rate=20.0):
        self.period = 1.0 / rate
        self.jobs = []           # (publisher, make() -> msg or None)
        self.on = True
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def add(self, pub, make):
        self.jobs.append((pub, make))

    def start(self):
        self._thread.start()
        return self

    def _run(self):
        while not self._stop.is_set():
            if self.on:
                for pub, make in self.jobs:
                    m = make()
                    if m is not None:
                        try:
                            pub.publish(m)
                        except Exception:
                            return
            time.sleep(self.period)

    def stop(self):
        self._stop.set()
        self._thread.join(2.0)


# ---------------------------------------------------------------------------- lead_ingest
def test_lead_ingest_filters_rejects_every_bad_input_and_reports_lost(graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TwistStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import NavSatFix

    lead_timeout = 1.5
    graph.start('pwc_autopilot_ros', 'lead_ingest',
                params={'lead_timeout': lead_timeout, 'inputs.odom': True, 'rate': 20.0})
    lead = graph.subscribe(topics.LEASH_LEAD, Odometry)
    smoothed = graph.subscribe(topics.LEASH_LEAD_SMOOTHED, PoseWithCovarianceStamped)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    pub_fix = graph.publisher(topics.LEAD_FIX, NavSatFix)
    pub_pose = graph.publisher(topics.LEAD_POSE, PoseStamped)
    pub_odom = graph.publisher(topics.LEAD_ODOM, Odometry)
    pub_vel = graph.publisher(topics.LEAD_VELOCITY, TwistStamped)
    assert matched(graph, (pub_fix, pub_pose, pub_odom, pub_vel)), 'lead_ingest did not subscribe'

    ltp = LocalTangentPlane(57.60, 11.60)
    t0 = time.time()
    speed = 5.0

    def truth(t):
        return 30.0 + speed * (t - t0), 10.0

    def good_fix():
        t = time.time()
        lat, lon, _ = ltp.to_geodetic(*truth(t))
        return navsatfix(t, lat, lon, 0.0, sigma=0.5)

    # 1. good fixes at 5 Hz: leash/lead follows the lead
    until = time.monotonic() + 4.0
    while time.monotonic() < until:
        pub_fix.publish(good_fix())
        time.sleep(0.2)
    assert graph.wait_for(lambda: len(lead) > 20, 5.0), 'no leash/lead'
    m = lead.last
    stamp = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
    tx, ty = truth(stamp)
    p = m.pose.pose.position
    assert math.hypot(p.x - tx, p.y - ty) < 3.0, (p.x, p.y, tx, ty)
    assert m.twist.twist.linear.x == pytest.approx(speed, abs=1.5)
    q = m.pose.pose.orientation
    assert abs(math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))) < 0.3   # course East
    assert m.header.frame_id == 'map' and m.child_frame_id == 'base_link'
    assert m.pose.covariance[0] > 0.0 and m.pose.covariance[7] > 0.0

    # 2. every kind of bad input, between good fixes
    nan = float('nan')

    def bad_inputs():
        t = time.time()
        lat, lon, _ = ltp.to_geodetic(*truth(t))
        jump_lat, jump_lon, _ = ltp.to_geodetic(truth(t)[0] + 500.0, 10.0)
        odom_nan = odometry(CraftState(t, nan, 10.0, yaw=0.0, u=speed))
        return [
            (pub_fix, navsatfix(t, nan, lon), 'fix_rejected_non_finite'),
            (pub_fix, navsatfix(t, 95.0, lon), 'rejected_lat_lon_out_of_range'),
            (pub_fix, navsatfix(t, lat, lon, status=STATUS_NO_FIX), 'rejected_no_fix'),
            (pub_fix, navsatfix(t + 30.0, lat, lon), 'rejected_future_stamp'),
            (pub_fix, navsatfix(t - 1.0, lat, lon), 'rejected_out_of_order'),
            (pub_fix, navsatfix(t, jump_lat, jump_lon, sigma=0.5), 'rejected_gate'),
            (pub_odom, odom_nan, 'odom_rejected_non_finite'),
            (pub_pose, pose_stamped(t, truth(t)[0], nan, 0.0), 'pose_rejected_non_finite'),
            (pub_vel, twist_stamped(t, nan, 0.0), 'velocity_rejected_non_finite'),
        ]

    lead.clear()
    keys = []
    for i in range(9):
        pub_fix.publish(good_fix())
        time.sleep(0.1)
        pub, msg, key = bad_inputs()[i]
        pub.publish(msg)
        keys.append(key)
        time.sleep(0.1)

    def all_counted():
        d = diag_of(diag, 'lead_ingest')
        return d is not None and all(int(d.get(k, '0')) >= 1 for k in keys)

    give_up = time.monotonic() + 10.0
    while not all_counted() and time.monotonic() < give_up:
        pub_fix.publish(good_fix())
        graph.wait_for(lambda: False, 0.2)     # sleeps, and fails if the node died
    d = diag_of(diag, 'lead_ingest')
    assert all_counted(), {k: (d or {}).get(k) for k in keys}
    assert int(d['rejected_non_finite']) >= 4
    msgs, _ = lead.snapshot()
    assert len(msgs) > 20
    for m in msgs:        # no bad input moved leash/lead off the lead
        stamp = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        tx, ty = truth(stamp)
        p = m.pose.pose.position
        assert math.isfinite(p.x) and math.isfinite(p.y)
        assert math.hypot(p.x - tx, p.y - ty) < 3.0, (p.x, p.y, tx, ty)
    # leash/lead_smoothed: where the lead was smoother_lag (4 s, config default) before the newest fix, on the
    # lead's track, stamped with that time; no bad input moved it either
    smsgs, srx = smoothed.snapshot()
    assert len(smsgs) >= 5, len(smsgs)
    wall_of_monotonic = time.time() - time.monotonic()
    for m, rx in zip(smsgs, srx):
        stamp = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        assert m.header.frame_id == 'map'
        assert 3.9 <= rx + wall_of_monotonic - stamp <= 6.0, rx + wall_of_monotonic - stamp
        tx, ty = truth(stamp)
        p = m.pose.pose.position
        assert math.hypot(p.x - tx, p.y - ty) < 1.5, (p.x, p.y, tx, ty)
        assert 0.0 < m.pose.covariance[0] < 1.0 and 0.0 < m.pose.covariance[7] < 1.0

    # 3. silence for lead_timeout: lost, WARN, and leash/lead stops
    def lost():
        d = diag_of(diag, 'lead_ingest')
        return d is not None and d.get('lead_lost') == 'True' and d['_level'] == 1
    assert graph.wait_for(lost, lead_timeout + 5.0), diag_of(diag, 'lead_ingest')
    n = len(lead)
    time.sleep(1.0)
    assert len(lead) == n, 'leash/lead still published while the lead is lost'
    # and it comes back with the lead
    for _ in range(5):
        pub_fix.publish(good_fix())
        time.sleep(0.2)
    assert graph.wait_for(lambda: len(lead) > n + 5, 5.0)


# ---------------------------------------------------------------------------- reference_generator
def test_reference_generator_modes_engage_estop_lead_lost_and_leash_min(graph):
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Bool, Float64, String
    from std_srvs.srv import SetBool

    graph.start('pwc_autopilot_ros', 'reference_generator', params={'lead_message_timeout': 0.5})
    speed = graph.subscribe(topics.REF_SPEED, Float64)
    heading = graph.subscribe(topics.REF_HEADING, Float64)
    mode = graph.subscribe(topics.SEA_MODE, String)
    limit = graph.subscribe(topics.REF_THROTTLE_LIMIT, Float64)
    pub_lead = graph.publisher(topics.LEASH_LEAD, Odometry)
    pub_odom = graph.publisher(topics.PWC_ODOM, Odometry)
    pub_estop = graph.publisher(topics.ESTOP, Bool)
    assert matched(graph, (pub_lead, pub_odom)), 'reference_generator did not subscribe'

    t0 = time.time()
    lead = {'x0': 36.0, 'speed': 3.0, 'on': True}

    def lead_msg():
        if not lead['on']:
            return None
        t = time.time()
        x = lead['x0'] + lead['speed'] * (t - t0)
        return odometry(CraftState(t, x, 0.0, yaw=0.0, u=lead['speed']))

    feeder = Feeder(20.0)
    feeder.add(pub_lead, lead_msg)
    feeder.add(pub_odom, lambda: odometry(CraftState(time.time(), 0.0, 0.0, yaw=0.0, u=0.0)))
    feeder.start()
    try:
        def recent(rec, n=5):
            msgs, _ = rec.snapshot()
            return [m.data for m in msgs[-n:]] if len(msgs) >= n else None

        def mode_is(value):
            return lambda: mode.last is not None and mode.last.data == value

        def speed_zero():
            v = recent(speed)
            return v is not None and all(x == 0.0 for x in v)

        # disengaged by default (autostart false)
        assert graph.wait_for(mode_is('disengaged'), 15.0), mode.last
        assert graph.wait_for(speed_zero, 5.0)
        assert graph.wait_for(lambda: limit.last is not None and limit.last.data == 1.0, 5.0)

        # engage through leash/engage
        with graph.lock:
            client = graph.node.create_client(SetBool, topics.SRV_ENGAGE)
        assert client.wait_for_service(timeout_sec=10.0)
        fut = client.call_async(SetBool.Request(data=True))
        assert graph.wait_for(fut.done, 10.0)
        assert fut.result().success
        assert graph.wait_for(mode_is('wake'), 10.0), mode.last
        assert graph.wait_for(lambda: speed.last is not None and speed.last.data > 0.5, 10.0), speed.last
        assert abs(heading.last.data) < 0.3        # along the lead's track, East

        # estop overrides everything
        pub_estop.publish(boolean(True))
        assert graph.wait_for(mode_is('estop'), 5.0), mode.last
        assert graph.wait_for(speed_zero, 5.0)
        pub_estop.publish(boolean(False))
        assert graph.wait_for(mode_is('wake'), 5.0), mode.last
        assert graph.wait_for(lambda: speed.last.data > 0.1, 10.0)

        # lead silent -> lead_lost, speed 0; back when it returns
        lead['on'] = False
        assert graph.wait_for(mode_is('lead_lost'), 5.0), mode.last
        assert graph.wait_for(speed_zero, 3.0)
        lead['on'] = True
        assert graph.wait_for(mode_is('wake'), 5.0), mode.last
        assert graph.wait_for(lambda: speed.last.data > 0.1, 10.0)

        # the leash_min rule: the lead 15 m ahead (stopped) -> speed 0 at once
        lead.update(x0=15.0, speed=0.0)
        assert graph.wait_for(speed_zero, 5.0), recent(speed)
        time.sleep(1.0)
        assert all(v == 0.0 for v in recent(speed, 10))
        assert mode.last.data == 'wake'
    finally:
        feeder.stop()


# ---------------------------------------------------------------------------- controllers
def test_controllers_sign_limit_stale_and_estop(graph):
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Bool, Float64

    limit_deg = 20.0
    limit = math.radians(limit_deg)
    graph.start('pwc_autopilot_ros', 'surge_controller')
    # the heel limit lifted (its range's top): here the steer limit is what binds (the next test has the heel limit)
    graph.start('pwc_autopilot_ros', 'heading_controller',
                params={'steer_limit_deg': limit_deg, 'max_lateral_accel': 50.0})
    throttle = graph.subscribe(topics.CMD_THROTTLE, Float64)
    steer = graph.subscribe(topics.CMD_STEER, Float64)
    pub_speed = graph.publisher(topics.REF_SPEED, Float64)
    pub_heading = graph.publisher(topics.REF_HEADING, Float64)
    pub_odom = graph.publisher(topics.PWC_ODOM, Odometry)
    pub_estop = graph.publisher(topics.ESTOP, Bool)
    assert matched(graph, (pub_speed, pub_heading, pub_odom)), 'controllers did not subscribe'
    assert graph.wait_for(lambda: pub_heading.get_subscription_count() >= 2
                          and pub_odom.get_subscription_count() >= 2, 15.0)

    ref = {'heading': 0.3, 'odom': True}
    feeder = Feeder(20.0)
    feeder.add(pub_speed, lambda: float64(5.0))
    feeder.add(pub_heading, lambda: float64(ref['heading']))
    feeder.add(pub_odom, lambda: odometry(CraftState(time.time(), 0.0, 0.0, yaw=0.0, u=3.0))
               if ref['odom'] else None)
    feeder.start()
    try:
        def last(rec, n=5):
            msgs, _ = rec.snapshot()
            return [m.data for m in msgs[-n:]] if len(msgs) >= n else None

        def both_zero():
            a, b = last(throttle), last(steer)
            return a is not None and b is not None and all(x == 0.0 for x in a + b)

        def driving():
            a, b = last(throttle), last(steer)
            return a is not None and b is not None and all(x > 0.05 for x in a) and all(x > 0.0 for x in b)

        # reference 0.3 rad to port of the craft's heading: positive steer; 5 m/s > 3 m/s: throttle
        assert graph.wait_for(driving, 15.0), (last(throttle), last(steer))
        assert all(0.0 <= x <= 1.0 for x in last(throttle))

        # a large error to starboard saturates at the limit, never beyond
        ref['heading'] = -2.5
        assert graph.wait_for(lambda: last(steer) is not None and all(x < -0.9 * limit for x in last(steer)), 5.0)
        time.sleep(0.5)

        # stale odometry -> throttle 0 and steer 0
        ref['odom'] = False
        assert graph.wait_for(both_zero, 5.0), (last(throttle), last(steer))
        ref.update(odom=True, heading=0.3)
        assert graph.wait_for(driving, 5.0)

        # estop -> 0 until released
        pub_estop.publish(boolean(True))
        assert graph.wait_for(both_zero, 5.0)
        time.sleep(0.5)
        assert both_zero()
        pub_estop.publish(boolean(False))
        assert graph.wait_for(driving, 5.0)

        msgs, _ = steer.snapshot()
        assert max(abs(m.data) for m in msgs) <= limit + 1e-12
        assert min(m.data for m in msgs) < -0.9 * limit
        msgs, _ = throttle.snapshot()
        assert all(0.0 <= m.data <= 1.0 for m in msgs)
    finally:
        feeder.stop()


def test_heading_controller_holds_the_heel_limit_and_follows_the_applied_throttle(graph):
    """At 6 m/s a 2.5 rad heading error asks full nozzle, but the default heel limit (5 m/s^2) holds
    it at a / (u K(u) ratio): 19.9 deg with the Table 5 throttle (ratio 1), half that with twice the
    throttle (twice the jet's momentum flux, twice the authority)."""
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64
    from pwc_autopilot_ros.control.pole_placement import nomoto_at, steady_state_throttle

    u = 6.0
    graph.start('pwc_autopilot_ros', 'heading_controller')
    steer = graph.subscribe(topics.CMD_STEER, Float64)
    pub_heading = graph.publisher(topics.REF_HEADING, Float64)
    pub_odom = graph.publisher(topics.PWC_ODOM, Odometry)
    pub_throttle = graph.publisher(topics.CMD_THROTTLE, Float64)
    assert matched(graph, (pub_heading, pub_odom, pub_throttle)), 'heading_controller did not subscribe'
    x_ss = steady_state_throttle(u)
    applied = {'throttle': x_ss}
    feeder = Feeder(20.0)
    feeder.add(pub_heading, lambda: float64(-2.5))
    feeder.add(pub_odom, lambda: odometry(CraftState(time.time(), 0.0, 0.0, yaw=0.0, u=u)))
    feeder.add(pub_throttle, lambda: float64(applied['throttle']))
    feeder.start()
    try:
        def settled_at(value):
            msgs, _ = steer.snapshot()
            tail = [m.data for m in msgs[-5:]]
            return len(tail) == 5 and all(abs(x - value) < 1e-6 for x in tail)

        heel_limit = 5.0 / (u * nomoto_at(u)[0])
        assert math.radians(15.0) < heel_limit < math.radians(24.0)    # below the 24 deg steer limit
        assert graph.wait_for(lambda: settled_at(-heel_limit), 10.0), steer.last
        applied['throttle'] = 2.0 * x_ss
        assert graph.wait_for(lambda: settled_at(-heel_limit / 2.0), 5.0), steer.last
        msgs, _ = steer.snapshot()
        assert max(abs(m.data) for m in msgs) <= heel_limit + 1e-9
    finally:
        feeder.stop()
