"""Thruster failure detection: the fit on synthetic signatures, then the real model in process.

The synthetic tests feed the monitor what the observers would report in steady flight: a
constant command, and a disturbance that steps. The closed-loop tests fly the bundled vehicle
(sitl/dynamics.py) with the controller the autopilot runs, through sitl.closed_loop.
"""

import math

import numpy as np
import pytest

from autopilot.core.allocation import ThrustAllocator
from autopilot.core.controller import make_controller, thruster_geometry
from autopilot.core.guidance import Guidance
from autopilot.core.mission import (
    ChangeSpeed,
    Mission,
    MissionLimits,
    Waypoint,
    interpret,
)
from autopilot.core.thruster_monitor import MonitorSettings, ThrusterMonitor
from autopilot.core.trajectory import HoldPose, PaperSpiral, ReferenceSample
from auvlink.geo import DEFAULT_LAT, DEFAULT_LON, GeoOrigin
from auvlink.mavlink.spiral import paper_spiral_mission
from auvlink.records import NavFix
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState
from sitl.events import CurrentGust, OceanCurrent, ThrusterFault, paper_robustness
from sitl.scenario import load_scenario

AUV = load_vehicle("auv")
GEOMETRY = thruster_geometry(AUV)
H = 0.01
HORIZONTAL = (0, 1, 2, 3)
SPIRAL = PaperSpiral()
SETTINGS = MonitorSettings()


# -- synthetic signatures ------------------------------------------------------------------


def steady_flight(force, fault=None, k=1.0, t_fault=20.0, duration=30.0, extra=None, ref=None):
    """Feed the monitor a steady flight producing body force ``force``; from ``t_fault`` on,
    thruster ``fault`` loses ``k`` of its thrust (the disturbance moves by -k B_i u_i, and the
    loops make up for it through the allocation, as they do) or ``extra`` (a disturbance step)
    adds to the disturbance. Returns the monitor and the first conviction, if any."""
    monitor = ThrusterMonitor(GEOMETRY, H)
    alloc = ThrustAllocator(GEOMETRY)
    base = np.array([-f for f in force])  # in steady flight the force balances the disturbance

    def flight(after_fault: bool) -> tuple[tuple, tuple]:
        """(thrust, disturbance) before or after t_fault: each is steady, so worked out once."""
        d = base.copy()
        if after_fault and extra is not None:
            d = d + np.asarray(extra)
        thrust = alloc.allocate(tuple(-d)).thrust
        if after_fault and fault is not None:
            # the loops settle where the produced force balances d: solve for the command
            lost = np.zeros(4)
            for _ in range(50):
                thrust = alloc.allocate(tuple(-d - lost)).thrust
                lost = -k * np.asarray(GEOMETRY[fault].column) * thrust[fault]
            d = d + lost
        return thrust, tuple(d)

    steady = {False: flight(False), True: flight(True)}
    for n in range(int(duration / H)):
        t = n * H
        thrust, d = steady[t >= t_fault]
        failure = monitor.update(t, thrust, d, 0.0, ref)
        if failure is not None:
            return monitor, failure
    return monitor, None


def test_only_the_horizontal_thrusters_can_be_told_apart_and_are_watched():
    monitor = ThrusterMonitor(GEOMETRY, H)
    assert monitor.watched == [True] * 4 + [False] * 4  # the vertical columns are identical


@pytest.mark.parametrize("index", HORIZONTAL)
@pytest.mark.parametrize("force", [(170.0, 0.0, 0.0, 0.0), (-40.0, 60.0, 300.0, 15.0)])
def test_a_dead_thruster_is_convicted_by_its_own_signature(index, force):
    monitor, failure = steady_flight(force, fault=index)
    assert failure is not None and failure.index == index
    delay = failure.t - 20.0
    assert SETTINGS.window <= delay <= SETTINGS.window + SETTINGS.hold + 1.0
    assert failure.k == pytest.approx(1.0, abs=0.15)
    assert failure.explained > 0.95
    assert monitor.failed[index]
    assert sum(monitor.watched) == 0  # without one, the other three are all indispensable


@pytest.mark.parametrize("angle_deg", range(0, 360, 30))
@pytest.mark.parametrize("size", [20.0, 150.0])
def test_a_current_or_a_pure_moment_never_looks_like_a_thruster(angle_deg, size):
    """A force through the centre (a current) or a pure yaw moment explains at most half of
    any thruster's signature, however the loops then share the thrust."""
    a = math.radians(angle_deg)
    current = (size * math.cos(a), size * math.sin(a), 0.0, 0.0)
    for extra in (current, (0.0, 0.0, 0.0, size / 3.0)):
        monitor, failure = steady_flight((30.0, 10.0, 0.0, 0.0), extra=extra, duration=25.0)
        assert failure is None
        fits = [f for f in monitor.fits if f is not None]
        assert fits and max(f.explained for f in fits) <= 0.5 + 1e-6


def test_a_heave_disturbance_is_no_thruster_failure():
    _, failure = steady_flight((100.0, 0.0, 300.0, 0.0), extra=(0.0, 0.0, -150.0, 0.0))
    assert failure is None


def test_a_weakened_thruster_is_left_to_the_observer():
    monitor, failure = steady_flight((170.0, 0.0, 0.0, 0.0), fault=0, k=0.5, duration=30.0)
    assert failure is None
    monitor, _ = steady_flight((170.0, 0.0, 0.0, 0.0), fault=0, k=0.5, duration=23.0)
    fit = monitor.fits[0]  # when a dead one would have been convicted
    assert fit.k == pytest.approx(0.5, abs=0.1) and fit.explained > 0.95  # seen, not convicted


def test_no_verdict_during_a_planned_turn():
    turning = ReferenceSample(0.0, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.1))
    _, failure = steady_flight((170.0, 0.0, 0.0, 0.0), fault=1, ref=turning)
    assert failure is None
    cruising = ReferenceSample(0.0, (0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
    assert steady_flight((170.0, 0.0, 0.0, 0.0), fault=1, ref=cruising)[1] is not None


def test_a_barely_used_thruster_is_not_convicted_on_a_perfect_fit():
    """Below 5 N of command a loss is too small to act on, however well it fits."""
    monitor, failure = steady_flight((2.0, 0.0, 0.0, 0.0), fault=0)
    assert failure is None
    fit = monitor.fits[0]
    assert fit.explained > 0.9 and fit.thrust_rms < SETTINGS.min_thrust


def test_clear_watches_every_thruster_again():
    monitor, failure = steady_flight((170.0, 0.0, 0.0, 0.0), fault=2)
    assert failure is not None
    monitor.clear()
    assert monitor.failed == [False] * 8
    assert monitor.watched == [True] * 4 + [False] * 4


def test_the_monitor_costs_one_call_on_most_ticks():
    monitor = ThrusterMonitor(GEOMETRY, H)
    due = [monitor.due() for _ in range(100)]
    assert sum(due) == round(100 * H / SETTINGS.period)


# -- the controller: dropping, reporting, clearing -----------------------------------------


def test_a_pid_controller_has_no_monitor():
    assert make_controller(AUV, "pid").monitor is None
    assert make_controller(AUV, detect_failures=False).monitor is None


# -- the real model in process ---------------------------------------------------------------


def _spiral_start() -> VehicleState:
    p = SPIRAL.sample(0.0).pos
    return VehicleState(0.0, p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0, 0.0)


def _leg(events, detect=True, duration=82.0, controller=None):
    """A 75 m leg north at 1 m/s (~60 N per horizontal thruster), as the process test flies."""
    mission = Mission((ChangeSpeed(0, 1.0), Waypoint(1, (75.0, 0.0, 2.0), 0.0, 1.0)))
    guidance = Guidance(mission, (0.0, 0.0, 2.0, 0.0), MissionLimits.for_vehicle(AUV))
    start = VehicleState(0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    c = controller or make_controller(AUV, detect_failures=detect)
    return run_closed_loop(AUV, c, guidance, duration, start, events)


def _distance(log, t0):
    e = np.linalg.norm(log.tracking_error()[:, :3], axis=1)
    return e[log.t >= t0]


@pytest.mark.parametrize("index", [0, 2])
def test_a_dead_thruster_on_a_fast_leg_is_found_and_tracking_recovers(index):
    controller = make_controller(AUV)
    found = _leg([ThrusterFault(60.0, index, 0.0)], controller=controller)
    kept = _leg([ThrusterFault(60.0, index, 0.0)], detect=False)
    assert [f.index for f in found.thruster_failures] == [index]
    delay = found.thruster_failures[0].t - 60.0
    assert delay < 3.5
    after = found.thruster_failures[0].t + 5.0
    assert kept.thruster_failures == []
    # measured: 0.65 m at most after the failure with detection, 3.2 m without (index 0)
    assert np.max(_distance(found, 60.0)) < 1.0
    assert np.sqrt(np.mean(_distance(found, after) ** 2)) < 0.25 * np.sqrt(
        np.mean(_distance(kept, after) ** 2)
    )
    # the allocation flies without it; the shell hears of it once; a re-arm restores it
    assert not controller.allocator.healthy[index]
    assert np.all(found.thrust[found.t > found.thruster_failures[0].t + 0.1, index] == 0.0)
    assert [f.index for f in controller.pop_failures()] == [index]
    assert controller.pop_failures() == []
    fix = NavFix(90.0, 75.0, 0.0, 2.0, 0.0)
    controller.observe(fix)  # disarmed: the watch restarts, the conviction stays
    assert controller.failed_thrusters == (index,)
    controller.clear_failures()
    assert controller.failed_thrusters == () and controller.allocator.healthy == [True] * 8
    assert controller.monitor.watched == [True] * 4 + [False] * 4


def test_the_bundled_scenario_on_the_spiral_is_found_within_seconds():
    log = run_closed_loop(
        AUV, make_controller(AUV), SPIRAL, 70.0, _spiral_start(), load_scenario("thruster-failure")
    )
    assert [f.index for f in log.thruster_failures] == [0]  # front-right
    assert 60.0 < log.thruster_failures[0].t < 63.5
    assert np.max(np.abs(log.thrust[log.t > log.thruster_failures[0].t + 0.1, 0])) == 0.0


def test_a_weakened_thruster_is_not_dropped_and_the_observer_compensates_it():
    """Documented: efficiency 0.5 fits k ~ 0.5 on a steady leg, below the 0.65 to convict."""
    log = _leg([ThrusterFault(60.0, 0, 0.5)])
    assert log.thruster_failures == []
    assert np.max(_distance(log, 60.0)) < 0.05  # measured 0.022 m


GUSTS = [
    CurrentGust(15.0 + 12.0 * j, 2.0 + 3.0 * (j % 3), 0.5 * math.cos(j), 0.5 * math.sin(j))
    for j in range(10)
]


@pytest.mark.parametrize(
    ("name", "plant", "events", "duration"),
    [
        ("spiral", AUV, [], 120.0),
        ("spiral, no thrust limits", AUV.unlimited(), [], 60.0),
        ("current 0.3 m/s from the east", AUV, [OceanCurrent(0.0, 0.0, -0.3)], 120.0),
        ("current 0.3 m/s north-east", AUV, [OceanCurrent(0.0, 0.212, 0.212)], 120.0),
        ("gusts of 0.5 m/s", AUV, GUSTS, 140.0),
        ("robustness set", AUV, paper_robustness(step_time=20.0, noise_time=70.0), 120.0),
    ],
)
def test_no_false_alarm_on_the_spiral(name, plant, events, duration):
    log = run_closed_loop(
        plant, make_controller(plant), SPIRAL, duration, _spiral_start(), events, seed=3
    )
    assert log.thruster_failures == [], name
    if name == "robustness set":
        assert np.max(np.abs(log.tracking_error()[:, 2])) > 14.0  # the 15 m step happened


@pytest.mark.parametrize(("speed", "towards_deg"), [(0.2, 90), (0.2, 135), (0.2, 180), (0.3, 180)])
def test_no_false_alarm_on_the_spiral_mission_across_a_current(speed, towards_deg):
    """`groundstation spiral`'s mission from the surface: its first leg starts across the
    current, whose drag and Munk moment change together with the speed. With no verdict
    until 1.5 s after the manoeuvre a healthy thruster was convicted 8-16 s in (process
    review); FAULT_SETTLE waits for the baseline."""
    limits = MissionLimits.for_vehicle(AUV)
    origin = GeoOrigin(DEFAULT_LAT, DEFAULT_LON)
    mission = interpret(paper_spiral_mission(depth=40.0), origin, limits)
    a = math.radians(towards_deg)
    north, east = speed * math.cos(a), speed * math.sin(a)
    start = VehicleState(0.0, 0.0, 0.0, 0.0, 0.0, north, east, 0.0, 0.0)  # drifting, disarmed
    guidance = Guidance(mission, (0.0, 0.0, 0.0, 0.0), limits)
    current = [OceanCurrent(0.0, north, east)]
    log = run_closed_loop(AUV, make_controller(AUV), guidance, 40.0, start, current)
    assert log.thruster_failures == []


def test_no_false_alarm_under_thrust_saturation():
    p = SPIRAL.sample(0.0).pos
    start = VehicleState(0.0, p[0] - 1.0, p[1] - 1.0, p[2], 0.0, 0.0, 0.0, 0.0, 0.0)
    log = run_closed_loop(AUV, make_controller(AUV), SPIRAL, 30.0, start)
    assert log.saturated.sum() > 100  # 1 s of it
    assert log.thruster_failures == []


def test_no_false_alarm_holding_station_in_a_current_with_gusts():
    start = VehicleState(0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    events = [OceanCurrent(0.0, 0.2, 0.1), *GUSTS]
    log = run_closed_loop(AUV, make_controller(AUV), HoldPose((0, 0, 2, 0)), 140.0, start, events)
    assert log.thruster_failures == []
