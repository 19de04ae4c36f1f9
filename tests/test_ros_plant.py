"""The plant node over DDS: identification experiments through its topics (thesis
Tables 4 and 5, section 4.1), open-loop behaviour, and refusal of bad commands."""
import math
import threading
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, Float64

from pwc_msgs_py import topics
from pwc_msgs_py.messages import state_from_odometry
from pwc_sim_ros.physics.craft_parameters import CraftParameters
from pwc_sim_ros.physics.identification import NOMOTO_TARGETS, SURGE_TARGETS, fit_nomoto, fit_surge_step, \
    throttle_for_speed

pytestmark = [pytest.mark.ros, pytest.mark.wall_clock]

IDEAL_ACTUATORS = {'throttle_time_constant': 0.0, 'steer_rate_deg': 1000.0}


class CommandStream:
    """Publishes throttle and steer at 50 Hz (wall) from a thread, values settable."""

    def __init__(self, graph):
        self.throttle_pub = graph.publisher(topics.CMD_THROTTLE, Float64)
        self.steer_pub = graph.publisher(topics.CMD_STEER, Float64)
        self.throttle, self.steer = 0.0, 0.0
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()

    def _run(self):
        while not self._stop.is_set():
            self.throttle_pub.publish(Float64(data=self.throttle))
            self.steer_pub.publish(Float64(data=self.steer))
            time.sleep(0.02)

    def stop(self):
        self._stop.set()
        self._t.join(1.0)


def series(recorder):
    msgs, _ = recorder.snapshot()
    states = [state_from_odometry(m) for m in msgs]
    return (np.array([s.t for s in states]), np.array([s.u for s in states]),
            np.array([s.r for s in states]), states)


def start_plant(graph, **params):
    p = {'publish_clock': True, 'real_time_factor': 4.0, 'cmd_timeout': 5.0}
    p.update(params)
    graph.start('pwc_sim_ros', 'plant', params=p)
    odom = graph.subscribe(topics.PWC_ODOM, Odometry)
    assert graph.wait_for(lambda: len(odom) > 5, 20.0), 'no pwc/odom'
    return odom


@pytest.mark.parametrize('throttle, speed, time_constant', SURGE_TARGETS)
def test_surge_step_through_topics_matches_table5(graph, throttle, speed, time_constant):
    odom = start_plant(graph, **IDEAL_ACTUATORS)
    cmd = CommandStream(graph)
    try:
        cmd.throttle = throttle
        t0 = series(odom)[0][-1]
        assert graph.wait_for(lambda: series(odom)[0][-1] > t0 + 15.0, 30.0)
    finally:
        cmd.stop()
    t, u, _, _ = series(odom)
    moving = np.nonzero(u > 1e-6)[0]
    t_step = t[moving[0] - 1]
    sel = t >= t_step
    fit = fit_surge_step(t[sel], np.full(sel.sum(), throttle), u[sel])
    assert fit.steady_state == pytest.approx(speed, rel=0.05)
    assert fit.time_constant == pytest.approx(time_constant, rel=0.20)


@pytest.mark.parametrize('speed, gain, time_constant', NOMOTO_TARGETS)
def test_steer_step_through_topics_matches_table4(graph, speed, gain, time_constant):
    hold = throttle_for_speed(speed, CraftParameters())
    odom = start_plant(graph, initial_speed=speed, **IDEAL_ACTUATORS)
    cmd = CommandStream(graph)
    steer = math.radians(15.0)   # topic sign: positive turns to port (ENU yaw rate > 0)
    try:
        cmd.throttle = hold
        t0 = series(odom)[0][-1]
        assert graph.wait_for(lambda: series(odom)[0][-1] > t0 + 8.0, 30.0)
        cmd.steer = steer
        t1 = series(odom)[0][-1]
        assert graph.wait_for(lambda: series(odom)[0][-1] > t1 + 4.0, 30.0)
    finally:
        cmd.stop()
    t, u, r, _ = series(odom)
    turning = np.nonzero((t > t1 - 1.0) & (np.abs(r) > 1e-9))[0]
    t_step = t[turning[0] - 1]
    sel = (t >= t_step - 0.5) & (t <= t_step + 3.0)
    x = np.where(t[sel] > t_step, steer, 0.0)
    assert u[sel][0] == pytest.approx(speed, rel=0.05)   # the run was at the table's speed
    fit = fit_nomoto(t[sel], x, r[sel])
    assert fit.gain > 0, 'positive steer must turn the craft to port (positive ENU yaw rate)'
    assert fit.gain == pytest.approx(gain, rel=0.10)
    assert fit.time_constant == pytest.approx(time_constant, rel=0.25)


def test_plant_at_rest_publishes_contract_topics_and_stays_put(graph):
    graph.start('pwc_sim_ros', 'plant', params={'publish_clock': True, 'real_time_factor': 4.0,
                                                 'initial_pose': [10.0, -5.0, 1.0]})
    odom = graph.subscribe(topics.PWC_ODOM, Odometry)
    clock = graph.subscribe(topics.CLOCK, Clock)
    vent = graph.subscribe(topics.JET_VENTILATED, Bool)
    height = graph.subscribe(topics.TRUTH_WAVE_HEIGHT, Float64)
    assert graph.wait_for(lambda: len(odom) > 50 and len(clock) > 10 and len(vent) and len(height), 20.0)
    # the truth stays on sim/truth/sea/* (sea_truth_to_autopilot defaults to false)
    assert graph.node.count_publishers(topics.WAVE_HEIGHT) == 0
    t, u, r, states = series(odom)
    assert t[-1] > t[0] + 0.5
    for s in states:
        assert (s.x, s.y) == pytest.approx((10.0, -5.0), abs=1e-6)
        assert s.yaw == pytest.approx(1.0, abs=1e-9)
    assert height.last.data == 0.0 and vent.last.data is False


def test_bad_commands_are_refused_counted_and_never_move_the_craft(graph):
    graph.start('pwc_sim_ros', 'plant', params={'publish_clock': True, 'real_time_factor': 4.0})
    odom = graph.subscribe(topics.PWC_ODOM, Odometry)
    diag = graph.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    thr = graph.publisher(topics.CMD_THROTTLE, Float64)
    steer = graph.publisher(topics.CMD_STEER, Float64)
    assert graph.wait_for(lambda: len(odom) > 5, 20.0)
    deadline = time.monotonic() + 3.0
    while time.monotonic() < deadline:
        for v in (float('nan'), float('inf'), 1.5, -0.2):
            thr.publish(Float64(data=v))
        for v in (float('nan'), -float('inf'), 1.0):
            steer.publish(Float64(data=v))
        time.sleep(0.02)

    def counters():
        out = {}
        for arr in diag.snapshot()[0]:
            for st in arr.status:
                if st.name.endswith('plant'):
                    out.update({kv.key: kv.value for kv in st.values})
        return out
    keys = ('rejected_throttle_nonfinite', 'rejected_throttle_out_of_range',
            'rejected_steer_nonfinite', 'rejected_steer_out_of_range')
    assert graph.wait_for(lambda: all(int(counters().get(k, 0)) > 0 for k in keys), 10.0), counters()
    _, u, _, states = series(odom)
    assert np.all(np.abs(u) < 1e-9) and all(abs(s.x) < 1e-9 and abs(s.y) < 1e-9 for s in states)
    assert graph.processes[0].alive()


def test_estop_and_stale_commands_give_zero_thrust(graph):
    odom = start_plant(graph, cmd_timeout=0.5)
    cmd = CommandStream(graph)
    estop = graph.publisher(topics.ESTOP, Bool)
    try:
        cmd.throttle = 0.32
        t0 = series(odom)[0][-1]
        assert graph.wait_for(lambda: series(odom)[0][-1] > t0 + 6.0, 30.0)
        u_running = series(odom)[1][-1]
        assert u_running > 4.0
        estop.publish(Bool(data=True))
        t1 = series(odom)[0][-1]
        assert graph.wait_for(lambda: series(odom)[0][-1] > t1 + 6.0, 30.0)
        assert series(odom)[1][-1] < 0.5 * u_running          # coasting down, no thrust
        estop.publish(Bool(data=False))
        t2 = series(odom)[0][-1]
        assert graph.wait_for(lambda: series(odom)[1][-1] > u_running * 0.9, 30.0)
    finally:
        cmd.stop()
    # commands stop: after cmd_timeout the plant treats them as zero throttle
    t3, u3 = series(odom)[0][-1], series(odom)[1][-1]
    assert graph.wait_for(lambda: series(odom)[0][-1] > t3 + 6.0, 30.0)
    assert series(odom)[1][-1] < 0.5 * u3
