"""Water-jet thrust (eq. 55-56) and thrust allocation (section 2.6), pure numpy.

eq. 56: v_2 = sqrt(2 (p_1 - p_2) / rho).  The thesis's pressure estimate p_1 = p_2 (1 + 9 u)
is replaced by a fitted throttle map (CraftParameters.jet_velocity, deviation: no power
law reproduces Table 5).  Throttle is a fraction in [0, 1] (the thesis's percent / 100).

eq. 55: T = 150 rho q (v_2 - v_1), q = A_o v_2, i.e. T = k_T v_2 (v_2 - u_r) with
k_T = 150 rho A_o fitted; v_1 is the craft's surge speed through the water (u_r).  The
thrust therefore falls with craft speed, and is clipped at zero (a jet cannot pull).

Allocation (section 2.6, l_phi = l_theta = 0, l_psi = L/2), by the jet's momentum:
    X = m_dot (v_2 cos s - u_r) (>= 0),   Y = -m_dot v_2 sin s,   N = l_psi m_dot v_2 sin s,
with m_dot = k_T v_2 the mass flow (eq. 55, q = A_o v_2).  Deviation: the thesis takes
X = T cos s, Y = T sin s, N = l_psi T sin s.  The steering nozzle turns the outgoing jet,
whose momentum flux is m_dot v_2; the inlet's momentum drag m_dot u_r acts along the hull and
is not turned (Allison, "Marine waterjet propulsion", SNAME Trans. 1993; Fossen 2021 sec. 9.4,
waterjet).  So the side force exceeds T sin s by v_2 / (v_2 - u_r): 1.6 at 2.5 m/s, 2.0 at
6 m/s, 1 at rest.  This, with the SI yaw added mass, makes Table 4's K / T consistent at the
three speeds (docs/plant.md, "Jet steering by momentum").  At s = 0 nothing changes.
Sign: the thesis prints Y = +T sin s.  For a jet at the stern (x = -l_psi) a side
force that yaws the bow to starboard (N > 0) pushes the stern to port, N = x Y =
(-l_psi)(-T sin s); Y = +T sin s with N > 0 is inconsistent.  We keep the thesis's N
(positive s -> positive r, the calibrated quantity) and make Y consistent with it.
"""
from __future__ import annotations

import numpy as np

from pwc_sim_ros.physics.craft_parameters import CraftParameters


def jet_velocity(throttle, craft: CraftParameters):
    """v_2 [m/s] of eq. 56 for throttle fraction(s) in [0, 1] (vectorised throttle map)."""
    thr = np.maximum(np.asarray(throttle, dtype=float), 0.0)
    knots = np.asarray(craft.jet_velocity_knots, dtype=float)
    t0, v0 = knots[0]
    tl, vl = knots[-1]
    out = np.interp(thr, knots[:, 0], knots[:, 1])
    out = np.where(thr < t0, v0 * np.sqrt(thr / t0), out)
    return np.where(thr > tl, vl * np.sqrt(thr / tl), out)


def jet_thrust(throttle, surge_speed, craft: CraftParameters):
    """T [N] of eq. 55 (>= 0)."""
    v2 = jet_velocity(throttle, craft)
    return np.maximum(craft.jet_thrust_gain * v2 * (v2 - surge_speed), 0.0)


def jet_force(throttle, surge_speed, steer, craft: CraftParameters):
    """Generalised jet force (n, 6) body FRD [N, N m] for throttle fraction(s), surge speed through
    the water u_r [m/s] and nozzle angle(s) s [rad] (section 2.6 by the jet's momentum, above)."""
    v2 = np.atleast_1d(jet_velocity(throttle, craft))
    u = np.broadcast_to(np.asarray(surge_speed, dtype=float), v2.shape)
    steer = np.broadcast_to(np.asarray(steer, dtype=float), v2.shape)
    m_dot = craft.jet_thrust_gain * v2                       # [kg/s], eq. 55 with q = A_o v_2
    axial = np.maximum(m_dot * (v2 * np.cos(steer) - u), 0.0)
    side = m_dot * v2 * np.sin(steer)
    tau = np.zeros(v2.shape + (6,))
    tau[..., 0] = axial
    tau[..., 1] = -side
    tau[..., 3] = craft.roll_lever * axial + craft.jet_side_force_depth * side   # side force z_j below G
    tau[..., 4] = craft.pitch_lever * axial
    tau[..., 5] = craft.yaw_lever * side
    return tau
