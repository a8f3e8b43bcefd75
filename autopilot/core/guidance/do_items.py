"""DO and CONDITION items: one start and one verify function each, as ArduSub's
commands_logic.cpp has them.

Those that take effect at once (DO_CHANGE_SPEED, DO_SET_HOME, a skipped command) are done as
soon as they start; a CONDITION_DELAY is done when its time has passed, a CONDITION_YAW when
the heading has settled within ``YAW_REACHED`` of its target.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

from autopilot.core.guidance.heading import FixedHeading, HeadingPlan
from autopilot.core.guidance.reports import ReportKind
from autopilot.core.guidance.state import FlightState, MissionContext, RunningItem
from autopilot.core.mission.items import (
    ChangeSpeed,
    ConditionDelay,
    ConditionYaw,
    MissionItem,
    SetHome,
    Skipped,
)
from autopilot.core.mission.limits import MissionLimits
from auvlink.geo import wrap_angle
from auvlink.mavlink.mission_items import command_name

YAW_REACHED = math.radians(2.0)
"""A CONDITION_YAW is done within this of its heading (ArduSub's verify_yaw: 2 degrees)."""


class DoHandler(NamedTuple):
    """A DO or CONDITION item's functions; ``replay`` puts its setting in force on a resume."""

    start: Callable[[MissionContext, float, RunningItem], None]
    verify: Callable[[MissionContext, float, RunningItem], bool]
    replay: Callable[[FlightState, MissionLimits, MissionItem], None] | None = None


def done_at_once(g: MissionContext, t: float, running: RunningItem) -> bool:
    return True


def replay_change_speed(st: FlightState, limits: MissionLimits, item: ChangeSpeed) -> None:
    if item.speed is not None:
        st.speed = min(item.speed, limits.max_speed)


def start_change_speed(g: MissionContext, t: float, running: RunningItem) -> None:
    item = running.item
    st = g.state
    replay_change_speed(st, g.limits, item)
    if item.speed is not None and not g.planning and t < st.traverses[-1].t_end:
        g.emit(
            t,
            ReportKind.NOTICE,
            item.seq,
            f"item {item.seq}: {st.speed:g} m/s from the next leg on "
            "(the leg in progress is planned whole)",
        )


def start_condition_delay(g: MissionContext, t: float, running: RunningItem) -> None:
    """Nothing to do but wait: ``running.since`` is when the delay began."""


def verify_condition_delay(g: MissionContext, t: float, running: RunningItem) -> bool:
    return t >= running.since + running.item.seconds


def replay_condition_yaw(st: FlightState, limits: MissionLimits, item: ConditionYaw) -> None:
    """An absolute CONDITION_YAW stays in force; a relative one depended on its moment."""
    if not item.relative:
        st.absolute_heading = item.heading


def start_condition_yaw(g: MissionContext, t: float, running: RunningItem) -> None:
    item = running.item
    st = g.state
    plan = st.heading
    heading = wrap_angle(plan.at(t)[0] + item.heading) if item.relative else item.heading
    rate_limit = item.rate
    if rate_limit is not None and rate_limit > g.limits.yaw_rate:
        g.emit(
            t,
            ReportKind.NOTICE,
            item.seq,
            f"item {item.seq}: yaw rate {math.degrees(rate_limit):.1f} deg/s limited to "
            f"the vehicle's {math.degrees(g.limits.yaw_rate):.1f} deg/s",
        )
    st.absolute_heading = heading
    running.heading = heading
    begin = plan.steady_after(t)  # a turn under way first ends its ramp
    psi, rate, _ = plan.at(begin)
    target = FixedHeading(heading)
    st.heading = HeadingPlan.onto(target, psi, begin, g.limits, rate, rate_limit, plan)


def verify_condition_yaw(g: MissionContext, t: float, running: RunningItem) -> bool:
    st = g.state
    if st.absolute_heading != running.heading:
        return True  # another item set a heading since: this one is over
    psi = g.fix.psi if g.fix is not None else math.nan
    settled = t >= st.heading.t_end
    return settled and abs(wrap_angle(psi - running.heading)) <= YAW_REACHED


def start_set_home(g: MissionContext, t: float, running: RunningItem) -> None:
    item = running.item
    if item.position is not None:
        home = item.position
    else:
        fix = g.fix
        where = (fix.x, fix.y, fix.z) if fix is not None else (math.nan,) * 3
        if not all(math.isfinite(v) for v in where):  # a dropout: the reference instead
            where = g.sample(t).pos[:3]
        home = (float(where[0]), float(where[1]), max(float(where[2]), 0.0))
    g.home = home
    x, y, z = home
    g.emit(
        t,
        ReportKind.HOME_SET,
        item.seq,
        f"Mission: item {item.seq} set home at {x:.1f} m N, {y:.1f} m E, {z:.1f} m deep",
        home,
    )


def start_skipped(g: MissionContext, t: float, running: RunningItem) -> None:
    warn_skipped(g, t, running.item)


def warn_skipped(g: MissionContext, t: float, item: Skipped) -> None:
    """A command stored but not flown (navigation or not) is said when reached."""
    g.emit(
        t,
        ReportKind.WARNING,
        item.seq,
        f"Mission: skipping item {item.seq} ({command_name(item.command)}): {item.reason}",
    )


DO_ITEMS: dict[type, DoHandler] = {
    ChangeSpeed: DoHandler(start_change_speed, done_at_once, replay_change_speed),
    ConditionDelay: DoHandler(start_condition_delay, verify_condition_delay),
    ConditionYaw: DoHandler(start_condition_yaw, verify_condition_yaw, replay_condition_yaw),
    SetHome: DoHandler(start_set_home, done_at_once),
    Skipped: DoHandler(start_skipped, done_at_once),
}
"""The DO and CONDITION items this vehicle runs, by type (DO_JUMP is followed by the walk in
``autopilot/core/sequencing.py`` and never runs)."""
