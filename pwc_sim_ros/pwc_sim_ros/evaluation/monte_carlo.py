"""Monte-Carlo sea-state evaluator: where does the leash hold, where is the craft at risk?

Pure Python (no DDS, no rclpy)::

    python -m pwc_sim_ros.evaluation.monte_carlo [--cases 200] [--grid | --random] [--seed S]
                                      [--duration 90] [--settle 15] [--out out/monte_carlo]
                                      [--jobs 1] [--batch-size N] [--sea-state-source estimator|truth]
                                   [--replot]

(``--replot``: redraw the picture and summary from an existing results.csv.)

Samples sea states (Hs 0-2.5 m, period 3-10 s, every wave direction relative to
the lead's course, current 0-1 m/s in any direction, both wave models: pulse and
irregular), runs the closed-loop leash mission of each (lead boat straight at
5 m/s, GNSS 2 Hz with 1.5 m noise, the craft starting 30 m behind it at 5 m/s)
and writes to ``--out``:

- ``results.csv``: one row per case, its inputs and outcomes (columns in ``COLUMNS``);
- ``summary.json``: counts and rates of leash held / at risk / gap lost / capsized,
  overall, per wave model and per Hs band;
- ``monte_carlo.png``: per wave model, a polar plot (relative wave direction x Hs)
  and an Hs x period panel, markers coloured by outcome, and the outcome rates per
  Hs band.

Vectorised over runs: the plant of a batch is ONE ``PlantModel(n=cases)`` and the
waves one batch object per wave model (``BatchPulseWaves``, ``BatchIrregularWaves``:
per-craft height, period and direction, which ``waves.PulseWaves`` /
``waves.IrregularWaves`` cannot take: they hold one scalar sea for all n), routed to
their cases by ``SeaBatch``; the current is the plant's per-craft ``current_ned``.
The autopilot logic (LeadIngest, ReferenceGenerator, SurgeController,
HeadingController), the lead boat and the GNSS run as one ``closed_loop.CaseAutopilot``
per case: the same per-tick wiring (order, calls, recording, MissionResult assembly)
``closed_loop.run_mission`` drives for its one SimulatedCraft, here fed from the batched
plant; tests/test_monte_carlo.py checks that a case run through both agrees.

Conventions of the table (degrees where a name ends ``_deg``):
- ``wave_angle_deg``: the wave propagation direction relative to the lead's course,
  clockwise (the plant's angle of attack gamma = beta - psi, encounter.py):
  0 following sea, 90 waves travelling to starboard (arriving on the port beam),
  180 head sea, 270 arriving on the starboard beam. ``wave_from_deg`` is where the
  waves come FROM relative to the bow (0 = from ahead), as the polar plot draws it.
- ``current_angle_deg``: the direction the water flows toward relative to the
  lead's course, clockwise (0 = with the lead).
- Outcomes (after ``settle`` s, default 15 s, the start-up transient):
  ``gap_held`` = time fraction of the gap (along the lead's true track,
  pwc_sim_ros.evaluation.metrics) inside 20-50 m; ``leash_held`` = gap_held >= ``held_fraction``
  (0.95) and not capsized; ``gap_lost`` = not leash_held; ``at_risk`` = max roll above
  ``risk_roll_deg`` (22.4 deg: 0.7 of the hull's 32 deg angle of maximum GZ, the acceptance
  scenarios' physical roll limit, docs/plant.md) or any beam-sector wave hit (in seas above ``risk_min_hs``,
  0.2 m: a crest of a 2 cm sea is no risk) or capsized. ``outcome`` (the picture's
  colour): capsized, else gap_lost, else at_risk, else held.
- ``max_roll_deg`` / ``max_pitch_deg``: over every plant step (0.01 s), not only the
  recorded samples; wave hits: the plant's per-sector counters (waves met, in the sector
  of the craft's own heading at the hit); ``wave_sector`` is the case's nominal sector
  (relative to the lead's course).
- Hs and period are sampled independently over the whole box, so some cases are
  steeper than real seas (Hs / wavelength above 1/7 breaks): ``steepness`` says so.
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import enum
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

from pwc_msgs_py.encounter import (EncounterPhase, EncounterSector,
                                   encounter_sector_index, signed_encounter_frequency, wavelength)
from pwc_msgs_py.frames import enu_yaw_to_ned_yaw, ned_yaw_to_enu_yaw, quaternion_from_euler, wrap_angle
from pwc_msgs_py.topics import SeaMode

from pwc_sim_ros.evaluation.closed_loop import (_CRAFT_KEYS, SECTORS, CaseAutopilot, MissionConfig, MissionResult, TickSchedule,
                          plant_defaults)
from pwc_sim_ros.physics.imu import SimulatedImu
from pwc_sim_ros.physics.plant_model import PlantModel
from pwc_sim_ros.physics.plant_setup import CurrentModel, SimulatedCraft, WaveModel
from pwc_sim_ros.physics.waves import (IrregularWaves, PulseWaves, WaveBookkeeping, irregular_sea_update,
                                      pulse_loads)

N_SECTORS = len(EncounterSector)
HS_BANDS = ((0.0, 0.5), (0.5, 1.0), (1.0, 1.5), (1.5, 2.0), (2.0, 2.5))
SEA_MODELS = (WaveModel.PULSE, WaveModel.IRREGULAR)


class Sampling(enum.Enum):
    RANDOM = 'random'
    GRID = 'grid'


class Outcome(enum.Enum):
    HELD = 'held'            # gap held, no risk sign
    AT_RISK = 'at_risk'      # gap held, but max roll / beam hits
    GAP_LOST = 'gap_lost'    # gap outside 20-50 m too long (at risk or not)
    CAPSIZED = 'capsized'


OUTCOME_COLOURS = {Outcome.HELD: '#2ca02c', Outcome.AT_RISK: '#ff9f1c', Outcome.GAP_LOST: '#d62728',
                   Outcome.CAPSIZED: '#111111'}
OUTCOME_LABELS = {Outcome.HELD: 'leash held', Outcome.AT_RISK: 'held, at risk (roll / beam hits)',
                  Outcome.GAP_LOST: 'gap lost', Outcome.CAPSIZED: 'capsized'}


# ---------------------------------------------------------------------------- cases
@dataclass(frozen=True)
class SeaCase:
    """One sea state, relative to the lead's course (see the module docstring)."""
    index: int
    wave_model: WaveModel
    height: float              # Hs [m]
    period: float              # T (peak period for irregular) [s]
    wave_angle: float          # gamma: propagation relative to the course, clockwise [rad]
    current_speed: float       # [m/s]
    current_angle: float       # flow direction relative to the course, clockwise [rad]
    seed: int                  # irregular sea and GNSS noise


@dataclass
class SweepConfig:
    """The mission every case flies, and the outcome thresholds."""
    duration: float = 90.0          # simulated [s]
    settle: float = 15.0            # outcomes are taken after this [s]
    lead_speed: float = 5.0         # [m/s], straight, lead course ENU yaw lead_yaw
    lead_yaw: float = 0.0           # ENU [rad]
    start_gap: float = 30.0         # craft starts this far behind the lead [m]
    initial_speed: float = 5.0      # craft's start surge [m/s]
    gnss_rate: float = 2.0          # [Hz]
    gnss_noise: float = 1.5         # [m]
    gnss_latency: float = 0.2       # [s]
    record_rate: float = 10.0       # time-series samples for the metrics [Hz]
    held_fraction: float = 0.95     # leash held: time fraction in 20-50 m at least this
    risk_roll_deg: float = 22.4     # at risk: max roll above this [deg] (0.7 x the 32 deg of max GZ)
    risk_min_hs: float = 0.2        # at risk: beam hits count above this Hs [m] (sea_state's calm limit)
    sea_state_source: str = 'estimator'   # 'estimator': sea/* from the sea_state_estimator; 'truth': the plant's


def sample_cases(n: int, sampling: Sampling = Sampling.RANDOM, seed: int = 0) -> List[SeaCase]:
    """n sea states. RANDOM: uniform in Hs [0, 2.5], T [3, 10], wave and current angle [0, 360),
    current [0, 1] m/s, the wave models alternating. GRID: every combination of the wave model,
    8 wave angles (45 deg apart), and Hs x period levels sized to give at most n cases (Hs
    0.5-2.5 m, T 3-10 s), the current drawn at random (seeded) for each; at least 16 cases."""
    rng = np.random.default_rng(seed)
    cases = []
    if Sampling(sampling) is Sampling.RANDOM:
        for i in range(n):
            hs, tp, wave = rng.uniform(0.0, 2.5), rng.uniform(3.0, 10.0), rng.uniform(0.0, 2 * math.pi)
            cur, cur_dir = rng.uniform(0.0, 1.0), rng.uniform(0.0, 2 * math.pi)
            seed_i = rng.integers(0, 2 ** 31 - 1)
            cases.append(SeaCase(i, SEA_MODELS[i % 2], float(hs), float(tp), float(wave), float(cur),
                                 float(cur_dir), int(seed_i)))
        return cases
    n_dir = 8
    per = max(1, n // (len(SEA_MODELS) * n_dir))
    n_hs = max(1, int(round(math.sqrt(per * 1.3))))
    n_hs = min(n_hs, per)
    n_t = max(1, per // n_hs)
    hs_levels = np.linspace(0.5, 2.5, n_hs) if n_hs > 1 else np.array([1.5])
    t_levels = np.linspace(3.0, 10.0, n_t) if n_t > 1 else np.array([6.0])
    i = 0
    for model in SEA_MODELS:
        for hs in hs_levels:
            for tp in t_levels:
                for d in range(n_dir):
                    cases.append(SeaCase(i, model, float(hs), float(tp), 2 * math.pi * d / n_dir,
                                         float(rng.uniform(0.0, 1.0)), float(rng.uniform(0.0, 2 * math.pi)),
                                         int(rng.integers(0, 2 ** 31 - 1))))
                    i += 1
    return cases


def case_plant_params(case: SeaCase, sweep: SweepConfig) -> dict:
    """The plant node parameters of a case (over closed_loop.plant_defaults())."""
    course_ned = enu_yaw_to_ned_yaw(sweep.lead_yaw)
    return {'waves.model': case.wave_model.value, 'waves.height': case.height, 'waves.period': case.period,
            'waves.direction': ned_yaw_to_enu_yaw(course_ned + case.wave_angle), 'waves.seed': case.seed,
            'current.speed': case.current_speed,
            'current.direction': ned_yaw_to_enu_yaw(course_ned + case.current_angle),
            'initial_pose': [0.0, 0.0, sweep.lead_yaw], 'initial_speed': sweep.initial_speed}


def case_mission(case: SeaCase, sweep: SweepConfig) -> MissionConfig:
    """The closed_loop.MissionConfig of a case (run_mission and run_batch take the same)."""
    lx, ly = sweep.start_gap * math.cos(sweep.lead_yaw), sweep.start_gap * math.sin(sweep.lead_yaw)
    return MissionConfig(plant=case_plant_params(case, sweep),
                         lead=dict(path='straight', speed=sweep.lead_speed,
                                   start_pose=(lx, ly, sweep.lead_yaw)),
                         gnss=dict(rate_hz=sweep.gnss_rate, noise_sigma=sweep.gnss_noise,
                                   latency=sweep.gnss_latency, seed=case.seed % 100003),
                         duration=sweep.duration, record_rate=sweep.record_rate,
                         sea_state_source=sweep.sea_state_source)


# ---------------------------------------------------------------------------- batch waves
class BatchPulseWaves(WaveBookkeeping):
    """waves.PulseWaves with a sea of its own for each craft (per-craft height, period, direction).

    The same equations as PulseWaves.update (thesis eq. 71-73, sec. 5.4.3), with
    ``period``, ``direction`` and ``vertical_force`` (n,) arrays; built from n
    one-craft PulseWaves (``from_singles``) so a case means what it means to the plant node.
    """

    def __init__(self, singles: Sequence[PulseWaves]):
        super().__init__(len(singles))
        s0 = singles[0]
        def shared(w):
            return w.lever, w.pulse_fraction, w.horizontal_fraction, w.g, w.encounter_phase.change_threshold
        for s in singles:
            if shared(s) != shared(s0):
                raise ValueError('BatchPulseWaves: the craft must share lever, pulse fraction and thresholds')
        self.height = np.array([s.height for s in singles])
        self.period = np.array([s.period for s in singles])
        self.direction = np.array([s.direction for s in singles])
        self.vertical_force = np.array([s.vertical_force for s in singles])
        self.roll_moment = np.array([s.roll_moment for s in singles])
        self.pitch_moment = np.array([s.pitch_moment for s in singles])
        self.lever, self.pulse_fraction = s0.lever, s0.pulse_fraction
        self.horizontal_fraction, self.g = s0.horizontal_fraction, s0.g
        self._omega0 = 2.0 * math.pi / self.period
        self._k = self._omega0 ** 2 / self.g
        self._phase = EncounterPhase(self.n, s0.encounter_phase.change_threshold,
                                     np.array([float(s.encounter_phase._initial[0]) for s in singles]))
        self._active = self.vertical_force > 0.0

    @property
    def phase(self) -> np.ndarray:
        return self._phase.r

    def update(self, t: float, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        gamma = wrap_angle(self.direction - eta[:, 5])
        self.angle_of_attack = gamma
        omega_e = np.abs(signed_encounter_frequency(nu[:, 0], self.period, gamma, nu[:, 1], self.g))
        r = self._phase.update(t, omega_e)
        self.hit = (r < self.pulse_fraction) & ~self._phase.frozen & self._active
        self._count(np.where(self._active, self._phase.new_hits, 0))
        return pulse_loads(self.hit, gamma, self.vertical_force, self.roll_moment, self.pitch_moment,
                           self.horizontal_fraction)

    def elevation(self, t: float, north, east) -> np.ndarray:
        """PulseWaves.elevation per craft: a sinusoid of amplitude height/2 along its direction (eq. 69)."""
        x = (np.asarray(north, float) * np.cos(self.direction)
             + np.asarray(east, float) * np.sin(self.direction))
        return 0.5 * self.height * np.cos(self._omega0 * t - self._k * x)


class BatchIrregularWaves(WaveBookkeeping):
    """waves.IrregularWaves with a sea of its own for each craft: the components of n one-craft
    IrregularWaves stacked into (n, K) arrays; update / elevation are IrregularWaves' equations
    (waves.long_wave_loads: Froude-Krylov / hydrostatic long-wave forces with hull averaging and
    the linear damping of the orbital velocity and the added mass of its acceleration, resolved into body
    axes; thesis sec. 7.3.1) row by row."""

    def __init__(self, singles: Sequence[IrregularWaves]):
        super().__init__(len(singles))
        s0 = singles[0]
        for s in singles:
            if (len(s.omega), s.g, s.length, s.beam, s.hull_averaging) != (len(s0.omega), s0.g, s0.length,
                                                                          s0.beam, s0.hull_averaging):
                raise ValueError('BatchIrregularWaves: the craft must share components count and hull')
        st = lambda name: np.array([getattr(s, name) for s in singles], dtype=float)   # noqa: E731
        self.height, self.period, self.direction = st('height'), st('period'), st('direction')
        self.omega, self.amplitude = st('omega'), st('amplitude')
        self.wave_number, self.component_direction = st('wave_number'), st('component_direction')
        self.phase_offset, self._kn, self._ke = st('phase_offset'), st('_kn'), st('_ke')
        self.heave_stiffness, self.roll_stiffness = st('heave_stiffness'), st('roll_stiffness')
        self.pitch_stiffness, self.horizontal_gain = st('pitch_stiffness'), st('horizontal_gain')
        self.linear_damping = st('linear_damping')                         # (n, 3) [N s/m]
        self.lateral_force_depth = st('lateral_force_depth')               # (n,) [m] below G
        self.added_mass = st('added_mass')                                 # (n, 4) [kg, kg m^2]
        self.pitch_damping = st('pitch_damping')                           # (n,) [N m s/rad]
        terms = [s.speed_terms for s in singles]                           # STRIP_THEORY's speed terms or None
        if all(t is None for t in terms):
            self.speed_terms = None
        elif any(t is None for t in terms):
            raise ValueError('BatchIrregularWaves: the craft must all have or all lack the pitch speed terms')
        else:
            self.speed_terms = tuple(np.array(col, dtype=float) for col in zip(*terms))   # 4 x (n,)
        fk = [s.froude_krylov for s in singles]                            # STRIP_THEORY's F-K inertia or None
        if all(t is None for t in fk):
            self.froude_krylov = None
        elif any(t is None for t in fk):
            raise ValueError('BatchIrregularWaves: the craft must all have or all lack the Froude-Krylov inertia')
        else:
            self.froude_krylov = tuple(np.array(col, dtype=float) for col in zip(*fk))        # 3 x (n,)
        ar = [s.added_resistance for s in singles]                         # STRIP_THEORY's added resistance or None
        if all(t is None for t in ar):
            self.added_resistance = None
        elif any(t is None for t in ar):
            raise ValueError('BatchIrregularWaves: the craft must all have or all lack the added resistance')
        else:
            self.added_resistance = tuple(np.array(col, dtype=float) for col in zip(*ar))    # 18 x (n,)
        self.peak_index = np.array([s.peak_index for s in singles], dtype=np.int64)
        self.g, self.length, self.beam, self.hull_averaging = s0.g, s0.length, s0.beam, s0.hull_averaging
        self._reset_crests()
        self.encounter_period = self.period.copy()

    def _arg(self, t, north, east):
        return (self.omega * t - np.asarray(north, float)[:, None] * self._kn
                - np.asarray(east, float)[:, None] * self._ke + self.phase_offset)

    def elevation(self, t: float, north, east) -> np.ndarray:
        return np.sum(np.cos(self._arg(t, north, east)) * self.amplitude, axis=1)

    def update(self, t: float, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        return irregular_sea_update(self, t, eta, nu)


class SeaBatch:
    """The plant disturbance of a batch: routes each craft to its wave batch (or none).

    ``waves``: per craft the one-craft wave object SimulatedCraft built (None: calm).
    Exposes per craft ``phase`` (nan: no waves), ``hit``, ``hit_counts`` (n, 5).
    """

    def __init__(self, waves: Sequence[Optional[object]]):
        self.n = len(waves)
        self.groups = []
        for cls, batch_cls in ((PulseWaves, BatchPulseWaves), (IrregularWaves, BatchIrregularWaves)):
            idx = np.array([i for i, w in enumerate(waves) if isinstance(w, cls)], dtype=np.int64)
            if len(idx):
                self.groups.append((idx, batch_cls([waves[i] for i in idx])))
        self.has_waves = np.array([w is not None for w in waves])
        self.hit = np.zeros(self.n, dtype=bool)

    def update(self, t: float, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        tau = np.zeros((self.n, 6))
        hit = np.zeros(self.n, dtype=bool)
        for idx, w in self.groups:
            tau[idx] = w.update(t, eta[idx], nu[idx])
            hit[idx] = w.hit
        self.hit = hit
        return tau

    def elevation(self, t: float, north, east) -> np.ndarray:
        out = np.zeros(self.n)
        for idx, w in self.groups:
            out[idx] = w.elevation(t, north[idx], east[idx])
        return out

    @property
    def phase(self) -> np.ndarray:
        out = np.full(self.n, np.nan)
        for idx, w in self.groups:
            out[idx] = w.phase
        return out

    @property
    def hit_counts(self) -> np.ndarray:
        out = np.zeros((self.n, N_SECTORS), dtype=np.int64)
        for idx, w in self.groups:
            out[idx] = w.hit_counts
        return out


# ---------------------------------------------------------------------------- the batch closed loop
@dataclass
class BatchRun:
    """run_batch's output: one closed_loop.MissionResult per case and the plant-rate extremes."""
    results: List[MissionResult]
    max_roll: np.ndarray             # |roll| max over every plant step [rad]
    max_pitch: np.ndarray
    capsized: np.ndarray
    wall_time: float


def _check_batchable(cfgs: Sequence[MissionConfig], values: Sequence[dict]):
    c0 = cfgs[0]
    keys = ('duration', 'control_rate', 'lead_publish_rate', 'lead_rate', 'odom_rate', 'sea_publish_period', 'imu',
            'record_rate')
    for c, v in zip(cfgs, values):
        if c.events:
            raise ValueError('run_batch: events are not supported (use run_mission)')
        if any(getattr(c, k) != getattr(c0, k) for k in keys) or v['dt'] != values[0]['dt']:
            raise ValueError('run_batch: every case must share the duration, rates and plant dt')
        if float(v.get('waves.start_time', 0.0)) > 0.0:
            raise ValueError('run_batch: waves.start_time > 0 is not supported')
        relative = CurrentModel(v['current.model']) is CurrentModel.RELATIVE_VELOCITY
        if v['current.speed'] > 0.0 and not relative:
            raise ValueError('run_batch: only the relative-velocity current is batched')


def run_batch(cfgs: Sequence[MissionConfig], progress=None) -> BatchRun:
    """Simulate the missions together: one PlantModel(n) and SeaBatch, one closed_loop.CaseAutopilot per case.

    The wiring, rates, order within a tick and recording are CaseAutopilot's, as in closed_loop.run_mission
    (GNSS fixes with the lead's Doppler velocity when ``MissionConfig.lead_velocity``; no
    events, waves from t = 0): tests/test_monte_carlo.py holds the two in agreement.
    ``progress(now, duration)`` is called every ~10 % of the run.
    """
    wall0 = time.perf_counter()
    values = []
    for cfg in cfgs:
        v = plant_defaults()
        v.update(cfg.plant)
        values.append(v)
    _check_batchable(cfgs, values)
    n = len(cfgs)
    singles = [SimulatedCraft(v) for v in values]        # each case exactly as the plant node builds it
    p0 = singles[0].plant
    for s in singles:
        if s.plant.craft != p0.craft or s.plant.actuators != p0.actuators:
            raise ValueError('run_batch: every case must share the craft and actuator parameters')
    sea = SeaBatch([s.waves for s in singles])
    current = np.vstack([s.plant.current_ned[0] for s in singles])
    plant = PlantModel(n, craft=p0.craft, actuators=p0.actuators, disturbances=[sea] if sea.groups else [],
                       current_ned=current)
    plant.reset(eta=np.vstack([s.plant.eta[0] for s in singles]),
                nu=np.vstack([s.plant.nu[0] for s in singles]))
    dt = singles[0].dt
    cfg0 = cfgs[0]
    sched = TickSchedule.of(cfg0, dt)
    logic = [CaseAutopilot(c, v, s.waves is not None) for c, v, s in zip(cfgs, values, singles)]
    est_idx = [i for i, c in enumerate(logic) if c.estimator is not None]
    imu = SimulatedImu(n, cfg0.imu) if est_idx else None
    n_imu = max(1, int(round(1.0 / (cfg0.imu.rate * dt))))
    waves_any = sea.has_waves
    steps = sched.steps
    n_prog = max(1, steps // 10)

    throttle = np.zeros(n)
    steer = np.zeros(n)
    hit_since_rec = np.zeros(n, dtype=bool)
    max_roll = np.zeros(n)
    max_pitch = np.zeros(n)
    rec_plant = {k: [] for k in ('t',) + _CRAFT_KEYS + ('phase', 'hit', 'vent')}
    rec_hits = []

    def enu():
        eta, nu = plant.eta, plant.nu
        return (eta[:, 1], eta[:, 0], wrap_angle(math.pi / 2.0 - eta[:, 5]), eta[:, 3], -eta[:, 4],
                nu[:, 0], -nu[:, 1], -nu[:, 5])

    for c in logic:
        c.publish_sea(0.0)
    for k in range(steps + 1):
        now = k * dt
        odom_tick = k % sched.n_odom == 0
        sea_tick = k % sched.n_sea == 0
        ctrl_tick = k % sched.n_ctrl == 0
        rec_tick = k % sched.n_rec == 0
        if imu is not None and k % n_imu == 0:
            smp = imu.sample(now, plant.eta, plant.nu)
            if smp is not None:
                for i in est_idx:
                    logic[i].imu_update(smp.t, quaternion_from_euler(float(smp.roll[i]), float(smp.pitch[i]),
                                                                     float(smp.yaw[i])),
                                        tuple(smp.angular_velocity[i]), tuple(smp.specific_force[i]))
        if odom_tick:
            x, y, yaw, _roll, _pitch, u, v_sway, r = enu()
            xs, ys, yaws, us, rs = x.tolist(), y.tolist(), yaw.tolist(), u.tolist(), r.tolist()
            vs = v_sway.tolist()
            vents = plant.jet_ventilated.tolist()
            phases = sea.phase.tolist() if sea.groups else [math.nan] * n
            t_odom = plant.time
        for i, c in enumerate(logic):
            odom = ((t_odom, xs[i], ys[i], yaws[i], us[i], rs[i], vents[i],
                     phases[i] if c.waves_active else None, vs[i]) if odom_tick else None)
            c.tick(k, now, sched, odom=odom, publish_sea=sea_tick)
            if ctrl_tick:
                throttle[i], steer[i] = c.throttle, c.steer
        if rec_tick:
            for key, arr in zip(_CRAFT_KEYS, enu()):
                rec_plant[key].append(np.array(arr, dtype=float))
            rec_plant['t'].append(now)
            rec_plant['phase'].append(sea.phase if sea.groups else np.full(n, np.nan))
            rec_plant['hit'].append(hit_since_rec.copy())
            rec_plant['vent'].append(plant.jet_ventilated.copy())
            rec_hits.append(sea.hit_counts if sea.groups else np.zeros((n, N_SECTORS), dtype=np.int64))
            hit_since_rec[:] = False
        if progress is not None and k % n_prog == 0 and k > 0:
            progress(now, cfg0.duration)
        if k == steps:
            break
        plant.step(throttle, -steer, dt)          # frames.steer_topic_to_model, element-wise
        if sea.groups:
            hit_since_rec |= sea.hit & waves_any
        np.maximum(max_roll, np.abs(plant.eta[:, 3]), out=max_roll)
        np.maximum(max_pitch, np.abs(plant.eta[:, 4]), out=max_pitch)

    t = np.asarray(rec_plant['t'], dtype=float)
    P = {k: np.vstack(v) for k, v in rec_plant.items() if k != 't'}        # (samples, n)
    H = np.stack(rec_hits)                                                 # (samples, n, sectors)
    sector_col = {s.name.lower(): int(s) for s in EncounterSector}
    results = []
    for i, c in enumerate(logic):
        hits = {s: (H[:, i, sector_col[s]].astype(int) if waves_any[i] else np.zeros(len(t), dtype=int))
                for s in SECTORS}
        results.append(c.result(
            t, {k: P[k][:, i].copy() for k in _CRAFT_KEYS},
            {'phase': P['phase'][:, i].copy(), 'hit': P['hit'][:, i].astype(bool),
             'ventilated': P['vent'][:, i].astype(bool)},
            hits, bool(plant.capsized[i]), steps * dt))
    return BatchRun(results, max_roll, max_pitch, plant.capsized.copy(), time.perf_counter() - wall0)


# ---------------------------------------------------------------------------- outcomes
COLUMNS = ('case', 'wave_model', 'hs_m', 'period_s', 'wave_angle_deg', 'wave_from_deg', 'wave_sector',
           'current_mps', 'current_angle_deg', 'seed', 'steepness',
           'gap_held', 'gap_min_m', 'gap_max_m', 'gap_rms_error_m', 'min_distance_m',
           'max_roll_deg', 'max_pitch_deg', 'capsized',
           'hits_total', 'hits_following', 'hits_quartering', 'hits_beam', 'hits_bow', 'hits_head',
           'cross_track_rms_m', 'made_good_toward_lead_mps', 'mean_speed_mps') + \
    tuple(f'mode_{m.value}' for m in SeaMode) + ('leash_held', 'at_risk', 'gap_lost', 'outcome')


def _sector_name(gamma: float) -> str:
    return EncounterSector(int(encounter_sector_index(gamma))).name.lower()


def evaluate_case(case: SeaCase, result: MissionResult, max_roll: float, max_pitch: float,
                  sweep: SweepConfig) -> dict:
    """One row of results.csv (see COLUMNS and the module docstring)."""
    m = result.metrics(evaluate_after=sweep.settle)
    g, x, prog = m['gap'], m['cross_track'], m['progress']
    hits = m['waves']['hits_by_sector']
    dur = max(m['duration'] or 0.0, 1e-9)
    modes = m['modes']['time_in_mode_s']
    held_frac = g.get('fraction_in_band_after_catchup')
    held_frac = 0.0 if held_frac is None else held_frac
    capsized = bool(result.capsized)
    max_roll_deg, max_pitch_deg = math.degrees(max_roll), math.degrees(max_pitch)
    leash_held = held_frac >= sweep.held_fraction and not capsized
    beam_hits = hits.get('beam', 0) if case.height > sweep.risk_min_hs else 0
    at_risk = max_roll_deg > sweep.risk_roll_deg or beam_hits > 0 or capsized
    outcome = (Outcome.CAPSIZED if capsized else Outcome.GAP_LOST if not leash_held
               else Outcome.AT_RISK if at_risk else Outcome.HELD)
    lam = wavelength(case.period)
    row = {
        'case': case.index, 'wave_model': case.wave_model.value, 'hs_m': case.height, 'period_s': case.period,
        'wave_angle_deg': math.degrees(case.wave_angle) % 360.0,
        'wave_from_deg': (math.degrees(case.wave_angle) + 180.0) % 360.0,
        'wave_sector': _sector_name(case.wave_angle),
        'current_mps': case.current_speed, 'current_angle_deg': math.degrees(case.current_angle) % 360.0,
        'seed': case.seed, 'steepness': case.height / lam,
        'gap_held': held_frac, 'gap_min_m': g.get('min_after_catchup'),
        'gap_max_m': g.get('max_after_catchup'), 'gap_rms_error_m': g.get('rms_error_after_catchup'),
        'min_distance_m': m['distance_to_lead'].get('min'),
        'max_roll_deg': max_roll_deg, 'max_pitch_deg': max_pitch_deg, 'capsized': capsized,
        'hits_total': int(sum(hits.values())) if hits else 0,
        'cross_track_rms_m': x.get('rms_after_catchup'),
        'made_good_toward_lead_mps': prog.get('made_good_toward_lead_mps'),
        'mean_speed_mps': prog.get('mean_speed'),
        'leash_held': leash_held, 'at_risk': at_risk, 'gap_lost': not leash_held, 'outcome': outcome.value,
    }
    for s in SECTORS:
        row[f'hits_{s}'] = int(hits.get(s, 0))
    for mode in SeaMode:
        row[f'mode_{mode.value}'] = float(modes.get(mode.value, 0.0)) / dur
    return {k: (float(v) if isinstance(v, np.floating) else bool(v) if isinstance(v, np.bool_) else v)
            for k, v in ((k, row[k]) for k in COLUMNS)}


def _rates_of(rows: List[dict], risk_roll_deg: float) -> dict:
    n = len(rows)
    out = {'cases': n}
    for key in ('leash_held', 'at_risk', 'gap_lost', 'capsized'):
        c = sum(1 for r in rows if r[key])
        out[key] = c
        out[f'{key}_rate'] = round(c / n, 4) if n else None
    out['beam_hit_cases'] = sum(1 for r in rows if r['hits_beam'] > 0)
    out['beam_hits_total'] = int(sum(r['hits_beam'] for r in rows))
    out['max_roll_over_limit_cases'] = sum(1 for r in rows if r['max_roll_deg'] > risk_roll_deg)
    out['outcomes'] = {o.value: sum(1 for r in rows if r['outcome'] == o.value) for o in Outcome}
    if n:
        out['gap_held_mean'] = round(float(np.mean([r['gap_held'] for r in rows])), 4)
    return out


def summarize(rows: List[dict], sweep: SweepConfig, extra: Optional[dict] = None) -> dict:
    """summary.json: counts and rates overall, per wave model, per Hs band (and per model x band)."""
    def _rates(sel):
        return _rates_of(sel, sweep.risk_roll_deg)

    s = {'definitions': {
        'leash_held': f'time fraction of the gap inside 20-50 m after {sweep.settle:g} s '
                      f'>= {sweep.held_fraction:g}, not capsized',
        'at_risk': f'max roll > {sweep.risk_roll_deg:g} deg, or any beam-sector wave hit (Hs > '
                   f'{sweep.risk_min_hs:g} m), or capsized',
        'gap_lost': 'not leash_held', 'capsized': 'roll beyond the plant capsize_roll, the hull\'s angle of vanishing stability (thrust ends)'},
        'sweep': dataclasses.asdict(sweep), 'all': _rates(rows)}
    s['by_wave_model'] = {m.value: _rates([r for r in rows if r['wave_model'] == m.value])
                          for m in SEA_MODELS}
    bands = {}
    for lo, hi in HS_BANDS:
        last = hi == HS_BANDS[-1][1]
        sel = [r for r in rows if lo <= r['hs_m'] < hi or (last and r['hs_m'] == hi)]
        bands[f'{lo:.1f}-{hi:.1f}'] = _rates(sel)
    s['by_hs_band'] = bands
    s['by_wave_model_and_hs_band'] = {
        m.value: {k: _rates([r for r in rows if r['wave_model'] == m.value and
                             (lo <= r['hs_m'] < hi or (hi == HS_BANDS[-1][1] and r['hs_m'] == hi))])
                  for (lo, hi), k in zip(HS_BANDS, bands)} for m in SEA_MODELS}
    s['by_wave_sector'] = {sec: _rates([r for r in rows if r['wave_sector'] == sec]) for sec in SECTORS}
    if extra:
        s.update(extra)
    return s


# ---------------------------------------------------------------------------- output
def write_table(rows: List[dict], path) -> Path:
    path = Path(path)
    with open(path, 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(COLUMNS))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f'{v:.4g}' if isinstance(v, float) else v) for k, v in r.items()})
    return path


def read_table(path) -> List[dict]:
    """results.csv back into rows (the types evaluate_case gives; empty cells None)."""
    texts = {'wave_model', 'wave_sector', 'outcome'}
    flags = {'capsized', 'leash_held', 'at_risk', 'gap_lost'}
    ints = {'case', 'seed'} | {c for c in COLUMNS if c.startswith('hits_')}
    rows = []
    with open(path, newline='') as f:
        for raw in csv.DictReader(f):
            row = {}
            for k, v in raw.items():
                if k in texts:
                    row[k] = v
                elif k in flags:
                    row[k] = v == 'True'
                elif v == '':
                    row[k] = None
                else:
                    row[k] = int(v) if k in ints else float(v)
            rows.append(row)
    return rows


def write_picture(rows: List[dict], summary: dict, path, title: str = '') -> Path:
    """monte_carlo.png: per wave model a polar plot (where the waves come from, relative to the bow,
    x Hs) and an Hs x period panel, coloured by outcome; outcome rates per Hs band below."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    path = Path(path)
    fig = plt.figure(figsize=(16, 13), dpi=90)
    gs = fig.add_gridspec(3, 2, height_ratios=[1.3, 1.0, 0.75], hspace=0.45, wspace=0.18, top=0.86,
                          bottom=0.05, left=0.06, right=0.97)
    for col, model in enumerate(SEA_MODELS):
        sel = [r for r in rows if r['wave_model'] == model.value]
        ax = fig.add_subplot(gs[0, col], projection='polar')
        ax.set_theta_zero_location('N')
        ax.set_theta_direction(-1)
        for o in Outcome:
            rr = [r for r in sel if r['outcome'] == o.value]
            if not rr:
                continue
            th = np.radians([r['wave_from_deg'] for r in rr])
            hs = [r['hs_m'] for r in rr]
            sz = [(40 if o is Outcome.CAPSIZED else 16) + 40 * r['current_mps'] for r in rr]
            ax.scatter(th, hs, s=sz, c=OUTCOME_COLOURS[o], marker='X' if o is Outcome.CAPSIZED else 'o',
                       alpha=0.85, edgecolors='white', linewidths=0.4, zorder=3)
        ax.set_ylim(0.0, 2.6)
        ax.set_yticks([0.5, 1.0, 1.5, 2.0, 2.5])
        ax.set_yticklabels(['0.5', '1.0', '1.5', '2.0', 'Hs 2.5 m'], fontsize=7)
        ax.set_xticks(np.radians([0, 45, 90, 135, 180, 225, 270, 315]))
        ax.set_xticklabels(['ahead\n(head sea)', 'stbd bow', 'stbd beam', 'stbd quarter',
                            'astern\n(following)', 'port quarter', 'port beam', 'port bow'], fontsize=8)
        # the beam sector (|gamma| 75-120 deg): waves from 60-105 deg off the bow, either side
        ax.bar(np.radians([82.5, 277.5]), [2.6, 2.6], width=np.radians(45), bottom=0.0, color='#9467bd',
               alpha=0.08, zorder=0)
        a = summary['by_wave_model'][model.value]
        ax.set_title(f'{model.value} waves: where they come from (relative to the bow) x Hs\n'
                     f'held {a["leash_held"]}/{a["cases"]}, at risk {a["at_risk"]}, '
                     f'gap lost {a["gap_lost"]}, capsized {a["capsized"]}', fontsize=10, pad=14)

        ax2 = fig.add_subplot(gs[1, col])
        for o in Outcome:
            rr = [r for r in sel if r['outcome'] == o.value]
            if rr:
                ax2.scatter([r['period_s'] for r in rr], [r['hs_m'] for r in rr],
                            s=50 if o is Outcome.CAPSIZED else 28,
                            c=OUTCOME_COLOURS[o], marker='X' if o is Outcome.CAPSIZED else 'o', alpha=0.85,
                            edgecolors='white', linewidths=0.4, zorder=3)
        tt = np.linspace(3.0, 10.0, 50)
        ax2.plot(tt, wavelength(tt) / 7.0, color='#555555', lw=0.8, ls='--',
                 label='breaking limit Hs = wavelength / 7')
        ax2.set_xlim(2.8, 10.2)
        ax2.set_ylim(-0.05, 2.6)
        ax2.set_xlabel('wave period T [s] (peak period, irregular)')
        ax2.set_ylabel('Hs [m]')
        ax2.grid(alpha=0.3)
        ax2.legend(loc='upper left', fontsize=7)
        ax2.set_title(f'{model.value}: Hs x period (all directions)', fontsize=10)

    ax3 = fig.add_subplot(gs[2, :])
    bands = list(summary['by_hs_band'].keys())
    width = 0.38
    for j, model in enumerate(SEA_MODELS):
        per = summary['by_wave_model_and_hs_band'][model.value]
        for b, band in enumerate(bands):
            x0 = b + (j - 0.5) * width
            n = per[band]['cases']
            bottom = 0.0
            for o in Outcome:
                frac = per[band]['outcomes'][o.value] / n if n else 0.0
                ax3.bar(x0, frac, width=width * 0.95, bottom=bottom, color=OUTCOME_COLOURS[o],
                        edgecolor='white', linewidth=0.5)
                bottom += frac
            ax3.text(x0, 1.02, f'{model.value[0]} ({n})', ha='center', fontsize=7)
    ax3.set_xticks(range(len(bands)))
    ax3.set_xticklabels([f'Hs {band} m' for band in bands])
    ax3.set_ylim(0, 1.12)
    ax3.set_ylabel('fraction of cases')
    ax3.set_title('outcome per Hs band (left bar p = pulse, right bar i = irregular; case count in brackets)',
                  fontsize=10)
    handles = [Line2D([], [], marker='X' if o is Outcome.CAPSIZED else 'o', ls='', color=OUTCOME_COLOURS[o],
                      markersize=8, label=OUTCOME_LABELS[o]) for o in Outcome]
    handles.append(Line2D([], [], marker='o', ls='', color='#999999', markersize=4,
                          label='polar marker size: current 0-1 m/s'))
    fig.legend(handles=handles, loc='upper center', ncol=5, fontsize=10, frameon=False,
               bbox_to_anchor=(0.5, 0.965))
    a = summary['all']
    fig.suptitle(title or (f'Monte-Carlo leash evaluation: {a["cases"]} sea states, '
                           f'leash held {a["leash_held"]} ({100 * (a["leash_held_rate"] or 0):.0f} %), '
                           f'at risk {a["at_risk"]}, '
                           f'gap lost {a["gap_lost"]}, capsized {a["capsized"]}'), fontsize=13, y=0.995)
    fig.savefig(path)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------- sweep
def _run_chunk(args):
    cases, sweep, label = args
    t0 = time.perf_counter()

    def progress(now, duration):
        print(f'[monte_carlo] {label}: {len(cases)} cases, simulated {now:5.1f}/{duration:g} s, '
              f'wall {time.perf_counter() - t0:6.1f} s', flush=True)

    run = run_batch([case_mission(c, sweep) for c in cases], progress=progress)
    rows = [evaluate_case(c, r, run.max_roll[i], run.max_pitch[i], sweep)
            for i, (c, r) in enumerate(zip(cases, run.results))]
    print(f'[monte_carlo] {label}: done, simulation {run.wall_time:.1f} s, with metrics '
          f'{time.perf_counter() - t0:.1f} s', flush=True)
    return rows


def run_sweep(cases: Sequence[SeaCase], sweep: SweepConfig, jobs: int = 1, batch_size: int = 0) -> List[dict]:
    """Rows of results.csv for the cases, in case order. jobs > 1: the batches in worker processes."""
    jobs = max(1, int(jobs))
    cases = list(cases)
    if batch_size <= 0:
        batch_size = max(1, math.ceil(len(cases) / jobs))
    chunks = [cases[i:i + batch_size] for i in range(0, len(cases), batch_size)]
    args = [(ch, sweep, f'batch {k + 1}/{len(chunks)}') for k, ch in enumerate(chunks)]
    if jobs == 1 or len(chunks) == 1:
        out = [_run_chunk(a) for a in args]
    else:
        import multiprocessing as mp
        with mp.get_context('fork').Pool(min(jobs, len(chunks))) as pool:
            out = pool.map(_run_chunk, args)
    rows = [r for chunk in out for r in chunk]
    rows.sort(key=lambda r: r['case'])
    return rows


def _print_summary(s: dict, wall: float):
    print(f'[monte_carlo] wall time {wall:.1f} s')
    hdr = f'{"":22s}{"cases":>6s}{"held":>6s}{"risk":>6s}{"lost":>6s}{"caps":>6s}{"held %":>8s}'
    print(hdr)

    def line(name, a):
        print(f'{name:22s}{a["cases"]:6d}{a["leash_held"]:6d}{a["at_risk"]:6d}{a["gap_lost"]:6d}'
              f'{a["capsized"]:6d}{100 * (a["leash_held_rate"] or 0):8.1f}')

    line('all', s['all'])
    for k, a in s['by_wave_model'].items():
        line(k, a)
    for k, a in s['by_hs_band'].items():
        line(f'Hs {k} m', a)
    for k, a in s['by_wave_sector'].items():
        line(f'waves {k}', a)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='python -m pwc_sim_ros.evaluation.monte_carlo', description=__doc__.split('\n')[0])
    ap.add_argument('--cases', type=int, default=200, help='number of sea states (grid: at most this many)')
    g = ap.add_mutually_exclusive_group()
    g.add_argument('--grid', dest='sampling', action='store_const', const=Sampling.GRID)
    g.add_argument('--random', dest='sampling', action='store_const', const=Sampling.RANDOM)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--duration', type=float, default=90.0, help='simulated seconds per case')
    ap.add_argument('--settle', type=float, default=15.0, help='outcomes are taken after this many seconds')
    ap.add_argument('--out', default='out/monte_carlo')
    ap.add_argument('--jobs', type=int, default=1, help='worker processes (each runs one batch)')
    ap.add_argument('--batch-size', type=int, default=0, help='cases per batch (default: cases / jobs)')
    ap.add_argument('--sea-state-source', choices=('estimator', 'truth'), default='estimator',
                    help='the autopilot reads the sea from the sea_state_estimator (default) or the truth')
    ap.add_argument('--replot', action='store_true',
                    help='only redraw monte_carlo.png and summary.json from OUT/results.csv')
    a = ap.parse_args(argv)
    if a.replot:
        out = Path(a.out)
        rows = read_table(out / 'results.csv')
        sweep = SweepConfig(duration=a.duration, settle=a.settle)
        old = json.loads((out / 'summary.json').read_text()) if (out / 'summary.json').exists() else {}
        summary = summarize(rows, sweep, extra={'run': old['run']} if 'run' in old else None)
        (out / 'summary.json').write_text(json.dumps(summary, indent=2))
        write_picture(rows, summary, out / 'monte_carlo.png')
        _print_summary(summary, summary.get('run', {}).get('wall_time_s', 0.0))
        return 0
    if a.cases < 1:
        ap.error('--cases must be positive')
    if a.settle >= a.duration:
        ap.error('--settle must be shorter than --duration')
    sampling = a.sampling or Sampling.RANDOM
    sweep = SweepConfig(duration=a.duration, settle=a.settle, sea_state_source=a.sea_state_source)
    cases = sample_cases(a.cases, sampling, a.seed)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f'[monte_carlo] {len(cases)} cases ({sampling.value}, seed {a.seed}), {a.duration:g} s each, '
          f'jobs {a.jobs}, cpus {os.cpu_count()}, load {os.getloadavg()[0]:.2f}', flush=True)
    t0 = time.perf_counter()
    rows = run_sweep(cases, sweep, a.jobs, a.batch_size)
    wall_sim = time.perf_counter() - t0
    summary = summarize(rows, sweep, extra={
        'run': {'cases': len(cases), 'sampling': sampling.value, 'seed': a.seed, 'jobs': a.jobs,
                'wall_time_s': round(wall_sim, 1), 'cpus': os.cpu_count(),
                'load_average_1min_at_end': round(os.getloadavg()[0], 2)}})
    write_table(rows, out / 'results.csv')
    (out / 'summary.json').write_text(json.dumps(summary, indent=2))
    write_picture(rows, summary, out / 'monte_carlo.png')
    wall = time.perf_counter() - t0
    summary['run']['wall_time_with_outputs_s'] = round(wall, 1)
    (out / 'summary.json').write_text(json.dumps(summary, indent=2))
    _print_summary(summary, wall)
    print(f'[monte_carlo] wrote {out / "results.csv"}, {out / "summary.json"}, {out / "monte_carlo.png"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
