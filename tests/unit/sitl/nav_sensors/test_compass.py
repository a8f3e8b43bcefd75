"""The compass: the earth's field in the body frame plus the hard-iron bias, with its noise."""

import math
import random
from dataclasses import replace

import numpy as np
import pytest

from auvlink.vehicle import CompassSpec
from sitl.nav_sensors.compass import Compass
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.normal import BLOCK_ROWS
from tests.unit.sitl.nav_sensors.stats import assert_gaussian


@pytest.mark.parametrize("psi", [0.0, 0.7, -2.0, 3.0])
def test_the_field_less_the_hard_iron_gives_the_heading(psi):
    spec = replace(CompassSpec(), noise=0.0)
    x, y, z = Compass(spec, random.Random(0)).measure(psi, NavFaults())
    bx, by, bz = (b / 1000.0 for b in spec.hard_iron)
    assert math.atan2(-(y - by), x - bx) == pytest.approx(psi, abs=1e-12)
    assert z - bz == pytest.approx(spec.earth_field[2])
    assert math.atan2(-y, x) != pytest.approx(psi, abs=0.01)  # the bias needs correcting


def test_noise_per_axis_and_the_hard_iron_as_the_mean():
    spec = CompassSpec()
    compass = Compass(spec, random.Random(5))
    out = [compass.measure(0.0, NavFaults()) for _ in range(4000)]
    n, e, d = spec.earth_field
    for axis, true in enumerate((n, e, d)):
        assert_gaussian([m[axis] for m in out], true + spec.hard_iron[axis] / 1000.0,
                        spec.noise / 1000.0)  # fmt: skip


def test_the_heading_noise_is_the_estimators_compass_noise():
    spec = CompassSpec()
    horizontal = math.hypot(spec.earth_field[0], spec.earth_field[1])
    assert spec.noise / 1000.0 / horizontal == pytest.approx(0.01, rel=0.01)  # NAV_MAG_NSE


def test_a_bias_step_adds_its_mgauss():
    spec = replace(CompassSpec(), noise=0.0)
    compass = Compass(spec, random.Random(0))
    before = compass.measure(0.3, NavFaults())
    after = compass.measure(0.3, NavFaults(compass_bias=(30.0, -10.0, 5.0)))
    assert [a - b for a, b in zip(after, before, strict=True)] == pytest.approx(
        [0.030, -0.010, 0.005]
    )


def test_block_drawn_noise_is_that_of_one_draw_at_a_time():
    """Three draws a measurement, a block of measurements drawn at once: bit for bit the
    readings of one draw at a time from the same stream, across block boundaries."""
    spec = CompassSpec()
    compass = Compass(spec, random.Random(4))
    stream = np.random.default_rng(random.Random(4).getrandbits(64))
    noiseless = Compass(replace(spec, noise=0.0), random.Random(4))
    sd = spec.noise / 1000.0
    for k in range(BLOCK_ROWS + 5):
        psi = 0.01 * k
        clean = noiseless.measure(psi, NavFaults())
        want = tuple(c + sd * float(stream.standard_normal()) for c in clean)
        assert compass.measure(psi, NavFaults()) == want, k
