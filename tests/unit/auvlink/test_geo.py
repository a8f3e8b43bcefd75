"""The geodetic origin: conversions invert each other and agree with WGS-84's scale."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from auvlink.geo import DEFAULT_LAT, DEFAULT_LON, GeoOrigin, parse_origin, wrap_angle

origins = st.builds(
    GeoOrigin,
    st.floats(-80.0, 80.0),
    st.floats(-180.0, 180.0),
)
metres = st.floats(-20_000.0, 20_000.0)


@given(origins, metres, metres, st.floats(0.0, 1200.0))
def test_local_to_geodetic_and_back_is_exact(origin: GeoOrigin, x: float, y: float, z: float):
    lat, lon, alt = origin.to_geodetic(x, y, z)
    assert -180.0 < lon <= 180.0
    back = origin.to_local(lat, lon, alt)
    assert back.x == pytest.approx(x, abs=1e-6)
    assert back.y == pytest.approx(y, abs=1e-6)
    assert back.z == z


@given(origins, st.floats(-0.1, 0.1), st.floats(-0.1, 0.1), st.floats(-1200.0, 0.0))
def test_geodetic_to_local_and_back_is_exact(origin: GeoOrigin, dlat, dlon, alt):
    lat = origin.lat + dlat
    lon = origin.lon + dlon
    local = origin.to_local(lat, lon, alt)
    back = origin.to_geodetic(*local)
    assert back.lat == pytest.approx(lat, abs=1e-11)
    assert math.remainder(back.lon - lon, 360.0) == pytest.approx(0.0, abs=1e-11)
    assert back.alt == alt


def test_altitude_is_negative_depth():
    origin = GeoOrigin()
    assert origin.to_local(origin.lat, origin.lon, -50.0) == (0.0, 0.0, 50.0)
    assert origin.to_geodetic(0.0, 0.0, 50.0).alt == -50.0


def test_degree_lengths_match_wgs84():
    """At the equator a degree of latitude is 110 574 m and of longitude 111 320 m."""
    equator = GeoOrigin(0.0, 0.0)
    assert equator.to_local(0.001, 0.0).x == pytest.approx(110.574, abs=1e-3)
    assert equator.to_local(0.0, 0.001).y == pytest.approx(111.320, abs=1e-3)
    sixty = GeoOrigin(60.0, 0.0)
    assert sixty.to_local(60.0, 0.001).y == pytest.approx(55.800, abs=1e-3)


def test_north_and_east_are_positive_x_and_y():
    origin = GeoOrigin()
    p = origin.to_local(origin.lat + 1e-4, origin.lon + 1e-4)
    assert p.x > 0 and p.y > 0


def test_longitude_wraps_across_the_date_line():
    origin = GeoOrigin(10.0, 179.999)
    p = origin.to_local(10.0, -179.999)
    assert p.y == pytest.approx(2 * 0.001 * 111_320 * math.cos(math.radians(10.0)), rel=1e-2)
    assert origin.to_geodetic(p.x, p.y).lon == pytest.approx(-179.999)


def test_default_origin_is_at_sea_in_monterey_bay():
    assert (GeoOrigin().lat, GeoOrigin().lon) == (DEFAULT_LAT, DEFAULT_LON)
    assert 36.5 < DEFAULT_LAT < 37.0 and -122.5 < DEFAULT_LON < -121.8


@pytest.mark.parametrize("lat, lon", [(90.0, 0.0), (-89.5, 0.0), (math.nan, 0.0), (0.0, 181.0)])
def test_unusable_origins_are_refused(lat, lon):
    with pytest.raises(ValueError, match="origin"):
        GeoOrigin(lat, lon)


def test_parse_origin():
    assert parse_origin("43.1, 5.9") == GeoOrigin(43.1, 5.9)
    for bad in ("43.1", "a,b", "1,2,3", "95,0"):
        with pytest.raises(ValueError, match="origin"):
            parse_origin(bad)


@given(st.floats(-100.0, 100.0))
def test_wrap_angle_is_in_half_open_range_and_equivalent(a: float):
    w = wrap_angle(a)
    assert -math.pi < w <= math.pi
    assert math.sin(w) == pytest.approx(math.sin(a), abs=1e-9)
    assert math.cos(w) == pytest.approx(math.cos(a), abs=1e-9)


def test_wrap_angle_maps_minus_pi_to_pi():
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(math.pi) == math.pi
