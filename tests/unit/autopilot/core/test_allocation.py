"""Thrust allocation: exact when feasible, direction kept when saturated, failures dropped."""

import numpy as np
import pytest

from autopilot.core.allocation import ThrustAllocator
from autopilot.core.controller import thruster_geometry
from auvlink.vehicle import load_vehicle

GEOMETRY = thruster_geometry(load_vehicle("auv"))


def test_feasible_force_is_produced_exactly():
    alloc = ThrustAllocator(GEOMETRY)
    force = (120.0, -80.0, 200.0, 40.0)
    out = alloc.allocate(force)
    assert out.force == pytest.approx(force, abs=1e-9)
    assert not out.saturated


def test_saturation_scales_the_group_and_keeps_the_force_direction():
    alloc = ThrustAllocator(GEOMETRY)
    request = (3000.0, 1500.0, 100.0, 300.0)
    out = alloc.allocate(request)
    assert out.saturated
    assert max(abs(t) for t in out.thrust) <= 150.0 + 1e-9
    horizontal = np.array([out.force[0], out.force[1], out.force[3]])
    wanted = np.array([request[0], request[1], request[3]])
    cos = horizontal @ wanted / np.linalg.norm(horizontal) / np.linalg.norm(wanted)
    assert cos == pytest.approx(1.0, abs=1e-12)
    assert out.force[2] == pytest.approx(100.0)  # the vertical group is not scaled


def test_a_failed_thruster_is_dropped_and_the_rest_still_span_x_y_n():
    alloc = ThrustAllocator(GEOMETRY)
    alloc.set_health([True, False, True, True, True, True, True, True])
    out = alloc.allocate((60.0, 30.0, 50.0, 10.0))
    assert out.thrust[1] == 0.0  # exactly: a failed thruster is not commanded at all
    assert out.force == pytest.approx((60.0, 30.0, 50.0, 10.0), abs=1e-9)
    assert alloc.rank == 4


def test_normalised_commands_stay_within_minus_one_to_one():
    alloc = ThrustAllocator(GEOMETRY)
    out = alloc.allocate((5000.0, 0.0, -5000.0, 0.0))
    cmds = alloc.normalised(out.thrust)
    assert max(abs(c) for c in cmds) == pytest.approx(1.0)
