"""Parameter declarations: checked where they are made, complete for every owner, each bound
to the one field it sets."""

import pytest

from autopilot.core.failsafe import Failsafes, GcsAction
from autopilot.core.parameters import apply_parameter, declare, field_of
from autopilot.mavlink.onboard import Onboard
from auvlink.vehicle import load_vehicle


def test_declare_refuses_bad_declarations():
    with pytest.raises(ValueError, match="1..16"):
        declare("A_NAME_LONGER_THAN_16", 1.0, 0.0, 2.0, "s", "too long", field="p")
    with pytest.raises(ValueError, match=r"not in \[0.0, 2.0\]"):
        declare("P", 3.0, 0.0, 2.0, "s", "default out of range", field="p")
    with pytest.raises(ValueError, match="integer default"):
        declare("P", 0.5, 0, 2, "", "half an integer", integer=True, field="p")
    with pytest.raises(ValueError, match="one line"):
        declare("P", 1.0, 0.0, 2.0, "s", "", field="p")
    with pytest.raises(ValueError, match="not finite"):
        declare("P", 1.0, 0.0, float("inf"), "s", "unbounded", field="p")


def test_every_parameter_of_the_vehicle_says_what_it_does():
    specs = Onboard.build(load_vehicle("auv")).params.specs
    for spec in specs:
        assert spec.description and "\n" not in spec.description, spec.name
        assert spec.min <= spec.default <= spec.max, spec.name
    assert {s.units for s in specs if s.name.endswith("_WC")} == {"rad/s"}
    assert {s.units for s in specs if s.name.startswith("FS_") and "TIMEOUT" in s.name} == {"s"}


def owners_by_name():
    """Every owner of the vehicle's parameters, as the parameter service gathers them."""
    params = Onboard.build(load_vehicle("auv")).params
    return params, params.owners


def takes(spec, value) -> bool:
    try:
        spec.field_value(value)
    except ValueError:
        return False
    return True


def _nearest_first(spec):
    """The whole numbers in the declared range other than the default, nearest first (the
    lower of two at the same distance first): a 24-bit device id's range is not listed."""
    low, high, default = int(spec.min), int(spec.max), int(spec.default)
    for distance in range(1, high - low + 1):
        for v in (default - distance, default + distance):
            if low <= v <= high:
                yield v


def other_valid_value(spec):
    """A value within the declared range that is not the default, and that its converter takes
    (an enum may have holes: ArduSub's button functions the vehicle lacks)."""
    if spec.integer:
        return next(v for v in _nearest_first(spec) if takes(spec, v))
    if spec.default < spec.max:
        return spec.default + 0.1 * (spec.max - spec.default)
    return spec.default - 0.1 * (spec.default - spec.min)


def test_every_parameter_sets_the_field_its_declaration_names():
    """A value set through the service lands in its own field, and in no other field."""
    params, owners = owners_by_name()
    for spec in params.specs:
        if spec.min == spec.max:
            continue  # what the vehicle is: one value, any other refused (their own tests)
        owner = owners[spec.name]
        siblings = [s for s in owner.parameters() if s.name != spec.name]
        before = {s.name: field_of(owner, s.name) for s in siblings}
        stored = params.set(spec.name, other_valid_value(spec))
        assert stored != spec.default, spec.name
        assert field_of(owner, spec.name) == spec.field_value(stored), spec.name
        assert field_of(owner, spec.name) != spec.field_value(spec.default), spec.name
        assert {s.name: field_of(owner, s.name) for s in siblings} == before, spec.name
        params.set(spec.name, spec.default)


def test_an_undeclared_name_is_refused_and_changes_nothing():
    """No name falls through to another parameter's field."""
    _, owners = owners_by_name()
    for owner in {id(o): o for o in owners.values()}.values():
        before = {s.name: field_of(owner, s.name) for s in owner.parameters()}
        with pytest.raises(ValueError, match="has no parameter 'NOT_DECLARED'"):
            apply_parameter(owner, "NOT_DECLARED", 1.0)
        assert {s.name: field_of(owner, s.name) for s in owner.parameters()} == before


def test_a_value_the_converter_refuses_changes_nothing():
    fs = Failsafes()
    with pytest.raises(ValueError, match="FS_GCS_ENABLE: 7"):
        apply_parameter(fs, "FS_GCS_ENABLE", 7)
    assert fs.gcs_action is GcsAction.WARN


def test_a_declaration_names_the_field_it_sets():
    with pytest.raises(ValueError, match="field"):
        declare("P", 1.0, 0.0, 2.0, "s", "no field", field="")
    with pytest.raises(ValueError, match="field"):
        declare("P", 1.0, 0.0, 2.0, "s", "a field that is no name", field="a.2b")
