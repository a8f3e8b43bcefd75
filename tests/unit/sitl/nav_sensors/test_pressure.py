"""The pressure sensor: depth with its noise and offset."""

import random
from dataclasses import replace

import pytest

from auvlink.vehicle import PressureSpec
from sitl.nav_sensors.pressure import PressureSensor
from tests.unit.sitl.nav_sensors.stats import assert_gaussian


def test_depth_noise_and_offset():
    spec = replace(PressureSpec(), bias=0.15)
    sensor = PressureSensor(spec, random.Random(2))
    out = [sensor.measure(0.05 * i, 30.0) for i in range(4000)]
    assert_gaussian([(r.pressure_hpa - 1013.25) / 98.0 for r in out], 30.15, spec.noise)
    assert {r.temperature for r in out} == {15.0}
    assert out[7].t == 0.05 * 7


def test_the_pressure_is_of_the_waters_specific_gravity():
    spec = replace(PressureSpec(), noise=0.0, specific_gravity=1.025)
    reading = PressureSensor(spec, random.Random(0)).measure(0.0, 100.0)
    assert reading.pressure_hpa == pytest.approx(1013.25 + 98.0 * 1.025 * 100.0)
