"""tools/scenario_table on the real processes: a short scenario flown and reviewed from its log,
the nothing-lost check on that run's own counts, and the thrust-limit bound."""

import math
from dataclasses import replace

from auvlink.vehicle import Damping, load_vehicle
from groundstation.logreview.reader import read_log
from sitl.scenario import load_scenario
from tools.scenario_table import (
    heave_recovery_bound,
    logged_counts,
    lost_messages,
    plant_at,
    review_log,
    run_case,
    spiral_depth,
    table_scenarios,
)


def test_a_short_current_run_is_reviewed_from_its_log_and_loses_nothing(tmp_path):
    review = run_case("current-0.3", "ladrc", tmp_path, margin=20.0)
    assert review.completed, review.problems
    assert review.problems == []
    # about 24 s to the spiral's start, 20 m of descent, the stop: a real lockstep flight
    assert 40.0 < review.duration_s < 90.0
    assert review.published["nav/estimate"] > 4000
    assert review.lost == []
    for axis in ("x", "y", "z", "psi"):
        assert 0.0 < review.rms[axis] <= review.max[axis], axis
    for axis in ("x", "y", "z"):  # a steady 0.3 m/s current: LADRC stays within 5 cm
        assert review.max[axis] < 0.05, axis
        assert review.recovery[axis] == 0.0, axis
    assert 0.0 < review.recovery["psi"] < 20.0  # the turn to the mission's 60 degrees
    # the 20 m descent starts about 24 s after arming; its slow-down ends the steady part
    assert 40.0 < review.descent_end_t - review.armed_t < review.duration_s
    assert review.event == "OceanCurrent at 0 s"

    # The same real counts, against a log cut short: what the cut took is named per topic.
    data = review.log.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    scenario = load_scenario("current-0.3")
    short = review_log(cut, scenario, "ladrc", review.published)
    assert short.lost, "a log with half the file gone must not pass"
    assert {topic for topic, _, _ in short.lost} >= {"sim/truth", "nav/estimate"}
    assert all(logged < published for _, published, logged in short.lost)

    # ... and against counts that miss a topic the log holds: an extra message fails too.
    logged = logged_counts(read_log(review.log))
    without_truth = {k: v for k, v in review.published.items() if k != "sim/truth"}
    assert lost_messages(without_truth, logged) == [("sim/truth", 0, logged["sim/truth"])]
    one_more = review.published | {"status": review.published["status"] + 1}
    assert lost_messages(one_more, logged) == [
        ("status", review.published["status"] + 1, review.published["status"])
    ]


def test_the_table_covers_every_bundled_scenario_long_enough_for_its_events():
    names = table_scenarios()
    assert {"paper-robustness", "current-0.3", "thruster-failure", "lossy-link"} <= set(names)
    assert "example" not in names
    assert spiral_depth(load_scenario("paper-robustness")) == 650.0  # past the 500 s noise
    assert spiral_depth(load_scenario("thruster-failure")) == 210.0


def test_the_thrust_bound_is_the_bang_bang_time_and_drag_and_mass_lengthen_it():
    auv = load_vehicle("auv")
    no_drag = replace(auv, d33=Damping(0.0, 0.0))
    a = 600.0 / auv.m33  # four vertical thrusters of 150 N
    double_integrator = 2 * math.sqrt(15 / a)
    bound = heave_recovery_bound(no_drag, 15.0, 0.0, 0.0)
    assert math.isclose(bound, double_integrator, rel_tol=1e-3)
    plant = plant_at(load_scenario("paper-robustness"), 300.0, auv)
    assert plant.m33 == 1.2 * auv.m33
    bound = heave_recovery_bound(plant, 15.0, 1.0, 0.05)
    assert double_integrator < bound < 30.0
