"""Parameter declarations: checked where they are made, complete for every owner."""

import pytest

from autopilot.core.parameters import declare
from autopilot.mavlink.onboard import Onboard
from auvlink.vehicle import load_vehicle


def test_declare_refuses_bad_declarations():
    with pytest.raises(ValueError, match="1..16"):
        declare("A_NAME_LONGER_THAN_16", 1.0, 0.0, 2.0, "s", "too long")
    with pytest.raises(ValueError, match=r"not in \[0.0, 2.0\]"):
        declare("P", 3.0, 0.0, 2.0, "s", "default out of range")
    with pytest.raises(ValueError, match="integer default"):
        declare("P", 0.5, 0, 2, "", "half an integer", integer=True)
    with pytest.raises(ValueError, match="one line"):
        declare("P", 1.0, 0.0, 2.0, "s", "")
    with pytest.raises(ValueError, match="not finite"):
        declare("P", 1.0, 0.0, float("inf"), "s", "unbounded")


def test_every_parameter_of_the_vehicle_says_what_it_does():
    specs = Onboard.build(load_vehicle("auv")).params.specs
    for spec in specs:
        assert spec.description and "\n" not in spec.description, spec.name
        assert spec.min <= spec.default <= spec.max, spec.name
    assert {s.units for s in specs if s.name.endswith("_WC")} == {"rad/s"}
    assert {s.units for s in specs if s.name.startswith("FS_") and "TIMEOUT" in s.name} == {"s"}
