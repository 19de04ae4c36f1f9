"""Rough-water strategies by encounter angle (thesis 4.2.2-4.2.7, 5.2).

Pure Python, ENU. The target is the lead; the line is the straight line from
the craft to it (eq. 96), psi_L its heading. The angle of attack of the line is
gamma_L = wrap(beta - psi_L) with beta the wave propagation direction (5.2
step 2): gamma = 0 following sea, |gamma| = pi head sea. Sectors (4.2.2, head
sector extended to 180 deg, see thesis-notes) come from
``pwc_msgs_py.encounter.classify_encounter``, with ``sector_hysteresis_deg``
so the mode does not chatter on a boundary.

Strategies (speed references are always also bounded by the leash's speed, so
rough water never runs the craft into the lead; leash_min stays a hard rule):

- HEAD (4.2.3): steer the line, slow (``head_sea_speed``), and accelerate only
  between waves: during the hit window (the first ``hit_window`` of each
  encounter period, and the last ``pre_hit_window`` before it, from
  ``sea/wave_phase`` r, r = 0 at a hit) a throttle limit of ``hit_throttle_ratio``
  times the steady-state throttle of ``head_sea_speed`` is output (published
  on pwc/ref/throttle_limit). A speed reference alone cannot do this through a
  PI with a 1.7 s surge time constant; a throttle cap can. hit_throttle_ratio
  0.15 (was 0.2): the throttle between waves runs below the steady-state map
  (the integrator carries the plant mismatch), so 0.2 gave a measured hit /
  between ratio of 0.288 against the 0.30 limit; 0.15 gives 0.195, and more
  way made good (1.32 m/s vs 1.26).
- FOLLOWING / QUARTERING (4.2.4, 4.2.6): steer the line and ride on the back
  of a crest: speed U = c / cos(gamma) with the phase speed c = g T / (2 pi)
  (eq. 91 / 93 corrected: omega_0 = 2 pi / T), plus a phase correction towards
  r = ``following_phase_target`` (just behind the crest ahead). When U exceeds
  speed_max (c = 9.4 m/s at T = 6 s) the crests will overtake the craft
  whatever it does; it then holds speed_max, which minimises the crossing rate
  (c - U cos gamma) / lambda (option MIN_CROSSINGS, in diagnostics).
- BEAM (4.2.5), by feasibility:
  1. RIDE_BETWEEN (option 3, eq. 92): needs U > c, i.e. c below
     ``beam_ride_speed_fraction * speed_max`` (T < about 3.4 s at 6 m/s); heading
     at |gamma| = arccos(c / U) on the target's side, phase held at r = 0.5.
  2. TURN_TO_MEET (option 2): cruise along the line, turn head-on before each
     hit, turn back after it. Feasible if two turns of |gamma_L| - pi (the
     turn time estimated from the Nomoto model at the current speed, the steer
     limit and ``turn_rate_efficiency``) plus the hit window fit in the
     encounter period with ``min_way_fraction`` left to make way. The turn
     starts when the predicted time to the hit is below turn time +
     ``turn_margin``.
  3. BOW_ON zig-zag otherwise: heading at |gamma| = ``beam_meet_aoa_deg`` (bow-on,
     default 145 deg) on the target's side, head-sea speed and throttle limit:
     every wave is met on the bow and the craft still makes way toward the
     target (U sin(180 deg - 145 deg) = 0.57 U). As it climbs up-wave, the line
     to the target turns into the quartering sector, where the craft runs
     with the waves toward the target: the legs alternate, a zig-zag.
  With the thesis's 6 s and 8 s beam seas at 5 m/s, 2 is infeasible with the
  default margins (two 90 deg turns take about 6 s), so 3 is chosen: the
  thesis's craft tried 2 and did not make it in time (6.3.4).
- BOW (4.2.7, option 1 with drift compensation): heading turned from the line
  to |gamma| = ``bow_meet_aoa_deg`` (160 deg, inside the head sector) on the
  target's side, then as head sea; the drift is compensated continuously
  because the line is recomputed each step.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Optional

from pwc_msgs_py.encounter import EncounterSector, SECTOR_BOUNDS_DEG, classify_encounter, \
    encounter_period, phase_speed, wavelength
from pwc_msgs_py.frames import wrap_angle
from pwc_msgs_py.topics import SeaMode

from pwc_autopilot_ros.control.pole_placement import nomoto_at, steady_state_throttle

_SECTOR_MODE = {
    EncounterSector.FOLLOWING: SeaMode.FOLLOWING,
    EncounterSector.QUARTERING: SeaMode.QUARTERING,
    EncounterSector.BEAM: SeaMode.BEAM,
    EncounterSector.BOW: SeaMode.BOW,
    EncounterSector.HEAD: SeaMode.HEAD,
}


class RoughOption(enum.Enum):
    PHASE_LOCK = 'phase_lock'              # following / quartering, riding behind a crest
    MIN_CROSSINGS = 'min_crossings'        # following / quartering, crest speed unreachable
    HEAD_PULSE = 'head_pulse'              # head sea: slow, thrust between waves
    BOW_MEET = 'bow_meet'                  # bow sea: turned to (nearly) head-on
    RIDE_BETWEEN = 'ride_between'          # beam option 3
    TURN_TO_MEET_CRUISE = 'turn_to_meet_cruise'   # beam option 2, between hits
    TURN_TO_MEET_MEET = 'turn_to_meet_meet'       # beam option 2, head-on for the hit
    BEAM_BOW_ON = 'beam_bow_on'            # beam fallback: bow-on zig-zag


@dataclass(frozen=True)
class SeaStrategyParams:
    speed_max: float = 6.0                  # speed_max: highest speed reference [m/s] (shared with the leash)
    steer_limit_deg: float = 24.0           # steer_limit_deg: steer limit used to estimate turn times [deg]
    head_sea_speed: float = 3.0             # head_sea_speed: slow speed into head / bow seas [m/s], [0.5, 10]
    hit_window: float = 0.2                 # hit_window: fraction of the encounter period after a hit [-], [0, 0.5]
    pre_hit_window: float = 0.05            # pre_hit_window: fraction before a hit also limited [-], [0, 0.3]
    hit_throttle_ratio: float = 0.15        # hit_throttle_ratio: throttle cap in the hit window / steady throttle
    sector_hysteresis_deg: float = 5.0      # sector_hysteresis_deg: hysteresis on sector boundaries [deg], [0, 15]
    following_phase_target: float = 0.15    # following_phase_target: phase r held behind a crest [-], [0, 1)
    phase_gain: float = 0.3                 # phase_gain: phase-hold gain [1/s], [0, 5]
    phase_correction_max: float = 1.0       # phase_correction_max: phase-hold speed correction limit [m/s]
    beam_ride_speed_fraction: float = 0.9   # beam_ride_speed_fraction: ride-between needs c < this * speed_max [-]
    beam_meet_aoa_deg: float = 145.0        # beam_meet_aoa_deg: |gamma| of the bow-on zig-zag legs [deg], [120, 180]
    bow_meet_aoa_deg: float = 160.0         # bow_meet_aoa_deg: |gamma| held in bow seas [deg], [150, 180]
    quartering_max_aoa_deg: float = 63.0    # quartering_max_aoa_deg: heading kept at most this far off the waves'
    #                                          travel in following/quartering seas (beam sector from 75) [deg], [15, 75]
    turn_rate_efficiency: float = 0.7       # turn_rate_efficiency: achieved / Nomoto max yaw rate [-], [0.1, 1]
    turn_settle_time: float = 0.3           # turn_settle_time: added to each estimated turn [s], [0, 5]
    turn_margin: float = 1.0                # turn_margin: turn this much earlier than estimated [s], [0, 10]
    min_way_fraction: float = 0.1           # min_way_fraction: share of the period left to make way [-], [0, 0.9]
    phase_timeout: float = 2.0              # phase_timeout: wave phase older than this is unknown [s], [0.1, 60]

    @property
    def steer_limit(self) -> float:
        return math.radians(self.steer_limit_deg)


@dataclass(frozen=True)
class WaveInfo:
    direction: float                  # propagation direction beta, ENU [rad]
    period: float                     # T [s]
    phase: Optional[float] = None     # encounter phase r in [0, 1), None if unknown
    phase_time: Optional[float] = None


@dataclass(frozen=True)
class StrategyOutput:
    mode: SeaMode
    heading_ref: float
    speed_ref: float
    throttle_limit: Optional[float]   # absolute cap in [0, 1], None = no cap
    option: RoughOption
    sector: EncounterSector
    line_angle_of_attack: float       # gamma_L [rad]
    free_speed: float = 0.0           # the strategy's own speed, before the leash's cap [m/s]


def _wrap01(x: float) -> float:
    """Phase difference wrapped to [-0.5, 0.5)."""
    return (x + 0.5) % 1.0 - 0.5


class SeaStrategy:
    """Encounter-angle strategy selection and references for rough water."""

    def __init__(self, params: SeaStrategyParams = SeaStrategyParams()):
        self.params = params
        self.reset()

    def reset(self) -> None:
        self.sector: Optional[EncounterSector] = None
        self._meeting = False
        self._prev_r: Optional[float] = None
        self._hit_seen = False
        self._last_gamma = 0.0
        self._crossing = False                       # a turn through the beam sector under way
        self._last_heading: Optional[float] = None
        self.holding_turn = False                    # this step held a turn back (diagnostics)

    # -- helpers -------------------------------------------------------------
    def classify(self, gamma: float) -> EncounterSector:
        """Sector of gamma with hysteresis against the previous sector."""
        new = classify_encounter(gamma)
        old = self.sector
        if old is None or new == old:
            self.sector = new
            return new
        if abs(int(new) - int(old)) == 1:
            boundary = SECTOR_BOUNDS_DEG[min(int(new), int(old))]
            if abs(abs(math.degrees(wrap_angle(gamma))) - boundary) < self.params.sector_hysteresis_deg:
                return old
        self.sector = new
        return new

    def turn_time(self, dpsi: float, speed: float) -> float:
        """Estimated time to turn by dpsi [rad] at surge speed [m/s] (Nomoto, steer limit)."""
        p = self.params
        k, t = nomoto_at(max(speed, 0.5))
        r_max = k * p.steer_limit * p.turn_rate_efficiency
        return t + abs(dpsi) / max(r_max, 1e-6) + p.turn_settle_time

    def _phase(self, t: float, wave: WaveInfo) -> Optional[float]:
        if wave.phase is None or not math.isfinite(wave.phase):
            return None
        if wave.phase_time is not None and t - wave.phase_time > self.params.phase_timeout:
            return None
        return wave.phase % 1.0

    def _in_hit_window(self, r: Optional[float]) -> bool:
        p = self.params
        return r is not None and (r < p.hit_window or r > 1.0 - p.pre_hit_window)

    def _head_refs(self, speed_cap: float, r: Optional[float]):
        # the hit-window limit is hit_throttle_ratio of the steady-state throttle of the head-sea speed
        # itself, not of the leash's lower cap: behind a slow lead a cap scaled down with the speed
        # starved the craft (at a 1.9 m/s lead it made good 1.69 m/s, 12 % short of the way it made at
        # 3 m/s per unit of speed reference, so leash/status over-promised)
        speed = min(self.params.head_sea_speed, speed_cap)
        limit = (self.params.hit_throttle_ratio * steady_state_throttle(self.params.head_sea_speed)
                 if self._in_hit_window(r) else None)
        return speed, limit

    def beam_turn_to_meet_feasible(self, speed: float, period: float, gamma_line: float) -> bool:
        p = self.params
        te_line = encounter_period(speed, period, gamma_line)
        te_head = encounter_period(p.head_sea_speed, period, math.pi)
        dpsi = math.pi - abs(wrap_angle(gamma_line))
        budget = 2.0 * self.turn_time(dpsi, speed) + (p.hit_window + p.pre_hit_window) * te_head + p.turn_margin
        return budget <= (1.0 - p.min_way_fraction) * te_line

    def beam_ride_feasible(self, period: float) -> bool:
        return phase_speed(period) < self.params.beam_ride_speed_fraction * self.params.speed_max

    # -- main ----------------------------------------------------------------
    def step(self, t: float, x: float, y: float, yaw: float, surge: float,
             target_x: float, target_y: float, wave: WaveInfo, speed_cap: float) -> StrategyOutput:
        """References for rough water. speed_cap: the leash's speed reference [m/s]."""
        p = self.params
        beta = wave.direction
        psi_line = math.atan2(target_y - y, target_x - x)
        gamma = wrap_angle(beta - psi_line)
        self._last_gamma = gamma
        sector = self.classify(gamma)
        mode = _SECTOR_MODE[sector]
        r = self._phase(t, wave)
        side = 1.0 if gamma >= 0.0 else -1.0        # psi = beta - gamma: keep the target's side
        cap = max(min(speed_cap, p.speed_max), 0.0)
        c = phase_speed(wave.period)
        lam = wavelength(wave.period)
        psi_head_on = wrap_angle(beta + math.pi)
        if sector is not EncounterSector.BEAM:
            self._meeting = False

        if sector in (EncounterSector.FOLLOWING, EncounterSector.QUARTERING):
            # Steer the line, but never closer to the beam than quartering_max_aoa_deg: a line at
            # the 75 deg sector edge (kept by the sector hysteresis) put the craft's heading in
            # the beam sector at every yaw kick of a wave (measured over DDS: 2 beam hits, T 8 s).
            g_max = math.radians(p.quartering_max_aoa_deg)
            g_abs = min(abs(gamma), g_max)
            psi_line = wrap_angle(beta - side * g_abs)
            cg = max(math.cos(g_abs), 1e-3)
            u_lock = c / cg
            if u_lock <= p.speed_max:
                corr = 0.0
                if r is not None:
                    corr = p.phase_gain * _wrap01(r - p.following_phase_target) * lam / cg
                    corr = min(max(corr, -p.phase_correction_max), p.phase_correction_max)
                speed, option = u_lock + corr, RoughOption.PHASE_LOCK
            else:
                speed, option = p.speed_max, RoughOption.MIN_CROSSINGS
            out = (psi_line, min(max(speed, 0.0), cap), None, option)
        elif sector is EncounterSector.HEAD:
            speed, limit = self._head_refs(cap, r)
            out = (psi_line, speed, limit, RoughOption.HEAD_PULSE)
        elif sector is EncounterSector.BOW:
            off = math.pi - math.radians(p.bow_meet_aoa_deg)
            psi = wrap_angle(beta - side * (math.pi - off))
            speed, limit = self._head_refs(cap, r)
            out = (psi, speed, limit, RoughOption.BOW_MEET)
        else:
            out = self._beam(t, gamma, side, psi_line, psi_head_on, surge, cap, c, lam, r, wave)
        heading, speed, limit, option = out
        heading = self._gate_beam_crossing(yaw, heading, surge, wave, r)
        self._last_heading = heading
        self._prev_r = r
        return StrategyOutput(mode, wrap_angle(heading), speed, limit, option, sector, gamma,
                              self._free_speed(option, r, c, lam))

    def _gate_beam_crossing(self, yaw: float, heading: float, surge: float, wave: WaveInfo,
                            r: Optional[float]) -> float:
        """Hold back a turn that would sweep the craft's heading into the beam sector until it can be
        finished before the next hit.

        A leg change of the bow-on zig-zag (quartering at ``quartering_max_aoa_deg`` <-> bow-on at
        ``beam_meet_aoa_deg``, 82 deg) crosses the beam sector (75-120 deg); a hit during the turn is
        a beam hit (measured over DDS, beam_sea_T8 with the hull's righting curve: 1 hit, at a leg
        change). With the phase known the turn starts only while the time to the next hit,
        (1 - r) T_e at the present encounter angle, exceeds the turn time (``turn_time``) plus
        ``turn_margin``; until then the last heading reference is held. Once started, a turn is
        never stopped half-way (the craft would sit in the beam sector). Without a phase nothing is
        held (nothing to time it by)."""
        self.holding_turn = False
        beta = wave.direction
        lo, hi = (math.radians(b) for b in SECTOR_BOUNDS_DEG[1:3])
        g_now = abs(wrap_angle(beta - yaw))
        g_ref = abs(wrap_angle(beta - heading))
        enters = (g_now < lo and g_ref > lo) or (g_now > hi and g_ref < hi)
        if not enters:
            self._crossing = False        # no turn into the beam ahead, or already inside the sector
            return heading
        if self._crossing or r is None or self._last_heading is None:
            self._crossing = True
            return heading
        te = encounter_period(max(surge, 0.5), wave.period, wrap_angle(beta - yaw))
        if (1.0 - r) * te >= self.turn_time(wrap_angle(heading - yaw), surge) + self.params.turn_margin:
            self._crossing = True
            return heading
        self.holding_turn = True
        return self._last_heading

    def _free_speed(self, option: 'RoughOption', r: Optional[float], c: float, lam: float) -> float:
        """The speed the active option sails at when the leash does not cap it [m/s]: what the craft can
        sustain in this sea and mode (for leash/status)."""
        p = self.params
        if option in (RoughOption.HEAD_PULSE, RoughOption.BOW_MEET, RoughOption.BEAM_BOW_ON,
                      RoughOption.TURN_TO_MEET_MEET):
            return min(p.head_sea_speed, p.speed_max)
        if option is RoughOption.PHASE_LOCK:
            g_abs = min(abs(self._last_gamma), math.radians(p.quartering_max_aoa_deg))
            return min(c / max(math.cos(g_abs), 1e-3), p.speed_max)
        if option is RoughOption.RIDE_BETWEEN:
            return p.beam_ride_speed_fraction * p.speed_max
        return p.speed_max

    def _beam(self, t, gamma, side, psi_line, psi_head_on, surge, cap, c, lam, r, wave):
        p = self.params
        beta = wave.direction
        if self.beam_ride_feasible(wave.period):
            u = p.beam_ride_speed_fraction * p.speed_max
            g_ride = math.acos(min(c / u, 1.0))
            corr = 0.0
            if r is not None:
                corr = p.phase_gain * _wrap01(r - 0.5) * lam
                corr = min(max(corr, -p.phase_correction_max), p.phase_correction_max)
            return beta - side * g_ride, min(max(u + corr, 0.0), cap), None, RoughOption.RIDE_BETWEEN
        cruise = max(cap, 0.0)
        if r is not None and self.beam_turn_to_meet_feasible(max(surge, cruise, 0.5), wave.period, gamma):
            hit_now = self._prev_r is not None and r < self._prev_r - 0.5
            if self._meeting:
                if hit_now:
                    self._hit_seen = True
                if self._hit_seen and p.hit_window <= r < 0.5:
                    self._meeting = False
            else:
                u = max(surge, 0.5)
                te_now = encounter_period(u, wave.period, gamma)
                time_to_hit = (1.0 - r) * te_now
                dpsi = math.pi - abs(gamma)
                if time_to_hit <= self.turn_time(dpsi, u) + p.turn_margin:
                    self._meeting = True
                    self._hit_seen = False
            if self._meeting:
                speed, limit = self._head_refs(cap, r)
                return psi_head_on, speed, limit, RoughOption.TURN_TO_MEET_MEET
            return psi_line, cruise, None, RoughOption.TURN_TO_MEET_CRUISE
        self._meeting = False
        off = math.pi - math.radians(p.beam_meet_aoa_deg)
        psi = beta - side * (math.pi - off)
        speed, limit = self._head_refs(cap, r)
        return psi, speed, limit, RoughOption.BEAM_BOW_ON
