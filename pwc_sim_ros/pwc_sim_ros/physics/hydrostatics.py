"""Hydrostatics of the PWC hull: righting lever GZ(heel) at constant displacement, GM_T and GM_L.

Pure numpy, no rclpy.  ``python -m pwc_sim_ros.hydrostatics`` prints the transverse righting curve
as one JSON object (docs/contract.md, additions of 2026-12-15).  The plant restores roll with this
curve (``righting.py``: K = m g GZ(phi), capsize past the vanishing angle); pitch stays linear with the
thesis's GM_L (eq. 38, 66); see docs/plant.md, "Righting curve in the plant".

The hull (``pwc_hull``)
-----------------------
Table 2 of the thesis gives L = 3.35 m, half-width b = 0.75 m and draught a = 0.3 m with a half-circle
of radius 0.75 m as the "approximate shape".  A half-circle is not a PWC: its metacentre stays at the
circle's centre, GZ = GM sin(phi) peaks at 90 deg and vanishes at 180 deg, and GM_T = 0.625 m puts G
0.125 m above the keel (shared/design/physics-anchors.md).  Table 2's mass and dimensions do not agree
for any convex prismatic section either: a box 3.35 x 1.5 x 0.3 m displaces 1,545 kg, the finest, a
V, 773 kg, against 348 kg.

The section used here keeps Table 2's principal dimensions and takes a PWC's shape (half-breadths y
from the centreline, heights z above the keel, metres):

* a V bottom from the keel (0, 0) to a hard chine at (b, a) = (0.75, 0.30): Table 2's half-width and
  draught read as the chine half-beam and the depth of the bottom.  That is a deadrise of
  atan(0.30 / 0.75) = 21.8 deg, the deadrise of PWC and small planing hulls (20-24 deg at the transom);
* wall-sided topsides from the chine up to the deck edge at z = 0.45 m (``deck_height``): a PWC's hull
  shell is about 0.45-0.55 m deep and the footwells, recessed into the deck, are self-bailing, so the
  buoyant hull ends at the footwell floor;
* a buoyant seat and engine-cowl block 0.50 m wide up to z = 0.85 m (``seat_half_width``,
  ``seat_height``): the enclosed engine compartment under the seat; the Yamaha WaveRunner of the
  anchors is 1.19 m high to the handlebars.

The planform is prismatic over the aft half (``parallel_fraction`` = 0.5: a PWC is widest from the
transom to about midships, where the jet pump and engine sit) and its half-breadths taper linearly to
zero at the bow (a pointed bow; scaling only y also makes the bow's V deeper, as PWC bows are).
The keel is straight (the rise of the forefoot is ignored) and trim is held fixed while heeling (the
classic cross-curve method); the longitudinal shift of the centre of buoyancy with heel is not
balanced by trim.

Method
------
Each of ``stations`` sections is clipped by the water's half-plane (Sutherland-Hodgman; exact for a
simple, even non-convex, polygon when only area and first moments are needed), giving the displaced
area, its centroid and the waterline chord.  The volume is integrated over the length (Simpson's
rule, ``integration_weights``; the planform knuckle sits on an even station).  For each heel the
waterline offset is solved so that the displaced volume equals m / rho (safeguarded Newton inside a bisection bracket; dV/dc is the waterplane
area).  GZ = (B - G) . h, h the horizontal unit vector in the heeled section plane pointing to the low
side: positive GZ rights the craft.

Centre of gravity
-----------------
KG = 0.34 m above the keel (``KG_M``), chosen so that the small-angle GM_T reproduces eq. 43
(0.625 m) within 5 % on this hull at the thesis's 348 kg (KB 0.155 m + BM 0.807 m - KG gives
0.622 m; the test checks the 5 %).  Plausibility for the unmanned 348 kg craft, a mass budget
(estimate, kg at m above the keel): engine 110 at 0.30, jet pump 25 at 0.15, fuel 45 at 0.25, hull
laminate 80 at 0.25, battery 15 at 0.30, deck, seat, steering and electronics 60 at 0.70, the rest
13 at 0.40: KG = 0.344 m.  A seated 80 kg rider with his centre of gravity 0.25 m above the seat
(z = 1.10 m) raises KG to 0.48 m at 428 kg; the deeper waterline widens the waterplane, so GM_T
only falls to 0.585 m, but the maximum of GZ moves to about 23 deg and GZ vanishes near 60 deg
(``with_rider``, printed as an extra key): a ridden PWC is balanced by its rider.  G 0.125 m above
the keel, which the half-circle would need, is below the engine's crankshaft.
LCG = LCB upright (the craft floats level at rest).

Results (``python -m pwc_sim_ros.hydrostatics``): draught 0.232 m, GM_T 0.622 m, maximum GZ
0.235 m at 32 deg (the low-side deck edge immerses at 20 deg, the lever of the immersing deck then
grows more slowly than G's; the keel emerges at 54 deg), GZ vanishing at 91 deg, an
inverted equilibrium near 152 deg (lying on the seat block; a capsized PWC floats inverted), GM_L
5.3 m against the thesis's 3.47 m (eq. 44 takes Delta = 1.68, which is not m / rho).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

RHO_SEA_WATER = 1025.0   # [kg/m^3], sea water at 15 degC, 35 g/kg salinity (the thesis's Table 2 uses 1014)
MASS_KG = 348.0          # [kg], dry weight, Table 2 (the plant's mass, eq. 24)
KG_M = 0.34              # [m], centre of gravity above the keel; chosen so GM_T ~ eq. 43, argued above
GM_T_THESIS_M = 0.625    # [m], eq. 43 / 65
GM_L_THESIS_M = 3.47     # [m], eq. 44 / 66
RIDER_MASS_KG = 80.0     # [kg], seated rider (physics-anchors: the Yamaha service-manual driver)
RIDER_CG_ABOVE_SEAT_M = 0.25  # [m], seated adult's centre of gravity above the seat surface (estimate)


def integration_weights(x) -> np.ndarray:
    """Quadrature weights [m] over stations x [m]: composite Simpson on an odd number of equally spaced
    stations (exact for the quadratic x^2 moments and for a knuckle on an even station), else trapezoid."""
    x = np.asarray(x, float)
    dx = np.diff(x)
    if len(x) >= 3 and len(x) % 2 == 1 and np.allclose(dx, dx[0], rtol=1e-9):
        w = np.ones(len(x))
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0
        return w * dx[0] / 3.0
    w = np.zeros(len(x))
    w[:-1] += dx / 2.0
    w[1:] += dx / 2.0
    return w


@dataclass(frozen=True)
class Hull:
    """A hull as y-scaled copies of one section polygon along the length.

    ``section``: (k, 2) polygon (y, z) [m], counter-clockwise, z = 0 at the keel.
    ``x``: (n,) station positions [m] from the transom, ascending.  ``scale``: (n,) half-breadth
    factor of each station (1 = the section as given)."""
    section: np.ndarray
    x: np.ndarray
    scale: np.ndarray

    @classmethod
    def prismatic(cls, section, length: float, stations: int = 3) -> "Hull":
        x = np.linspace(0.0, length, stations)
        return cls(np.asarray(section, float), x, np.ones_like(x))

    @property
    def weights(self) -> np.ndarray:
        """Quadrature weights [m] for integrating over the stations (``integration_weights``)."""
        return integration_weights(self.x)

    def station_polygon(self, i: int) -> np.ndarray:
        return self.section * np.array([self.scale[i], 1.0])


def pwc_hull(length: float = 3.35, chine_half_beam: float = 0.75, chine_height: float = 0.30,
             deck_height: float = 0.45, seat_half_width: float = 0.25, seat_height: float = 0.85,
             parallel_fraction: float = 0.5, stations: int = 41) -> Hull:
    """The PWC hull of the module docstring [m]: Table 2's L, b (chine half-beam) and a (chine height)."""
    b, a = chine_half_beam, chine_height
    section = np.array([
        (0.0, 0.0), (b, a), (b, deck_height), (seat_half_width, deck_height),
        (seat_half_width, seat_height), (-seat_half_width, seat_height),
        (-seat_half_width, deck_height), (-b, deck_height), (-b, a)])
    x_knuckle = parallel_fraction * length
    n_aft = max(2, int(round(parallel_fraction * (stations - 1))) + 1)
    x = np.concatenate([np.linspace(0.0, x_knuckle, n_aft),
                        np.linspace(x_knuckle, length, stations - n_aft + 1)[1:]])
    scale = np.where(x <= x_knuckle, 1.0, (length - x) / (length - x_knuckle))
    return Hull(section, x, np.clip(scale, 0.0, 1.0))


def clip_below(poly: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """Sutherland-Hodgman: the part of ``poly`` with p . normal <= offset (one half-plane)."""
    out = []
    d = poly @ normal - offset
    k = len(poly)
    for i in range(k):
        p, q = poly[i], poly[(i + 1) % k]
        dp, dq = d[i], d[(i + 1) % k]
        if dp <= 0.0:
            out.append(p)
        if (dp < 0.0 < dq) or (dq < 0.0 < dp):
            out.append(p + (q - p) * (dp / (dp - dq)))
    return np.array(out) if out else np.zeros((0, 2))


def area_centroid(poly: np.ndarray) -> tuple:
    """(area [m^2], centroid y, centroid z) of a polygon by the shoelace formula."""
    if len(poly) < 3:
        return 0.0, 0.0, 0.0
    y, z = poly[:, 0], poly[:, 1]
    y1, z1 = np.roll(y, -1), np.roll(z, -1)
    cross = y * z1 - y1 * z
    area = 0.5 * cross.sum()
    if area <= 0.0:
        return 0.0, 0.0, 0.0
    return area, ((y + y1) * cross).sum() / (6.0 * area), ((z + z1) * cross).sum() / (6.0 * area)


def chord_intervals(poly: np.ndarray, normal: np.ndarray, offset: float) -> list:
    """Intervals [(t0, t1)] [m] of the line p . normal = offset that lie inside ``poly``.

    t is the coordinate along t_hat = (normal_z, -normal_y) (for normal (0, 1), t is y)."""
    t_hat = np.array([normal[1], -normal[0]])
    d = poly @ normal - offset
    ts = []
    k = len(poly)
    for i in range(k):
        dp, dq = d[i], d[(i + 1) % k]
        if (dp < 0.0) != (dq < 0.0):
            p, q = poly[i], poly[(i + 1) % k]
            ts.append(float((p + (q - p) * (dp / (dp - dq))) @ t_hat))
    ts.sort()
    return [(ts[j], ts[j + 1]) for j in range(0, len(ts) - 1, 2)]


class Hydrostatics:
    """Displaced volume, centre of buoyancy and righting levers of a ``Hull`` at a given mass.

    ``mass`` [kg], ``rho`` [kg/m^3], ``kg`` [m] above the keel; G at (y = 0, z = kg), LCG = LCB upright."""

    def __init__(self, hull: Hull, mass: float = MASS_KG, rho: float = RHO_SEA_WATER, kg: float = KG_M):
        self.hull, self.mass, self.rho, self.kg = hull, mass, rho, kg
        self.volume = mass / rho                       # [m^3], eq. 30: rho g V = m g
        self._w = hull.weights
        self._polys = [hull.station_polygon(i) for i in range(len(hull.x))]
        self._vertices = np.array(self._polys)                      # (stations, k, 2)
        self._upright = self.waterline(0.0, 0.0)
        self.lcg = self._upright['x_b']                # [m] from the transom

    # --- core: one waterplane, all stations ----------------------------------------------
    def station_integrals(self, heel: float, trim: float, c: float) -> dict:
        """Clip every station by the water plane and integrate it (all stations at once).

        heel [rad] > 0 puts starboard (+y) down; trim [rad] > 0 puts the bow (+x) down.  The 3-D plane
        -x sin(trim) + (y ny + z nz) cos(trim) = c, (ny, nz) = (-sin(heel), cos(heel)) the earth-up
        direction in the section plane, cuts station x along y ny + z nz = (c + x sin(trim)) / cos(trim).
        Area and first moments are the shoelace sums that ``clip_below`` + ``area_centroid`` give
        (Sutherland-Hodgman): with the origin shifted onto the cutting line the closing segments along
        the line contribute nothing, so only each edge's submerged part counts."""
        n = np.array([-math.sin(heel), math.cos(heel)])
        t_hat = np.array([n[1], -n[0]])
        off = (c + self.hull.x * math.sin(trim)) / math.cos(trim)                 # (s,)
        p = self._vertices - off[:, None, None] * n                              # (s, k, 2), origin on the line
        q = np.roll(p, -1, axis=1)
        dp, dq = p @ n, q @ n                                                    # (s, k)
        with np.errstate(divide='ignore', invalid='ignore'):
            frac = np.where(dp != dq, dp / (dp - dq), 0.0)
        x = p + (q - p) * frac[..., None]
        a = np.where((dp <= 0.0)[..., None], p, x)
        b = np.where((dq <= 0.0)[..., None], q, x)
        keep = ~((dp > 0.0) & (dq > 0.0))
        cross = np.where(keep, a[..., 0] * b[..., 1] - b[..., 0] * a[..., 1], 0.0)
        area = 0.5 * cross.sum(axis=1)
        my = ((a[..., 0] + b[..., 0]) * cross).sum(axis=1) / 6.0
        mz = ((a[..., 1] + b[..., 1]) * cross).sum(axis=1) / 6.0
        crossing = (dp < 0.0) != (dq < 0.0)
        chord = np.where(crossing, np.sign(dq - dp) * (x @ t_hat), 0.0).sum(axis=1)
        safe = np.where(area > 0.0, area, 1.0)
        return {'area': area, 'y': np.where(area > 0.0, my / safe, 0.0) + off * n[0],
                'z': np.where(area > 0.0, mz / safe, 0.0) + off * n[1], 'chord': chord}

    def waterline(self, heel: float, trim: float = 0.0) -> dict:
        """The waterline at heel, trim [rad]: offset c [m] along earth-up for which the displaced volume is
        m / rho, the volume [m^3], the centre of buoyancy (x_b from the transom, y_b, z_b) [m] and the
        waterplane area [m^2]."""
        normal = np.array([-math.sin(heel), math.cos(heel)])
        proj = np.concatenate([p @ normal for p in self._polys])
        xs = np.concatenate([np.full(len(p), x) for p, x in zip(self._polys, self.hull.x)])
        offs = proj * math.cos(trim) - xs * math.sin(trim)
        lo, hi = float(offs.min()), float(offs.max())
        c = lo + 0.3 * (hi - lo)
        for _ in range(100):
            st = self.station_integrals(heel, trim, c)
            f = float(self._w @ st['area']) - self.volume
            dfdc = float(self._w @ st['chord']) / math.cos(trim)
            if f > 0.0:
                hi = c
            else:
                lo = c
            if abs(f) < 1e-13 * self.volume or hi - lo < 1e-13:
                break
            c_new = c - f / dfdc if dfdc > 0.0 else 0.5 * (lo + hi)
            c = c_new if lo < c_new < hi else 0.5 * (lo + hi)
        vol = float(self._w @ st['area'])
        return {'c': c, 'volume': vol,
                'x_b': float(self._w @ (st['area'] * self.hull.x)) / vol,
                'y_b': float(self._w @ (st['area'] * st['y'])) / vol,
                'z_b': float(self._w @ (st['area'] * st['z'])) / vol,
                'waterplane_area': float(self._w @ st['chord'])}

    # --- results -------------------------------------------------------------------------
    def displaced_volume(self, heel: float) -> float:
        """Displaced volume [m^3] at heel [rad] with the solved waterline."""
        return self.waterline(heel, 0.0)['volume']

    def gz(self, heel: float) -> float:
        """Transverse righting lever GZ [m] at heel [rad] (> 0 rights the craft)."""
        s = self.waterline(heel, 0.0)
        return (s['y_b'] - 0.0) * math.cos(heel) + (s['z_b'] - self.kg) * math.sin(heel)

    def gz_longitudinal(self, trim: float) -> float:
        """Longitudinal righting lever [m] at trim [rad] (bow down > 0), G at (lcg, kg)."""
        s = self.waterline(0.0, trim)
        return (s['x_b'] - self.lcg) * math.cos(trim) + (s['z_b'] - self.kg) * math.sin(trim)

    @property
    def draught(self) -> float:
        """Upright draught [m] at the keel (the keel is z = 0 at every station)."""
        return self._upright['c']

    @property
    def kb(self) -> float:
        """Height of the upright centre of buoyancy above the keel [m]."""
        return self._upright['z_b']

    def waterplane_inertia(self) -> tuple:
        """(I_T about the centreline, I_L about the centre of flotation) [m^4] of the upright waterplane,
        eq. 41-42 evaluated on the real waterplane, and the waterplane area [m^2]."""
        normal = np.array([0.0, 1.0])
        i_t = np.zeros(len(self._polys))
        width = np.zeros(len(self._polys))
        for i, poly in enumerate(self._polys):
            for t0, t1 in chord_intervals(poly, normal, self.draught):
                i_t[i] += (t1 ** 3 - t0 ** 3) / 3.0
                width[i] += t1 - t0
        area = float(self._w @ width)
        x_f = float(self._w @ (width * self.hull.x)) / area
        i_l = float(self._w @ (width * (self.hull.x - x_f) ** 2))
        return float(self._w @ i_t), i_l, area

    def gm_closed_form(self) -> tuple:
        """(GM_T, GM_L) [m] = KB + I/V - KG (eq. 39-42), I from ``waterplane_inertia``."""
        i_t, i_l, _ = self.waterplane_inertia()
        return self.kb + i_t / self.volume - self.kg, self.kb + i_l / self.volume - self.kg

    def gm_t(self, dphi: float = 1e-4) -> float:
        """Small-angle GM_T [m] = dGZ/dphi at 0, central difference of the integrated curve."""
        return (self.gz(dphi) - self.gz(-dphi)) / (2.0 * dphi)

    def gm_l(self, dtheta: float = 1e-4) -> float:
        """Small-angle GM_L [m], the same method in pitch."""
        return (self.gz_longitudinal(dtheta) - self.gz_longitudinal(-dtheta)) / (2.0 * dtheta)

    def curve(self, heel_deg) -> np.ndarray:
        """GZ [m] at each heel [deg]."""
        return np.array([self.gz(math.radians(h)) for h in heel_deg])

    def vanishing_angle(self, heel_deg, gz) -> float:
        """Angle of vanishing stability [deg]: the first + to - crossing of GZ after its maximum,
        refined by bisection on the integrated GZ."""
        heel_deg, gz = np.asarray(heel_deg, float), np.asarray(gz, float)
        k = int(np.argmax(gz))
        for j in range(k, len(gz) - 1):
            if gz[j] > 0.0 >= gz[j + 1]:
                lo, hi = heel_deg[j], heel_deg[j + 1]
                for _ in range(40):
                    mid = 0.5 * (lo + hi)
                    if self.gz(math.radians(mid)) > 0.0:
                        lo = mid
                    else:
                        hi = mid
                return 0.5 * (lo + hi)
        return float('nan')

    def max_gz_angle(self, heel_deg, gz) -> float:
        """Heel of maximum GZ [deg], refined by golden-section search around the grid maximum."""
        heel_deg, gz = np.asarray(heel_deg, float), np.asarray(gz, float)
        k = int(np.argmax(gz))
        lo, hi = heel_deg[max(k - 1, 0)], heel_deg[min(k + 1, len(gz) - 1)]
        g = (math.sqrt(5.0) - 1.0) / 2.0
        for _ in range(40):
            a, b = hi - g * (hi - lo), lo + g * (hi - lo)
            if self.gz(math.radians(a)) >= self.gz(math.radians(b)):
                hi = b
            else:
                lo = a
        return 0.5 * (lo + hi)


def with_rider(hull: Hull, mass: float = MASS_KG, kg: float = KG_M,
               rider_mass: float = RIDER_MASS_KG, seat_height: float = 0.85) -> Hydrostatics:
    """The same hull with a seated rider added (the plausibility check of KG in the module docstring)."""
    total = mass + rider_mass
    kg_total = (mass * kg + rider_mass * (seat_height + RIDER_CG_ABOVE_SEAT_M)) / total
    return Hydrostatics(hull, total, RHO_SEA_WATER, kg_total)


def report(heel_step_deg: float = 1.0) -> dict:
    """The contract's JSON object (docs/contract.md): transverse righting curve 0..180 deg and extras."""
    hull = pwc_hull()
    hs = Hydrostatics(hull)
    heel = np.arange(0.0, 180.0 + 1e-9, heel_step_deg)
    gz = hs.curve(heel)
    i_t, i_l, a_wp = hs.waterplane_inertia()
    rider = with_rider(hull)
    rider_gz = rider.curve(heel)
    return {
        'heel_deg': [round(float(h), 6) for h in heel],
        'gz_m': [round(float(g), 6) + 0.0 for g in gz],
        'gm_t_m': round(hs.gm_t(), 5),
        'max_gz_deg': round(hs.max_gz_angle(heel, gz), 3),
        'vanishing_deg': round(hs.vanishing_angle(heel, gz), 3),
        'max_gz_m': round(float(gz.max()), 5),
        'gm_t_thesis_m': GM_T_THESIS_M,
        'gm_l_m': round(hs.gm_l(), 4),
        'gm_l_thesis_m': GM_L_THESIS_M,
        'kg_m': KG_M,
        'kb_m': round(hs.kb, 5),
        'bm_t_m': round(i_t / hs.volume, 5),
        'draught_m': round(hs.draught, 5),
        'displacement_kg': MASS_KG,
        'volume_m3': round(hs.volume, 6),
        'rho_kg_m3': RHO_SEA_WATER,
        'waterplane_area_m2': round(a_wp, 5),
        'lcg_from_transom_m': round(hs.lcg, 5),
        'with_rider': {
            'displacement_kg': rider.mass,
            'kg_m': round(rider.kg, 5),
            'gm_t_m': round(rider.gm_t(), 5),
            'max_gz_deg': round(rider.max_gz_angle(heel, rider_gz), 3),
            'vanishing_deg': round(rider.vanishing_angle(heel, rider_gz), 3),
        },
    }


def main() -> None:
    print(json.dumps(report()))


if __name__ == '__main__':
    main()
