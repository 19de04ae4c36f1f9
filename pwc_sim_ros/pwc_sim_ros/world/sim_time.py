"""Simulated time and sea truth, shared by the two simulators (`plant` and `mavlink_vehicle`).

Both nodes own a plant that they step in fixed RK4 steps so that simulated
time runs real_time_factor times faster than the wall, and, with
publish_clock, both are the one source of /clock for every use_sim_time node.
What they have in common lives here so that the two behave alike:

- SIM_TIME_SPECS: the parameters real_time_factor, publish_clock, clock_rate,
  clock_wait_subscribers, clock_wait_timeout (same names, defaults and ranges
  in both nodes).
- SimulatedTime (pure, no rclpy): the wall-clock -> simulated-time mapping.
  Simulated time is held at its start value until /clock has
  clock_wait_subscribers subscriptions (plus 0.5 s for discovery to settle)
  or clock_wait_timeout passes; then target(wall) = sim_start + (wall -
  wall_start) * rtf. A simulator that cannot keep up calls slip(): simulated
  time then falls behind instead of running away.
- ClockPublisher: /clock at clock_rate (simulated time), published as the
  plant steps.
- SeaTruthPublisher: the sea truth of the contract, sim/truth/sea/wave_height,
  wave_period, wave_direction (transient-local: on start, every wall
  second and when waves.start_time is reached), wave_phase and
  pwc/jet_ventilated (with the craft state); on sea/* too when
  sea_truth_to_autopilot is true.
- ImuPublisher: pwc/imu from the simulated SBG Ellipse2-D (physics.imu).

The two publisher classes are node-side helpers (rclpy and message types are
imported when one is built, never at module import).
"""
from __future__ import annotations

import math
from typing import Callable, Optional

from pwc_msgs_py.params import ParamSpec

SIM_TIME_SPECS = (
    ParamSpec('real_time_factor', 1.0, 'simulated seconds per wall second', min=0.05, max=50.0, dynamic=False),
    ParamSpec('publish_clock', False, 'publish /clock (simulated time for use_sim_time nodes)', dynamic=False),
    ParamSpec('clock_rate', 100.0, '/clock rate, simulated time', 'Hz', min=10.0, max=1000.0, dynamic=False),
    ParamSpec('clock_wait_subscribers', 0, 'hold simulated time at 0 until /clock has this many subscriptions '
              '(the scenario runner sets it to the number of use_sim_time nodes, so nothing misses the start)',
              min=0, max=1000, dynamic=False),
    ParamSpec('clock_wait_timeout', 30.0, 'start anyway after this long waiting for clock_wait_subscribers',
              's (wall)', min=0.0, max=600.0, dynamic=False),
)

SETTLE_AFTER_MATCH = 0.5    # wall s between /clock reaching its subscriber count and the start


class SimulatedTime:
    """Simulated time at a real-time factor, held at the start until /clock has its subscribers.

    All times given to it are wall seconds of one monotonic clock (time.monotonic()).
    hold: hold simulated time until wait_subscribers subscriptions (publish_clock and
    clock_wait_subscribers > 0 in the nodes).
    """

    def __init__(self, real_time_factor: float, wall_now: float, hold: bool = False,
                 wait_subscribers: int = 0, wait_timeout: float = 30.0, sim_start: float = 0.0):
        self.rtf = float(real_time_factor)
        self.wait_subscribers = int(wait_subscribers)
        self.waiting = bool(hold) and self.wait_subscribers > 0
        self.wait_deadline = wall_now + float(wait_timeout)
        self.wait_matched_at: Optional[float] = None
        self.started_without_subscribers = False
        self.wall_start = wall_now
        self.sim_start = float(sim_start)
        self.slips = 0

    def target(self, wall_now: float, subscriber_count: Callable[[], int] = lambda: 0,
               sim_now: Optional[float] = None) -> Optional[float]:
        """The simulated time the plant should have reached at wall_now; None while held.

        sim_now: the plant's time, from which simulated time starts when the hold ends
        (default: where it was held).
        """
        if self.waiting:
            if self.wait_matched_at is None and subscriber_count() >= self.wait_subscribers:
                self.wait_matched_at = wall_now
            ready = self.wait_matched_at is not None and wall_now - self.wait_matched_at >= SETTLE_AFTER_MATCH
            if not ready and wall_now < self.wait_deadline:
                return None
            self.started_without_subscribers = not ready
            self.waiting = False
            self.wall_start = wall_now
            if sim_now is not None:
                self.sim_start = float(sim_now)
        return self.sim_start + (wall_now - self.wall_start) * self.rtf

    def slip(self, wall_now: float, sim_now: float) -> None:
        """The plant could not keep up: simulated time continues from sim_now at wall_now."""
        self.wall_start = wall_now
        self.sim_start = float(sim_now)
        self.slips += 1


class ClockPublisher:
    """/clock from a simulator, every 1 / clock_rate of simulated time (stamp = offset + sim time)."""

    def __init__(self, node, clock_rate: float, dt: float, offset: float = 0.0):
        from rosgraph_msgs.msg import Clock as ClockMsg
        from pwc_msgs_py import topics
        self._msg_type = ClockMsg
        self.pub = node.create_publisher(ClockMsg, topics.CLOCK, 10)
        # on the step grid: every steps_per_clock steps of dt, as the plant always did
        self.period = max(1, round(1.0 / (clock_rate * dt))) * dt
        self._half_dt = 0.5 * dt
        self.offset = offset
        self._next = self.period
        self.masters = ClockMasterWatch('clock_masters')     # another graph's /clock on this domain

    def check_masters(self, node, wall: float, diag) -> None:
        """Free-running: report a second /clock publisher on the graph (ClockMasterWatch)."""
        self.masters.check(node, wall, diag, 'every use_sim_time node of this graph takes both clocks')

    def subscription_count(self) -> int:
        return self.pub.get_subscription_count()

    def on_time(self, sim_time: float) -> None:
        """Call after the plant stepped to sim_time: publishes once if a /clock tick is due."""
        if sim_time + self._half_dt < self._next:
            return
        from pwc_msgs_py.messages import stamp_from_seconds
        while self._next <= sim_time + self._half_dt:
            self._next += self.period
        c = self._msg_type()
        c.clock = stamp_from_seconds(self.offset + sim_time)
        self.pub.publish(c)


class SeaTruthPublisher:
    """The plant's sea truth for a plant_setup.SimulatedCraft.

    Always on sim/truth/sea/* (contract additions of 2026-12-15); on the autopilot's sea/*
    only when ``sea_truth_to_autopilot`` is true (the plant's parameter, default false: the
    sea_state_estimator publishes sea/* from the craft's own IMU). A node that does not
    declare the parameter (the simulated MAVLink craft) keeps publishing its truth on sea/*.
    """

    def __init__(self, node, craft, values: dict):
        from std_msgs.msg import Bool, Float64
        from pwc_msgs_py import topics
        from pwc_msgs_py.qos import publisher_qos
        self.topics = topics
        self.craft = craft
        self.height = float(values['waves.height'])
        self.period = float(values['waves.period'])
        self.direction = float(values['waves.direction'])
        self.to_autopilot = bool(values.get('sea_truth_to_autopilot', True))
        self.pub_vent = node.create_publisher(Bool, topics.JET_VENTILATED, publisher_qos(topics.JET_VENTILATED))
        names = (topics.WAVE_DIRECTION, topics.WAVE_PERIOD, topics.WAVE_HEIGHT, topics.WAVE_PHASE)
        self.pub_truth = {name: node.create_publisher(Float64, topics.TRUTH_OF[name],
                                                      publisher_qos(topics.TRUTH_OF[name])) for name in names}
        self.pub_sea = ({name: node.create_publisher(Float64, name, publisher_qos(name)) for name in names}
                        if self.to_autopilot else {})

    def _publish(self, name: str, value: float) -> None:
        from pwc_msgs_py.messages import float64
        msg = float64(value)
        self.pub_truth[name].publish(msg)
        if self.to_autopilot:
            self.pub_sea[name].publish(msg)

    def publish_sea_state(self) -> None:
        """wave_height (0 until the waves act), wave_period, wave_direction (ENU, wrapped)."""
        from pwc_msgs_py.frames import wrap_angle
        t = self.topics
        height = self.height if self.craft.waves_active else 0.0
        self._publish(t.WAVE_HEIGHT, height)
        self._publish(t.WAVE_PERIOD, self.period)
        self._publish(t.WAVE_DIRECTION, wrap_angle(self.direction))

    def publish_state_truth(self) -> None:
        """pwc/jet_ventilated, and wave_phase while the waves act (with each craft state)."""
        from pwc_msgs_py.messages import boolean
        self.pub_vent.publish(boolean(self.craft.jet_ventilated))
        phase = self.craft.wave_phase
        if phase is not None:
            self._publish(self.topics.WAVE_PHASE, phase)


# -- lockstep ---------------------------------------------------------------------------------
LOCKSTEP_SPECS = (
    ParamSpec('lockstep', False, 'lockstep simulated time (docs/lockstep.md): /clock advances only when every '
              'node of lockstep_participants has acknowledged the previous tick; real_time_factor is then a '
              'ceiling. Off: free-running real time (hardware, ros2 run by hand)', dynamic=False),
    ParamSpec('lockstep_participants', [], 'fully qualified names of the nodes that acknowledge each tick '
              '(the scenario runner fills it in)', kind='str_array', dynamic=False),
    ParamSpec('lockstep_timeout', 10.0, 'a participant that has not acknowledged a tick within this long is '
              'reported late (diagnostics lockstep_late_<node>, metrics) and the tick ends without it',
              's (wall)', min=0.1, max=600.0, dynamic=False),
    ParamSpec('lockstep_max_period', 0.1, 'longest simulated step between two /clock ticks when no participant '
              'asks for an earlier one', 's', min=0.001, max=10.0, dynamic=False),
)

LOCKSTEP_RESEND = 0.5       # wall s: /clock is sent again while acknowledgements are missing
CLOCK_MASTER_CHECK_PERIOD = 1.0   # wall s between two counts of the graph's /clock publishers


class ClockMasterWatch:
    """Counts the graph's /clock publishers once a wall second (CLOCK_MASTER_CHECK_PERIOD), for a
    simulator that publishes /clock, lockstep or free-running.

    A second /clock publisher is another graph on this ROS_DOMAIN_ID (or a stray hand-run plant):
    every use_sim_time node of this graph then takes both clocks, and in lockstep the other graph's
    acknowledgements (the same node names) mix with this one's (docs/lockstep.md, "Two graphs on
    one domain"). The most seen (this simulator included) is set in the node's diagnostics under
    ``key`` and logged as an error once per increase.
    """

    def __init__(self, key: str):
        self.key = key
        self.most = 1                   # most /clock publishers seen on the graph (this one included)
        self.checked = -math.inf        # wall time of the last look at the graph

    def check(self, node, wall: float, diag, consequence: str) -> None:
        if wall - self.checked < CLOCK_MASTER_CHECK_PERIOD:
            return
        from pwc_msgs_py import topics
        if self.checked == -math.inf:
            diag.set(self.key, self.most)            # readers see the count from the first look on
        self.checked = wall
        n = node.count_publishers(topics.CLOCK)
        if n > self.most:
            self.most = n
            diag.set(self.key, n)
            node.get_logger().error(f'{n} publishers of /clock on this ROS_DOMAIN_ID (another graph?); '
                                    f'{consequence}')


class LockstepMaster:
    """The clock master's side of lockstep (docs/lockstep.md); the plant owns one.

    Tracks the acknowledgements (node_support.LOCKSTEP_ACK_TOPIC) of the participants
    for the last /clock tick sent, says when the tick is complete and which time the
    next tick should carry (the earliest time a participant asked for, at most
    max_period ahead; None while a participant holds the world), and reports a
    participant that missed lockstep_timeout (late counts by node).
    on_complete() is called from the acknowledgement callback when the last one arrives.
    """

    def __init__(self, node, participants, timeout: float, max_period: float, on_complete: Callable[[], None]):
        from rosgraph_msgs.msg import Clock as ClockMsg
        from sensor_msgs.msg import TimeReference
        from pwc_msgs_py import topics
        from pwc_msgs_py.node_support import LOCKSTEP_ACK_TOPIC, lockstep_ack_qos
        self._clock_type = ClockMsg
        self.participants = [p if p.startswith('/') else '/' + p for p in participants]
        self.timeout = float(timeout)
        self.max_period_ns = int(round(max_period * 1e9))
        self.on_complete = on_complete
        self.pub = node.create_publisher(ClockMsg, topics.CLOCK, 10)
        self.sub = node.create_subscription(TimeReference, LOCKSTEP_ACK_TOPIC, self._on_ack, lockstep_ack_qos())
        self.done = {p: -1 for p in self.participants}
        self.wake = {p: 0 for p in self.participants}
        self.tick_ns: Optional[int] = None
        self.sent_at = 0.0
        self.last_send = 0.0
        self.excused = set()
        self.late: dict = {}
        self.rounds = 0
        self.held_reported = False      # lockstep_round: the hold at the current tick has been reported
        self.clock_masters = ClockMasterWatch('lockstep_clock_masters')   # other graphs on this domain
        # the QoS events of the node's publishers and of the readers in its wait set: built at the
        # first lockstep_round (the node has all its publishers then), looked at once a wall second
        # (node_support.QosEventPoll) instead of in every wait of the master's executor
        self.qos_poll = None

    def subscription_count(self) -> int:
        return self.pub.get_subscription_count()

    def _on_ack(self, msg) -> None:
        name = msg.source if msg.source.startswith('/') else '/' + msg.source
        if name not in self.done:
            return
        done = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if done < self.done[name]:
            return
        self.done[name] = done
        self.wake[name] = msg.time_ref.sec * 1_000_000_000 + msg.time_ref.nanosec
        if self.complete():
            self.on_complete()

    def complete(self) -> bool:
        if self.tick_ns is None:
            return True
        return all(d >= self.tick_ns or p in self.excused for p, d in self.done.items())

    def missing(self):
        return [p for p, d in self.done.items() if self.tick_ns is not None and d < self.tick_ns]

    def next_ns(self) -> Optional[int]:
        """The time of the next tick; None while a participant holds the world at the current one."""
        now = self.tick_ns or 0
        cand = now + self.max_period_ns
        for p in self.participants:
            if p in self.excused and self.done[p] < now:
                continue
            w = self.wake[p]
            if w <= now and self.done[p] >= now:
                return None          # held
            cand = min(cand, max(w, now + 1))
        return cand

    def send(self, tick_ns: int, wall_now: float) -> None:
        if tick_ns != self.tick_ns:
            self.rounds += 1
            self.excused = set()
            self.sent_at = wall_now
        self.tick_ns = tick_ns
        self.last_send = wall_now
        c = self._clock_type()
        c.clock.sec, c.clock.nanosec = divmod(tick_ns, 1_000_000_000)
        self.pub.publish(c)

    def check(self, wall_now: float):
        """While a tick is incomplete: resend it now and then; past the timeout, excuse the late ones.

        Returns the names excused now (the caller reports them)."""
        if self.tick_ns is None or self.complete():
            return []
        if wall_now - self.sent_at > self.timeout:
            late = self.missing()
            for p in late:
                self.excused.add(p)
                self.late[p] = self.late.get(p, 0) + 1
            return late
        if wall_now - self.last_send > LOCKSTEP_RESEND:
            self.send(self.tick_ns, wall_now)
        return []


def lockstep_round(node, master: LockstepMaster, sim_time: SimulatedTime, steps: int, dt_ns: int, diag,
                   begin: Callable[[], None], advance: Callable[[int], None], held: Callable[[], None]) -> None:
    """One round of a lockstep clock master (docs/lockstep.md), the same for `plant` and `mavlink_vehicle`.

    steps: the plant steps of dt_ns taken so far. Once /clock has its readers: begin() and the first
    tick; then, whenever every participant has acknowledged (late ones reported in diag and the log),
    advance(n) steps the plant to n steps (the next tick a participant asked for, on the step grid,
    not beyond the real-time-factor ceiling) and the tick is sent; held() once when a participant holds
    the world. diag: a node_support.DiagnosticsPublisher."""
    import time
    m = master
    if m.qos_poll is None:
        from pwc_msgs_py.node_support import QosEventPoll
        m.qos_poll = QosEventPoll(node)
    m.qos_poll()
    wall = time.monotonic()
    waiting = sim_time.waiting
    target = sim_time.target(wall, m.subscription_count, sim_now=steps * dt_ns * 1e-9)
    if target is None:
        return
    log = node.get_logger()
    if waiting and sim_time.started_without_subscribers:
        log.warning('clock_wait_subscribers not reached; starting simulated time anyway')
    m.clock_masters.check(node, wall, diag, 'this run is not in lockstep any more')
    if m.tick_ns is None:
        begin()
        m.send(steps * dt_ns, wall)
        diag.set('lockstep_state', 'running')
        return
    for name in m.check(wall):
        key = name.strip('/').replace('/', '_')
        diag.count('lockstep_late')
        diag.count(f'lockstep_late_{key}')
        log.warning(f'lockstep: {name} did not acknowledge t = {m.tick_ns * 1e-9:.3f} s '
                    f'within {m.timeout:g} s (wall); going on without it')
    if not m.complete():
        return
    nxt = m.next_ns()
    if nxt is None:
        if not m.held_reported:
            m.held_reported = True
            diag.set('lockstep_state', 'held')
            diag.set('lockstep_rounds', m.rounds)
            held()
        return
    steps_target = -(-nxt // dt_ns)
    if steps_target * dt_ns * 1e-9 > target + 1e-9:
        return          # the real-time-factor ceiling: the steady tick comes back
    m.held_reported = False
    diag.set('lockstep_state', 'running')
    advance(steps_target)
    m.send(steps_target * dt_ns, time.monotonic())
    diag.set('lockstep_rounds', m.rounds)


class ImuPublisher:
    """pwc/imu (sensor_msgs/Imu) from a plant_setup.SimulatedCraft through physics.imu.SimulatedImu.

    ``on_step()`` after every plant step: samples every 1 / imu.rate s of plant time (on the
    step grid), stamped plant time + offset; base_link FLU rates and specific force, map ENU
    orientation. Covariances from the IMU's noise figures (per-sample variances).
    """

    def __init__(self, node, craft, values: dict, offset: float = 0.0):
        from sensor_msgs.msg import Imu
        from pwc_msgs_py import topics
        from pwc_msgs_py.qos import publisher_qos
        from pwc_sim_ros.physics.imu import SimulatedImu, imu_parameters
        self._msg_type = Imu
        self.craft = craft
        self.imu = SimulatedImu(1, imu_parameters(values))
        self.pub = node.create_publisher(Imu, topics.PWC_IMU, publisher_qos(topics.PWC_IMU))
        self.steps_per_sample = max(1, round(1.0 / (self.imu.params.rate * craft.dt)))
        self.offset = offset
        self.steps = 0
        self.published = 0
        ip = self.imu.params
        half = 0.5 * ip.rate
        self.cov_acc = (ip.accel_noise_density ** 2 * half + ip.accel_bias_repeatability ** 2) if ip.noise else 0.0
        self.cov_gyro = (ip.gyro_noise_density ** 2 * half + ip.gyro_bias_repeatability ** 2) if ip.noise else 0.0
        self.cov_att = ((ip.roll_pitch_sigma ** 2, ip.roll_pitch_sigma ** 2, ip.heading_sigma ** 2)
                        if ip.noise else (0.0, 0.0, 0.0))
        self.on_step(force=True)

    def on_step(self, force: bool = False) -> None:
        if not force:
            self.steps += 1
            if self.steps % self.steps_per_sample:
                return
        plant = self.craft.plant
        s = self.imu.sample(plant.time, plant.eta, plant.nu)
        if s is None:
            return
        from pwc_msgs_py.frames import quaternion_from_euler
        from pwc_msgs_py.messages import stamp_from_seconds
        m = self._msg_type()
        m.header.stamp = stamp_from_seconds(self.offset + s.t)
        m.header.frame_id = 'base_link'
        qx, qy, qz, qw = quaternion_from_euler(float(s.roll[0]), float(s.pitch[0]), float(s.yaw[0]))
        m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = qx, qy, qz, qw
        w, f = s.angular_velocity[0], s.specific_force[0]
        m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = float(w[0]), float(w[1]), float(w[2])
        m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = (float(f[0]), float(f[1]),
                                                                                     float(f[2]))
        ca, cg, co = self.cov_acc, self.cov_gyro, self.cov_att
        m.orientation_covariance = [co[0], 0.0, 0.0, 0.0, co[1], 0.0, 0.0, 0.0, co[2]]
        m.angular_velocity_covariance = [cg, 0.0, 0.0, 0.0, cg, 0.0, 0.0, 0.0, cg]
        m.linear_acceleration_covariance = [ca, 0.0, 0.0, 0.0, ca, 0.0, 0.0, 0.0, ca]
        self.pub.publish(m)
        self.published += 1
