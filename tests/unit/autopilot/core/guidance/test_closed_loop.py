"""Closed-loop runs on the bundled vehicle (thrust limits on, no noise): how closely the vehicle
flies the paths guidance plans."""

from __future__ import annotations

import math

import numpy as np

from autopilot.core.controller import make_controller
from autopilot.core.guidance.executor import Guidance
from autopilot.core.guidance.reports import ReportKind
from autopilot.core.mission.items import (
    ChangeSpeed,
    ConditionYaw,
    LoiterTurns,
    Mission,
    Waypoint,
)
from autopilot.core.mission.limits import MissionLimits
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState
from tests.unit.autopilot.core.guidance.flights import (
    DEG,
    wrapped,
)

VEHICLE = load_vehicle("auv")


def fly_closed_loop(mission: Mission, start: tuple[float, float, float, float], duration: float):
    guidance = Guidance(mission, start, MissionLimits.for_vehicle(VEHICLE))
    initial = VehicleState(0.0, *start, 0.0, 0.0, 0.0, 0.0)
    log = run_closed_loop(VEHICLE, make_controller(VEHICLE), guidance, duration, initial)
    return log, guidance.pop_reports(), guidance


def distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    u = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - a - np.outer(u, ab), axis=1)


def test_closed_loop_waypoints_are_flown_within_20_cm_and_reached():
    waypoints = [
        Waypoint(1, (10.0, 0.0, 2.0), 1.0, 0.3),
        Waypoint(2, (10.0, 10.0, 5.0), 0.0, 0.3),
        Waypoint(3, (0.0, 10.0, 5.0), 0.0, 0.3, yaw=-90.0 * DEG),
        Waypoint(4, (0.0, 0.0, 1.0), 0.0, 0.3),
    ]
    mission = Mission((ChangeSpeed(0, 0.8), *waypoints))
    log, events, guidance = fly_closed_loop(mission, (0.0, 0.0, 0.0, 0.0), 120.0)
    assert guidance.finished
    started = {e.seq: e.t for e in events if e.kind is ReportKind.ITEM_STARTED}
    reached = {e.seq: e.t for e in events if e.kind is ReportKind.ITEM_REACHED}
    previous = np.zeros(3)
    worst = 0.0
    for wp in waypoints:
        target = np.array(wp.position)
        leg = (log.t >= started[wp.seq]) & (log.t <= reached[wp.seq])
        worst = max(worst, distance_to_segment(log.truth[leg, :3], previous, target).max())
        at_reach = np.searchsorted(log.t, reached[wp.seq])
        assert np.linalg.norm(log.truth[at_reach, :3] - target) <= wp.acceptance_radius
        previous = target
    assert worst < 0.2, f"cross-track error {worst:.3f} m"


def test_closed_loop_helix_within_5_cm_and_heading_within_1_degree():
    centre, radius, turns, end_depth, heading = np.array([0.0, 0.0]), 6.0, 1.0, 12.0, 30.0 * DEG
    mission = Mission(
        (
            ChangeSpeed(0, 0.6),
            ConditionYaw(1, heading),
            LoiterTurns(2, tuple(centre), turns, radius, end_depth),
        )
    )
    start = (2.0, 1.0, 3.0, 0.0)
    log, _, guidance = fly_closed_loop(mission, start, 90.0)
    assert guidance.finished
    ref_rho = np.hypot(*(log.reference[:, :2] - centre).T)
    helix = np.arange(len(log.t)) >= np.argmax(np.abs(ref_rho - radius) < 1e-9)
    rel = log.truth[helix, :2] - centre
    bearing = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    start_bearing, start_depth = math.atan2(start[1], start[0]), start[2]
    path_depth = start_depth + (bearing - start_bearing) / (2 * np.pi * turns) * (
        end_depth - start_depth
    )
    path_depth = np.clip(path_depth, start_depth, end_depth)
    radial = np.hypot(rel[:, 0], rel[:, 1]) - radius
    cross_track = np.hypot(radial, log.truth[helix, 2] - path_depth)
    assert cross_track.max() < 0.05, f"helix cross-track error {cross_track.max():.4f} m"
    settled = np.abs(wrapped(log.reference[:, 3] - heading)) < 1e-12
    heading_error = np.abs(wrapped(log.truth[settled, 3] - heading))
    assert settled.sum() > 1000
    assert heading_error.max() < 1.0 * DEG, f"heading error {heading_error.max() / DEG:.3f} deg"
