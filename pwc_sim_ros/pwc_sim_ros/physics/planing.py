"""Savitsky's (1964) planing-hull equations for the PWC: running trim and the quasi-static trim stiffness
behind ``CraftParameters.planing_pitch_stiffness`` (pure Python + scipy; the plant does not import this).

``python -m pwc_sim_ros.physics.planing`` prints the running trim, the wetted length-beam ratio and the
stiffness at 2.3-8 m/s and the fitted k_pl.

Savitsky, D. (1964), "Hydrodynamic design of planing hulls", Marine Technology 1(1), 71-95:

    C_V = U / sqrt(g b)                                           speed coefficient
    C_L_beta = Delta / (1/2 rho U^2 b^2)                          lift coefficient of the load Delta
    C_L_beta = C_L0 - 0.0065 beta C_L0^0.6                        deadrise correction (beta in degrees)
    C_L0 = tau^1.1 (0.012 lambda^0.5 + 0.0055 lambda^2.5 / C_V^2) flat-plate lift (tau in degrees)
    l_p / (lambda b) = 0.75 - 1 / (5.21 C_V^2 / lambda^2 + 2.39)  centre of pressure, forward of the transom

valid for 0.60 <= C_V <= 13, 2 <= tau <= 15 deg, lambda <= 4. b is the chine beam (1.5 m, Table 2's 2 b;
hydrostatics.pwc_hull's chine half-beam 0.75 m), beta the deadrise, atan(0.3 / 0.75) = 21.8 deg (Table 2's a
over b, hydrostatics.pwc_hull), Delta = m g = 348 x 9.81 N, rho 1025 kg/m^3 (sea water, as added_mass.py).

Running trim (Savitsky's simplified case: thrust and friction through G): at a given U and trim tau the
wetted length lambda b follows from the lift carrying Delta; the trim is where the centre of pressure lies
under G, l_p = LCG = 1.303 m forward of the transom (hydrostatics.py, LCG = LCB upright).

Trim stiffness: at fixed U and fixed load (the craft rises or sinks until the lift carries it again), a
larger trim needs less wetted length, so l_p moves aft and the lift Delta at l_p gives a bow-down moment
about G: K_pl = -Delta d l_p / d tau [N m/rad] at the running trim (central difference, 1e-3 deg). Above
4 m/s it grows about as U^2 (K_pl / U^2 = 1010-1120 kg at 5-8 m/s); the plant takes
K_pl = k_pl (U^2 - U_0^2), U_0 = 0.6 sqrt(g b) (C_V = 0.6, the lower bound of the equations' range), with
k_pl the least-squares fit over 5-8 m/s (``fit_planing_stiffness``; CraftParameters' value is tested equal).
"""
from __future__ import annotations

import json
import math

from scipy.optimize import brentq

from pwc_sim_ros.physics.hydrostatics import MASS_KG, RHO_SEA_WATER

GRAVITY = 9.81                                 # [m/s^2], Table 2 (the plant's g)
CHINE_BEAM = 1.5                               # b [m], Table 2's 2 b (pwc_hull chine half-beam 0.75 m)
DEADRISE_DEG = math.degrees(math.atan(0.3 / 0.75))   # beta [deg], Table 2's a / b (pwc_hull's V), 21.8 deg
LCG_FROM_TRANSOM = 1.3027777777777776          # [m], hydrostatics.py (LCG = LCB upright; the aftmost station)
FIT_SPEEDS = (5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0)   # [m/s], the fit's speeds (setting)


def onset_speed(b: float = CHINE_BEAM, g: float = GRAVITY) -> float:
    """U_0 [m/s] at C_V = 0.6, the lower bound of Savitsky's lift equation's range."""
    return 0.6 * math.sqrt(g * b)


def _cl0_from_clbeta(cl_beta: float, beta_deg: float) -> float:
    return brentq(lambda c0: c0 - 0.0065 * beta_deg * c0 ** 0.6 - cl_beta, 1e-9, 10.0)


def wetted_lambda(tau_deg: float, speed: float, mass: float = MASS_KG, b: float = CHINE_BEAM,
                  beta_deg: float = DEADRISE_DEG, rho: float = RHO_SEA_WATER, g: float = GRAVITY) -> float:
    """lambda [-], mean wetted length over beam, at which the lift at trim ``tau_deg`` carries m g."""
    cv = speed / math.sqrt(g * b)
    cl0 = _cl0_from_clbeta(mass * g / (0.5 * rho * speed * speed * b * b), beta_deg)
    return brentq(lambda lam: tau_deg ** 1.1 * (0.012 * lam ** 0.5 + 0.0055 * lam ** 2.5 / cv ** 2) - cl0,
                  1e-6, 200.0)


def centre_of_pressure(tau_deg: float, speed: float, b: float = CHINE_BEAM, g: float = GRAVITY, **kw) -> float:
    """l_p [m] forward of the transom at trim ``tau_deg`` and load m g."""
    cv = speed / math.sqrt(g * b)
    lam = wetted_lambda(tau_deg, speed, b=b, g=g, **kw)
    return lam * b * (0.75 - 1.0 / (5.21 * cv * cv / (lam * lam) + 2.39))


def running_trim(speed: float, lcg: float = LCG_FROM_TRANSOM, **kw) -> float:
    """Running trim tau [deg]: the centre of pressure under G."""
    return brentq(lambda t: centre_of_pressure(t, speed, **kw) - lcg, 0.2, 30.0)


def savitsky_trim_stiffness(speed: float, mass: float = MASS_KG, g: float = GRAVITY, **kw) -> float:
    """K_pl = -m g d l_p / d tau [N m/rad] at the running trim, load m g held (module docstring)."""
    tau = running_trim(speed, mass=mass, g=g, **kw)
    h = 1e-3                                                                   # [deg]
    dl = (centre_of_pressure(tau + h, speed, mass=mass, g=g, **kw)
          - centre_of_pressure(tau - h, speed, mass=mass, g=g, **kw)) / (2.0 * h)
    return -mass * g * dl * 180.0 / math.pi


def fit_planing_stiffness(speeds=FIT_SPEEDS) -> float:
    """k_pl [kg]: least squares of savitsky_trim_stiffness(U) = k_pl (U^2 - U_0^2) over ``speeds``."""
    u0 = onset_speed()
    xs = [u * u - u0 * u0 for u in speeds]
    ks = [savitsky_trim_stiffness(u) for u in speeds]
    return sum(x * k for x, k in zip(xs, ks)) / sum(x * x for x in xs)


def report() -> dict:
    k_pl = fit_planing_stiffness()
    u0 = onset_speed()
    rows = []
    for u in (2.5, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0):
        tau = running_trim(u)
        rows.append({'speed_m_s': u, 'C_V': round(u / math.sqrt(GRAVITY * CHINE_BEAM), 3),
                     'trim_deg': round(tau, 2), 'lambda': round(wetted_lambda(tau, u), 3),
                     'K_savitsky_N_m_rad': round(savitsky_trim_stiffness(u)),
                     'K_plant_N_m_rad': round(k_pl * max(u * u - u0 * u0, 0.0))})
    return {'k_pl_kg': k_pl, 'U_0_m_s': u0, 'chine_beam_m': CHINE_BEAM, 'deadrise_deg': DEADRISE_DEG,
            'lcg_from_transom_m': LCG_FROM_TRANSOM, 'rows': rows}


def main() -> None:
    print(json.dumps(report(), indent=1))


if __name__ == '__main__':
    main()
