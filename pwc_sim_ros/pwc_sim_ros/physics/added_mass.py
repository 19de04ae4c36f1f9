"""Added mass of the PWC hull in SI units by strip theory over Lewis-form sections (pure numpy).

``python -m pwc_sim_ros.physics.added_mass`` prints the diagonal of M_A (eq. 47) as JSON with units,
next to the plant's and the thesis's.  The plant uses these values (``CraftParameters.added_mass_diagonal``,
tested equal in test_added_mass.py) in place of eq. 48, which the thesis evaluated with rho = 1.0025
(kg/L taken as kg/m^3), i.e. 1/1000 of physical in every term but X_udot = m/20
(``CraftParameters.added_mass_eq48`` keeps those numbers).  docs/plant.md, "Added mass", has the
values side by side.

Two-dimensional coefficients (per metre of length, rho in kg/m^3)
-----------------------------------------------------------------
Closed forms for a half-submerged circle of radius R (physics-anchors):
heave, high frequency (free surface phi = 0): rho pi R^2 / 2; sway, high frequency: 2 rho R^2 / pi;
sway, low frequency (rigid lid, the manoeuvring limit): rho pi R^2 / 2; roll about the centre: 0.

A real section is replaced by the Lewis form with the same waterline half-beam b_s, draught d_s and
area A (z = M (zeta + a1 / zeta + a3 / zeta^3), Lewis 1929; coefficients as in Journee, "Quick strip
theory calculations", TU Delft report 1202-O).  Its double body (section plus mirror image) translating
or rotating in unbounded fluid gives, per half body,
heave (phi = 0 at the surface, the image moves with the body):  a33 = rho pi / 2 M^2 ((1 + a1)^2 + 3 a3^2)
sway (rigid lid, the image moves with the body):              a22 = rho pi / 2 M^2 ((1 - a1)^2 + 3 a3^2)
roll about the waterline centre (phi = 0):                    a44 = rho pi M^4 (a1^2 (1 + a3)^2 + 2 a3^2)
(the last from the rotating double body's stream function psi = Omega |z|^2 / 2 on the contour; for an
ellipse it is eq. 48's (b^2 - a^2)^2 rho pi / 16 per metre).  A circle has a1 = a3 = 0 and gives the
closed forms exactly.  A section whose area coefficient is outside the range of conventional Lewis forms
(loops) is fitted at the nearest valid value: here only the sharp bow, where the V is deeper than wide.

Which limits
------------
* Sway and yaw (Y_vdot, N_rdot): the low-frequency, rigid-lid limit, as in manoeuvring models.
* Heave, pitch and roll (Z_wdot, M_qdot, K_pdot): the infinite-frequency limit A(inf), the constant
  that Cummins' time-domain equation carries (the frequency-dependent rest is a radiation memory).  At
  the heave natural frequency of this craft (about 4.6 rad/s with these values, omega^2 b_s / g about
  1.3) the frequency-dependent coefficient differs from it (a half-circle's is below its limit at that
  omega^2 R / g, Ursell 1949).
* The sections are those of the craft at rest (draught 0.232 m).  On the plane the wetted beam
  shrinks and the sections behave like impacting wedges (Zarnick); no speed dependence is applied.
* Strip theory ignores three-dimensional end effects, which lower the coefficients of a hull this
  short (L / B_wl about 3) by very roughly 10-30 %; no end correction is applied.

Strip integration (x from the centre of gravity, LCG = LCB upright)
-----------------------------------------------------------------
Y_vdot = int a22 dx, Z_wdot = int a33 dx, K_pdot = int a44 dx, M_qdot = int x^2 a33 dx,
N_rdot = int x^2 a22 dx (Simpson's rule on the hull's stations when they allow it, else trapezoid).
Surge has no strip value: X_udot = k1 rho V, k1 the longitudinal added-mass coefficient (Lamb) of the
prolate spheroid with the double body's length L and volume 2 V.  The values are returned positive
(= -X_udot, ... in Fossen's sign convention, the diagonal of M_A in eq. 47), like
``CraftParameters.added_mass``.  Coupling terms (sway-roll a24, sway-yaw) are left out, as the thesis
does (section 2.5.1, assumption 2).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from pwc_sim_ros.physics.hydrostatics import (
    MASS_KG, RHO_SEA_WATER, Hydrostatics, chord_intervals, integration_weights, pwc_hull)


# --- closed forms, half-submerged circle, per metre -------------------------------------
def circle_heave_high_frequency(radius: float, rho: float) -> float:
    """a33 [kg/m] = rho pi R^2 / 2."""
    return rho * math.pi * radius ** 2 / 2.0


def circle_sway_high_frequency(radius: float, rho: float) -> float:
    """a22 [kg/m] = 2 rho R^2 / pi (free surface phi = 0)."""
    return 2.0 * rho * radius ** 2 / math.pi


def circle_sway_low_frequency(radius: float, rho: float) -> float:
    """a22 [kg/m] = rho pi R^2 / 2 (rigid lid)."""
    return rho * math.pi * radius ** 2 / 2.0


# --- Lewis forms --------------------------------------------------------------------------
def lewis_area_coefficient_range(h0: float) -> tuple:
    """(sigma_min, sigma_max) of conventional Lewis forms for b_s / d_s = h0 (Journee 1202-O)."""
    lo = 3.0 * math.pi / 32.0 * (2.0 - h0) if h0 <= 1.0 else 3.0 * math.pi / 32.0 * (2.0 - 1.0 / h0)
    return lo, math.pi / 32.0 * (10.0 + h0 + 1.0 / h0)


def lewis_coefficients(half_beam: float, draught: float, area: float) -> tuple:
    """(M [m], a1, a3, clamped) of the Lewis form with waterline half-beam b_s, draught d_s [m] and
    area A [m^2]; ``clamped`` says the area coefficient sigma = A / (2 b_s d_s) was moved into range."""
    h0 = half_beam / draught
    sigma = area / (2.0 * half_beam * draught)
    lo, hi = lewis_area_coefficient_range(h0)
    s = min(max(sigma, lo * (1.0 + 1e-9)), hi)
    q = ((h0 - 1.0) / (h0 + 1.0)) ** 2
    c1 = (3.0 + 4.0 * s / math.pi) + (1.0 - 4.0 * s / math.pi) * q
    a3 = (-c1 + 3.0 + math.sqrt(max(9.0 - 2.0 * c1, 0.0))) / c1
    a1 = (1.0 + a3) * (h0 - 1.0) / (h0 + 1.0)
    return half_beam / (1.0 + a1 + a3), a1, a3, bool(s != sigma)


def lewis_heave(m: float, a1: float, a3: float, rho: float) -> float:
    """a33 [kg/m], infinite frequency."""
    return rho * math.pi / 2.0 * m * m * ((1.0 + a1) ** 2 + 3.0 * a3 * a3)


def lewis_sway(m: float, a1: float, a3: float, rho: float) -> float:
    """a22 [kg/m], low frequency (rigid lid)."""
    return rho * math.pi / 2.0 * m * m * ((1.0 - a1) ** 2 + 3.0 * a3 * a3)


def lewis_roll(m: float, a1: float, a3: float, rho: float) -> float:
    """a44 [kg m^2/m] about the waterline centre, infinite frequency."""
    return rho * math.pi * m ** 4 * ((a1 * (1.0 + a3)) ** 2 + 2.0 * a3 * a3)


def spheroid_surge_coefficient(length: float, diameter: float) -> float:
    """k1 [-] of a prolate spheroid moving along its axis (Lamb, Hydrodynamics, section 373)."""
    e = math.sqrt(1.0 - (diameter / length) ** 2)
    alpha0 = 2.0 * (1.0 - e * e) / e ** 3 * (0.5 * math.log((1.0 + e) / (1.0 - e)) - e)
    return alpha0 / (2.0 - alpha0)


# --- strip integration -------------------------------------------------------------------------
@dataclass(frozen=True)
class Sections:
    """Upright sections along the hull: x [m] from G (forward +), waterline half-beam b_s [m],
    draught d_s [m], area A [m^2]."""
    x: np.ndarray
    half_beam: np.ndarray
    draught: np.ndarray
    area: np.ndarray


def hull_sections(hs: Hydrostatics) -> Sections:
    """The sections of ``hs``'s hull at its upright waterline."""
    c = hs.draught
    normal = np.array([0.0, 1.0])
    st = hs.station_integrals(0.0, 0.0, c)
    half = np.array([max([abs(t) for iv in chord_intervals(hs.hull.station_polygon(i), normal, c) for t in iv],
                         default=0.0) for i in range(len(hs.hull.x))])
    return Sections(hs.hull.x - hs.lcg, half, np.full(len(half), c), st['area'])


@dataclass(frozen=True)
class AddedMass:
    """Diagonal of M_A (eq. 47), positive: kg for surge/sway/heave, kg m^2 for roll/pitch/yaw."""
    x_udot: float
    y_vdot: float
    z_wdot: float
    k_pdot: float
    m_qdot: float
    n_rdot: float
    clamped_stations: int = 0

    def as_tuple(self) -> tuple:
        """(X_udot, Y_vdot, Z_wdot, K_pdot, M_qdot, N_rdot), the order of ``CraftParameters.added_mass``."""
        return (self.x_udot, self.y_vdot, self.z_wdot, self.k_pdot, self.m_qdot, self.n_rdot)


def strip_added_mass(x, a22, a33, a44, x_udot: float = 0.0, clamped_stations: int = 0) -> AddedMass:
    """Integrate sectional a22, a33 [kg/m] and a44 [kg m] over stations x [m] (from G) by strip theory."""
    x, a22, a33, a44 = (np.asarray(v, float) for v in (x, a22, a33, a44))
    w = integration_weights(x)
    return AddedMass(x_udot, float(w @ a22), float(w @ a33), float(w @ a44),
                     float(w @ (x * x * a33)), float(w @ (x * x * a22)), clamped_stations)


def lewis_strip_added_mass(sections: Sections, rho: float = RHO_SEA_WATER) -> AddedMass:
    """Strip theory over Lewis forms fitted to ``sections``; X_udot from the equivalent spheroid."""
    a22, a33, a44 = (np.zeros(len(sections.x)) for _ in range(3))
    clamped = 0
    for i, (b, d, a) in enumerate(zip(sections.half_beam, sections.draught, sections.area)):
        if a <= 0.0 or b <= 0.0 or d <= 0.0:
            continue
        m, a1, a3, cl = lewis_coefficients(b, d, a)
        clamped += int(cl)
        a22[i], a33[i], a44[i] = lewis_sway(m, a1, a3, rho), lewis_heave(m, a1, a3, rho), lewis_roll(m, a1, a3, rho)
    w = integration_weights(sections.x)
    volume = float(w @ sections.area)
    length = float(sections.x[-1] - sections.x[0])
    diameter = math.sqrt(12.0 * volume / (math.pi * length))     # spheroid volume pi/6 L D^2 = 2 V
    x_udot = spheroid_surge_coefficient(length, diameter) * rho * volume
    return strip_added_mass(sections.x, a22, a33, a44, x_udot, clamped)


def pwc_added_mass() -> AddedMass:
    """M_A of the PWC hull of ``hydrostatics.pwc_hull`` at 348 kg in sea water."""
    return lewis_strip_added_mass(hull_sections(Hydrostatics(pwc_hull())))


@dataclass(frozen=True)
class DisplacedWaterInertia:
    """Inertia of the water the hull displaces, upright at rest, about G: the coefficients of the long-wave
    Froude-Krylov inertia force (``displaced_water_inertia``)."""
    mass: float              # rho int S dx [kg] (= rho V = m at equilibrium)
    first_moment: float      # rho int x S dx [kg m] (= rho V (LCB - LCG) = 0 here)
    pitch_inertia: float     # rho int x^2 S dx [kg m^2]

    def as_tuple(self) -> tuple:
        """(mass [kg], first moment [kg m], pitch inertia [kg m^2]), the order of
        ``CraftParameters.froude_krylov_inertia``."""
        return (self.mass, self.first_moment, self.pitch_inertia)


def displaced_water_inertia(sections: Sections, rho: float = RHO_SEA_WATER) -> DisplacedWaterInertia:
    """rho int S dx, rho int x S dx, rho int x^2 S dx over the sections' immersed areas S(x) [m^2], x [m] from G
    (forward +), with the stations' quadrature (``integration_weights``).

    Where they enter (waves.long_wave_loads, CraftParameters.froude_krylov_inertia): the incident wave's
    dynamic pressure p_I acts on the wetted hull; closing the hull at the calm waterplane S_0 (Gauss), the
    force is -int_{S_B} p_I n dS = e_up int_{S_0} p_I dS - int_V grad p_I dV, and in the linearised incident
    flow -grad p_I = rho du_I/dt (Euler at a fixed point), so the Froude-Krylov force is the waterplane's
    hydrostatic part (rho g A_wp zeta, in the plant already) plus rho int_V du_I/dt dV: the water's
    acceleration at a fixed point times the displaced water's mass distribution (the Smith effect of the
    pressure's decay with depth; Newman 1977 sec. 6.17, Salvesen, Tuck & Faltinsen 1970's Froude-Krylov term
    in the long-wave limit e^{kz} ~ 1 + kz). With the vertical acceleration a_z(x) = a_z(G) + x da_z/dx along
    a long wave, the vertical part integrates to rho int S dx a_z(G) + rho int x S dx da_z/dx in heave and, as a
    moment about G, to rho int x S dx a_z(G) + rho int x^2 S dx da_z/dx in pitch; da_z/dx is (minus, with z down)
    the wave slope's angular acceleration. For the PWC hull at 348 kg in sea water (``pwc_displaced_water_inertia``):
    348.0 kg (m / rho by construction of the waterline), 0 kg m (LCB = LCG upright, to 2e-13) and 223.0 kg m^2
    (radius of gyration 0.800 m; the plant's rigid-body I_yy by the thesis's half-cylinder, eq. 21, is 187.2)."""
    x, area = np.asarray(sections.x, float), np.asarray(sections.area, float)
    w = integration_weights(x)
    return DisplacedWaterInertia(float(rho * (w @ area)), float(rho * (w @ (x * area))),
                                 float(rho * (w @ (x * x * area))))


def pwc_displaced_water_inertia() -> DisplacedWaterInertia:
    """``displaced_water_inertia`` of the PWC hull of ``hydrostatics.pwc_hull`` at 348 kg in sea water."""
    return displaced_water_inertia(hull_sections(Hydrostatics(pwc_hull())))


def thesis_eq48(rho: float, mass: float = MASS_KG, length: float = 3.35, a: float = 0.3, b: float = 0.75) -> tuple:
    """Eq. 48 as printed, with the density ``rho`` [kg/m^3]: (X_udot, ..., N_rdot)."""
    pi = math.pi
    return (mass / 20.0, length * pi * rho * a * a / 2.0, length * pi * rho * b * b / 2.0,
            (b * b - a * a) ** 2 * length * pi * rho / 16.0,
            mass * a ** 3 / 30.0 + length ** 3 * pi * rho * b * b / 24.0,
            mass * b ** 3 / 30.0 + length ** 3 * pi * rho * a * a / 24.0)


NAMES = ('X_udot', 'Y_vdot', 'Z_wdot', 'K_pdot', 'M_qdot', 'N_rdot')
UNITS = ('kg', 'kg', 'kg', 'kg m^2', 'kg m^2', 'kg m^2')


def report() -> dict:
    """Strip-theory values, the plant's (the same, rounded), the thesis's eq. 48 with rho in kg/L and
    eq. 48 at 1014 kg/m^3, with units."""
    from pwc_sim_ros.physics.craft_parameters import CraftParameters
    am = pwc_added_mass()
    plant = CraftParameters().added_mass
    thesis = CraftParameters().added_mass_eq48
    eq48 = thesis_eq48(1014.0)
    return {'rho_kg_m3': RHO_SEA_WATER, 'displacement_kg': MASS_KG,
            'clamped_lewis_stations': am.clamped_stations,
            'added_mass': {n: {'strip_theory': round(v, 3), 'plant': round(p, 4),
                               'eq48_rho_kg_per_litre': round(t, 4), 'eq48_rho_1014': round(e, 2), 'unit': u}
                           for n, v, p, t, e, u in zip(NAMES, am.as_tuple(), plant, thesis, eq48, UNITS)}}


def main() -> None:
    print(json.dumps(report()))


if __name__ == '__main__':
    main()
