"""Physical and calibrated constants of the PWC plant model (pure Python, no rclpy).

Every field carries its unit and the thesis equation/table it comes from
("Autopilot for a Personal Watercraft", Lund 2020, TFRT-6103).  The defaults ARE
the calibrated values (re-derive them with ``python -m pwc_sim_ros.physics.fit_constants``).

Deviations from the thesis (see docs/plant.md and docs/deviations.md, '## Plant model'):

* Added mass eq. 48 is evaluated with the density taken numerically in kg/L
  (``rho_added_mass`` = 1.0025), the way Table 3 takes rho for the damping.  With
  rho = 1014 kg/m^3 the yaw inertia is 641 kg m^2 and Tables 4 and 5 cannot both be
  met (a Nomoto T of 0.4 s then needs a ~1000 N m steering moment, i.e. ~2300 N of
  thrust at 6 m/s, while a 1.7 s surge time constant allows a drag slope of only
  ~215 N/(m/s)); with 1.0025 the thesis's own c_psi reproduces T ~ 0.4 s at 6 m/s,
  which is evidence that the thesis did the same.
* The surge (eq. 53), yaw (eq. 54) damping and the jet constants (eq. 55-56) are
  re-fitted to Tables 4-5 (the thesis left them loose); yaw damping has a linear
  term proportional to the surge speed (N_r scales with U in Fossen's models).
* Linear damping added in sway, heave, roll, pitch (quadratic alone decays too
  slowly at small amplitude).
* Roll restoring: the hull's righting curve m g GZ(phi) (``roll_restoring`` = 'hull',
  righting.py) instead of eq. 38's linear m g GM_T phi, and capsize at the hull's angle of
  vanishing stability (91.3 deg).  Pitch stays linear with eq. 44's GM_L (docs/plant.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace


@dataclass(frozen=True)
class CraftParameters:
    # --- Table 2 -----------------------------------------------------------------
    length: float = 3.35                 # L [m], LOA, Table 2
    radius: float = 0.75                 # r [m], half-cylinder radius for inertia, Table 2 / eq. 20-22
    half_width: float = 0.75             # b [m], width/2, Table 2
    draught: float = 0.3                 # a [m], Table 2
    rho: float = 1014.0                  # rho [kg/m^3], water density, Table 2 (restoring eq. 38, jet eq. 56)
    gravity: float = 9.81                # g [m/s^2], Table 2
    mass: float = 348.0                  # m [kg], dry weight, Table 2, eq. 24
    # --- added mass eq. 48 ---------------------------------------------------------
    rho_added_mass: float = 1.0025       # [kg/L taken numerically] density used in eq. 48 (deviation, see docstring)
    # --- restoring eq. 38 / 65-66 ------------------------------------------------------
    gm_transverse: float = 0.625         # GM_T [m], eq. 43/65
    gm_longitudinal: float = 3.47        # GM_L [m], eq. 44/66
    # --- damping, Table 3 / eq. 52-54 -------------------------------------------------
    rho_damping: float = 1.0025          # rho [kg/L numerically], Table 3
    c_surge: float = -270.7             # c_u [-], eq. 53 (Table 3: -440; re-fitted to Table 5)
    surge_damping_linear: float = 80.0   # X_u [N s/m], linear surge damping (deviation: eq. 53 alone ~ u^2 at low
    #                                      speed gives no finite stopping distance, the craft creeps on for ever;
    #                                      Fossen's low-speed models carry a linear term; 80 N s/m stops it in ~5 s)
    c_yaw: float = 0.0                 # c_psi [-], eq. 54 read as D_psi = c_psi rho/2 |r| (Table 3: -704; re-fitted)
    yaw_damping_per_speed: float = 82.29 # N_rU [N m s/rad per m/s], linear yaw damping N_rU*U_r*r, U_r = |(u_r, v_r)| (deviation, fitted)
    yaw_damping_linear: float = 25.21   # N_r0 [N m s/rad], linear yaw damping floor at rest (deviation; fit drives it to 0)
    c_sway: float = -400.0               # c_sway [-], quadratic, Table 3
    c_heave: float = -400.0              # c_heave [-], quadratic, Table 3
    c_roll: float = -400.0               # c_roll [-], quadratic, Table 3
    c_pitch: float = -400.0              # c_pitch [-], quadratic, Table 3
    sway_damping_linear: float = 3000.0  # [N s/m], linear sway damping (deviation, hull lateral resistance)
    heave_damping_linear: float = 1500.0  # [N s/m], linear heave damping (deviation, zeta ~ 0.2)
    roll_damping_linear: float = 40.0     # [N m s/rad], linear roll damping (deviation, zeta ~ 0.06)
    pitch_damping_linear: float = 300.0   # [N m s/rad], linear pitch damping (deviation, zeta ~ 0.1)
    # --- jet, eq. 55-56 and section 2.6 ----------------------------------------------
    ambient_pressure: float = 101325.0   # p_2 [Pa], eq. 56
    jet_velocity_knots: tuple = ((0.11, 6.804), (0.22, 9.230), (0.32, 12.086))  # (throttle [-], v_2 [m/s]), eq. 56 map (re-fitted)
    jet_thrust_gain: float = 9.3441       # k_T = 150 rho A_o [kg/m], T = k_T v_2 (v_2 - u_r), eq. 55 (re-fitted)
    yaw_lever: float = 3.35 / 2.0        # l_psi [m], section 2.6, L/2
    roll_lever: float = 0.0              # l_phi [m], section 2.6 (kept zero)
    pitch_lever: float = 0.0             # l_theta [m], section 2.6 (kept zero)
    # --- roll restoring (deviation from eq. 38: the hull's righting curve) ---------------
    roll_restoring: str = 'hull'         # 'hull': K = m g GZ(phi) of the PWC hull (righting.py, hydrostatics.py);
    #                                      'linear': eq. 38's m g GM_T phi (for comparison only)
    # --- jet ventilation / capsize (not in the thesis) ---------------------------------
    nozzle_depth: float = 0.2            # [m], nozzle depth below still waterline at rest, at body x = -L/2
    capsize_roll: float = math.radians(91.3)  # [rad], |roll| beyond this latches capsized: the hull's angle of
    #                                      vanishing stability (python -m pwc_sim_ros.hydrostatics, vanishing_deg 91.3;
    #                                      test_righting checks it), past which GZ < 0 turns the craft over

    @classmethod
    def calibrated(cls) -> "CraftParameters":
        """The calibrated parameter set (identical to the defaults)."""
        return cls()

    @classmethod
    def thesis_table3(cls) -> "CraftParameters":
        """The thesis's uncalibrated Table 3 / eq. 55-56 constants, for comparison only."""
        return cls(c_surge=-440.0, c_yaw=-704.0, yaw_damping_per_speed=0.0, yaw_damping_linear=0.0)

    def with_(self, **changes) -> "CraftParameters":
        return replace(self, **changes)

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    # --- derived quantities -------------------------------------------------------------
    @property
    def inertia(self) -> tuple:
        """(I_xx, I_yy, I_zz) [kg m^2], half-cylinder eq. 20-22 (= 48.94, 187.20, 187.20, eq. 23)."""
        m, r, L = self.mass, self.radius, self.length
        ixx = 0.5 * 0.5 * m * r * r
        iyy = 0.5 * (1.0 / 12.0) * m * (3.0 * r * r + L * L)
        return (ixx, iyy, iyy)

    @property
    def added_mass(self) -> tuple:
        """Diagonal of M_A, eq. 48 (positive numbers, = -X_udot, -Y_vdot, ... ), SI units."""
        m, L, a, b, rho = self.mass, self.length, self.draught, self.half_width, self.rho_added_mass
        pi = math.pi
        return (m / 20.0,
                L * pi * rho * a * a / 2.0,
                L * pi * rho * b * b / 2.0,
                (b * b - a * a) ** 2 * L * pi * rho / 16.0,
                m * a ** 3 / 30.0 + L ** 3 * pi * rho * b * b / 24.0,
                m * b ** 3 / 30.0 + L ** 3 * pi * rho * a * a / 24.0)

    @property
    def mass_diagonal(self) -> tuple:
        """Diagonal of M = M_RB + M_A (eq. 24 + 48, eq. 57)."""
        ixx, iyy, izz = self.inertia
        rb = (self.mass, self.mass, self.mass, ixx, iyy, izz)
        return tuple(x + y for x, y in zip(rb, self.added_mass))

    @property
    def waterplane_area(self) -> float:
        """A_wp = 2 b L [m^2], box approximation, section 2.4.2."""
        return 2.0 * self.half_width * self.length

    @property
    def heave_stiffness(self) -> float:
        """rho g A_wp [N/m], eq. 38."""
        return self.rho * self.gravity * self.waterplane_area

    @property
    def roll_stiffness(self) -> float:
        """rho g Delta GM_T [N m/rad], eq. 38, with rho g Delta = m g (eq. 30)."""
        return self.mass * self.gravity * self.gm_transverse

    def righting_curve(self):
        """The roll restoring K(phi) [N m] the plant uses (``roll_restoring``): the hull's m g GZ(phi)
        (righting.RightingCurve) or eq. 38's linear m g GM_T phi (righting.LinearRighting)."""
        from pwc_sim_ros.physics.righting import LinearRighting, RightingCurve
        if self.roll_restoring == 'hull':
            return RightingCurve.hull(self.mass, self.gravity)
        if self.roll_restoring == 'linear':
            return LinearRighting(self.roll_stiffness)
        raise ValueError(f'roll_restoring must be hull or linear, not {self.roll_restoring!r}')

    @property
    def pitch_stiffness(self) -> float:
        """rho g Delta GM_L [N m/rad], eq. 38, with rho g Delta = m g (eq. 30)."""
        return self.mass * self.gravity * self.gm_longitudinal

    @property
    def surge_drag_coefficient(self) -> float:
        """d_u [kg/m]: surge drag X_D = d_u u|u| / (1+|u|) = -c_u rho/2 u^2 a_l, a_l = a/(1+|u|), eq. 53."""
        return -self.c_surge * self.rho_damping / 2.0 * self.draught

    def quadratic_damping(self, c: float) -> float:
        """Quadratic coefficient -c rho/2 (Table 3 numerics) [N s^2/m^2 or N m s^2/rad^2]."""
        return -c * self.rho_damping / 2.0

    def jet_velocity(self, throttle: float) -> float:
        """v_2 [m/s] for a throttle fraction (eq. 56 with a fitted throttle map, deviation).

        eq. 56: v_2 = sqrt(2 (p_1 - p_2) / rho).  The thesis's p_1 = p_2 (1 + 9 u) is an
        unvalidated guess, and no power law v_2 ~ throttle^n reproduces Table 5's convex
        speed-vs-throttle curve (2.5/4/6 m/s at 11/22/32 %).  The jet velocity is therefore
        a throttle map: piecewise linear through ``jet_velocity_knots``, and the eq. 56
        shape (v_2 ~ sqrt(throttle), i.e. p_1 - p_2 ~ throttle) below the first and above
        the last knot.  The equivalent jet pressure is p_1 - p_2 = rho v_2^2 / 2."""
        knots = self.jet_velocity_knots
        if throttle <= 0.0:
            return 0.0
        t0, v0 = knots[0]
        if throttle <= t0:
            return v0 * math.sqrt(throttle / t0)
        for (ta, va), (tb, vb) in zip(knots[:-1], knots[1:]):
            if throttle <= tb:
                return va + (vb - va) * (throttle - ta) / (tb - ta)
        tl, vl = knots[-1]
        return vl * math.sqrt(throttle / tl)
