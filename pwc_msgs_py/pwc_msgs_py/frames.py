"""Frame conventions of the contract, converted in one tested place.

Topics are ENU / FLU (REP-103): x East, y North, z Up; body x forward,
y left, z up; yaw 0 = East, counter-clockwise positive.
The thesis model (Fossen) is NED / FRD: x North, y East, z Down; body x
forward, y right, z down; yaw 0 = North, clockwise positive.

Pure numpy; every function accepts scalars or numpy arrays.
"""
from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Wrap an angle to [-pi, pi) (thesis eq. 98: mod(angle + pi, 2 pi) - pi).

    Used on headings and on heading errors so that the controller takes the
    short way round (thesis Table 7).
    """
    if np.ndim(angle) == 0:
        a = math.fmod(float(angle) + math.pi, TWO_PI)
        if a < 0.0:
            a += TWO_PI
        a -= math.pi
        # fmod can land exactly on +pi through rounding; the interval is half-open
        return -math.pi if a >= math.pi else a
    a = np.mod(np.asarray(angle, dtype=float) + math.pi, TWO_PI) - math.pi
    return np.where(a >= math.pi, -math.pi, a)


def heading_error(reference, heading):
    """Signed shortest-way heading error reference - heading (eq. 98 on the error)."""
    return wrap_angle(np.asarray(reference) - np.asarray(heading)) if np.ndim(reference) or np.ndim(heading) \
        else wrap_angle(float(reference) - float(heading))


# --- positions / vectors: ENU <-> NED (world), FLU <-> FRD (body) -----------------

def enu_to_ned(x_east, y_north, z_up=0.0):
    """World vector ENU -> NED: (north, east, down)."""
    return y_north, x_east, -np.asarray(z_up) if np.ndim(z_up) else -z_up


def ned_to_enu(north, east, down=0.0):
    """World vector NED -> ENU: (east, north, up)."""
    return east, north, -np.asarray(down) if np.ndim(down) else -down


def flu_to_frd(x, y, z=0.0):
    """Body vector FLU -> FRD (also for angular rates p, q, r)."""
    return x, -y, -z


def frd_to_flu(x, y, z=0.0):
    """Body vector FRD -> FLU (its own inverse, named for readability)."""
    return x, -y, -z


def enu_yaw_to_ned_yaw(yaw_enu):
    """ENU yaw (0 = East, CCW) -> NED yaw (0 = North, CW), wrapped to [-pi, pi)."""
    return wrap_angle(math.pi / 2.0 - np.asarray(yaw_enu)) if np.ndim(yaw_enu) \
        else wrap_angle(math.pi / 2.0 - float(yaw_enu))


def ned_yaw_to_enu_yaw(yaw_ned):
    """NED yaw -> ENU yaw, wrapped to [-pi, pi). The map is an involution."""
    return enu_yaw_to_ned_yaw(yaw_ned)


def euler_ned_to_enu(roll, pitch, yaw):
    """Attitude of an FRD body in NED -> attitude of the FLU body in ENU.

    Roll keeps its sign (about x forward in both), pitch changes sign
    (FRD pitch-up positive about y-right; FLU pitch about y-left is nose-down
    positive), yaw maps by enu_yaw_to_ned_yaw.
    """
    return roll, -np.asarray(pitch) if np.ndim(pitch) else -pitch, ned_yaw_to_enu_yaw(yaw)


def euler_enu_to_ned(roll, pitch, yaw):
    """Inverse of euler_ned_to_enu."""
    return roll, -np.asarray(pitch) if np.ndim(pitch) else -pitch, enu_yaw_to_ned_yaw(yaw)


# --- quaternions (x, y, z, w), ZYX Euler (yaw, then pitch, then roll) ---------------

def quaternion_from_euler(roll, pitch, yaw):
    """Quaternion (x, y, z, w) of the intrinsic ZYX rotation yaw-pitch-roll."""
    cr, sr = math.cos(roll / 2.0), math.sin(roll / 2.0)
    cp, sp = math.cos(pitch / 2.0), math.sin(pitch / 2.0)
    cy, sy = math.cos(yaw / 2.0), math.sin(yaw / 2.0)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def euler_from_quaternion(x, y, z, w):
    """(roll, pitch, yaw) of a quaternion, yaw and roll in [-pi, pi), pitch in [-pi/2, pi/2].

    The quaternion is normalised first; a zero quaternion raises ValueError.
    """
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(n) or n < 1e-12:
        raise ValueError('quaternion has zero or non-finite norm')
    x, y, z, w = x / n, y / n, z / n, w / n
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    pitch = math.asin(s)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return wrap_angle(roll), pitch, wrap_angle(yaw)


def yaw_from_quaternion(x, y, z, w):
    """Yaw only (cheaper, and what planar consumers need)."""
    return euler_from_quaternion(x, y, z, w)[2]


# --- the nozzle angle ----------------------------------------------------------

def steer_topic_to_model(steer):
    """pwc/cmd/steer (positive turns to port, ENU) -> the thesis's nozzle angle s
    (positive gives N > 0, a starboard turn in NED)."""
    return -steer


def steer_model_to_topic(s):
    """Inverse of steer_topic_to_model."""
    return -s


# --- time ------------------------------------------------------------------------

def is_fresh(stamp, now, timeout):
    """True when stamp is at most ``timeout`` old AND at most ``timeout`` in the future.

    A stamp far ahead of the clock (a clock that went back: a simulator restarted;
    a publisher on another time base) must not count as fresh for ever.
    """
    if stamp is None:
        return False
    age = now - stamp
    return -timeout <= age <= timeout
