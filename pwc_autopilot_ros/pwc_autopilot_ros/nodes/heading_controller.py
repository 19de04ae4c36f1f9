"""ROS node `heading_controller`: heading reference + odometry -> pwc/cmd/steer (rad, positive = port).

A thin shell over control.heading.HeadingController (PID by pole placement,
gain-scheduled on surge speed, error wrapped by eq. 98, derivative on the
measured yaw rate, anti-windup). Inputs: pwc/ref/heading (ENU yaw),
pwc/odom (yaw from the orientation, yaw rate = twist.angular.z in base_link,
surge = twist.linear.x), pwc/jet_ventilated (integration frozen), pwc/estop, and
pwc/cmd/throttle (the surge controller's throttle, for the steering-authority scheduling;
older than ``cmd_timeout`` it is not used and the gains are Table 4's at the speed).
Every 1/``rate`` s of the node clock it publishes the steer, never beyond
``steer_limit_deg``; odometry or reference older than ``cmd_timeout``
(odometry by its header stamp, the Float64 reference by receipt time on the
node clock), or estop, give steer 0. Non-finite inputs are counted and
ignored.
"""
from __future__ import annotations

import math

from pwc_msgs_py import topics
from pwc_msgs_py.node_support import DiagnosticsPublisher, node_main, now_seconds

from pwc_autopilot_ros.control.heading import HeadingController, SteerReason
from pwc_autopilot_ros.nodes.controller_inputs import ControllerNode, FloatReference
from pwc_autopilot_ros.parameters import HEADING_CONTROLLER_PARAMS, build_heading_controller

PARAMS = HEADING_CONTROLLER_PARAMS


class HeadingControllerNode(ControllerNode):
    def __init__(self):
        super().__init__('heading_controller', PARAMS, build_heading_controller, HeadingController,
                         topics.CMD_STEER)
        self.saturated_steps = 0
        self.throttle = FloatReference(self, self.diag, topics.CMD_THROTTLE, 'throttle', clamp=(0.0, 1.0))
        self._start(f'steer limit {self.params["steer_limit_deg"]} deg')

    # -- step --------------------------------------------------------------------
    def _on_tick(self):
        now = now_seconds(self)
        inp = self.inputs
        o = inp.odom
        vent = inp.ventilated_now(now, self.params['cmd_timeout'])
        out = self.ctrl.step(now, self.heading_ref.value, self.heading_ref.time, None if o is None else o.yaw,
                             0.0 if o is None else o.r, 0.0 if o is None else o.u, inp.odom_time,
                             vent, inp.estop, throttle=self.throttle.fresh(now, self.params['cmd_timeout']))
        lim = self.ctrl.params.steer_limit
        steer = out.steer
        if not math.isfinite(steer):
            steer = 0.0
        if out.saturated:
            self.saturated_steps += 1
        self._publish(min(max(steer, -lim), lim), out)     # the contract's hard limit, whatever the logic says

    def _report_references(self, d, now):
        d.set('heading_ref', self.heading_ref.value)
        d.set('yaw', None if self.inputs.odom is None else self.inputs.odom.yaw)
        d.set('ref_age', None if self.heading_ref.time is None else round(now - self.heading_ref.time, 3))
        d.set('saturated_steps', self.saturated_steps)
        d.set('throttle', self.throttle.value)

    def _report_step(self, d, out):
        d.set('steer', round(out.steer, 4))
        d.set('steer_deg', round(math.degrees(out.steer), 2))
        d.set('error_deg', round(math.degrees(out.error), 2))
        d.set('reason', out.reason)
        self._report_gains(d, out.gains)
        if out.gains is not None:
            d.set('kd', round(out.gains.kd, 4))
        d.set('authority_ratio', round(out.authority_ratio, 3))

    def _status(self, out):
        if out.reason is SteerReason.OK:
            return DiagnosticsPublisher.OK, 'saturated' if out.saturated else 'ok'
        return DiagnosticsPublisher.WARN, f'steer 0: {out.reason.value}'


main = node_main(HeadingControllerNode)


if __name__ == '__main__':
    main()
