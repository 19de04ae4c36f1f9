"""Cross-flow drag of the PWC hull (Fossen's cross-flow drag principle), pure Python/numpy.

In the plant (issue #12): the constants are ``CraftParameters``' crossflow_rho, crossflow_draught,
crossflow_cd and length (``derive_from_hull`` derives them from ``pwc_hull``; test_crossflow checks
they agree); plant_model uses ``crossflow_integrals``, hydrodynamics ``crossflow_moment`` and
``crossflow_sway_force``.

Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed. (Wiley 2021), section 6.4
("cross-flow drag principle"), and the ``crossFlowDrag`` / ``Hoerner`` functions of his Python Vehicle
Simulator (``gnc.py``): each strip dx of the hull at x (from the origin, forward +) meets the local
cross-flow v + x r and feels the two-dimensional drag of a flat-bottomed section,

    Y_cf = -1/2 rho int T(x) C_d(x) |v + x r| (v + x r) dx
    N_cf = -1/2 rho int T(x) C_d(x) x |v + x r| (v + x r) dx ,

with C_d the 2-D cross-flow drag coefficient of the section read from Hoerner's curve against
B / (2 T) (Hoerner, Fluid-Dynamic Drag, 1965, ch. 3; as digitised in Fossen's ``Hoerner``).

For the plant's hull T and C_d are constant along the length (below), so the integrals over
x in [-a, a], a = L / 2, have closed forms (``crossflow_integrals``; tests check them against a strip
sum).  With w = min(|v|, a |r|):

    I_N(v, r) = int x |v + x r| (v + x r) dx
              = sgn(r) (a^4 r^2 / 2 + a^2 w^2 - w^4 / (6 r^2)) + 4/3 a^3 r (|v| - w)     [m^4/s^2]
    I_Y(v, r) = int |v + x r| (v + x r) dx
              = sgn(v) (2 a^2 |r| w + 2 w^3 / (3 |r|) + 2 a (v^2 - w^2))                  [m^3/s^2]

(w = |v| when the zero of the cross-flow, x = -v / r, lies on the hull; w = a |r| when it does not).
I_N is odd in r and even in v: a pure sway gives no cross-flow yaw moment on a fore-aft symmetric
lateral plane, a pure yaw r gives N = -1/2 rho T C_d a^4 r |r| / 2.  I_Y(v, 0) = 2 a v |v| is the pure
sway drag, which Table 3's quadratic sway term (sway_damping_quadratic) already is; see ``crossflow_sway_force``.

The hull (``derive_from_hull``)
-------------------------------
``hydrostatics.pwc_hull`` at 348 kg in sea water: the keel is straight, so the sectional draught is the
upright draught T = 0.2325 m at every station, and the lateral plane is a rectangle L x T, symmetric
about mid-length, which is the plant's origin (the jet lever is L / 2, section 2.6, and the inertia of
eq. 20-22 is taken about the middle of the half-cylinder).  The waterline beam is B = 1.1625 m over the
aft half (the V bottom cut at T) and tapers to the bow; as in Fossen's ``crossFlowDrag`` one C_d is
taken from the widest (midship) section: B / (2 T) = 2.50, C_d = 0.608 (Hoerner).  The narrower bow
sections would have a higher C_d (about 0.8 at B / 2T = 1); that is left out, which keeps the lateral
plane symmetric and the yaw damping on the low side.

The density is sea water, 1025 kg/m^3 (``hydrostatics.RHO_SEA_WATER``), in SI, not the thesis's
Table-3 numerics (rho = 1.0025 read in kg/L): the cross-flow term is a physical strip integral, not a
Table 3 coefficient.  The plant's Table 2 density (1014 kg/m^3, fresh-to-brackish water of the
thesis's trials) would make it 1 % smaller.
"""
from __future__ import annotations

import math

import numpy as np

from pwc_sim_ros.physics.hydrostatics import RHO_SEA_WATER, Hydrostatics, chord_intervals, pwc_hull

# Hoerner's 2-D cross-flow drag coefficient of a flat-bottomed section against B / (2 T)
# (Hoerner 1965, as digitised in Fossen's Python Vehicle Simulator, gnc.Hoerner).
HOERNER_B_OVER_2T = (0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336,
                     0.9880, 1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031)
HOERNER_CD = (1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796,
              0.8284, 0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593)


def hoerner_cd(b_over_2t: float) -> float:
    """C_d [-] of Hoerner's curve at B / (2 T) [-] (linear interpolation, held at the ends)."""
    return float(np.interp(b_over_2t, HOERNER_B_OVER_2T, HOERNER_CD))


def derive_from_hull(rho: float = RHO_SEA_WATER) -> dict:
    """The cross-flow constants of ``hydrostatics.pwc_hull`` at rest: draught T [m], widest waterline
    beam B [m], B / (2 T) [-], Hoerner's C_d [-], rho [kg/m^3] and 1/2 rho T C_d [kg/m^2]."""
    hs = Hydrostatics(pwc_hull(), rho=rho)
    t = hs.draught
    normal = np.array([0.0, 1.0])
    beam = max(sum(t1 - t0 for t0, t1 in chord_intervals(hs.hull.station_polygon(i), normal, t))
               for i in range(len(hs.hull.x)))
    cd = hoerner_cd(beam / (2.0 * t))
    return {'draught': t, 'beam': beam, 'b_over_2t': beam / (2.0 * t), 'cd': cd, 'rho': rho,
            'coefficient': 0.5 * rho * t * cd}


def crossflow_integrals(xp, v, r, a):
    """(I_N [m^4/s^2], I_Y [m^3/s^2]) of the module docstring for cross-flow v [m/s], yaw rate r [rad/s]
    and half-length a [m]; ``xp`` is a namespace with abs, minimum, sign (math floats or numpy arrays)."""
    av, ar = xp.abs(v), xp.abs(r)
    w = xp.minimum(av, a * ar)
    w2 = w * w
    q = w / xp.maximum(ar, 1e-300)       # w / |r| <= a, and 0 when r = 0
    i_n = xp.sign(r) * (0.5 * a ** 4 * r * r + a * a * w2 - w2 * q * q / 6.0) \
        + (4.0 / 3.0) * a ** 3 * r * (av - w)
    i_y = xp.sign(v) * (2.0 * a * a * ar * w + 2.0 * w2 * q / 3.0 + 2.0 * a * (v * v - w2))
    return i_n, i_y


def crossflow_moment(v, r, craft) -> np.ndarray:
    """N_cf [N m] of the hull (``CraftParameters``), numpy arrays."""
    i_n, _ = crossflow_integrals(np, np.asarray(v, float), np.asarray(r, float), 0.5 * craft.length)
    return -craft.crossflow_coefficient * i_n


def crossflow_sway_force(v, r, craft) -> np.ndarray:
    """The yaw-dependent part of Y_cf [N]: Y_cf(v, r) - Y_cf(v, 0).  The pure-sway part
    -1/2 rho T C_d L v |v| is Table 3's quadratic sway damping (sway_damping_quadratic) and is not added twice."""
    a = 0.5 * craft.length
    v = np.asarray(v, float)
    _, i_y = crossflow_integrals(np, v, np.asarray(r, float), a)
    return -craft.crossflow_coefficient * (i_y - 2.0 * a * v * np.abs(v))


def strip_crossflow(v: float, r: float, x, draught, cd, rho: float) -> tuple:
    """(Y_cf [N], N_cf [N m]) by strip integration (Simpson/trapezoid over stations x [m] from the
    origin) with sectional draught and C_d arrays: the reference the closed forms are tested against."""
    from pwc_sim_ros.physics.hydrostatics import integration_weights
    x = np.asarray(x, float)
    w = integration_weights(x)
    cross = v + x * r
    dens = 0.5 * rho * np.asarray(draught, float) * np.asarray(cd, float) * np.abs(cross) * cross
    return float(-(w @ dens)), float(-(w @ (x * dens)))


def scalar_sign(x: float) -> float:
    """sign(x) of a float (-1, 0 or 1), the math counterpart of numpy.sign for the plant's scalar path."""
    return math.copysign(1.0, x) if x else 0.0
