"""Build a simulated craft (plant + disturbances) from its ROS parameters, and read it in ENU.

Pure Python: the plant node, the simulated MAVLink craft and the batch tools
all build the craft here, from the same ParamSpecs, so a scenario file means
the same thing to each of them. The plant works in NED/FRD (thesis); this
module converts at its boundary with pwc_msgs_py.frames only.
"""
from __future__ import annotations

import dataclasses
import math
from enum import Enum
from typing import Optional

import numpy as np

from pwc_msgs_py.frames import enu_yaw_to_ned_yaw, euler_ned_to_enu, frd_to_flu, ned_to_enu
from pwc_msgs_py.messages import CraftState
from pwc_msgs_py.params import ParamSpec

from pwc_sim_ros.physics.actuators import ActuatorParameters
from pwc_sim_ros.physics.craft_parameters import CraftParameters, HeavePitchAddedMass
from pwc_sim_ros.physics.current_force import CurrentForce
from pwc_sim_ros.physics.plant_model import PlantModel
from pwc_sim_ros.physics.waves import IrregularWaves, PulseScaling, PulseWaves, craft_sea_terms


class WaveModel(str, Enum):
    NONE = 'none'
    PULSE = 'pulse'
    IRREGULAR = 'irregular'


class CurrentModel(str, Enum):
    RELATIVE_VELOCITY = 'relative_velocity'   # eq. 74-75
    FORCE = 'force'                           # eq. 76-81


def _pose_check(v):
    return None if abs(v[2]) <= 4 * math.pi else 'yaw must be within +-4 pi rad'


PLANT_MODEL_SPECS = (
    ParamSpec('initial_pose', [0.0, 0.0, 0.0], 'start pose [x, y, yaw] in map (ENU)', 'm, m, rad',
              min=-1e6, max=1e6, length=3, check=_pose_check, dynamic=False),
    ParamSpec('initial_speed', 0.0, 'start surge speed', 'm/s', min=0.0, max=10.0, dynamic=False),
    ParamSpec('dt', 0.01, 'fixed RK4 integration step', 's', min=0.001, max=0.05, dynamic=False),
    ParamSpec('waves.model', 'none', 'wave model', choices=tuple(m.value for m in WaveModel), dynamic=False),
    ParamSpec('waves.height', 0.0, 'significant wave height Hs', 'm', min=0.0, max=5.0, dynamic=False),
    ParamSpec('waves.period', 6.0, 'wave period T (peak period for irregular)', 's', min=1.0, max=20.0,
              dynamic=False),
    ParamSpec('waves.direction', 0.0, 'wave propagation direction, ENU yaw', 'rad', min=-4 * math.pi,
              max=4 * math.pi, dynamic=False),
    ParamSpec('waves.start_time', 0.0, 'plant time from which the waves act (a calm leg, then a rough one; '
              'before it the sea is calm and sea/wave_height reads 0)', 's', min=0.0, max=1e6, dynamic=False),
    ParamSpec('waves.seed', 0, 'random seed of the irregular sea', min=0, max=2 ** 31 - 1, dynamic=False),
    ParamSpec('waves.spreading_s', 10.0, 'cos-2s directional spreading exponent (irregular)', min=0.0,
              max=100.0, dynamic=False),
    ParamSpec('waves.pulse_scaling', 'slope', "pulse model hit size: slope (the wave slope's moment, matched to "
              'the irregular sea), height (waves.pulse_force scaled by Hs/waves.reference_height) or constant '
              "(the thesis's waves.pulse_force)", choices=tuple(m.value for m in PulseScaling), dynamic=False),
    ParamSpec('waves.pulse_force', 5000.0, 'pulse model vertical force at waves.reference_height (thesis 5.4.3; '
              'pulse_scaling height or constant)',
              'N', min=0.0, max=50000.0, dynamic=False),
    ParamSpec('waves.reference_height', 1.8, 'wave height at which the pulse force is waves.pulse_force',
              'm', min=0.1, max=10.0, dynamic=False),
    ParamSpec('current.speed', 0.0, 'current speed', 'm/s', min=0.0, max=3.0, dynamic=False),
    ParamSpec('current.direction', 0.0, 'direction the water flows toward, ENU yaw', 'rad',
              min=-4 * math.pi, max=4 * math.pi, dynamic=False),
    ParamSpec('current.model', 'relative_velocity', 'current as relative velocity (eq. 74-75) or force (76-81)',
              choices=tuple(m.value for m in CurrentModel), dynamic=False),
    ParamSpec('steer_limit_deg', 24.0, 'nozzle travel (Chalmers craft, thesis 7.1)', 'deg', min=1.0, max=45.0,
              dynamic=False),
    ParamSpec('steer_rate_deg', 90.0, 'nozzle slew rate', 'deg/s', min=1.0, max=1000.0, dynamic=False),
    ParamSpec('throttle_time_constant', 0.2, 'first-order throttle lag', 's', min=0.0, max=5.0, dynamic=False),
    ParamSpec('capsize_roll_deg', 91.3, 'roll beyond which the craft is capsized (thrust ends); default the '
              "hull's angle of vanishing stability (python -m pwc_sim_ros.hydrostatics)", 'deg',
              min=10.0, max=180.0, dynamic=False),
    ParamSpec('nozzle_depth', 0.2, 'jet nozzle depth below the still waterline at rest', 'm', min=0.01,
              max=1.0, dynamic=False),
    ParamSpec('heave_pitch_added_mass', 'strip_theory', "heave and pitch hydrodynamics: strip_theory (SI: strip "
              "theory's added mass, radiation damping, the dry-transom, planing and Froude-Krylov terms; "
              "docs/plant.md 'SI heave and pitch') or eq48 (the thesis's eq. 48 numbers in kg/L, for comparison)",
              choices=tuple(m.value for m in HeavePitchAddedMass), dynamic=False),
)


class SimulatedCraft:
    """A PlantModel of one craft with its disturbances, configured from parameters."""

    def __init__(self, values: dict):
        self.values = dict(values)
        craft = dataclasses.replace(CraftParameters(),
                                    capsize_roll=math.radians(values['capsize_roll_deg']),
                                    nozzle_depth=values['nozzle_depth'],
                                    heave_pitch_added_mass=HeavePitchAddedMass(values['heave_pitch_added_mass']))
        act = ActuatorParameters(steer_limit=math.radians(values['steer_limit_deg']),
                                 steer_rate=math.radians(values['steer_rate_deg']),
                                 throttle_time_constant=values['throttle_time_constant'])
        self.wave_model = WaveModel(values['waves.model'])
        self.wave_direction_enu = float(values['waves.direction'])
        beta_ned = enu_yaw_to_ned_yaw(self.wave_direction_enu)
        self.waves = None
        if self.wave_model is WaveModel.PULSE:
            # The sea starts between two crests (phase 0.5): eq. 72 puts a hit at t = 0, i.e. a
            # wave would strike in the very step the waves (and the published sea state) appear.
            self.waves = PulseWaves(1, values['waves.height'], values['waves.period'], beta_ned,
                                    pulse_force=values['waves.pulse_force'],
                                    scaling=values['waves.pulse_scaling'],
                                    reference_height=values['waves.reference_height'], initial_phase=0.5)
        elif self.wave_model is WaveModel.IRREGULAR:
            s = values['waves.spreading_s']
            self.waves = IrregularWaves(1, values['waves.height'], values['waves.period'], beta_ned,
                                        spreading_s=s if s > 0 else None, seed=values['waves.seed'],
                                        **craft_sea_terms(craft))
        # waves.start_time: the waves join the plant's disturbances at that plant time.
        self.waves_start_time = float(values.get('waves.start_time', 0.0))
        self._waves_pending = self.waves is not None and self.waves_start_time > 0.0
        disturbances = [self.waves] if (self.waves is not None and not self._waves_pending) else []
        speed = values['current.speed']
        flow_ned = enu_yaw_to_ned_yaw(values['current.direction'])
        current_ned = None
        if speed > 0.0:
            if CurrentModel(values['current.model']) is CurrentModel.FORCE:
                disturbances.append(CurrentForce(1, speed, flow_ned))
            else:
                current_ned = [speed * math.cos(flow_ned), speed * math.sin(flow_ned)]
        self.plant = PlantModel(1, craft=craft, actuators=act, disturbances=disturbances,
                                current_ned=current_ned)
        x, y, yaw = values['initial_pose']
        eta = np.array([y, x, 0.0, 0.0, 0.0, enu_yaw_to_ned_yaw(yaw)])
        nu = np.array([values['initial_speed'], 0, 0, 0, 0, 0], dtype=float)
        self.plant.reset(eta=eta, nu=nu)
        self.dt = float(values['dt'])
        self.steer_limit = act.steer_limit

    def step(self, throttle: float, steer_model: float) -> None:
        """One fixed step; steer in the model's sign (frames.steer_topic_to_model)."""
        if self._waves_pending and self.plant.time + 0.5 * self.dt >= self.waves_start_time:
            self.plant.disturbances = (self.waves,) + tuple(self.plant.disturbances)
            self._waves_pending = False
        self.plant.step(throttle, steer_model, self.dt)

    @property
    def waves_active(self) -> bool:
        """True once the waves act on the craft (waves.model not none, past waves.start_time)."""
        return self.waves is not None and not self._waves_pending

    @property
    def hits_by_sector(self) -> dict:
        """Wave hits so far per sea sector name ('following', 'quartering', 'beam', 'bow', 'head')."""
        if self.waves is None:
            return {}
        return {s.name.lower(): int(c[0]) for s, c in self.waves.hits_by_sector.items()}

    @property
    def time(self) -> float:
        return self.plant.time

    def state_enu(self, t_offset: float = 0.0) -> CraftState:
        """The craft as pwc/odom carries it: ENU pose, FLU twist; stamp = plant time + offset."""
        eta, nu = self.plant.eta[0], self.plant.nu[0]
        x, y, z = ned_to_enu(float(eta[0]), float(eta[1]), float(eta[2]))
        roll, pitch, yaw = euler_ned_to_enu(float(eta[3]), float(eta[4]), float(eta[5]))
        u, v, w = frd_to_flu(float(nu[0]), float(nu[1]), float(nu[2]))
        p, q, r = frd_to_flu(float(nu[3]), float(nu[4]), float(nu[5]))
        return CraftState(self.plant.time + t_offset, x, y, z, roll, pitch, yaw, u, v, w, p, q, r)

    @property
    def wave_phase(self) -> Optional[float]:
        return None if not self.waves_active else float(self.waves.phase[0])

    @property
    def wave_hit(self) -> bool:
        return bool(self.waves_active and self.waves.hit[0])

    @property
    def jet_ventilated(self) -> bool:
        return bool(self.plant.jet_ventilated[0])

    @property
    def capsized(self) -> bool:
        return bool(self.plant.capsized[0])

    def hold_jet_out(self, seconds: float) -> None:
        """Test hook: the nozzle is out of the water for the next `seconds`."""
        self.plant.force_ventilated_until[0] = self.plant.time + max(0.0, seconds)
