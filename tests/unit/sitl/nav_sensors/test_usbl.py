"""The USBL: noise growing with slant range, outliers at their rate, and a dropout."""

import math
import random
from dataclasses import replace

import pytest

from auvlink.vehicle import UsblSpec
from sitl.dynamics import VehicleState
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.usbl import Usbl
from tests.unit.sitl.nav_sensors.stats import assert_gaussian, binomial_bounds

CLEAN = replace(UsblSpec(), outlier_probability=0.0)


def _at(x: float, y: float, z: float) -> VehicleState:
    return VehicleState(0.0, x, y, z, 0.0, 0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("where", [(0.0, 0.0, 10.0), (300.0, -400.0, 1200.0)])
def test_noise_grows_with_the_slant_range(where):
    usbl = Usbl(CLEAN, random.Random(1))
    slant = math.dist((0.0, 0.0, 0.0), where)
    sd = CLEAN.noise + CLEAN.range_noise * slant
    fixes = [usbl.fix(_at(*where), NavFaults()) for _ in range(3000)]
    for axis in range(3):
        assert_gaussian(
            [(f.reading.x, f.reading.y, f.reading.z)[axis] for f in fixes], where[axis], sd
        )
    assert {(f.reading.slant_range, f.accuracy) for f in fixes} == {(slant, sd)}


def test_the_delay_is_the_acoustic_travel_time_plus_processing():
    usbl = Usbl(UsblSpec(), random.Random(0))
    assert usbl.delay(1500.0) == pytest.approx(1.0 + 0.1)
    assert usbl.delay(0.0) == pytest.approx(0.1)


@pytest.mark.parametrize(("faults", "p", "size"), [(NavFaults(), 0.01, 20.0),
    (NavFaults(usbl_outlier_probability=0.2, usbl_outlier_size=50.0), 0.2, 50.0)])  # fmt: skip
def test_outliers_come_at_the_configured_rate_and_size(faults, p, size):
    usbl = Usbl(UsblSpec(), random.Random(6))
    n = 5000
    errors = [math.dist((f.reading.x, f.reading.y, f.reading.z), (0.0, 0.0, 20.0))
              for f in (usbl.fix(_at(0.0, 0.0, 20.0), faults) for _ in range(n))]  # fmt: skip
    sd = UsblSpec().noise + UsblSpec().range_noise * 20.0
    outliers = [e for e in errors if e > 10.0 * sd]
    low, high = binomial_bounds(n, p)
    assert low <= len(outliers) <= high, len(outliers)
    assert all(size - 10.0 * sd < e < size + 10.0 * sd for e in outliers)


def test_a_dropout_gives_no_fix_and_leaves_the_later_fixes_as_they_were():
    plain, faulty = Usbl(CLEAN, random.Random(2)), Usbl(CLEAN, random.Random(2))
    here = _at(5.0, 5.0, 30.0)
    for k in range(10):
        a = plain.fix(here, NavFaults())
        b = faulty.fix(here, NavFaults(usbl_lost=k < 5))
        assert (b is None) if k < 5 else (b == a)
