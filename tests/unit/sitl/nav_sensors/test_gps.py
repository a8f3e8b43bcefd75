"""The GPS: a fix only with the antenna out of the water, with its noise."""

import random

import pytest

from auvlink.vehicle import GpsSpec
from sitl.dynamics import VehicleState
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.gps import Gps
from tests.unit.sitl.nav_sensors.stats import assert_gaussian

SPEC = GpsSpec()


def _at(z: float, t: float = 0.0) -> VehicleState:
    return VehicleState(t, 12.0, -7.0, z, 0.0, 0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize(("depth", "fix"), [(0.0, True), (0.29, True), (0.31, False),
                                            (5.0, False), (-0.2, True)])  # fmt: skip
def test_a_fix_only_near_the_surface(depth, fix):
    assert (Gps(SPEC, random.Random(0)).fix(_at(depth), NavFaults()) is not None) == fix


def test_horizontal_noise_per_axis():
    gps = Gps(SPEC, random.Random(8))
    fixes = [gps.fix(_at(0.1, 0.2 * k), NavFaults()) for k in range(3000)]
    assert_gaussian([f.reading.x for f in fixes], 12.0, SPEC.noise)
    assert_gaussian([f.reading.y for f in fixes], -7.0, SPEC.noise)
    assert {(f.accuracy, f.satellites) for f in fixes} == {(2.0, 10)}


def test_a_gps_loss_fault_takes_the_fix_away_at_the_surface():
    assert Gps(SPEC, random.Random(0)).fix(_at(0.0), NavFaults(gps_lost=True)) is None
