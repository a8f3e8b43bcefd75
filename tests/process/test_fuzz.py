"""Hostile datagrams at running processes mid-mission (tools/fuzz_stack.py, bounded): both
survive, the mission completes, every rejection is counted and none was by luck. The same
inputs, generated, at the parser and the services in process: tests/unit (test_endpoint,
test_mission_service, test_param_service)."""

from tests.support.missions import survey_with_helix
from tests.support.text import number
from tools.fuzz_stack import fuzz_during_mission


def test_processes_fly_a_mission_through_hostile_datagrams(stack, tmp_path):
    sim = stack.sitl("--lockstep")
    autopilot = stack.autopilot()
    mission = tmp_path / "survey.plan"
    survey_with_helix(mission)
    fuzz_during_mission(stack, mission, count=3000)
    assert sim.alive() and autopilot.alive()
    assert autopilot.stop() == 0 and sim.stop() == 0
    ap_out, sim_out = autopilot.output(), sim.output()
    assert number(ap_out, "bad datagrams sim") == 0  # the simulator's link was not fuzzed...
    assert number(ap_out, "gcs") > 500 and number(sim_out, "bad datagrams") > 500  # ...these
    assert number(ap_out, "failed messages") == 0  # each refused by a check, none by luck
    assert number(ap_out, "refused commands") > 50
