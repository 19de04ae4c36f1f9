"""ROS node `mavlink_bridge`: drives the craft's flight controller (ArduPilot Rover) over MAVLink.

A shell over mavlink.bridge_core.LinkThread, which owns the connection and takes
every decision (see its docstring, and docs/handover.md for who drives when).
This node only turns topics into inbox items and the thread's results into
topics, services and /diagnostics.

Topics in: pwc/cmd/throttle, pwc/cmd/steer, pwc/estop, pwc/sea_mode ('disengaged'
hands the craft over; no pwc/sea_mode at all does not). Out: pwc/odom, pwc/fix,
pwc/imu, /diagnostics.

Services (std_srvs): mavlink_bridge/arm (SetBool), mavlink_bridge/set_manual,
set_hold, release, engage (Trigger). Each answers within service_timeout (< 2 s,
contract): success only on the vehicle's acknowledgement, else false with the
reason. The services live on a companion node `<name>_services` (same namespace,
so the same service names) spun by its own single-threaded executor in its own
thread; their callbacks are synchronous and wait on a threading.Event that the
I/O thread sets. The node itself keeps rclpy's single-threaded executor, so its
topics, timers and diagnostics run while a call waits, at no extra cost per
message (a MultiThreadedExecutor doubled the node's CPU time).

Lockstep (docs/lockstep.md: PWC_LOCKSTEP=1 and use_sim_time): the I/O thread runs
in its lockstep mode (bridge_core docstring). The node's lockstep hooks put each
/clock tick in the inbox after the commands delivered at it, hold the
acknowledgement until the thread has done the tick's work (telemetry in, pwc/odom
out, the RC override sent) and ask for a tick at every command time.
"""
from __future__ import annotations

import os

os.environ['MAVLINK20'] = '1'   # before pymavlink is imported anywhere in this process

import math  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from typing import List, Tuple  # noqa: E402

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from sensor_msgs.msg import Imu, NavSatFix  # noqa: E402
from std_msgs.msg import Float64, String  # noqa: E402
from std_srvs.srv import SetBool, Trigger  # noqa: E402

from pwc_msgs_py import topics  # noqa: E402
from pwc_msgs_py.messages import navsatfix, odometry, stamp_from_seconds  # noqa: E402
from pwc_msgs_py.node_support import (DiagnosticsPublisher, add_shutdown_hook, declare_parameters,  # noqa: E402
                                      lockstep_requested, node_main, now_seconds, subscribe_estop)
from pwc_msgs_py.params import ParameterError  # noqa: E402
from pwc_msgs_py.qos import publisher_qos, subscription_qos  # noqa: E402

from pwc_autopilot_ros.mavlink.bridge_core import (CMD_ARM, CMD_DO_SET_MODE, PARAMS, LinkThread,  # noqa: E402,F401
                                                   command_config)
from pwc_autopilot_ros.mavlink.link import Failsafe  # noqa: E402
from pwc_autopilot_ros.mavlink.signing import SigningKeyError, key_file_is_private  # noqa: E402
from pwc_autopilot_ros.mavlink.telemetry import ROVER_MODE_NUMBERS  # noqa: E402

SRV_SET_MANUAL = topics.SRV_SET_MANUAL
SRV_SET_HOLD = topics.SRV_SET_HOLD


class MavlinkBridgeNode(Node):
    def __init__(self):
        super().__init__('mavlink_bridge')
        self.params = declare_parameters(self, PARAMS)
        p = dict(self.params)
        try:
            command_config(p)
        except ValueError as e:
            raise ParameterError('steer_channel/throttle_channel/*_pwm_*', str(e)) from None
        if p['signing_key_file']:
            if not key_file_is_private(p['signing_key_file']):
                self.get_logger().warning('signing key file is readable by group or others')
        self.service_timeout = p['service_timeout']
        self.diag = DiagnosticsPublisher(self)
        self.pub_odom = self.create_publisher(Odometry, topics.PWC_ODOM, publisher_qos(topics.PWC_ODOM))
        self.pub_fix = self.create_publisher(NavSatFix, topics.PWC_FIX, publisher_qos(topics.PWC_FIX))
        self.pub_imu = self.create_publisher(Imu, topics.PWC_IMU, publisher_qos(topics.PWC_IMU))
        # Timeouts, rates and the ramp run on the node clock: simulated time under use_sim_time,
        # else the steady clock (bridge_core docstring).
        sim_time = bool(self.get_parameter('use_sim_time').value)
        self._io_clock = (lambda: now_seconds(self)) if sim_time else time.monotonic
        self.lockstep = lockstep_requested(self)
        try:
            self.io = LinkThread(p, self._publish_state, self._publish_fix, self.get_logger(),
                                 clock=self._io_clock, sim_time=sim_time, publish_imu=self._publish_imu,
                                 lockstep=self.lockstep, on_tick_done=self._on_tick_done)
        except SigningKeyError as e:
            raise ParameterError('signing_key_file', str(e)) from None
        # pwc/odom, pwc/fix, pwc/imu stamped with the node clock (in lockstep: the tick being processed)
        self.io.ros_clock = self.io.clock if self.lockstep else (lambda: now_seconds(self))
        self.create_subscription(Float64, topics.CMD_THROTTLE, self._on_throttle,
                                 subscription_qos(topics.CMD_THROTTLE))
        self.create_subscription(Float64, topics.CMD_STEER, self._on_steer,
                                 subscription_qos(topics.CMD_STEER))
        self.create_subscription(String, topics.SEA_MODE, self._on_sea_mode, subscription_qos(topics.SEA_MODE))
        subscribe_estop(self, self._on_estop)
        # before the first thread starts: a SIGINT landing anywhere in the rest of __init__ (the
        # first log line below takes rclpy's logger tens of ms) leaves run_node without this node,
        # and a thread left running aborts the process at exit (node_support docstring)
        add_shutdown_hook(self.on_shutdown)
        self._start_services()
        # 5 Hz refresh in the default group (serialised with the diagnostics publisher's own 1 Hz
        # timer); a change of level or message is published at once
        self.create_timer(0.2, self._update_diagnostics)
        self.io.start()
        self.get_logger().info(f'mavlink_bridge on {p["url"]}, {p["command_mode"]}, target '
                               f'{p["target_system"]}/{p["target_component"]}, signing '
                               f'{"on" if p["signing_key_file"] else "off"}')

    def _start_services(self) -> None:
        """The companion node of the services and its executor thread (module docstring)."""
        ns = self.get_namespace()
        # the executor before the services: once they are on the graph a SIGINT may land at any time
        # and must not interrupt rclpy's Executor.__init__ (see node_support.run_node)
        self._srv_exec = SingleThreadedExecutor(context=self.context)
        self.srv_node = rclpy.create_node(f'{self.get_name()}_services', namespace=ns, context=self.context,
                                          use_global_arguments=False, start_parameter_services=False)
        n = self.srv_node
        n.create_service(SetBool, topics.SRV_ARM, self._on_arm)
        n.create_service(Trigger, SRV_SET_MANUAL, self._on_set_manual)
        n.create_service(Trigger, SRV_SET_HOLD, self._on_set_hold)
        n.create_service(Trigger, topics.SRV_RELEASE, self._on_release)
        n.create_service(Trigger, topics.SRV_BRIDGE_ENGAGE, self._on_engage)
        self._srv_exec.add_node(n)
        self._srv_stop = threading.Event()
        self._srv_thread = threading.Thread(target=self._spin_services, name='mavlink_bridge_services',
                                            daemon=True)
        self._srv_thread.start()

    def _spin_services(self) -> None:
        while not self._srv_stop.is_set() and self.context.ok():
            try:
                self._srv_exec.spin_once(timeout_sec=0.1)
            except Exception:
                if self._srv_stop.is_set() or not self.context.ok():
                    return

    # -- lockstep (run_node attaches the participant with these) --------------------------
    def lockstep_hooks(self):
        return {'on_tick': lambda ns: self.io.put(('tick', ns)), 'ready': self.io.tick_done,
                'next_wakeup': self.io.next_wakeup_ns}

    def _on_tick_done(self, ns: int) -> None:   # I/O thread
        participant = getattr(self, '_lockstep', None)
        if participant is not None:
            participant.poke()

    # -- inputs ------------------------------------------------------------------------
    def _on_throttle(self, msg):
        self.io.put(('throttle', self._io_clock(), msg.data))

    def _on_steer(self, msg):
        self.io.put(('steer', self._io_clock(), msg.data))

    def _on_estop(self, msg):
        self.io.put(('estop', bool(msg.data)))

    def _on_sea_mode(self, msg):
        self.io.put(('sea_mode', msg.data))

    # -- services: synchronous, bounded wait on the I/O thread --------------------------
    def _ask(self, item_of) -> Tuple[bool, str]:
        """Put a request whose last element is the completion callback; wait at most service_timeout."""
        done = threading.Event()
        result: List[Tuple[bool, str]] = []

        def on_done(ok, text):   # I/O thread
            if not result:
                result.append((bool(ok), str(text)))
            done.set()

        self.io.put(item_of(on_done))
        if not done.wait(self.service_timeout):
            return False, f'no answer from the vehicle within {self.service_timeout:g} s'
        return result[0]

    def _vehicle_command(self, command: int, params, what: str) -> Tuple[bool, str]:
        return self._ask(lambda cb: ('command', command, params, cb, what))

    def _on_arm(self, request, response):
        ok, text = self._vehicle_command(CMD_ARM, [1.0 if request.data else 0.0],
                                         'arm' if request.data else 'disarm')
        response.success, response.message = ok, text
        return response

    def _on_set_manual(self, request, response):
        response.success, response.message = self._vehicle_command(
            CMD_DO_SET_MODE, [1, ROVER_MODE_NUMBERS['MANUAL']], 'mode MANUAL')
        return response

    def _on_set_hold(self, request, response):
        response.success, response.message = self._vehicle_command(
            CMD_DO_SET_MODE, [1, ROVER_MODE_NUMBERS['HOLD']], 'mode HOLD')
        return response

    def _on_release(self, request, response):
        response.success, response.message = self._ask(lambda cb: ('release', cb))
        return response

    def _on_engage(self, request, response):
        response.success, response.message = self._ask(lambda cb: ('engage', cb))
        return response

    # -- outputs (called from the I/O thread; rclpy publishers are thread-safe) ---------
    def _publish_state(self, state):
        try:
            self.pub_odom.publish(odometry(state))
        except Exception:
            pass

    def _publish_fix(self, fix):
        try:
            self.pub_fix.publish(navsatfix(fix.t, fix.lat, fix.lon, fix.alt,
                                           None if fix.horizontal_variance is None
                                           else math.sqrt(fix.horizontal_variance), fix.status))
        except Exception:
            pass

    def _publish_imu(self, t, sample):
        m = Imu()
        m.header.stamp = stamp_from_seconds(t)
        m.header.frame_id = topics.FRAME_BASE_LINK
        q = m.orientation
        q.x, q.y, q.z, q.w = sample.orientation
        w = m.angular_velocity
        w.x, w.y, w.z = sample.angular_velocity
        a = m.linear_acceleration
        a.x, a.y, a.z = sample.linear_acceleration
        try:
            self.pub_imu.publish(m)
        except Exception:
            pass

    def _update_diagnostics(self):
        s = self.io.snapshot()
        if not s:
            return
        d = self.diag
        before = (d.level, d.message)
        for k in ('link', 'failsafe', 'authority', 'authority_reason', 'heartbeat_age', 'packet_loss', 'mode',
                  'armed', 'gps_fix_type', 'satellites', 'battery_voltage', 'throttle_sent', 'steer_sent',
                  'channels_sent', 'rc_in', 'servo_out', 'rc_status', 'channels', 'channel_source', 'gcs_sysid',
                  'command_mode', 'signing', 'vehicle_signs', 'connected', 'datum_error'):
            d.set(k, s[k])
        d.set('effect_errors', ','.join(sorted(s['effect_errors'])))
        for k in ('packets_received', 'packets_lost', 'packets_out_of_order'):
            d.counters[k] = s[k]
        for group in ('counters', 'rx_counters', 'sup_counters', 'handover_counters'):
            for k, v in s[group].items():
                d.counters[k] = v
        errors = s['effect_errors']
        if s['datum_error']:
            d.status(d.ERROR, s['datum_error'])
        elif errors:
            d.status(d.ERROR, '; '.join(errors[k] for k in sorted(errors))
                     + ('' if s['link'] == 'up' else '; link lost'))
        elif s['link'] != 'up':
            d.status(d.ERROR, 'link lost' if s['connected'] else 'no connection')
        elif s['authority'] != 'engaged':
            d.status(d.WARN, f'{s["authority"]}: {s["authority_reason"]} (not overriding)')
        elif s['failsafe'] != Failsafe.NONE.value:
            d.status(d.WARN, f'failsafe: {s["failsafe"]}')
        else:
            d.status(d.OK, f'driving, mode {s["mode"]}, {"armed" if s["armed"] else "disarmed"}')
        if (d.level, d.message) != before:
            d.publish()

    def on_shutdown(self):
        """Stop the I/O thread (it leaves the craft a neutral command), then the services thread,
        and destroy the services' executor and node: all before run_node destroys this node and
        shuts rclpy down. Idempotent; safe on a node whose __init__ was interrupted."""
        io = getattr(self, 'io', None)
        try:
            if io is not None and io.is_alive():
                io.stop()
        finally:
            self._stop_services()

    def _stop_services(self) -> None:
        thread = getattr(self, '_srv_thread', None)
        if thread is None:
            return
        self._srv_stop.set()
        try:
            self._srv_exec.wake()
        except Exception:
            pass
        # a call in progress waits at most service_timeout for the (stopped) I/O thread; the
        # margin is for a loaded machine to schedule the thread
        thread.join(self.service_timeout + 5.0)
        if thread.is_alive():
            return   # still inside its executor: destroying what it waits on would abort
        self._srv_thread = None
        try:
            self._srv_exec.shutdown(timeout_sec=1.0)
        except Exception:
            pass
        try:
            self.srv_node.destroy_node()
        except Exception:
            pass


main = node_main(MavlinkBridgeNode)


if __name__ == '__main__':
    main()
