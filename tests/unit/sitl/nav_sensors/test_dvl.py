"""The DVL: velocity over the bottom with its noise, only with bottom lock."""

import random

import pytest

from auvlink.vehicle import DvlSpec
from sitl.dynamics import VehicleState
from sitl.nav_sensors.dvl import Dvl
from sitl.nav_sensors.faults import NavFaults
from tests.unit.sitl.nav_sensors.stats import assert_gaussian

SPEC = DvlSpec()
FLOOR = 80.0


def _state(t: float, z: float) -> VehicleState:
    return VehicleState(t, 3.0, -2.0, z, 0.4, 0.8, -0.1, 0.05, 0.02)


@pytest.mark.parametrize(
    ("altitude", "locked"),
    [(60.0, False), (50.5, False), (49.5, True), (10.0, True), (0.06, True), (0.04, False),
     (-3.0, False)],
)  # fmt: skip
def test_bottom_lock_only_between_the_minimum_and_maximum_altitude(altitude, locked):
    ping = Dvl(SPEC, random.Random(0), FLOOR).ping(_state(0.0, FLOOR - altitude), NavFaults())
    assert (ping is not None) == locked
    if locked:
        assert ping.altitude == pytest.approx(altitude)
        assert (ping.min_altitude, ping.max_altitude) == (0.05, 50.0)


def test_velocity_noise_per_axis_and_pings_dt_apart():
    dvl = Dvl(SPEC, random.Random(4), FLOOR)
    pings = [dvl.ping(_state(0.2 * k, 40.0), NavFaults()) for k in range(3000)]
    truth = _state(0.0, 40.0)
    assert_gaussian([p.reading.u for p in pings], truth.u, SPEC.noise)
    assert_gaussian([p.reading.v for p in pings], truth.v, SPEC.noise)
    assert_gaussian([p.reading.w for p in pings], truth.w, SPEC.noise)
    assert {round(p.interval, 9) for p in pings} == {0.2}
    assert all(p.reading.valid for p in pings)
    assert {p.fom for p in pings} == {SPEC.fom}


def test_a_lock_loss_fault_silences_it_and_the_next_ping_spans_the_gap():
    dvl = Dvl(SPEC, random.Random(0), FLOOR)
    assert dvl.ping(_state(0.0, 40.0), NavFaults()) is not None
    assert dvl.ping(_state(0.2, 40.0), NavFaults(dvl_lock_lost=True)) is None
    after = dvl.ping(_state(0.4, 40.0), NavFaults())
    assert after is not None and after.interval == pytest.approx(0.2)
