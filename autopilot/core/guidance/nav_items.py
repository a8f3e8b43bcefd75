"""Navigation items: one start and one verify function each, as ArduSub's commands_logic.cpp.

A start function plans the item's legs from where the last one ended (``here``) and names the
point it must reach; the executor then turns the heading onto the new legs. Every navigation
item is done the same way (``verify_arrival``): its reference has arrived, the fix is within
the acceptance radius, its hold time has passed and the heading has settled.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

from autopilot.core.geometry import Vec3
from autopilot.core.guidance.paths import HelixLeg, Path, StraightLeg, Traverse, at_rest
from autopilot.core.guidance.profile import RestToRestProfile
from autopilot.core.guidance.reports import ReportKind
from autopilot.core.guidance.state import FlightState, MissionContext, NavTarget, RunningItem
from autopilot.core.mission.items import (
    Land,
    Loiter,
    LoiterTurns,
    MissionItem,
    NavDelay,
    ReturnToLaunch,
    Waypoint,
)
from autopilot.core.mission.limits import MissionLimits
from auvlink.records import NavFix

CENTRIPETAL_SHARE = 0.5
"""Share of the acceleration limit a helix may spend on centripetal acceleration (the rest,
sqrt(1 - share^2), is for speeding up along it)."""
HEADING_SHARE = 0.5
"""Share of the yaw limits a heading that follows a helix may spend on following it."""


class NavStart(NamedTuple):
    """The legs a navigation item flies, the point it must reach, and the leg whose direction
    the heading follows; ``turn`` False keeps the heading as it was (NAV_DELAY)."""

    traverses: list[Traverse]
    target: NavTarget
    heading_leg: Traverse | None
    turn: bool = True


class NavHandler(NamedTuple):
    """A navigation item's functions; ``replay`` puts its settings in force on a resume."""

    start: Callable[[MissionContext, float, MissionItem, Vec3, float], NavStart]
    verify: Callable[[MissionContext, float, RunningItem], bool]
    replay: Callable[[FlightState, MissionLimits, MissionItem], None] | None = None


def verify_arrival(g: MissionContext, t: float, running: RunningItem) -> bool:
    """Arrived, within reach, held, and the heading settled (ArduSub's verify_nav_wp)."""
    st = g.state
    nav = st.nav
    if nav is None:
        return False
    if nav.reached_at is None:
        arrived = t >= st.traverses[-1].t_end
        if not (arrived and (nav.pos is None or _distance(g.fix, nav.pos) <= nav.radius)):
            return False
        nav.reached_at = t
    return t >= nav.reached_at + nav.hold and t >= st.heading.t_end


def replay_waypoint(st: FlightState, limits: MissionLimits, item: Waypoint) -> None:
    """A waypoint's yaw is an absolute heading that stays in force."""
    if not math.isnan(item.yaw):
        st.absolute_heading = item.yaw


def start_waypoint(g: MissionContext, t: float, item: Waypoint, here: Vec3, psi: float) -> NavStart:
    replay_waypoint(g.state, g.limits, item)
    end = resolve(item.position, here)
    leg = straight(g, here, end, t)
    return NavStart([leg], NavTarget(end, item.acceptance_radius, item.hold), leg)


def start_loiter(g: MissionContext, t: float, item: Loiter, here: Vec3, psi: float) -> NavStart:
    end = resolve(item.position, here)
    leg = straight(g, here, end, t)
    hold = math.inf if item.duration is None else item.duration
    return NavStart([leg], NavTarget(end, g.limits.acceptance_radius, hold), leg)


def start_loiter_turns(
    g: MissionContext, t: float, item: LoiterTurns, here: Vec3, psi: float
) -> NavStart:
    """A straight entry out (or in) to the circle at the current bearing, then the helix."""
    cx, cy = (here[0], here[1]) if math.isnan(item.centre[0]) else item.centre
    reach = max(abs(cx), abs(cy)) + abs(item.radius)
    if reach > g.limits.max_range:  # centred where the vehicle is: known only now
        g.emit(
            t,
            ReportKind.WARNING,
            item.seq,
            f"Mission: skipping item {item.seq} (LOITER_TURNS): its circle reaches "
            f"{reach:.0f} m from the origin, beyond the {g.limits.max_range:g} m range",
        )
        return NavStart([at_rest(here, t)], NavTarget(None, 0.0, 0.0), None, turn=False)
    dx, dy = here[0] - cx, here[1] - cy
    bearing = math.atan2(dy, dx) if math.hypot(dx, dy) > 1e-9 else psi
    r = abs(item.radius)
    start = (cx + r * math.cos(bearing), cy + r * math.sin(bearing), here[2])
    entry = straight(g, here, start, t)
    helix = HelixLeg((cx, cy), item.radius, item.turns, bearing, here[2], item.end_depth)
    speed, acc = _helix_limits(g, helix)
    if speed < g.state.speed:
        g.emit(
            t,
            ReportKind.NOTICE,
            item.seq,
            f"item {item.seq}: helix speed limited to {speed:.2f} m/s by its radius",
        )
    spiral = traverse(g, helix, speed, acc, entry.t_end)
    return NavStart([entry, spiral], NavTarget(spiral.end, g.limits.acceptance_radius, 0.0), spiral)


def start_return_to_launch(
    g: MissionContext, t: float, item: ReturnToLaunch, here: Vec3, psi: float
) -> NavStart:
    leg = straight(g, here, g.home, t)
    return NavStart([leg], NavTarget(g.home, g.limits.acceptance_radius, 0.0), leg)


def start_land(g: MissionContext, t: float, item: Land, here: Vec3, psi: float) -> NavStart:
    """Across at the current depth, then straight up (ArduSub's do_surface)."""
    x, y, _ = resolve((*item.position, here[2]), here)
    across = straight(g, here, (x, y, here[2]), t)
    up = straight(g, (x, y, here[2]), (x, y, 0.0), across.t_end)
    return NavStart([across, up], NavTarget((x, y, 0.0), g.limits.acceptance_radius, 0.0), across)


def start_nav_delay(
    g: MissionContext, t: float, item: NavDelay, here: Vec3, psi: float
) -> NavStart:
    return NavStart([at_rest(here, t)], NavTarget(None, 0.0, item.seconds), None, turn=False)


NAV_ITEMS: dict[type, NavHandler] = {
    Waypoint: NavHandler(start_waypoint, verify_arrival, replay_waypoint),
    Loiter: NavHandler(start_loiter, verify_arrival),
    LoiterTurns: NavHandler(start_loiter_turns, verify_arrival),
    ReturnToLaunch: NavHandler(start_return_to_launch, verify_arrival),
    Land: NavHandler(start_land, verify_arrival),
    NavDelay: NavHandler(start_nav_delay, verify_arrival),
}
"""The navigation items this vehicle flies, by type."""


def straight(g: MissionContext, start: Vec3, end: Vec3, t0: float) -> Traverse:
    """A straight leg at the speed in force."""
    return traverse(g, StraightLeg(start, end), g.state.speed, g.limits.acceleration, t0)


def traverse(g: MissionContext, path: Path, speed: float, acc: float, t0: float) -> Traverse:
    profile = RestToRestProfile.plan(path.length, speed, acc, g.limits.jerk)
    return Traverse(path, profile, t0)


def _helix_limits(g: MissionContext, helix: HelixLeg) -> tuple[float, float]:
    """Speed and tangential acceleration that keep the helix within every limit."""
    lim = g.limits
    speed = min(g.state.speed, math.sqrt(CENTRIPETAL_SHARE * lim.acceleration / helix.curvature))
    acc = lim.acceleration * math.sqrt(1.0 - CENTRIPETAL_SHARE**2)
    if g.state.absolute_heading is None:
        k = abs(helix.turn_rate_per_metre)
        speed = min(speed, HEADING_SHARE * lim.yaw_rate / k)
        acc = min(acc, HEADING_SHARE * lim.yaw_acceleration / k)
    return speed, acc


def resolve(position: Vec3, here: Vec3) -> Vec3:
    """A position whose x, y are NaN ("where the vehicle is") made concrete."""
    x, y, z = position
    if math.isnan(x) or math.isnan(y):
        return (here[0], here[1], z)
    return position


def _distance(fix: NavFix, pos: Vec3) -> float:
    """3-D distance from the fix to a point; NaN (never within reach) while a channel drops."""
    return math.dist((fix.x, fix.y, fix.z), pos)
