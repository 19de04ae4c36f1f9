"""Heading PID: heading reference + measured yaw and yaw rate -> nozzle angle (steer).

Thesis eq. 82 (PID), gains by pole placement eq. 83-86 on the Nomoto models of
Table 4, error wrapped by eq. 98 so the craft always turns the short way
(Table 7). ENU: heading and yaw are ENU yaw (0 = East, CCW), the yaw rate is
the FLU body rate r (positive = turning to port), and steer positive turns the
craft to port (positive yaw rate), so the loop has the thesis's sign structure
with every angle mirrored.

    steer = Kp e + Ki int(e) - Kd r_measured,   e = wrap(psi_ref - psi)

Differences from the thesis (docs/deviations.md):
- The derivative acts on the measured yaw rate, not on de/dt: a step of the
  reference gives no derivative kick, and no numeric differentiation is needed.
- Gains are scheduled on surge speed over Table 4's three models (the thesis
  designed at 6 m/s only); tuned gains may override (``gains_mode='tuned'``).
- Gains are also scheduled on the jet's steering authority (``authority_scheduling``).
  Table 4's K was identified with the throttle that holds each speed. A water jet steers by
  turning its momentum flux m_dot v_2, which goes with v_2^2, i.e. with the pump pressure,
  i.e. with the throttle (eq. 55-56; the thesis's p_1 - p_2 is proportional to throttle). So at
  surge speed u and throttle x the loop's gain is K(u) x / x_ss(u), with x_ss from Table 5
  (``steady_state_throttle``): up to about 8 times Table 4's when the craft accelerates from
  low speed at high throttle. Every PID gain of eq. 83-85 goes as 1 / K, so all three are
  divided by that ratio, clamped to [``authority_ratio_min``, ``authority_ratio_max``]. Without
  it the loop, tuned for K(u), limit-cycles at full steer when the throttle is high and the
  speed low (measured on the plant: +-24 deg at about 1 Hz, yaw rates to 110 deg/s).
- Heel limit (``max_lateral_accel``): the nozzle angle is also limited to
  a_max / (|u| K_eff), K_eff = K(u) times the authority ratio above, so that a steady turn's
  lateral acceleration u r = u K_eff s stays below a_max. An unmanned craft heels outward in a
  turn (the hull's lateral force acts below G: m g GM_T phi = z_h (m + X_udot) u r, about 11 deg
  quasi-static at 5 m/s^2, docs/plant.md "Heel in turns") and rings after it; at full throttle and
  6 m/s a full-steer turn heeled the demo's craft to 25 deg (the scenarios' limit is 22.4 deg,
  0.7 of the angle of maximum GZ). At cruise (5 m/s, Table 5 throttle) the default 5 m/s^2 leaves
  the whole 24 deg.
- Anti-windup: conditional integration (only inside ``integral_zone_deg``, not
  while saturated in the direction of the error, not while the jet is
  ventilated), and the integral's contribution is clamped to
  ``integral_limit`` rad. The thesis left this open (4.2.1).
- Stale odometry or reference (older than ``stale_timeout``) and estop give
  steer 0 and reset the integrator.
The integrator uses the trapezoidal rule on the sampled error.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Optional

from pwc_msgs_py.frames import heading_error, is_fresh

from pwc_autopilot_ros.control.pole_placement import (NOMOTO_TABLE, PidGains, nomoto_at, scheduled_heading_gains,
                                                      steady_state_throttle)
from pwc_autopilot_ros.control.scheduled import ScheduledController


class SteerReason(enum.Enum):
    OK = 'ok'
    ESTOP = 'estop'
    STALE_ODOM = 'stale_odom'
    STALE_REFERENCE = 'stale_reference'
    NO_INPUT = 'no_input'


@dataclass(frozen=True)
class HeadingControllerParams:
    steer_limit_deg: float = 24.0      # steer_limit_deg: nozzle angle limit [deg], range [1, 45] (contract)
    gains_mode: str = 'scheduled'      # gains_mode: 'scheduled' (pole placement on Table 4) or 'tuned'
    zeta: float = 1.0                  # zeta: closed-loop damping for pole placement [-], range [0.3, 3]
    omega_b: float = 3.0               # omega_b: closed-loop bandwidth for pole placement [rad/s], range [0.1, 20]
    kp_scale: float = 1.0              # kp_scale: multiplier on the scheduled Kp [-], range [0, 10]
    ki_scale: float = 1.0              # ki_scale: multiplier on the scheduled Ki [-], range [0, 10]
    kd_scale: float = 1.0              # kd_scale: multiplier on the scheduled Kd [-], range [0, 10]
    kp_tuned: float = 15.0             # kp_tuned: Kp when gains_mode='tuned' [rad/rad], range [0, 100] (Table 6)
    ki_tuned: float = 0.5              # ki_tuned: Ki when gains_mode='tuned' [rad/(rad s)], range [0, 100]
    kd_tuned: float = 5.0              # kd_tuned: Kd when gains_mode='tuned' [rad/(rad/s)], range [0, 100]
    integral_zone_deg: float = 15.0    # integral_zone_deg: integrate only while |error| below this [deg], range [0, 180]
    integral_limit: float = 0.1        # integral_limit: max |Ki * integral| [rad], range [0, 0.8]
    stale_timeout: float = 0.5         # stale_timeout: odometry / reference older than this -> steer 0 [s], range [0.05, 10]
    max_dt: float = 0.2                # max_dt: longest integration step accepted [s], range [0.001, 1]
    authority_scheduling: bool = True  # authority_scheduling: divide the gains by throttle / x_ss(u) (docstring)
    authority_ratio_min: float = 0.5   # authority_ratio_min: lower clamp of that ratio [-], range [0.05, 1]
    authority_ratio_max: float = 8.0   # authority_ratio_max: upper clamp of that ratio [-], range [1, 50]
    max_lateral_accel: float = 5.0     # max_lateral_accel: steady-turn u r the nozzle is limited to [m/s^2]
    #                                    (0.51 g: 11 deg of quasi-static heel, half the 22.4 deg roll limit
    #                                    left for the ring-up), range [0.5, 50]

    @property
    def steer_limit(self) -> float:
        return math.radians(self.steer_limit_deg)


@dataclass(frozen=True)
class HeadingOutput:
    steer: float                       # rad, positive = turn to port, |steer| <= steer_limit
    error: float                       # wrapped heading error [rad]
    saturated: bool
    reason: SteerReason
    gains: Optional[PidGains] = None
    authority_ratio: float = 1.0       # the gains were divided by this (steering-authority scheduling)


class HeadingController(ScheduledController):
    """Heading PID with wrapped error, derivative on measured yaw rate, anti-windup."""

    def __init__(self, params: HeadingControllerParams = HeadingControllerParams()):
        super().__init__(params)

    def _scheduled_gains(self, surge_speed: float) -> PidGains:
        p = self.params
        g = scheduled_heading_gains(surge_speed, p.zeta, p.omega_b)
        return PidGains(g.kp * p.kp_scale, g.ki * p.ki_scale, g.kd * p.kd_scale)

    def authority_ratio(self, surge_speed: float, throttle: Optional[float]) -> float:
        """Steering authority now against Table 4's at this speed: throttle / x_ss(u) (module
        docstring), u clamped to Table 4's speeds (its models are held outside them), the ratio
        clamped to [authority_ratio_min, authority_ratio_max]; 1 without a usable throttle."""
        p = self.params
        if not p.authority_scheduling or throttle is None or not math.isfinite(throttle):
            return 1.0
        u = min(max(abs(surge_speed), NOMOTO_TABLE[0][0]), NOMOTO_TABLE[-1][0])
        ratio = max(throttle, 0.0) / steady_state_throttle(u)
        return min(max(ratio, p.authority_ratio_min), p.authority_ratio_max)

    def _zero(self, reason: SteerReason, error: float = 0.0) -> HeadingOutput:
        self.reset()
        return HeadingOutput(0.0, error, False, reason)

    def step(self, now: float, heading_ref: Optional[float], ref_time: Optional[float],
             yaw: Optional[float], yaw_rate: float, surge_speed: float, odom_time: Optional[float],
             ventilated: bool = False, estop: bool = False, throttle: Optional[float] = None) -> HeadingOutput:
        """One control step at time ``now`` [s].

        heading_ref [rad ENU] stamped ref_time [s]; yaw [rad ENU], yaw_rate [rad/s FLU],
        surge_speed [m/s] from odometry stamped odom_time [s]; throttle: the throttle being
        applied (fraction), for the authority scheduling; None: not known, no scheduling.
        """
        p = self.params
        if estop:
            return self._zero(SteerReason.ESTOP)
        if heading_ref is None or yaw is None or ref_time is None or odom_time is None:
            return self._zero(SteerReason.NO_INPUT)
        if not is_fresh(odom_time, now, p.stale_timeout) or not all(map(math.isfinite, (yaw, yaw_rate, surge_speed))):
            return self._zero(SteerReason.STALE_ODOM)
        if not is_fresh(ref_time, now, p.stale_timeout) or not math.isfinite(heading_ref):
            return self._zero(SteerReason.STALE_REFERENCE)
        e = heading_error(heading_ref, yaw)
        g = self.gains(abs(surge_speed))
        a = self.authority_ratio(surge_speed, throttle)
        if a != 1.0:
            g = PidGains(g.kp / a, g.ki / a, g.kd / a)
        limit = p.steer_limit
        speed = abs(surge_speed)
        if speed > 0.5:
            k_eff = nomoto_at(min(max(speed, NOMOTO_TABLE[0][0]), NOMOTO_TABLE[-1][0]))[0] * a
            limit = min(limit, p.max_lateral_accel / (speed * k_eff))
        unsat_wo_i = g.kp * e - g.kd * yaw_rate
        # conditional integration (anti-windup)
        if self._last_t is not None and not ventilated and g.ki > 0.0:
            dt = min(max(now - self._last_t, 0.0), p.max_dt)
            trial = unsat_wo_i + g.ki * self.integral
            saturated_same_way = (trial >= limit and e > 0.0) or (trial <= -limit and e < 0.0)
            if abs(e) < math.radians(p.integral_zone_deg) and not saturated_same_way:
                e_prev = self._last_e if self._last_e is not None else e
                self.integral += 0.5 * (e + e_prev) * dt
                i_max = p.integral_limit / g.ki
                self.integral = min(max(self.integral, -i_max), i_max)
        self._last_t = now
        self._last_e = e
        u = unsat_wo_i + g.ki * self.integral
        steer = min(max(u, -limit), limit)
        return HeadingOutput(steer, e, abs(u) > limit, SteerReason.OK, g, a)
