"""Heave and pitch radiation of the PWC hull: Frank close-fit sections and zero-speed strip theory.

NOT USED BY THE PLANT.  The plant keeps eq. 48's heave and pitch added mass (Z_wdot 2.97 kg, M_qdot
3.09 kg m^2, rho taken in kg/L) and its linear damping estimates (1500 N s/m, 300 N m s/rad).  Wiring the
SI inertia needs the relative-motion excitation first: with Z_wdot 1025 kg and M_qdot 528 kg m^2 but
the irregular sea's long-wave excitation without its (m + A) zeta_ddot terms the craft pitched to
43 deg in a 5 m/s head sea and made 2.6 m/s (docs/plant.md, "Added mass", measured 21 Dec).  This module
is the building block for that step: the frequency-dependent coefficients the plant would then use,
derived, tested and printed (``python -m pwc_sim_ros.physics.radiation``).

Two-dimensional problem (Frank 1967, "Oscillation of cylinders in or below the free surface of deep
fluids", NSRDC report 2375)
----------------------------------------------------------------------------------------------
A section symmetric about y = 0, z up, fluid z < 0, heaves with velocity Re[V exp(-i omega t)].  Its
potential Re[V phi exp(-i omega t)] is a distribution of pulsating sources of strength sigma_j, constant
on each of N straight segments ("close fit": the segments are chords between points on the contour) of
the starboard half and mirrored on the port half.  The deep-water free-surface Green function, nu =
omega^2 / g, source at (eta, zeta), s = (z + zeta) + i |y - eta|:

    G = ln r + ln r1 - 2 Re[F(s) + ln s] - 2 pi i exp(nu s),     F(s) = exp(nu s) E1(nu s)

(r to the source, r1 = |s| to its image above the surface; the classical deep-water source of Wehausen &
Laitone 1960, written here with -2 PV int_0^inf exp(k (z+zeta)) cos(k (y-eta)) / (k - nu) dk = -2 Re F(s) + 2 pi exp(nu a) sin(nu b),
a = z + zeta, b = |y - eta| (``wave_integral``, tested against direct quadrature), plus the outgoing
wave -2 pi i exp(nu a) cos(nu b)).  G satisfies nu G = dG/dz on z = 0 and radiates exp(i (nu |y| - omega t)).
The source integrals of ln r and ln r1 over a segment are closed forms (``_segment_log``); the smooth
rest, -2 Re[F + ln s] (a bounded, log-type term whose gradient is -2 nu (Re F, -Im F sgn(y-eta)) in
(z, y)), by Gauss-Legendre on each segment.  The body condition d phi / dn = n_z at the segment
midpoints (n into the fluid; the self term of ln r is the jump pi) gives N complex equations; then
Q = int phi n_z ds (midpoint rule, both halves) and

    a33 = -rho Re Q  [kg/m],     b33 = -rho omega Im Q  [N s/m per m].

Limits (tested): nu -> inf gives G -> ln r - ln r1 (phi = 0 on the surface), i.e. exactly the problem
whose Lewis-form closed form ``added_mass.lewis_heave`` evaluates; b33 -> 0 as omega -> 0 and as omega ->
inf; a33 -> +inf logarithmically as omega -> 0; in long waves b33 -> rho omega B_wl^2 (B_wl = 2 b_s the
waterline beam; the 2-D Haskind relation with the Froude-Krylov force rho g a B_wl, Newman 1962), measured
within 0.11 % at omega^2 b / g = 1e-4 for the semicircle and the hull's aft section.

Irregular frequencies.  A source distribution on the contour also solves the interior Dirichlet
problem with the free-surface condition on the inner waterline; at its eigenfrequencies the equations
are singular and a33, b33 show spikes (Frank 1967; John 1950).  Measured with this code: the semicircle's
first one in heave at nu R = 4.78 (a33 5.8 % low there, smooth outside nu R 4.74-4.84; Ursell's multipole
solution has none), the hull's aft Lewis section (b_s 0.581 m, d_s 0.232 m) at omega = 8.0 rad/s
(nu b_s = 3.8; b33 more than 1 % off its trend from 7.9 to about 8.5 rad/s).  No suppression (lid method) is
applied; the module's results are for omega <= 7.5 rad/s (``OMEGA_MAX``), which holds both natural
frequencies (heave 6.58, pitch 4.23 rad/s); ``irregular_frequency_check`` measures the smoothness.

Why Frank rather than Ursell-Tasai.  The Lewis multipole method (Tasai 1959; Journee 1202-O) is exact
for Lewis forms only; the close-fit method takes any contour, so the same code runs on the Lewis forms
(``contour='lewis'``, the default: its infinite-frequency limit is added_mass.py's a33, so the plant's
future Z_wdot and this module's A33(inf) are one number) and on the hull's own V sections
(``contour='hull'``: the sensitivity to the Lewis approximation, printed).  As an independent check, a
multipole solution of the semicircle by Ursell's method (Ursell 1949: a wave source at the origin plus the
multipoles cos(2m t) / r^2m + nu / (2m - 1) cos((2m - 1) t) / r^(2m-1), collocated on the circle) is
``ursell_semicircle``.

Strip theory at zero speed (Salvesen, Tuck & Faltinsen 1970, the U = 0 terms)
---------------------------------------------------------------------------
x from G (forward +), sections of ``added_mass.hull_sections`` (the 41 upright stations of
``hydrostatics.pwc_hull`` at 348 kg, draught 0.232 m), Simpson weights (``integration_weights``):
A33 = int a33 dx, B33 = int b33 dx, A55 = int x^2 a33 dx, B55 = int x^2 b33 dx, A35 = A53 = -int x a33 dx,
B35 = B53 = -int x b33 dx (printed; the natural frequencies below are uncoupled, as the plant's
equations are).
No end correction (3-D effects lower the coefficients of a hull with L / B_wl about 3 by very roughly
10-30 %) and no forward speed: at speed STF adds U / omega and U^2 / omega^2 terms to the pitch coefficients and the hull
planes (Zarnick's wedge strips), which this module does not model.

Natural frequencies, consistent with the frequency-dependent added mass: omega_n solves
omega^2 (m + A33(omega)) = C33 with the plant's C33 = rho g A_wp (``CraftParameters.heave_stiffness``,
49 985 N/m) and omega^2 (I_yy + A55(omega)) = C55 with C55 = m g GM_L (``pitch_stiffness``, 11 846 N m/rad),
m and I_yy the plant's (348 kg, 187.2 kg m^2); damping ratio B / (2 (M + A) omega_n) at omega_n.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import exp1

from pwc_sim_ros.physics.added_mass import Sections, hull_sections, lewis_coefficients, lewis_heave
from pwc_sim_ros.physics.hydrostatics import RHO_SEA_WATER, Hydrostatics, integration_weights, pwc_hull

GRAVITY = 9.81           # [m/s^2], Table 2 (the plant's g)
# segments per half contour (Richardson with 16): semicircle A(inf) within 0.06 %, a33 within 0.3 % and
# b33 within 2.1 % of Ursell's multipoles for nu R 0.1-2 (tests/test_radiation.py)
PANELS = 32
OMEGA_MAX = 7.5          # [rad/s], below the hull's first irregular frequency (8.0 rad/s, module docstring)
GAUSS_POINTS = 6         # Gauss-Legendre points per segment for the smooth wave part of G
_XG, _WG = np.polynomial.legendre.leggauss(GAUSS_POINTS)


# --- Green function -------------------------------------------------------------------------
def _f(nu: float, s: np.ndarray) -> np.ndarray:
    """F(s) = exp(nu s) E1(nu s) (complex s, Re s < 0, Im s >= 0)."""
    w = nu * s
    return np.exp(w) * exp1(w)


def wave_integral(nu: float, a, b) -> np.ndarray:
    """PV int_0^inf exp(k a) cos(k b) / (k - nu) dk [1] for a < 0, b >= 0 [m], nu [1/m]:
    Re F(a + i b) - pi exp(nu a) sin(nu b)."""
    a, b = np.asarray(a, float), np.abs(np.asarray(b, float))
    return np.real(_f(nu, a + 1j * b)) - math.pi * np.exp(nu * a) * np.sin(nu * b)


def _segment_log(p1: np.ndarray, p2: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple:
    """int ln |X - xi(s)| ds over the segments p1 -> p2 ((k, 2) [m]) at field points (x, y) ((n,) [m]):
    (value, d/dx, d/dy), each (n, k).  Closed forms: with u along and v across the segment,
    int_0^L ln sqrt((u - s)^2 + v^2) ds = h(u) - h(u - L), h(a) = a ln(a^2 + v^2) / 2 - a + v atan(a / v);
    d/du = ln(r_1 / r_2), d/dv = the angle the segment subtends."""
    p1, p2 = np.atleast_2d(p1), np.atleast_2d(p2)
    d = p2 - p1
    length = np.hypot(d[:, 0], d[:, 1])
    t = d / length[:, None]
    m = np.column_stack([-t[:, 1], t[:, 0]])
    dx, dy = x[:, None] - p1[None, :, 0], y[:, None] - p1[None, :, 1]
    u = dx * t[None, :, 0] + dy * t[None, :, 1]
    v = dx * m[None, :, 0] + dy * m[None, :, 1]
    small = np.abs(v) < 1e-14 * length[None, :]
    v = np.where(small, 0.0, v)
    safe_v = np.where(small, 1.0, v)

    def h(a):
        r2 = a * a + v * v
        la = np.where(r2 > 0.0, 0.5 * a * np.log(np.where(r2 > 0.0, r2, 1.0)), 0.0)
        return la - a + np.where(small, 0.0, v * np.arctan(a / safe_v))

    val = h(u) - h(u - length)
    du = 0.5 * np.log((u * u + v * v) / ((u - length) ** 2 + v * v))
    dv = np.arctan2(v * length, u * (u - length) + v * v)
    return val, du * t[None, :, 0] + dv * m[None, :, 0], du * t[None, :, 1] + dv * m[None, :, 1]


@dataclass(frozen=True)
class Contour:
    """Starboard half of a section's wetted contour, keel (y = 0) to waterline (z = 0): points (k, 2) [m]."""
    points: np.ndarray


def lewis_contour(m: float, a1: float, a3: float, panels: int = PANELS) -> Contour:
    """Points of the Lewis form y = M((1 + a1) sin t - a3 sin 3t), z = -M((1 - a1) cos t + a3 cos 3t),
    t = 0 (keel) .. pi/2 (waterline), equal steps in t (Journee 1202-O)."""
    t = np.linspace(0.0, 0.5 * math.pi, panels + 1)
    y = m * ((1.0 + a1) * np.sin(t) - a3 * np.sin(3.0 * t))
    z = -m * ((1.0 - a1) * np.cos(t) + a3 * np.cos(3.0 * t))
    y[0], z[-1] = 0.0, 0.0
    return Contour(np.column_stack([y, z]))


def semicircle_contour(radius: float, panels: int = PANELS) -> Contour:
    return lewis_contour(radius, 0.0, 0.0, panels)


def v_contour(half_beam: float, draught: float, panels: int = PANELS) -> Contour:
    """A V (the hull's upright wetted section): straight from the keel (0, -d) to (b, 0)."""
    f = np.linspace(0.0, 1.0, panels + 1)
    return Contour(np.column_stack([f * half_beam, -draught * (1.0 - f)]))


# --- the 2-D solver ---------------------------------------------------------------------------------
def _frank_solve(points: np.ndarray, omega: float, rho: float, g: float) -> tuple:
    """One close-fit solution on the polygon ``points`` (keel to waterline): (a33, b33)."""
    p = np.asarray(points, float)
    p1, p2 = p[:-1], p[1:]
    n = len(p1)
    mid = 0.5 * (p1 + p2)
    d = p2 - p1
    seg = np.hypot(d[:, 0], d[:, 1])
    normal = np.column_stack([d[:, 1], -d[:, 0]]) / seg[:, None]         # into the fluid
    xm, zm = mid[:, 0], mid[:, 1]
    infinite = math.isinf(omega)
    nu = math.inf if infinite else omega * omega / g
    image_sign = -1.0 if infinite else 1.0       # ln r - ln r1 (omega = inf) or ln r + ln r1 + wave part
    flip_y, flip_z = np.array([-1.0, 1.0]), np.array([1.0, -1.0])
    # sources: the starboard segments and their port mirrors (same strength, heave is symmetric)
    s1 = np.concatenate([p1, p1 * flip_y])
    s2 = np.concatenate([p2, p2 * flip_y])
    v, gy, gz = _segment_log(s1, s2, xm, zm)
    idx = np.arange(n)
    gy[idx, idx], gz[idx, idx] = math.pi * normal[:, 0], math.pi * normal[:, 1]     # self: the jump pi
    vi, gyi, gzi = _segment_log(s1 * flip_z, s2 * flip_z, xm, zm)
    pot = (v + image_sign * vi).astype(complex)
    dn = ((gy + image_sign * gyi) * normal[:, 0, None]
          + (gz + image_sign * gzi) * normal[:, 1, None]).astype(complex)
    if not infinite:
        # smooth wave part -2 Re[F + ln s] - 2 pi i exp(nu s), Gauss-Legendre on each source segment
        xs = 0.5 * (s1 + s2)[None, :, :] + 0.5 * _XG[:, None, None] * (s2 - s1)[None, :, :]    # (gp, 2n, 2)
        wq = 0.5 * np.concatenate([seg, seg])[None, :] * _WG[:, None]                          # (gp, 2n)
        dyy = xm[:, None, None] - xs[None, :, :, 0]                                              # (n, gp, 2n)
        s = (zm[:, None, None] + xs[None, :, :, 1]) + 1j * np.abs(dyy)
        f = _f(nu, s)
        ew = np.exp(nu * s)
        pot += np.einsum('igj,gj->ij', -2.0 * np.real(f + np.log(s)) - 2j * math.pi * ew, wq)
        d_dz = -2.0 * nu * np.real(f) - 2j * math.pi * nu * ew
        d_dy = np.sign(dyy) * (2.0 * nu * np.imag(f) + 2.0 * math.pi * nu * ew)
        dn += np.einsum('igj,gj->ij', d_dy * normal[:, 0, None, None] + d_dz * normal[:, 1, None, None], wq)
    dn = dn[:, :n] + dn[:, n:]
    pot = pot[:, :n] + pot[:, n:]
    sigma = np.linalg.solve(dn, normal[:, 1].astype(complex))
    q = 2.0 * np.sum((pot @ sigma) * normal[:, 1] * seg)
    return float(-rho * q.real), (0.0 if infinite else float(-rho * omega * q.imag))


def frank_heave(contour: "Contour", omega: float, rho: float = RHO_SEA_WATER, g: float = GRAVITY) -> tuple:
    """(a33 [kg/m], b33 [N s/m per m]) of the symmetric section at omega [rad/s] (math.inf: the
    infinite-frequency added mass, phi = 0 on the free surface, and b33 = 0).

    The constant-strength close-fit scheme converges at first order in the segment length here
    (measured on the semicircle: A(inf) error 0.34 / N with N segments per half), so the result is the
    Richardson extrapolation 2 X(N) - X(N / 2) of the contour's N segments and every second point
    (error below 0.1 % at N = 32 on the semicircle, ``tests/test_radiation.py``)."""
    p = np.asarray(contour.points, float)
    fine = _frank_solve(p, omega, rho, g)
    if len(p) < 5 or (len(p) - 1) % 2:
        return fine
    coarse = _frank_solve(p[::2], omega, rho, g)
    return 2.0 * fine[0] - coarse[0], 2.0 * fine[1] - coarse[1]


def ursell_semicircle(radius: float, omega: float, multipoles: int = 12, rho: float = RHO_SEA_WATER,
                      g: float = GRAVITY) -> tuple:
    """(a33, b33) of a heaving semicircle by Ursell's (1949) multipole method: phi = c0 G0 + sum p_m phi_2m,
    G0 the wave source at the origin (-2 PV int e^{kz} cos ky / (k - nu) dk - 2 pi i e^{nu z} cos nu y),
    phi_2m = cos(2m t) / r^2m + nu R / (2m - 1) cos((2m - 1) t) / r^(2m-1) (r in R, t from the downward
    vertical), collocated (least squares) on 4 x multipoles points of the quarter circle."""
    nu = omega * omega / g
    k = nu * radius                                                # nondimensional, lengths in R
    t = np.linspace(0.0, 0.5 * math.pi, 4 * multipoles + 1)[1:-1]

    def g0(r):
        a, b = -r * np.cos(t), r * np.sin(t)
        return -2.0 * wave_integral(k, a, b) - 2j * math.pi * np.exp(k * a) * np.cos(k * b)

    # d/dr on r = 1 of the wave source (central difference, step 1e-5 R: the term is smooth there)
    # and of the multipoles (closed form)
    h = 1e-5
    dcols = [(g0(1.0 + h) - g0(1.0 - h)) / (2.0 * h)]
    for mm in range(1, multipoles + 1):
        n2, n1 = 2 * mm, 2 * mm - 1
        dcols.append(-n2 * np.cos(n2 * t) - k * np.cos(n1 * t) + 0j)
    a_mat = np.array(dcols).T
    rhs = -np.cos(t) + 0j                                          # d phi / dr = n_z = -cos t (unit R)
    coef = np.linalg.lstsq(a_mat, rhs, rcond=None)[0]
    # Q = 2 int_0^{pi/2} phi(1, t) (-cos t) dt (in R^2), Gauss-Legendre on the quarter circle
    tg = 0.25 * math.pi * (_XG_FINE + 1.0)
    wg = 0.25 * math.pi * _WG_FINE
    a, b = -np.cos(tg), np.sin(tg)
    phi = coef[0] * (-2.0 * wave_integral(k, a, b) - 2j * math.pi * np.exp(k * a) * np.cos(k * b))
    for mm in range(1, multipoles + 1):
        phi = phi + coef[mm] * (np.cos(2 * mm * tg) + k / (2 * mm - 1) * np.cos((2 * mm - 1) * tg))
    q = 2.0 * np.sum(phi * (-np.cos(tg)) * wg) * radius * radius
    return float(-rho * q.real), float(-rho * omega * q.imag)


_XG_FINE, _WG_FINE = np.polynomial.legendre.leggauss(64)


# --- strip theory ----------------------------------------------------------------------------------
def section_contours(sections: Sections, contour: str = 'lewis', panels: int = PANELS) -> list:
    """One ``Contour`` (or None for a dry station) per section: the Lewis form of added_mass.py
    (``'lewis'``) or the hull's V (``'hull'``: every upright wetted section of ``pwc_hull`` is a V, the
    chine at 0.30 m being dry at the 0.232 m draught)."""
    out = []
    for b, d, a in zip(sections.half_beam, sections.draught, sections.area):
        if a <= 0.0 or b <= 0.0 or d <= 0.0:
            out.append(None)
        elif contour == 'lewis':
            out.append(lewis_contour(*lewis_coefficients(b, d, a)[:3], panels=panels))
        elif contour == 'hull':
            out.append(v_contour(b, d, panels))
        else:
            raise ValueError(f'contour {contour!r}: lewis or hull')
    return out


@dataclass(frozen=True)
class StripRadiation:
    """Zero-speed strip-theory coefficients at one omega [rad/s], about G: A33 [kg], B33 [N s/m],
    A55 [kg m^2], B55 [N m s/rad], A35 [kg m], B35 [N s]."""
    omega: float
    a33: float
    b33: float
    a55: float
    b55: float
    a35: float
    b35: float


class HullRadiation:
    """Sectional coefficients of a hull's sections on demand (cached per distinct section)."""

    def __init__(self, sections: Sections | None = None, contour: str = 'lewis', rho: float = RHO_SEA_WATER,
                 panels: int = PANELS):
        self.sections = sections if sections is not None else hull_sections(Hydrostatics(pwc_hull()))
        self.rho = rho
        self.contours = section_contours(self.sections, contour, panels)
        self.weights = integration_weights(self.sections.x)
        self._cache: dict = {}

    def sectional(self, omega: float) -> tuple:
        """(a33, b33) per station [kg/m, N s/m^2] at omega."""
        a = np.zeros(len(self.contours))
        b = np.zeros(len(self.contours))
        for i, c in enumerate(self.contours):
            if c is None:
                continue
            key = (c.points.tobytes(), float(omega))
            if key not in self._cache:
                self._cache[key] = frank_heave(c, omega, self.rho)
            a[i], b[i] = self._cache[key]
        return a, b

    def at(self, omega: float) -> StripRadiation:
        a, b = self.sectional(omega)
        x, w = self.sections.x, self.weights
        return StripRadiation(float(omega), float(w @ a), float(w @ b), float(w @ (x * x * a)),
                              float(w @ (x * x * b)), float(-(w @ (x * a))), float(-(w @ (x * b))))


def lewis_strip_heave_infinite(sections: Sections, rho: float = RHO_SEA_WATER) -> tuple:
    """(A33, A55) [kg, kg m^2] of added_mass.py's closed forms: its Z_wdot and M_qdot."""
    a = np.zeros(len(sections.x))
    for i, (b, d, ar) in enumerate(zip(sections.half_beam, sections.draught, sections.area)):
        if ar > 0.0 and b > 0.0 and d > 0.0:
            a[i] = lewis_heave(*lewis_coefficients(b, d, ar)[:3], rho)
    w = integration_weights(sections.x)
    return float(w @ a), float(w @ (sections.x ** 2 * a))


@dataclass(frozen=True)
class NaturalMode:
    """Undamped natural frequency omega_n [rad/s] solved with A(omega_n), the added mass/inertia and
    damping there, and the damping ratio B / (2 (M + A) omega_n) [-]."""
    omega_n: float
    added: float
    damping: float
    zeta: float
    stiffness: float
    rigid: float


def natural_mode(hr: HullRadiation, mode: str, stiffness: float, rigid: float,
                 bracket: tuple = (1.0, OMEGA_MAX)) -> NaturalMode:
    """Solve omega^2 (rigid + A(omega)) = stiffness (mode 'heave' uses A33, 'pitch' A55)."""
    def added(om):
        r = hr.at(om)
        return (r.a33, r.b33) if mode == 'heave' else (r.a55, r.b55)
    om = brentq(lambda w: w * w * (rigid + added(w)[0]) - stiffness, *bracket, xtol=1e-6)
    a, b = added(om)
    return NaturalMode(om, a, b, b / (2.0 * (rigid + a) * om), stiffness, rigid)


def irregular_frequency_check(hr: HullRadiation, omegas) -> float:
    """Largest relative second difference of A33 on the (equally spaced) omegas: a spike of an
    irregular frequency shows as a value of order 1; smooth curves give a few per cent or less."""
    a = np.array([hr.at(w).a33 for w in omegas])
    return float(np.max(np.abs(a[2:] - 2 * a[1:-1] + a[:-2]) / np.abs(a[1:-1])))


OMEGAS = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0)     # [rad/s], the printed table


def report() -> dict:
    from pwc_sim_ros.physics.craft_parameters import CraftParameters
    cp = CraftParameters()
    hr = HullRadiation()
    hull = HullRadiation(contour='hull')
    a33_inf, a55_inf = lewis_strip_heave_infinite(hr.sections)
    heave = natural_mode(hr, 'heave', cp.heave_stiffness, cp.mass)
    pitch = natural_mode(hr, 'pitch', cp.pitch_stiffness, cp.inertia[1])
    heave_v = natural_mode(hull, 'heave', cp.heave_stiffness, cp.mass)
    pitch_v = natural_mode(hull, 'pitch', cp.pitch_stiffness, cp.inertia[1])
    hs = Hydrostatics(pwc_hull())
    c33_hull = hr.rho * GRAVITY * hs.waterplane_inertia()[2]          # rho g A_wp of the hull's waterplane
    c55_hull = cp.mass * GRAVITY * hs.gm_l()                          # m g GM_L of the hull
    heave_h = natural_mode(hr, 'heave', c33_hull, cp.mass)
    pitch_h = natural_mode(hr, 'pitch', c55_hull, cp.inertia[1])
    inf = hr.at(math.inf)
    rows = [hr.at(w) for w in OMEGAS]
    return {
        'plant_uses_this': False,
        'rho_kg_m3': hr.rho, 'contour': 'lewis (added_mass.py sections), Frank close-fit',
        'panels_per_half_section': PANELS,
        'table': [{'omega_rad_s': r.omega, 'A33_kg': round(r.a33, 1), 'B33_N_s_m': round(r.b33, 1),
                   'A55_kg_m2': round(r.a55, 1), 'B55_N_m_s_rad': round(r.b55, 1),
                   'A35_kg_m': round(r.a35, 1), 'B35_N_s': round(r.b35, 1)} for r in rows],
        'infinite_frequency': {'A33_kg': round(inf.a33, 1), 'A55_kg_m2': round(inf.a55, 1),
                               'added_mass_py_Z_wdot_kg': round(a33_inf, 1),
                               'added_mass_py_M_qdot_kg_m2': round(a55_inf, 1)},
        'heave': {'stiffness_N_m': round(cp.heave_stiffness, 1), 'mass_kg': cp.mass,
                  'omega_n_rad_s': round(heave.omega_n, 3), 'A33_kg': round(heave.added, 1),
                  'B33_N_s_m': round(heave.damping, 1), 'damping_ratio': round(heave.zeta, 3)},
        'pitch': {'stiffness_N_m_rad': round(cp.pitch_stiffness, 1), 'I_yy_kg_m2': round(cp.inertia[1], 3),
                  'omega_n_rad_s': round(pitch.omega_n, 3), 'A55_kg_m2': round(pitch.added, 1),
                  'B55_N_m_s_rad': round(pitch.damping, 1), 'damping_ratio': round(pitch.zeta, 3)},
        'hull_v_sections': {'heave_omega_n': round(heave_v.omega_n, 3), 'heave_zeta': round(heave_v.zeta, 3),
                            'A33_inf_kg': round(hull.at(math.inf).a33, 1),
                            'pitch_omega_n': round(pitch_v.omega_n, 3), 'pitch_zeta': round(pitch_v.zeta, 3)},
        'with_hull_stiffness': {'C33_N_m': round(c33_hull, 1), 'heave_omega_n': round(heave_h.omega_n, 3),
                                'heave_zeta': round(heave_h.zeta, 3), 'C55_N_m_rad': round(c55_hull, 1),
                                'pitch_omega_n': round(pitch_h.omega_n, 3),
                                'pitch_zeta': round(pitch_h.zeta, 3)},
        'plant_now': {'Z_wdot_kg': round(cp.added_mass[2], 4), 'M_qdot_kg_m2': round(cp.added_mass[4], 4),
                      'heave_damping_linear_N_s_m': cp.heave_damping_linear,
                      'pitch_damping_linear_N_m_s_rad': cp.pitch_damping_linear},
    }


def main() -> None:
    doc = report()
    print('Heave and pitch radiation, zero-speed strip theory over Frank close-fit Lewis sections '
          '(not used by the plant)')
    print(f"{'omega rad/s':>11} {'A33 kg':>9} {'B33 N s/m':>10} {'A55 kg m^2':>11} {'B55 N m s/rad':>14}")
    for r in doc['table']:
        print(f"{r['omega_rad_s']:11.2f} {r['A33_kg']:9.1f} {r['B33_N_s_m']:10.1f} {r['A55_kg_m2']:11.1f} "
              f"{r['B55_N_m_s_rad']:14.1f}")
    inf = doc['infinite_frequency']
    print(f"{'inf':>11} {inf['A33_kg']:9.1f} {0.0:10.1f} {inf['A55_kg_m2']:11.1f} {0.0:14.1f}"
          f"   (added_mass.py: Z_wdot {inf['added_mass_py_Z_wdot_kg']} kg, "
          f"M_qdot {inf['added_mass_py_M_qdot_kg_m2']} kg m^2)")
    h, p = doc['heave'], doc['pitch']
    print(f"heave: omega_n {h['omega_n_rad_s']} rad/s (C33 {h['stiffness_N_m']} N/m, m {h['mass_kg']} kg, "
          f"A33 {h['A33_kg']} kg), B33 {h['B33_N_s_m']} N s/m, damping ratio {h['damping_ratio']}")
    print(f"pitch: omega_n {p['omega_n_rad_s']} rad/s (C55 {p['stiffness_N_m_rad']} N m/rad, "
          f"I_yy {p['I_yy_kg_m2']} kg m^2, A55 {p['A55_kg_m2']} kg m^2), B55 {p['B55_N_m_s_rad']} N m s/rad, "
          f"damping ratio {p['damping_ratio']}")
    v = doc['hull_v_sections']
    print(f"on the hull's own V sections: A33(inf) {v['A33_inf_kg']} kg; heave omega_n {v['heave_omega_n']}, "
          f"zeta {v['heave_zeta']}; pitch omega_n {v['pitch_omega_n']}, zeta {v['pitch_zeta']}")
    w = doc['with_hull_stiffness']
    print(f"with the hull's own stiffnesses (rho g A_wp {w['C33_N_m']} N/m, "
          f"m g GM_L {w['C55_N_m_rad']} N m/rad): "
          f"heave omega_n {w['heave_omega_n']}, zeta {w['heave_zeta']}; pitch omega_n {w['pitch_omega_n']}, "
          f"zeta {w['pitch_zeta']}")
    print(json.dumps(doc))


if __name__ == '__main__':
    main()
