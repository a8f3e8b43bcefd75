"""FRAME_CONFIG: the vehicle file's thruster layout as ArduSub numbers it, and nothing else."""

from __future__ import annotations

from dataclasses import replace

import pytest

from autopilot.mavlink.onboard import Onboard
from auvlink.vehicle import load_vehicle


def test_the_bundled_vehicle_is_ardusubs_vectored_6dof_and_refuses_another_frame():
    v = Onboard.build(load_vehicle("auv"))
    assert v.params.get("FRAME_CONFIG") == 2
    for other in (0, 1, 3, 7):
        with pytest.raises(ValueError, match="out of range"):
            v.params.set("FRAME_CONFIG", other)
    assert v.params.get("FRAME_CONFIG") == 2


def test_thrusters_of_no_ardusub_frame_are_custom():
    custom = replace(load_vehicle("auv"), frame=None)
    assert Onboard.build(custom).params.get("FRAME_CONFIG") == 7
