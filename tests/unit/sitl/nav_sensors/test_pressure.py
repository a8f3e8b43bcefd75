"""The pressure sensor: depth with its noise and offset."""

import random
from dataclasses import replace

from auvlink.vehicle import PressureSpec
from sitl.nav_sensors.pressure import PressureSensor
from tests.unit.sitl.nav_sensors.stats import assert_gaussian


def test_depth_noise_and_offset():
    spec = replace(PressureSpec(), bias=0.15)
    sensor = PressureSensor(spec, random.Random(2))
    out = [sensor.measure(0.05 * i, 30.0) for i in range(4000)]
    assert_gaussian([r.depth for r in out], 30.15, spec.noise)
    assert {(r.specific_gravity, r.temperature) for r in out} == {(1.0, 15.0)}
    assert out[7].t == 0.05 * 7
