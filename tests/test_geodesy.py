"""Latitude/longitude <-> ENU about the datum (pwc_msgs_py.geodesy)."""
import math

import pytest
from hypothesis import given, strategies as st

from pwc_msgs_py.geodesy import LocalTangentPlane, valid_lat_lon

ltp = LocalTangentPlane(57.60, 11.60)


@given(st.floats(-20000, 20000), st.floats(-20000, 20000), st.floats(-50, 50))
def test_round_trip_enu(e, n, u):
    lat, lon, alt = ltp.to_geodetic(e, n, u)
    e2, n2, u2 = ltp.to_enu(lat, lon, alt)
    assert e2 == pytest.approx(e, abs=1e-6) and n2 == pytest.approx(n, abs=1e-6) and u2 == u


@given(st.floats(57.4, 57.8), st.floats(11.3, 11.9))
def test_round_trip_geodetic(lat, lon):
    e, n, _ = ltp.to_enu(lat, lon)
    lat2, lon2, _ = ltp.to_geodetic(e, n)
    assert lat2 == pytest.approx(lat, abs=1e-10) and lon2 == pytest.approx(lon, abs=1e-10)


def test_scale_matches_wgs84_at_gothenburg():
    # one arc-minute of latitude is about 1855 m at 57.6 N; one of longitude about 996 m
    _, n, _ = ltp.to_enu(57.60 + 1 / 60, 11.60)
    e, _, _ = ltp.to_enu(57.60, 11.60 + 1 / 60)
    assert n == pytest.approx(1855.0, rel=2e-3)
    assert e == pytest.approx(996.0, rel=3e-3)


def test_datum_is_origin_and_axes():
    assert ltp.to_enu(57.60, 11.60) == (0.0, 0.0, 0.0)
    e, n, _ = ltp.to_enu(57.601, 11.60)
    assert n > 0 and e == 0.0
    e, n, _ = ltp.to_enu(57.60, 11.601)
    assert e > 0 and n == 0.0


def test_antimeridian_is_continuous():
    p = LocalTangentPlane(0.0, 179.999)
    e, _, _ = p.to_enu(0.0, -179.999)
    assert e == pytest.approx(2 * 0.001 * math.pi / 180 * 6378137.0, rel=1e-3)


@pytest.mark.parametrize('lat, lon, ok', [
    (57.6, 11.6, True), (90.0, 180.0, True), (90.1, 0.0, False), (0.0, -180.5, False),
    (float('nan'), 0.0, False), (0.0, float('inf'), False)])
def test_valid_lat_lon(lat, lon, ok):
    assert valid_lat_lon(lat, lon) is ok


def test_bad_datum_refused():
    with pytest.raises(ValueError):
        LocalTangentPlane(95.0, 0.0)
