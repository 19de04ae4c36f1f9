"""Wave encounter kinematics: frequency, period, phase bookkeeping, sectors.

Pure numpy, no rclpy. Angles in radians, NED yaw (0 = North, clockwise); the
formulas only use beta - psi taken in one frame, so ENU callers get
gamma_enu = -gamma_ned (same |gamma|, same cos gamma, same sector). Lives in
pwc_msgs_py because the plant and the autopilot share it (the autopilot must
not import the simulator).
All functions accept scalars or numpy arrays (broadcast).

Angle of attack (thesis sec. 3.3, 5.4.3): ``gamma = beta - psi``, wrapped to
[-pi, pi), where ``beta`` is the wave *propagation* direction and ``psi`` the
heading. With that convention ``gamma = 0`` is a following sea (the waves travel
the way the craft points) and ``gamma = +-pi`` a head sea (waves come towards
the bow). Seen in the FRD body frame, ``gamma`` is the direction the waves
travel, measured clockwise from the bow: ``gamma = -pi/2`` means the waves
travel to port, i.e. they arrive on the starboard beam.

Deviations from the thesis (also in docs/deviations.md):
- Eq. 71 prints omega_0 = 1/T; the wave frequency is omega_0 = 2 pi / T [rad/s]
  (with 1/T the term omega_0^2 u / g is dimensionally wrong). Accordingly the
  encounter period is T_e = 2 pi / omega_e (the thesis's T_e = 1/omega_e is the
  same number only under its 1/T reading).
- The speed along the wave direction is u cos(gamma) + v sin(gamma) (sway
  included); with v = 0 (the default) this is eq. 71 exactly.
- The head-sea sector of sec. 4.2.2 is printed 150-160 deg; it is 150-180 deg.
"""
from __future__ import annotations

import enum
import math

import numpy as np

from pwc_msgs_py.frames import wrap_angle

GRAVITY = 9.81
"""Gravitational acceleration [m/s^2] (thesis Table 2)."""

#: Encounter frequencies below this [Hz] are treated as zero (T_e -> infinity).
MIN_ENCOUNTER_HZ = 1e-6


def wave_frequency(period):
    """Radian wave frequency omega_0 = 2 pi / T [rad/s] (eq. 69; eq. 71 corrected)."""
    return 2.0 * math.pi / np.asarray(period, dtype=float) if np.ndim(period) \
        else 2.0 * math.pi / float(period)


def wave_number(period, g: float = GRAVITY):
    """Deep-water wave number k = omega_0^2 / g [rad/m] (dispersion relation)."""
    w = wave_frequency(period)
    return w * w / g


def wavelength(period, g: float = GRAVITY):
    """Deep-water wavelength lambda = g T^2 / (2 pi) [m]."""
    return 2.0 * math.pi / wave_number(period, g)


def phase_speed(period, g: float = GRAVITY):
    """Deep-water phase speed c = g / omega_0 = g T / (2 pi) [m/s].

    This is the speed that rides with a wave (thesis eq. 91/93 corrected: they
    print U = g / omega_0 with omega_0 = 1/T, which gives 29-98 m/s).
    """
    return g / wave_frequency(period)


def angle_of_attack(wave_direction, heading):
    """Wave angle of attack gamma = beta - psi, wrapped to [-pi, pi) (sec. 5.4.3).

    ``wave_direction`` is the propagation direction beta (NED yaw), ``heading``
    the craft's NED yaw psi. gamma = pi: head sea; gamma = 0: following sea.
    """
    if np.ndim(wave_direction) or np.ndim(heading):
        return wrap_angle(np.asarray(wave_direction, dtype=float) - np.asarray(heading, dtype=float))
    return wrap_angle(float(wave_direction) - float(heading))


def signed_encounter_frequency(u, period, angle_of_attack, v=0.0, g: float = GRAVITY):
    """omega_0 - omega_0^2 / g * (u cos gamma + v sin gamma) [rad/s], eq. 71 without |.|.

    Negative when the craft outruns the waves (speed along the waves above the
    phase speed): it then overtakes the crests from behind.
    """
    w0 = wave_frequency(period)
    along = np.multiply(u, np.cos(angle_of_attack)) + np.multiply(v, np.sin(angle_of_attack))
    return w0 - w0 * w0 / g * along


def encounter_frequency(u, period, angle_of_attack, v=0.0, g: float = GRAVITY):
    """Encounter frequency omega_e = |omega_0 - omega_0^2 u cos(gamma) / g| [rad/s].

    Thesis eq. 71 with omega_0 = 2 pi / T (corrected). ``u`` surge [m/s],
    ``period`` wave period T [s], ``angle_of_attack`` gamma [rad], optional
    sway ``v`` [m/s] (extension, see module docstring). Head sea (gamma = pi)
    gives omega_e > omega_0.
    """
    return np.abs(signed_encounter_frequency(u, period, angle_of_attack, v, g))


def encounter_period(u, period, angle_of_attack, v=0.0, g: float = GRAVITY):
    """Encounter period T_e = 2 pi / omega_e [s]; ``inf`` when omega_e ~ 0."""
    we = np.asarray(encounter_frequency(u, period, angle_of_attack, v, g), dtype=float)
    with np.errstate(divide='ignore'):
        te = np.where(we / (2.0 * math.pi) < MIN_ENCOUNTER_HZ, np.inf,
                      2.0 * math.pi / np.maximum(we, 1e-300))
    return float(te) if te.ndim == 0 else te


class EncounterSector(enum.IntEnum):
    """Sea sectors by |gamma| (thesis sec. 4.2.2, head sector extended to 180 deg)."""

    FOLLOWING = 0   # 0 <= |gamma| < 15 deg
    QUARTERING = 1  # 15 <= |gamma| < 75 deg
    BEAM = 2        # 75 <= |gamma| < 120 deg
    BOW = 3         # 120 <= |gamma| < 150 deg
    HEAD = 4        # 150 <= |gamma| <= 180 deg


#: Lower sector bounds in degrees of |gamma| folded to [0, 180].
SECTOR_BOUNDS_DEG = (15.0, 75.0, 120.0, 150.0)


def encounter_sector_index(angle_of_attack):
    """Vectorised sector classification: int array of EncounterSector values."""
    folded = np.degrees(np.abs(wrap_angle(np.asarray(angle_of_attack, dtype=float))))
    folded = np.round(folded, 9)    # radians(120) must land in the bow sector, not 119.99999999
    return np.searchsorted(np.asarray(SECTOR_BOUNDS_DEG), folded, side='right').astype(np.int64)


def classify_encounter(angle_of_attack):
    """Sea sector of an angle of attack gamma [rad] (sec. 4.2.2, head 150-180 deg).

    |gamma| is folded to [0, 180] deg (both sides of the craft alike).
    Scalar in -> ``EncounterSector``; array in -> int array of sector values
    (compare with ``EncounterSector.HEAD`` etc., it is an IntEnum).
    """
    idx = encounter_sector_index(angle_of_attack)
    if np.ndim(angle_of_attack) == 0:
        return EncounterSector(int(idx))
    return idx


class EncounterPhase:
    """Per-craft encounter phase bookkeeping, thesis eq. 72-73 (vectorised over n).

    Stores per craft the time t_c and phase r_c of the last change of encounter
    period, and the encounter period T_e in use. The phase is

        r = (((t - t_c) + r_c T_e) mod T_e) / T_e               (eq. 73)

    in [0, 1); r = 0 at the moment a wave hits. T_e is replaced (and t_c, r_c
    stored) only when the new value differs by more than ``change_threshold``
    (1 %, sec. 5.4.3) from the one in use, so r is continuous at t_c.
    ``initial_phase`` is r at the first update (0: a wave hits then, as eq. 72
    at t = 0).

    Internally the encounter frequency f = 1/T_e [Hz] is stored, so T_e ->
    infinity (craft riding with the wave) is f = 0 and the phase freezes.
    An unwrapped phase is kept as well, so hits are counted even when a step
    spans more than one encounter period (``new_hits``).
    """

    def __init__(self, n: int, change_threshold: float = 0.01, initial_phase=0.0):
        self.n = int(n)
        self.change_threshold = float(change_threshold)
        self._initial = np.broadcast_to(np.asarray(initial_phase, dtype=float), (self.n,)).copy()
        self.t_c = np.zeros(self.n)
        self._p_c = self._initial.copy()        # unwrapped phase at t_c [cycles]
        self._f = np.zeros(self.n)              # encounter frequency in use [Hz]
        self._p = self._initial.copy()          # unwrapped phase now
        self.new_hits = np.zeros(self.n, dtype=np.int64)
        self._started = False

    @property
    def r(self) -> np.ndarray:
        """Current phase r in [0, 1), shape (n,)."""
        r = np.mod(self._p, 1.0)
        return np.where(r >= 1.0, 0.0, r)

    @property
    def r_c(self) -> np.ndarray:
        """Phase stored at the last change of T_e (eq. 73), in [0, 1)."""
        return np.mod(self._p_c, 1.0)

    @property
    def encounter_frequency_hz(self) -> np.ndarray:
        return self._f.copy()

    @property
    def encounter_period(self) -> np.ndarray:
        """T_e in use [s], ``inf`` where frozen."""
        return np.where(self._f > 0.0, 1.0 / np.maximum(self._f, 1e-300), np.inf)

    @property
    def frozen(self) -> np.ndarray:
        return self._f <= 0.0

    @property
    def cycles(self) -> np.ndarray:
        """Unwrapped phase [cycles] (encounter periods since the start)."""
        return self._p.copy()

    def update(self, t: float, encounter_frequency) -> np.ndarray:
        """Advance to time ``t`` [s] with the current omega_e [rad/s] (n,). Returns r."""
        if self.n == 1 and self._started:
            return self._update_one(t, float(np.ravel(encounter_frequency)[0]))
        f_new = np.broadcast_to(np.asarray(encounter_frequency, dtype=float), (self.n,)) / (2.0 * math.pi)
        f_new = np.where(f_new < MIN_ENCOUNTER_HZ, 0.0, f_new)
        if not self._started:
            self._started = True
            self.t_c[:] = t
            self._f[:] = f_new
            self._p_c[:] = self._initial
            prev = self._initial - 1e-9        # a phase starting at 0 counts as a hit
        else:
            prev = self._p
        p_old_rate = self._p_c + (t - self.t_c) * self._f
        # |T_new - T_old| > thr * T_old  <=>  |f_old - f_new| > thr * f_new
        changed = np.abs(self._f - f_new) > self.change_threshold * f_new
        self._p_c = np.where(changed, p_old_rate, self._p_c)
        self.t_c = np.where(changed, t, self.t_c)
        self._f = np.where(changed, f_new, self._f)
        self._p = self._p_c + (t - self.t_c) * self._f
        self.new_hits = np.maximum((np.floor(self._p) - np.floor(prev)).astype(np.int64), 0)
        return self.r

    def _update_one(self, t: float, omega_e: float) -> np.ndarray:
        """update() for a single craft in plain floats (numpy call overhead dominates at n = 1);
        the same arithmetic as the vectorised path, so both agree to rounding."""
        f_new = omega_e / (2.0 * math.pi)
        if f_new < MIN_ENCOUNTER_HZ:
            f_new = 0.0
        f_old, t_c, p_c = float(self._f[0]), float(self.t_c[0]), float(self._p_c[0])
        prev = float(self._p[0])
        if abs(f_old - f_new) > self.change_threshold * f_new:
            p_c = p_c + (t - t_c) * f_old
            t_c, f_old = t, f_new
            self._p_c[0], self.t_c[0], self._f[0] = p_c, t_c, f_new
        p = p_c + (t - t_c) * f_old
        self._p[0] = p
        self.new_hits[0] = max(int(math.floor(p) - math.floor(prev)), 0)
        r = p % 1.0
        return np.array([0.0 if r >= 1.0 else r])
