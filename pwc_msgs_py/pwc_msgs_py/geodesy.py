"""Latitude/longitude (WGS-84) <-> local East-North-Up about the datum.

Flat-Earth navigation (thesis 2.1.1): the craft works within a few km of the
datum, so the local tangent plane with the WGS-84 radii of curvature at the
datum (Fossen, Handbook 2011, sec. 2.2.4 'flat Earth') is exact to centimetres
there and, unlike a spherical approximation, is the same conversion in every
node. The map is affine in (lat, lon, alt), so the round trip is exact.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

WGS84_A = 6378137.0                 # semi-major axis, m
WGS84_F = 1.0 / 298.257223563       # flattening
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)  # first eccentricity squared

DEFAULT_DATUM_LAT = 57.60  # deg, off Gothenburg (contract)
DEFAULT_DATUM_LON = 11.60  # deg


def valid_lat_lon(lat: float, lon: float) -> bool:
    """True when lat in [-90, 90] and lon in [-180, 180] and both finite."""
    return (math.isfinite(lat) and math.isfinite(lon)
            and -90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0)


@dataclass(frozen=True)
class LocalTangentPlane:
    """ENU tangent plane at (datum_lat, datum_lon) in degrees, altitude 0."""

    datum_lat: float = DEFAULT_DATUM_LAT
    datum_lon: float = DEFAULT_DATUM_LON

    def __post_init__(self):
        if not valid_lat_lon(self.datum_lat, self.datum_lon) or abs(self.datum_lat) > 89.0:
            raise ValueError(f'datum ({self.datum_lat}, {self.datum_lon}) out of range')

    @property
    def _radii(self):
        phi = math.radians(self.datum_lat)
        s = math.sin(phi)
        denom = 1.0 - WGS84_E2 * s * s
        r_n = WGS84_A / math.sqrt(denom)                       # prime vertical
        r_m = WGS84_A * (1.0 - WGS84_E2) / denom ** 1.5         # meridian
        return r_m, r_n * math.cos(phi)

    def to_enu(self, lat: float, lon: float, alt: float = 0.0):
        """(lat, lon) degrees, alt m -> (east, north, up) m."""
        r_m, r_p = self._radii
        dlon = (lon - self.datum_lon + 180.0) % 360.0 - 180.0  # across the antimeridian
        return (math.radians(dlon) * r_p, math.radians(lat - self.datum_lat) * r_m, alt)

    def to_geodetic(self, east: float, north: float, up: float = 0.0):
        """(east, north, up) m -> (lat, lon) degrees, alt m."""
        r_m, r_p = self._radii
        lon = self.datum_lon + math.degrees(east / r_p)
        lon = (lon + 180.0) % 360.0 - 180.0
        return (self.datum_lat + math.degrees(north / r_m), lon, up)
