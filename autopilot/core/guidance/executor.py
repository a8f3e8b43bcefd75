"""The executor: runs a mission's items as AP_Mission runs them, by their family's table.

One navigation item at a time (started by its ``NAV_ITEMS`` entry, done when its verify says
so) and beside it, one at a time, the DO and CONDITION items between it and the navigation
item before (``DO_ITEMS``). Which item comes next, following DO_JUMPs, is
``autopilot/core/sequencing.py``'s walk.
"""

from __future__ import annotations

import math

from autopilot.core.geometry import ORIGIN3, Vec3
from autopilot.core.guidance.do_items import DO_ITEMS, DoHandler, warn_skipped
from autopilot.core.guidance.heading import (
    FixedHeading,
    HeadingPlan,
    HeadingTarget,
    PathHeading,
    WpYawBehavior,
)
from autopilot.core.guidance.nav_items import NAV_ITEMS, NavHandler
from autopilot.core.guidance.paths import Traverse, at_rest
from autopilot.core.guidance.reports import MissionProgress, MissionReport, ReachedItem, ReportKind
from autopilot.core.guidance.state import FlightState, RunningItem
from autopilot.core.mission.items import Mission, MissionItem, ReturnToLaunch, Skipped, is_nav
from autopilot.core.mission.limits import MissionLimits
from autopilot.core.sequencing import JumpCounts, Walk, next_item
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.geo import wrap_angle
from auvlink.records import NavFix

MAX_ITEMS_PER_ADVANCE = 255
"""DO and CONDITION items one advance may pass over: AP_Mission's guard against do-only loops."""

ITEMS: dict[type, NavHandler | DoHandler] = {**NAV_ITEMS, **DO_ITEMS}


class Guidance:
    """Flies a Mission: a ReferenceSource whose ``reference(t, fix)`` also advances the items.

    ``start_pose`` (x, y, z, psi) is where the reference starts, at rest: give the reference
    being tracked (or the estimate), so the loops see no step. The mission starts at the time
    of the first ``reference`` call, at item ``start_seq`` (None or home: the first item); the
    speed and heading set by the items before it are in force. ``home`` (NED m) is where
    RETURN_TO_LAUNCH goes until a DO_SET_HOME moves it; ``jumps`` are the DO_JUMP repeats done
    so far, kept across resumes by the caller (and updated here).
    """

    def __init__(
        self,
        mission: Mission,
        start_pose: Axes,
        limits: MissionLimits,
        start_seq: int | None = None,
        home: Vec3 = ORIGIN3,
        jumps: JumpCounts | None = None,
        yaw_behavior: WpYawBehavior = WpYawBehavior.NEXT_WAYPOINT,
    ) -> None:
        if not all(math.isfinite(v) for v in start_pose):
            raise ValueError(f"start_pose must be four finite numbers, got {start_pose}")
        start = 0
        if start_seq is not None and len(mission):
            try:
                start = mission.start_index(start_seq)
            except ValueError:
                raise ValueError(
                    f"start_seq {start_seq} is not an item of a {len(mission)}-item mission"
                ) from None
        self.mission = mission
        self.limits = limits
        self.home = home
        self.yaw_behavior = yaw_behavior
        """WP_YAW_BEHAVIOR: the heading on legs without a set heading (heading.py)."""
        self.jumps = jumps if jumps is not None else {}
        self._start_pose = start_pose
        self._start_index = start
        self.state = FlightState(limits.cruise_speed, None)
        """What the items set and fly: read and changed by the items' start functions."""
        for item in mission.items[:start]:
            self._replay(item)
        self._reports: list[MissionReport] = []
        self._reached: list[ReachedItem] = []
        self._started = False
        self._finished = False
        self._current_seq = mission.items[start].seq if len(mission) else -1
        self._nav: RunningItem | None = None
        self._do: RunningItem | None = None
        self._do_cursor: int | None = None
        """Index of the last DO or CONDITION item started since the navigation item began."""
        self.planning = False
        """True while a navigation item begins: what the DO items set now shapes its legs."""
        self.fix: NavFix | None = None
        """The latest fix, which decides the items reached."""

    @property
    def progress(self) -> MissionProgress:
        return MissionProgress(self._current_seq, tuple(self._reached), self._finished)

    @property
    def finished(self) -> bool:
        return self._finished

    def pop_reports(self) -> list[MissionReport]:
        """The reports since the last call, oldest first."""
        reports, self._reports = self._reports, []
        return reports

    def reference(self, t: float, fix: NavFix) -> ReferenceSample:
        """The reference at ``t`` (call with non-decreasing t); ``fix`` decides items reached."""
        self.fix = fix
        if not self._started:
            self._start(t)
            return self.sample(t)
        if not self._finished:
            # The do queue first: a navigation item waits for a heading turn in progress, so a
            # CONDITION_YAW done in this instant is not dropped with its leg.
            self._run_do_items(t)
        nav = self._nav
        if not self._finished and nav is not None and nav.handler.verify(self, t, nav):
            # One navigation item a tick, as AP_Mission verifies one per update: a loop of
            # items that are done at once cannot hold up the tick.
            self._reach(t, nav.item.seq)
            self._advance_nav(t, nav.index + 1)
        return self.sample(t)

    def sample(self, t: float) -> ReferenceSample:
        """The reference at ``t`` as planned, without advancing the items."""
        st = self.state
        heading = st.heading
        assert heading is not None  # planned when the mission starts, before any sample
        active = next((tr for tr in st.traverses if t <= tr.t_end), st.traverses[-1])
        pos, vel, acc = active.sample(t)
        psi, rate, yaw_acc = heading.at(t)
        return ReferenceSample(t, (*pos, psi), (*vel, rate), (*acc, yaw_acc))

    def emit(
        self, t: float, kind: ReportKind, seq: int, text: str, position: Vec3 | None = None
    ) -> None:
        """Tell the ground station (through the commander) something at ``t``."""
        self._reports.append(MissionReport(t, kind, seq, text, position))

    # -- the two queues ----------------------------------------------------------------------

    def _start(self, t: float) -> None:
        self._started = True
        x, y, z, psi = self._start_pose
        st = self.state
        st.traverses = [at_rest((x, y, z), t)]
        st.heading = HeadingPlan.onto(FixedHeading(wrap_angle(psi)), psi, t, self.limits)
        if not len(self.mission):
            self._finish(t, -1, "mission empty")
            return
        self._advance_nav(t, self._start_index)

    def _advance_nav(self, t: float, start: int) -> None:
        """AP_Mission::advance_current_nav_cmd: the next navigation item from index ``start``;
        the first DO item met on the way starts at once, the others wait their turn."""
        self._drop_waiting(t)
        self._nav = None
        self._do = None
        self._do_cursor = None
        index, passed = start, 0
        while True:
            walk = self._walk(t, index, count=True)
            if walk.index is None:
                self._run_do_items(t)
                self._finish_at_end(t, walk)
                return
            item = self.mission.items[walk.index]
            if is_nav(item):
                if not isinstance(item, Skipped):
                    break
                warn_skipped(self, t, item)
            elif self._do_cursor is None:
                self._start_do(t, walk.index)
            else:
                passed += 1
                if passed > MAX_ITEMS_PER_ADVANCE:
                    self._finish_at_end(t, Walk(None, looped=True, last=walk.index))
                    return
            index = walk.index + 1
        self._nav = RunningItem(walk.index, item, t, NAV_ITEMS[type(item)])
        self._current_seq = item.seq
        self.planning = True
        self._run_do_items(t)
        self.planning = False
        self._start_nav(t)

    def _run_do_items(self, t: float) -> None:
        """AP_Mission's do queue: verify the running DO item; when it is done, start the next
        one before the next navigation item (any number in one instant, if they are done at
        once)."""
        for _ in range(MAX_ITEMS_PER_ADVANCE):
            running = self._do
            if running is not None:
                if not running.handler.verify(self, t, running):
                    return
                self._reach(t, running.item.seq)
                self._do = None
            if self._do_cursor is None:
                return
            walk = self._walk(t, self._do_cursor + 1, count=False)
            if walk.index is None or is_nav(self.mission.items[walk.index]):
                self._do_cursor = None
                return
            self._start_do(t, walk.index)

    def _walk(self, t: float, start: int, count: bool) -> Walk:
        walk = next_item(self.mission, start, self.jumps, count)
        for text in walk.notices:
            self.emit(t, ReportKind.NOTICE, -1, text)
        return walk

    def _drop_waiting(self, t: float) -> None:
        """A DO or CONDITION item still running when its navigation item is done is dropped,
        with those waiting behind it (AP_Mission::advance_current_nav_cmd)."""
        running, nav = self._do, self._nav
        if running is None or nav is None:
            return
        self.emit(
            t,
            ReportKind.WARNING,
            running.item.seq,
            f"Mission: item {running.item.seq} ({type(running.item).__name__}) cut short: "
            f"item {nav.item.seq} is done",
        )

    def _finish_at_end(self, t: float, walk: Walk) -> None:
        """The mission ends at the last item reached, or where the walk ended if none was (a
        loop of jumps that gave up before any item)."""
        if self._reached:
            last = self._reached[-1].seq
        elif walk.last is not None:
            last = self.mission.items[walk.last].seq
        else:
            last = -1
        if walk.looped:
            self.emit(
                t,
                ReportKind.WARNING,
                last,
                "Mission: jumps loop without reaching a navigation item: mission ends",
            )
        self._finish(t, last, f"mission complete at item {last}")

    # -- starting items ----------------------------------------------------------------------

    def _start_nav(self, t: float) -> None:
        """Plan the navigation item's legs from where the last ended, then turn the heading
        onto them."""
        running = self._nav
        assert running is not None
        item = running.item
        self.emit(t, ReportKind.ITEM_STARTED, item.seq, f"mission item {item.seq} started")
        st = self.state
        heading = st.heading
        assert heading is not None  # planned when the mission starts
        here = st.traverses[-1].end
        psi, rate, _ = heading.at(t)
        legs = running.handler.start(self, t, item, here, psi)
        st.traverses = legs.traverses
        st.nav = legs.target
        if not legs.turn:
            return  # the heading goes on as it was
        target = self._heading_target(psi, legs.heading_leg, item)
        keep = (
            isinstance(target, FixedHeading)
            and isinstance(heading.target, FixedHeading)
            and target.psi == heading.target.psi
        )
        if not keep:  # a turn in progress onto the same heading (a CONDITION_YAW) goes on
            st.heading = HeadingPlan.onto(target, psi, t, self.limits, rate)

    def _heading_target(self, psi: float, leg: Traverse | None, item: MissionItem) -> HeadingTarget:
        st, behavior = self.state, self.yaw_behavior
        if st.absolute_heading is not None:
            return FixedHeading(st.absolute_heading)
        kept = behavior is WpYawBehavior.NEVER_CHANGE or (
            behavior is WpYawBehavior.NEXT_WAYPOINT_EXCEPT_RTL and isinstance(item, ReturnToLaunch)
        )
        if kept or leg is None or leg.path.heading(0.0) is None:
            return FixedHeading(psi)
        return PathHeading(leg)

    def _start_do(self, t: float, index: int) -> None:
        item = self.mission.items[index]
        running = RunningItem(index, item, t, DO_ITEMS[type(item)])
        self._do, self._do_cursor = running, index
        running.handler.start(self, t, running)

    def _replay(self, item: MissionItem) -> None:
        """The speed and heading mode an item before the start puts in force (a resume)."""
        handler = ITEMS.get(type(item))
        if handler is not None and handler.replay is not None:
            handler.replay(self.state, self.limits, item)

    # -- reports -----------------------------------------------------------------------------

    def _reach(self, t: float, seq: int) -> None:
        self._reached.append(ReachedItem(seq, t))
        self.emit(t, ReportKind.ITEM_REACHED, seq, f"mission item {seq} reached")

    def _finish(self, t: float, seq: int, text: str) -> None:
        self._finished = True
        self._nav = self._do = None
        self._do_cursor = None
        self.emit(t, ReportKind.MISSION_FINISHED, seq, text)
