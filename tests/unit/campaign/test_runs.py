"""Runs in process: results, refusals, determinism, and scenario files sitl can fly again."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import pytest

from autopilot.core.thruster_monitor import ThrusterFailure
from auvlink.vehicle import load_vehicle
from campaign.metrics import METRIC_NAMES, _convictions
from campaign.runs import build_cases, fly_case, gains_for, reference_case, reference_digest
from campaign.sampling import draws
from campaign.spec import parse_spec
from sitl.events import Displacement, OceanCurrent
from sitl.scenario import load_scenario, parse_scenario

SPEC = """\
name = "unit"
seed = 4
draws = 2
duration = 8.0

[initial]
dx = { uniform = [0.2, 0.5] }

[[event]]
at = 3.0
type = "current"
east = { uniform = [-0.2, 0.2] }

[gains.all]
wc = [2.0, 400.0]
"""


@pytest.fixture(scope="module")
def cases():
    spec = parse_spec(SPEC, "unit.toml")
    return build_cases(spec, draws(spec))


def test_a_run_flies_and_gives_every_metric(cases):
    result = fly_case(cases[0])
    assert result["status"] == "ok", result
    assert set(result["metrics"]) == set(METRIC_NAMES)
    m = result["metrics"]
    assert m["event_t"] == 3.0  # the current at 3 s is the latest disturbance
    assert 0.2 <= m["max_x"] <= 0.6  # the displacement at arming
    assert result["cpu_s"] > 0 and result["digest"]


def test_the_same_case_flies_the_same_numbers_and_another_seed_does_not(cases):
    a, b = fly_case(cases[0]), fly_case(cases[0])
    assert a["digest"] == b["digest"]
    assert a["metrics"] == b["metrics"]
    other = fly_case(
        dataclasses.replace(
            cases[0],
            seed=cases[0].seed + 1,
            scenario=cases[0].scenario.replace("[[event]]", "[[event]]\n", 1),
        )
    )
    assert other["seed"] != a["seed"]


def test_paired_controllers_fly_the_same_draw_and_seed(cases):
    ladrc = next(c for c in cases if c.controller == "ladrc" and c.draw == 1 and c.point == 0)
    pid = next(c for c in cases if c.controller == "pid" and c.draw == 1 and c.point == 0)
    assert (ladrc.seed, ladrc.scenario) == (pid.seed, pid.scenario)
    assert fly_case(ladrc)["digest"] != fly_case(pid)["digest"]


def test_gains_the_controller_refuses_are_a_result_not_an_exception(cases):
    refused = next(c for c in cases if c.point == 1)
    result = fly_case(refused)
    assert result["status"] == "refused"
    assert "wc=400" in result["reason"] and "unstable" in result["reason"]
    assert "metrics" not in result


def test_a_draw_that_makes_no_valid_event_is_invalid(cases):
    bad = dataclasses.replace(
        cases[0], scenario='[[event]]\nat = 1.0\ntype = "nav-noise"\nx = -1.0\n'
    )
    result = fly_case(bad)
    assert result["status"] == "invalid" and "field x" in result["reason"]


def test_the_scenario_file_is_what_sitl_flies(cases, tmp_path):
    path = tmp_path / "d0.toml"
    path.write_text(cases[0].scenario)
    scenario = load_scenario(path, load_vehicle("auv"))
    assert scenario.time_base == "armed"
    kinds = [type(e) for e in scenario.events]
    assert kinds == [Displacement, OceanCurrent]
    assert f"--seed {cases[0].seed}" in cases[0].scenario
    assert parse_scenario(cases[0].scenario).events == scenario.events


def test_gain_points_replace_the_nominal_gains():
    vehicle = load_vehicle("auv")
    nominal = gains_for(vehicle, ())
    g = gains_for(vehicle, (("all", "wc", 3.0), ("z", "wc", 1.5), ("x", "b0_scale", 2.0)))
    assert [g[a].wc for a in ("x", "y", "z", "psi")] == [3.0, 3.0, 1.5, 3.0]
    assert g["x"].b0 == pytest.approx(2.0 * nominal["x"].b0)
    assert g["y"].b0 == nominal["y"].b0 and g["x"].w0 == nominal["x"].w0


def test_convictions_delay_and_false_ones():
    scenario = parse_scenario('[[event]]\nat = 10.0\ntype = "thruster-fault"\nthruster = 2\n')
    names = ("a", "b", "c", "d")
    log = SimpleNamespace(
        thruster_failures=[ThrusterFailure(0, 4.0, 1.0, 0.9), ThrusterFailure(2, 12.5, 1.0, 0.9)]
    )
    out = _convictions(log, scenario, names)
    assert out == {"convicted": "a+c", "false_convictions": 1, "detection_delay_s": 2.5}


def test_the_reference_run_is_deterministic_in_this_process():
    assert reference_digest() == reference_digest()
    assert fly_case(reference_case())["digest"] == reference_digest()
