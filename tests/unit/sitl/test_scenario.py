"""Scenario files: the bundled ones load, and every mistake is named by line, event and field."""

import math
import re
from importlib import resources

import pytest

from auvlink.vehicle import load_vehicle
from sitl import events as ev
from sitl.events import paper_robustness
from sitl.link_impairment import LinkSettings
from sitl.scenario import (
    EVENT_TYPES,
    ScenarioError,
    bundled_scenarios,
    load_scenario,
    parse_scenario,
)

AUV = load_vehicle("auv")


@pytest.mark.parametrize("name", bundled_scenarios())
def test_every_bundled_scenario_loads_with_and_without_the_vehicle(name):
    s = load_scenario(name, AUV)
    assert s.name == name
    assert s.description
    assert s.time_base == "armed"
    assert s.events
    assert [e.t for e in s.events] == sorted(e.t for e in s.events)
    assert load_scenario(name) == s


def test_the_required_scenarios_are_bundled():
    assert {"paper-robustness", "current-0.3", "thruster-failure", "lossy-link"} <= set(
        bundled_scenarios()
    )


def test_paper_robustness_from_toml_equals_the_built_in_events():
    assert load_scenario("paper-robustness").events == tuple(paper_robustness())


def test_the_other_bundled_scenarios_say_what_they_promise():
    assert load_scenario("current-0.3").events == (ev.OceanCurrent(0.0, east=-0.3),)
    (fault,) = load_scenario("thruster-failure", AUV).events
    assert fault.efficiency == 0.0
    assert not AUV.thrusters[fault.index_in([t.name for t in AUV.thrusters])].vertical
    assert load_scenario("lossy-link").events == (ev.LinkFault(0.0, LinkSettings(loss=0.2)),)


def test_the_example_shows_every_event_type():
    example = load_scenario("example", AUV)
    classes = set(ev.InstantEvent.__args__) | set(ev.LastingEvent.__args__)
    assert {type(e) for e in example.events} == classes
    text = (resources.files("sitl") / "scenarios" / "example.toml").read_text()
    assert set(re.findall(r'^type = "([^"]+)"', text, re.M)) == set(EVENT_TYPES)


def test_load_by_path_and_unknown_names(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('[[event]]\nat = 1.0\ntype = "nav-dropout"\nduration = 2.0\n')
    s = load_scenario(path)
    assert (s.name, s.time_base, s.events) == ("mine", "armed", (ev.NavDropout(1.0, 2.0),))
    with pytest.raises(ScenarioError, match="not a bundled name .*paper-robustness"):
        load_scenario("no-such-scenario")


def test_events_are_sorted_by_time_keeping_the_file_order_of_ties():
    s = parse_scenario(
        'time_base = "simulation"\n'
        '[[event]]\nat = 5.0\ntype = "displacement"\ndz = 1.0\n'
        '[[event]]\nat = 1.0\ntype = "displacement"\ndz = 2.0\n'
        '[[event]]\nat = 5.0\ntype = "displacement"\ndz = 3.0\n'
    )
    assert s.time_base == "simulation"
    assert [e.dz for e in s.events] == [2.0, 1.0, 3.0]


def test_units_and_alternative_forms_convert():
    s = parse_scenario(
        '[[event]]\nat = 0\ntype = "current"\nspeed = 0.3\ntowards_deg = 270\ndown = 0.1\n'
        '[[event]]\nat = 1\ntype = "displacement"\ndpsi_deg = 90\n'
        '[[event]]\nat = 2\ntype = "current-sinusoid"\neast = 0.1\nperiod = 60\n'
        '[[event]]\nat = 3\ntype = "parameters"\nscale = { d33 = 1.1, m11 = 1.2 }\n'
        '[[event]]\nat = 4\ntype = "thruster-fault"\nthruster = 2\nefficiency = 0.5\n'
    )
    current, turn, wave, scale, fault = s.events
    assert current.north == pytest.approx(0.0, abs=1e-12)
    assert (current.east, current.down) == (pytest.approx(-0.3), 0.1)
    assert turn.dpsi == pytest.approx(math.pi / 2)
    assert wave.amplitude == (0.0, 0.1, 0.0) and wave.period == (60.0, 60.0, 60.0)
    assert scale.factors == (("m11", 1.2), ("d33", 1.1))
    assert fault == ev.ThrusterFault(4.0, 2, 0.5)


HEAD = 'name = "t"\n\n[[event]]\nat = 0.0\ntype = "current"\nnorth = 0.1\n\n'
"""Lines 1-7; the second event's [[event]] header is line 8, its first field line 9."""


def _second_event(*lines: str) -> str:
    return HEAD + "[[event]]\n" + "\n".join(lines) + "\n"


MISTAKES = [
    # (lines of the second event, line named, field named, words in the message)
    (["at = 1.0", 'type = "tide"'], 10, "type", "unknown event type 'tide'"),
    (["at = 1.0", "dz = 1.0"], 8, "type", "missing"),
    (['type = "displacement"', "dz = 1.0"], 8, "at", "missing"),
    (["at = -1.0", 'type = "displacement"'], 9, "at", "at least 0"),
    (['at = "10 s"', 'type = "displacement"'], 9, "at", "must be a number"),
    (["at = 1", 'type = "current"', "speeed = 0.3"], 11, "speeed", "not a field of a current"),
    (["at = 1", 'type = "displacement"', "dz = true"], 11, "dz", "must be a number"),
    (["at = 1", 'type = "displacement"', "dz = inf"], 11, "dz", "finite"),
    (["at = 1", 'type = "nav-noise"', "x = 0.02", "y = -0.1"], 12, "y", "at least 0"),
    (["at = 1", 'type = "nav-noise"', "psi_deg = -1"], 11, "psi_deg", "at least 0"),
    (
        ["at = 1", 'type = "thruster-fault"', "thruster = 0", "efficiency = 1.5"],
        12,
        "efficiency",
        "in 0..1",
    ),
    (
        ["at = 1", 'type = "thruster-fault"', "efficiency = -0.1", "thruster = 1"],
        11,
        "efficiency",
        "in 0..1",
    ),
    (
        ["at = 1", 'type = "thruster-fault"', 'thruster = "stern"'],
        11,
        "thruster",
        "no thruster 'stern' (the vehicle has front-right",
    ),
    (["at = 1", 'type = "thruster-fault"', "thruster = 8"], 11, "thruster", "0..7"),
    (["at = 1", 'type = "thruster-fault"', "thruster = -1"], 11, "thruster", "index from 0"),
    (["at = 1", 'type = "thruster-fault"', "thruster = true"], 11, "thruster", "name or an"),
    (["at = 1", 'type = "thruster-fault"'], 8, "thruster", "missing"),
    (["at = 1", 'type = "link"', "loss = 1.2"], 11, "loss", "in 0..1"),
    (["at = 1", 'type = "link"', "reorder = -0.5"], 11, "reorder", "in 0..1"),
    (["at = 1", 'type = "link"', "duplicate = 2"], 11, "duplicate", "in 0..1"),
    (["at = 1", 'type = "link"', "delay = -0.1"], 11, "delay", "at least 0"),
    (["at = 1", 'type = "link"', 'direction = "sideways"'], 11, "direction", "to-autopilot"),
    (["at = 1", 'type = "link"', "loss = 0.1", "duration = 0"], 12, "duration", "above 0"),
    (["at = 1", 'type = "nav-bias"', "x = 1", "duration = -5"], 12, "duration", "above 0"),
    (["at = 1", 'type = "nav-dropout"', "until = 5"], 11, "until", "not a field"),
    (["at = 1", 'type = "current-gust"', "east = 0.5"], 8, "duration", "missing"),
    (
        ["at = 1", 'type = "current"', "north = 0.1", "speed = 0.3", "towards_deg = 0"],
        11,
        "north",
        "not both",
    ),
    (["at = 1", 'type = "current"', "speed = 0.3"], 8, "towards_deg", "missing"),
    (["at = 1", 'type = "current"', "speed = -0.3", "towards_deg = 0"], 11, "speed", "at least 0"),
    (
        ["at = 1", 'type = "parameters"', "scale = { m55 = 1.2 }"],
        11,
        "scale.m55",
        "not a parameter",
    ),
    (["at = 1", 'type = "parameters"', "scale = { m11 = -1.2 }"], 11, "scale.m11", "above 0"),
    (["at = 1", 'type = "parameters"', "scale = 1.2"], 11, "scale", "table"),
    (
        ["at = 1", 'type = "parameters"', "", "[event.scale]", 'm11 = "x"'],
        12,
        "scale.m11",
        "must be a number",
    ),
    (["at = 1", 'type = "current-sinusoid"', "north = 0.1"], 8, "period", "missing"),
    (["at = 1", 'type = "current-sinusoid"', "north = 0.1", "period = 0"], 12, "period", "above 0"),
    (
        ["at = 1", 'type = "current-sinusoid"', "east = 0.1", "period = { north = 60 }"],
        12,
        "period.east",
        "missing for an axis",
    ),
    (
        ["at = 1", 'type = "current-sinusoid"', "east = 0.1", "period = { up = 60 }"],
        12,
        "period.up",
        "not an axis",
    ),
    (["at = 1", 'type = "dvl-lock-loss"', "duration = -1"], 11, "duration", "above 0"),
    (["at = 1", 'type = "compass-bias"'], 8, "x", "other than 0"),
    (["at = 1", 'type = "compass-bias"', "x = 5000"], 11, "x", "at most 2000"),
    (["at = 1", 'type = "gps-loss"', "depth = 1"], 11, "depth", "not a field of a gps-loss"),
    (["at = 1", 'type = "usbl-outliers"'], 8, "probability", "missing"),
    (["at = 1", 'type = "usbl-outliers"', "probability = 1.5"], 11, "probability", "in 0..1"),
    (["at = 1", 'type = "usbl-outliers"', "probability = 0.1", "size = 0"], 12, "size",
     "above 0"),
    (["at = 1", 'type = "usbl-dropout"', "duration = 0"], 11, "duration", "above 0"),
    (["at = 1", 'type = "imu-bias-drift"'], 8, "gyro_z_deg", "other than 0"),
    (["at = 1", 'type = "imu-bias-drift"', "gyro_z = 0.1"], 11, "gyro_z", "not a field"),
    (["at = 1", 'type = "imu-bias-drift"', 'accel_x = "x"'], 11, "accel_x", "a number"),
]  # fmt: skip


@pytest.mark.parametrize(("lines", "line", "field", "words"), MISTAKES)
def test_a_mistake_names_its_line_event_and_field(lines, line, field, words):
    with pytest.raises(ScenarioError) as err:
        parse_scenario(_second_event(*lines), "bad.toml", AUV)
    msg = str(err.value)
    assert msg.startswith(f"bad.toml:{line}: event 2"), msg
    assert f"field {field}:" in msg, msg
    assert words in msg, msg


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ('name = "t"\ntme_base = "armed"\n', 2, "field tme_base: unknown"),
        ('time_base = "boot"\n', 1, "field time_base: must be 'armed' or 'simulation'"),
        ("\nname = 3\n", 2, "field name: must be a non-empty string"),
        ('description = ["a"]\n', 1, "field description: must be a string"),
        ("[event]\nat = 1\n", 1, "events must be [[event]] tables"),
        ("\nseafloor_depth = -4\n", 2, "field seafloor_depth: must be above 0"),
        ('seafloor_depth = "deep"\n', 1, "field seafloor_depth: must be a number"),
    ],
)
def test_a_mistake_outside_the_events_names_its_line(text, line, words):
    with pytest.raises(ScenarioError) as err:
        parse_scenario(text, "bad.toml")
    assert str(err.value).startswith(f"bad.toml:{line}: {words}"), str(err.value)


def test_thruster_names_are_checked_only_against_a_vehicle():
    text = '[[event]]\nat = 1\ntype = "thruster-fault"\nthruster = "stern"\n'
    assert parse_scenario(text).events == (ev.ThrusterFault(1.0, "stern"),)
    with pytest.raises(ScenarioError, match=r"^<string>:4: event 1 \(thruster-fault\)"):
        parse_scenario(text, vehicle=AUV)


def test_events_given_inline_are_named_by_number_alone():
    with pytest.raises(ScenarioError, match=r"^x.toml: event 2 \(nav-bias\), field x:"):
        parse_scenario(
            'event = [{ at = 0, type = "nav-dropout" }, { at = 1, type = "nav-bias", x = "a" }]',
            "x.toml",
        )


def test_text_that_is_not_toml_is_refused_with_tomllibs_line():
    with pytest.raises(ScenarioError, match=r"bad.toml: not valid TOML: .*line 2"):
        parse_scenario('name = "t"\nat = = 1\n', "bad.toml")


def test_a_file_that_is_not_utf8_text_is_a_clear_error(tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(b'name = "t"\n\xff\xfe\x00 at = 1\n')
    with pytest.raises(ScenarioError, match=r"binary.toml: not a UTF-8 text file \(byte 11"):
        load_scenario(path)


def test_a_scenario_may_set_the_seafloor_and_the_nav_faults_parse_to_their_events():
    s = parse_scenario(
        "seafloor_depth = 35.0\n"
        '[[event]]\nat = 1\ntype = "imu-bias-drift"\ngyro_z_deg = 0.01\naccel_y = 0.002\n'
        '[[event]]\nat = 2\ntype = "compass-bias"\ny = -40\nduration = 5\n'
        '[[event]]\nat = 3\ntype = "usbl-outliers"\nprobability = 0.3\n'
    )
    assert s.seafloor_depth == 35.0
    drift, bias, outliers = s.events
    assert drift == ev.ImuBiasDrift(1.0, (0.0, 0.0, math.radians(0.01)), (0.0, 0.002, 0.0))
    assert bias == ev.CompassBias(2.0, 0.0, -40.0, 0.0, 5.0)
    assert outliers == ev.UsblOutliers(3.0, 0.3, None)
    assert parse_scenario("").seafloor_depth is None
