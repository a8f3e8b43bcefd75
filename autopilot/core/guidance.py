"""Guidance: a Mission turned into the reference the four loops track, plus mission progress.

Every leg is a path (a ``StraightLeg`` or a ``HelixLeg``) traversed from rest to rest with a
speed profile whose acceleration ramps are raised cosines: position, velocity and acceleration
are continuous and exactly each other's derivatives (the controller uses them as feedforward),
speed never exceeds the speed in force and acceleration never exceeds the limit. Because each
leg starts at rest where the previous one ended, nothing ever steps into the observers.

Heading is a target plus a decaying offset: the target is either an absolute heading
(CONDITION_YAW, or a waypoint's yaw) or the path's direction; when the target changes, the
offset from the old heading to the new target is removed along the same kind of rest-to-rest
profile, within what the yaw-rate and yaw-acceleration limits leave after the target's own
motion (a heading still turning is first brought to the target's rate, smoothly). Offsets take
the short way round, so turns across +-pi are as smooth as any other.

Items run as ArduPilot's AP_Mission runs them (``autopilot/core/sequencing.py``): one
navigation item at a time, done when its reference has arrived, the vehicle's fix is within the
acceptance radius, its hold time has passed and the heading has settled; beside it, one at a
time, the DO and CONDITION items that lie between it and the navigation item before. Those
that take effect at once (DO_CHANGE_SPEED, DO_SET_HOME) run in the same instant the navigation
item begins, before its legs are planned, as ArduSub's 400 Hz loop runs them within
milliseconds; a CONDITION_DELAY or a CONDITION_YAW holds back the items after it until it is
done, and the navigation item flies meanwhile. Items still waiting when the navigation item is
done are dropped, as in AP_Mission (said in a STATUSTEXT here). Two differences, both because
each leg is planned whole: a speed change that arrives during a leg takes effect from the next
leg (ArduSub changes the leg in progress), and a navigation item also waits for a heading turn
in progress to end (ArduSub lets the turn go on into the next leg). After the last item the
last pose is held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Protocol

from autopilot.core.mission import (
    ChangeSpeed,
    ConditionDelay,
    ConditionYaw,
    Land,
    Loiter,
    LoiterTurns,
    Mission,
    MissionItem,
    MissionLimits,
    NavDelay,
    ReturnToLaunch,
    SetHome,
    Skipped,
    Waypoint,
    is_nav,
)
from autopilot.core.sequencing import JumpCounts, Walk, next_item
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.geo import wrap_angle
from auvlink.mavlink.mission_items import command_name
from auvlink.records import NavFix

Vec3 = tuple[float, float, float]
ORIGIN3: Vec3 = (0.0, 0.0, 0.0)

# Moves shorter than this (m or rad) are not moves: the reference stays where it is.
MIN_LENGTH = 1e-9
# Legs shorter than this horizontally keep the heading instead of turning to face them.
MIN_HEADING_LEG = 1.0
# Share of the acceleration limit a helix may spend on centripetal acceleration (the rest,
# sqrt(1 - share^2), is for speeding up along it), and of the yaw limits on following it.
CENTRIPETAL_SHARE = 0.5
HEADING_SHARE = 0.5
YAW_REACHED = math.radians(2.0)
"""A CONDITION_YAW is done within this of its heading (ArduSub's verify_yaw: 2 degrees)."""
MAX_ITEMS_PER_ADVANCE = 255
"""DO and CONDITION items one advance may pass over: AP_Mission's guard against do-only loops."""


@dataclass(frozen=True)
class PathPoint:
    """A point of a path at arc length s, with the first two derivatives with respect to s."""

    pos: Vec3
    tangent: Vec3
    curvature: Vec3


@dataclass(frozen=True)
class StraightLeg:
    """The segment from ``start`` to ``end`` (NED m)."""

    start: Vec3
    end: Vec3

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    def at(self, s: float) -> PathPoint:
        n = self.length
        if n == 0.0:
            return PathPoint(self.start, ORIGIN3, ORIGIN3)
        d = tuple((e - b) / n for b, e in zip(self.start, self.end, strict=True))
        pos = tuple(b + di * s for b, di in zip(self.start, d, strict=True))
        return PathPoint(pos, d, ORIGIN3)

    def heading(self, s: float) -> tuple[float, float] | None:
        """Path direction (rad) and its rate per metre; None when too short to have one."""
        dx, dy = self.end[0] - self.start[0], self.end[1] - self.start[1]
        if math.hypot(dx, dy) < MIN_HEADING_LEG:
            return None
        return math.atan2(dy, dx), 0.0


@dataclass(frozen=True)
class HelixLeg:
    """``turns`` turns about ``centre`` at |radius|, clockwise seen from above if radius > 0.

    It starts at ``start_bearing`` (rad, from north) and ``start_depth`` and reaches
    ``end_depth`` linearly with the angle turned.
    """

    centre: tuple[float, float]
    radius: float
    turns: float
    start_bearing: float
    start_depth: float
    end_depth: float

    @property
    def arc(self) -> float:
        """Horizontal length: the circumference times the turns."""
        return 2.0 * math.pi * abs(self.radius) * self.turns

    @property
    def length(self) -> float:
        return math.hypot(self.arc, self.end_depth - self.start_depth)

    @property
    def _horizontal_share(self) -> float:
        return self.arc / self.length

    @property
    def curvature(self) -> float:
        """Magnitude of d2 pos / ds2: the centripetal acceleration per (m/s)^2 of speed."""
        return self._horizontal_share**2 / abs(self.radius)

    @property
    def turn_rate_per_metre(self) -> float:
        """Signed rate of the bearing from the centre per metre along the helix."""
        return math.copysign(self._horizontal_share / abs(self.radius), self.radius)

    def bearing_at(self, s: float) -> float:
        return self.start_bearing + self.turn_rate_per_metre * s

    def at(self, s: float) -> PathPoint:
        r = abs(self.radius)
        theta = self.bearing_at(s)
        c, sn = math.cos(theta), math.sin(theta)
        k = self.turn_rate_per_metre
        dz = (self.end_depth - self.start_depth) / self.length
        cx, cy = self.centre
        return PathPoint(
            (cx + r * c, cy + r * sn, self.start_depth + dz * s),
            (-r * k * sn, r * k * c, dz),
            (-r * k * k * c, -r * k * k * sn, 0.0),
        )

    def heading(self, s: float) -> tuple[float, float]:
        k = self.turn_rate_per_metre
        return wrap_angle(self.bearing_at(s) + math.copysign(math.pi / 2.0, k)), k


Path = StraightLeg | HelixLeg


@dataclass(frozen=True)
class RestToRestProfile:
    """Distance along a path over time: from rest, up to ``speed``, back to rest at ``length``.

    The speed ramps are raised cosines, v(t) = V/2 (1 - cos(pi t / T_ramp)): acceleration is
    continuous (zero at both ends of each ramp), peaks at A = pi V / (2 T_ramp) and its
    derivative, the jerk, at 2 A^2 / V. A and V are the largest within the three limits; a
    leg too short to reach the speed peaks lower, and with a lower A on the shortest legs, so
    that small corrections are as gentle as long legs.
    """

    length: float
    speed: float
    ramp: float
    duration: float

    @classmethod
    def plan(
        cls, length: float, max_speed: float, max_acc: float, max_jerk: float
    ) -> RestToRestProfile:
        if length <= MIN_LENGTH:
            return cls(0.0, 0.0, 0.0, 0.0)
        acc = min(max_acc, math.sqrt(max_jerk * max_speed / 2.0))
        speed = max_speed
        if length < math.pi * speed * speed / (2.0 * acc):
            acc = min(acc, (max_jerk**2 * length / (2.0 * math.pi)) ** (1.0 / 3.0))
            speed = math.sqrt(2.0 * acc * length / math.pi)
        ramp = math.pi * speed / (2.0 * acc)
        cruise = length - speed * ramp
        return cls(length, speed, ramp, 2.0 * ramp + max(cruise, 0.0) / speed)

    @property
    def peak_acceleration(self) -> float:
        return math.pi * self.speed / (2.0 * self.ramp) if self.ramp > 0.0 else 0.0

    def at(self, tau: float) -> tuple[float, float, float]:
        """(distance, speed, acceleration) at ``tau`` s after the start."""
        if self.duration == 0.0 or tau <= 0.0:
            return 0.0, 0.0, 0.0
        if tau >= self.duration:
            return self.length, 0.0, 0.0
        if tau < self.ramp:
            return self._ramp_up(tau)
        rest = self.duration - tau
        if rest < self.ramp:
            s, v, a = self._ramp_up(rest)
            return self.length - s, v, -a
        return self.speed * (tau - self.ramp / 2.0), self.speed, 0.0

    def phase_boundaries(self) -> tuple[float, ...]:
        """Times (s after the start) where the acceleration may change from zero to not."""
        return (0.0, self.ramp, self.duration - self.ramp, self.duration)

    def steady(self, tau: float) -> bool:
        """True where the acceleration is zero: before, after, and while cruising."""
        eps = 1e-9
        return (
            tau <= eps
            or tau >= self.duration - eps
            or self.ramp - eps <= tau <= self.duration - self.ramp + eps
        )

    def _ramp_up(self, tau: float) -> tuple[float, float, float]:
        V, T = self.speed, self.ramp
        w = math.pi / T
        return (
            0.5 * V * (tau - math.sin(w * tau) / w),
            0.5 * V * (1.0 - math.cos(w * tau)),
            0.5 * V * w * math.sin(w * tau),
        )


@dataclass(frozen=True)
class Traverse:
    """A path flown along a profile from time ``t0``: the reference of x, y, z."""

    path: Path
    profile: RestToRestProfile
    t0: float

    @property
    def t_end(self) -> float:
        return self.t0 + self.profile.duration

    @property
    def end(self) -> Vec3:
        return self.path.at(self.profile.length).pos

    def progress(self, t: float) -> tuple[float, float, float]:
        return self.profile.at(t - self.t0)

    def sample(self, t: float) -> tuple[Vec3, Vec3, Vec3]:
        """Position, velocity and acceleration: p(s), p' s_dot, p'' s_dot^2 + p' s_ddot."""
        s, sd, sdd = self.progress(t)
        pt = self.path.at(s)
        vel = tuple(d * sd for d in pt.tangent)
        acc = tuple(c * sd * sd + d * sdd for c, d in zip(pt.curvature, pt.tangent, strict=True))
        return pt.pos, vel, acc


def _at_rest(pos: Vec3, t: float) -> Traverse:
    return Traverse(StraightLeg(pos, pos), RestToRestProfile.plan(0.0, 1.0, 1.0, 1.0), t)


class HeadingTarget(Protocol):
    """Where the heading should point: angle, rate and acceleration at a time, and bounds."""

    max_rate: float
    max_acc: float

    def at(self, t: float) -> tuple[float, float, float]: ...

    def steady(self, t: float) -> bool:
        """True where the target's acceleration is zero."""
        ...

    def phase_boundaries(self) -> tuple[float, ...]:
        """Times where the target's acceleration may change from zero to not."""
        ...


@dataclass(frozen=True)
class FixedHeading:
    """An absolute heading (rad)."""

    psi: float
    max_rate: float = 0.0
    max_acc: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        return self.psi, 0.0, 0.0

    def steady(self, t: float) -> bool:
        return True

    def phase_boundaries(self) -> tuple[float, ...]:
        return ()


@dataclass(frozen=True)
class PathHeading:
    """The direction of a traverse's path, following it as the reference moves along."""

    traverse: Traverse

    @property
    def max_rate(self) -> float:
        return abs(self._rate_per_metre) * self.traverse.profile.speed

    @property
    def max_acc(self) -> float:
        return abs(self._rate_per_metre) * self.traverse.profile.peak_acceleration

    @property
    def _rate_per_metre(self) -> float:
        return self.traverse.path.heading(0.0)[1]

    def at(self, t: float) -> tuple[float, float, float]:
        s, sd, sdd = self.traverse.progress(t)
        psi, k = self.traverse.path.heading(s)
        return psi, k * sd, k * sdd

    def steady(self, t: float) -> bool:
        return self.traverse.profile.steady(t - self.traverse.t0)

    def phase_boundaries(self) -> tuple[float, ...]:
        return tuple(self.traverse.t0 + b for b in self.traverse.profile.phase_boundaries())


@dataclass(frozen=True)
class HeadingPlan:
    """Heading = target + an offset that goes to zero from ``t0``.

    The offset first loses its rate ``brake_rate`` (the heading's rate relative to the target
    when the plan began) over ``brake`` s, along a raised cosine, then the rest of it is removed
    from rest to rest by ``turn``, the short way. Before ``t0`` the heading is ``previous``'s:
    a plan begins where the heading's acceleration is zero (``steady_after``), so that rate and
    acceleration stay continuous through the change.
    """

    target: HeadingTarget
    offset: float
    brake_rate: float
    brake: float
    remaining: float
    turn: RestToRestProfile
    t0: float
    previous: HeadingPlan | None = None

    @classmethod
    def onto(
        cls,
        target: HeadingTarget,
        psi: float,
        t: float,
        limits: MissionLimits,
        rate: float = 0.0,
        max_rate: float | None = None,
        previous: HeadingPlan | None = None,
    ) -> HeadingPlan:
        """Turn from heading ``psi`` (turning at ``rate``, not accelerating) at ``t`` onto
        ``target`` the short way, within the limits and ``max_rate`` (rad/s; the yaw-rate
        limit by default); ``previous`` flies the heading until ``t``."""
        target_psi, target_rate, _ = target.at(t)
        offset = wrap_angle(psi - target_psi)
        relative = rate - target_rate
        acc = max(limits.yaw_acceleration - target.max_acc, 1e-6)
        brake = 0.0
        if abs(relative) > MIN_LENGTH:
            acc_brake = min(acc, math.sqrt(limits.yaw_jerk * abs(relative) / 2.0))
            brake = math.pi * abs(relative) / (2.0 * acc_brake)
        remaining = wrap_angle(offset + relative * brake / 2.0)
        top = limits.yaw_rate if max_rate is None else min(max_rate, limits.yaw_rate)
        turn = RestToRestProfile.plan(
            abs(remaining), max(top - target.max_rate, 1e-6), acc, limits.yaw_jerk
        )
        if previous is not None and previous.previous is not None and t >= previous.t0:
            previous = replace(previous, previous=None)  # long over: no chain of plans
        return cls(target, offset, relative, brake, remaining, turn, t, previous)

    @property
    def t_end(self) -> float:
        return self.t0 + self.brake + self.turn.duration

    def steady_after(self, t: float) -> float:
        """The first time from ``t`` on when the heading's acceleration is zero."""
        if t < self.t0:
            return self.t0
        start = self.t0 + self.brake
        own = (self.t0, start, *(start + b for b in self.turn.phase_boundaries()))
        for candidate in sorted({t, *(b for b in own + self.target.phase_boundaries() if b > t)}):
            in_brake = self.t0 + 1e-9 < candidate < start - 1e-9
            if (
                not in_brake
                and self.turn.steady(candidate - start)
                and self.target.steady(candidate)
            ):
                return candidate
        return max(t, self.t_end)

    def at(self, t: float) -> tuple[float, float, float]:
        if self.previous is not None and t < self.t0:
            return self.previous.at(t)
        psi, rate, acc = self.target.at(t)
        tau = t - self.t0
        if 0.0 <= tau < self.brake:
            r, w = self.brake_rate, math.pi / self.brake
            return (
                wrap_angle(psi + self.offset + 0.5 * r * (tau + math.sin(w * tau) / w)),
                rate + 0.5 * r * (1.0 + math.cos(w * tau)),
                acc - 0.5 * r * w * math.sin(w * tau),
            )
        done, turn_rate, turn_acc = self.turn.at(tau - self.brake)
        sign = math.copysign(1.0, self.remaining)
        return (
            wrap_angle(psi + self.remaining - sign * done),
            rate - sign * turn_rate,
            acc - sign * turn_acc,
        )


class ReportKind(Enum):
    """What happened; the autopilot maps each to a MAVLink message."""

    ITEM_STARTED = "item_started"  # MISSION_CURRENT(seq): a navigation item began
    ITEM_REACHED = "item_reached"  # MISSION_ITEM_REACHED(seq): an item is done (ArduSub's)
    MISSION_FINISHED = "mission_finished"  # STATUSTEXT, MISSION_CURRENT state complete
    HOME_SET = "home_set"  # HOME_POSITION and STATUSTEXT: DO_SET_HOME moved home
    NOTICE = "notice"  # STATUSTEXT (info): a jump counted, a helix slowed down by its radius
    WARNING = "warning"  # STATUSTEXT (warning): an item skipped or cut short


@dataclass(frozen=True)
class MissionReport:
    """Something the ground station should hear of, at simulation time ``t``; ``position`` is
    the new home of a HOME_SET (NED m)."""

    t: float
    kind: ReportKind
    seq: int
    text: str
    position: Vec3 | None = None


@dataclass(frozen=True)
class ReachedItem:
    """An item done, and when."""

    seq: int
    t: float


@dataclass(frozen=True)
class MissionProgress:
    """Where the mission stands: the current navigation item's seq (-1 for an empty mission)."""

    current_seq: int
    reached: tuple[ReachedItem, ...]
    finished: bool


@dataclass
class _NavTarget:
    """The point a navigation item must reach (None: nothing to reach), its hold, and when it
    was reached."""

    pos: Vec3 | None
    radius: float
    hold: float
    reached_at: float | None = None


@dataclass
class _Running:
    """An item of the mission being run: its index in the items, and when it started."""

    index: int
    item: MissionItem
    since: float
    heading: float = math.nan
    """A CONDITION_YAW's heading, once started."""


@dataclass
class _State:
    speed: float
    absolute_heading: float | None
    traverses: list[Traverse] = field(default_factory=list)
    heading: HeadingPlan | None = None
    nav: _NavTarget | None = None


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
        self.jumps = jumps if jumps is not None else {}
        self._start_pose = start_pose
        self._start_index = start
        self._state = _State(limits.cruise_speed, None)
        for item in mission.items[:start]:
            self._apply_setting(item)
        self._reports: list[MissionReport] = []
        self._reached: list[ReachedItem] = []
        self._started = False
        self._finished = False
        self._current_seq = mission.items[start].seq if len(mission) else -1
        self._nav: _Running | None = None
        self._do: _Running | None = None
        self._do_cursor: int | None = None
        """Index of the last DO or CONDITION item started since the navigation item began."""
        self._planning = False
        """True while a navigation item begins: what the DO items set now shapes its legs."""
        self._fix: NavFix | None = None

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
        self._fix = fix
        if not self._started:
            self._start(t)
            return self._sample(t)
        if not self._finished:
            # The do queue first: a navigation item waits for a heading turn in progress, so a
            # CONDITION_YAW done in this instant is not dropped with its leg.
            self._run_do_items(t)
        if not self._finished and self._nav_done(t, fix):
            # One navigation item a tick, as AP_Mission verifies one per update: a loop of
            # items that are done at once cannot hold up the tick.
            nav = self._nav
            assert nav is not None
            self._reach(t, nav.item.seq)
            self._advance_nav(t, nav.index + 1)
        return self._sample(t)

    # -- the two queues ----------------------------------------------------------------------

    def _start(self, t: float) -> None:
        self._started = True
        x, y, z, psi = self._start_pose
        st = self._state
        st.traverses = [_at_rest((x, y, z), t)]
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
                self._warn_skipped(t, item)
            elif self._do_cursor is None:
                self._start_do(t, walk.index)
            else:
                passed += 1
                if passed > MAX_ITEMS_PER_ADVANCE:
                    self._finish_at_end(t, Walk(None, looped=True))
                    return
            index = walk.index + 1
        self._nav = _Running(walk.index, item, t)
        self._current_seq = item.seq
        self._planning = True
        self._run_do_items(t)
        self._planning = False
        self._start_nav(t)

    def _run_do_items(self, t: float) -> None:
        """AP_Mission's do queue: verify the running DO item; when it is done, start the next
        one before the next navigation item (any number in one instant, if they are done at
        once)."""
        for _ in range(MAX_ITEMS_PER_ADVANCE):
            if self._do is not None:
                if not self._do_done(t):
                    return
                self._reach(t, self._do.item.seq)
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
            self._emit(t, ReportKind.NOTICE, -1, text)
        return walk

    def _drop_waiting(self, t: float) -> None:
        """A DO or CONDITION item still running when its navigation item is done is dropped,
        with those waiting behind it (AP_Mission::advance_current_nav_cmd)."""
        running, nav = self._do, self._nav
        if running is None or nav is None:
            return
        self._emit(
            t,
            ReportKind.WARNING,
            running.item.seq,
            f"Mission: item {running.item.seq} ({_name(running.item)}) cut short: "
            f"item {nav.item.seq} is done",
        )

    def _finish_at_end(self, t: float, walk: Walk) -> None:
        last = self._reached[-1].seq if self._reached else -1
        if walk.looped:
            self._emit(
                t,
                ReportKind.WARNING,
                last,
                "Mission: jumps loop without reaching a navigation item: mission ends",
            )
        self._finish(t, last, f"mission complete at item {last}")

    # -- navigation items --------------------------------------------------------------------

    def _nav_done(self, t: float, fix: NavFix) -> bool:
        st = self._state
        nav = st.nav
        if nav is None:
            return False
        if nav.reached_at is None:
            arrived = t >= st.traverses[-1].t_end
            if not (arrived and (nav.pos is None or _distance(fix, nav.pos) <= nav.radius)):
                return False
            nav.reached_at = t
        return t >= nav.reached_at + nav.hold and t >= st.heading.t_end

    def _start_nav(self, t: float) -> None:
        running = self._nav
        assert running is not None
        item = running.item
        self._emit(t, ReportKind.ITEM_STARTED, item.seq, f"mission item {item.seq} started")
        st = self._state
        lim = self.limits
        here = st.traverses[-1].end
        psi, rate, _ = st.heading.at(t)
        heading_leg: Traverse | None = None
        if isinstance(item, Waypoint):
            if not math.isnan(item.yaw):
                st.absolute_heading = item.yaw
            end = _resolve(item.position, here)
            heading_leg = self._straight(here, end, t)
            st.traverses = [heading_leg]
            st.nav = _NavTarget(end, item.acceptance_radius, item.hold)
        elif isinstance(item, Loiter):
            end = _resolve(item.position, here)
            heading_leg = self._straight(here, end, t)
            st.traverses = [heading_leg]
            hold = math.inf if item.duration is None else item.duration
            st.nav = _NavTarget(end, lim.acceptance_radius, hold)
        elif isinstance(item, LoiterTurns):
            st.traverses = self._helix_traverses(item, here, psi, t)
            heading_leg = st.traverses[-1]
            st.nav = _NavTarget(st.traverses[-1].end, lim.acceptance_radius, 0.0)
        elif isinstance(item, ReturnToLaunch):
            heading_leg = self._straight(here, self.home, t)
            st.traverses = [heading_leg]
            st.nav = _NavTarget(self.home, lim.acceptance_radius, 0.0)
        elif isinstance(item, Land):
            x, y, _ = _resolve((*item.position, here[2]), here)
            heading_leg = self._straight(here, (x, y, here[2]), t)
            up = self._straight((x, y, here[2]), (x, y, 0.0), heading_leg.t_end)
            st.traverses = [heading_leg, up]
            st.nav = _NavTarget((x, y, 0.0), lim.acceptance_radius, 0.0)
        elif isinstance(item, NavDelay):
            st.traverses = [_at_rest(here, t)]
            st.nav = _NavTarget(None, 0.0, item.seconds)
            return  # the heading goes on as it was
        target = self._heading_target(psi, heading_leg)
        keep = (
            isinstance(target, FixedHeading)
            and isinstance(st.heading.target, FixedHeading)
            and target.psi == st.heading.target.psi
        )
        if not keep:  # a turn in progress onto the same heading (a CONDITION_YAW) goes on
            st.heading = HeadingPlan.onto(target, psi, t, lim, rate)

    def _heading_target(self, psi: float, leg: Traverse | None) -> HeadingTarget:
        st = self._state
        if st.absolute_heading is not None:
            return FixedHeading(st.absolute_heading)
        if leg is None or leg.path.heading(0.0) is None:
            return FixedHeading(psi)
        return PathHeading(leg)

    def _straight(self, start: Vec3, end: Vec3, t0: float) -> Traverse:
        return self._traverse(
            StraightLeg(start, end), self._state.speed, self.limits.acceleration, t0
        )

    def _traverse(self, path: Path, speed: float, acc: float, t0: float) -> Traverse:
        profile = RestToRestProfile.plan(path.length, speed, acc, self.limits.jerk)
        return Traverse(path, profile, t0)

    def _helix_traverses(
        self, item: LoiterTurns, here: Vec3, psi: float, t: float
    ) -> list[Traverse]:
        """A straight entry out (or in) to the circle at the current bearing, then the helix."""
        cx, cy = (here[0], here[1]) if math.isnan(item.centre[0]) else item.centre
        dx, dy = here[0] - cx, here[1] - cy
        bearing = math.atan2(dy, dx) if math.hypot(dx, dy) > 1e-9 else psi
        r = abs(item.radius)
        start = (cx + r * math.cos(bearing), cy + r * math.sin(bearing), here[2])
        entry = self._straight(here, start, t)
        helix = HelixLeg((cx, cy), item.radius, item.turns, bearing, here[2], item.end_depth)
        speed, acc = self._helix_limits(helix)
        if speed < self._state.speed:
            self._emit(
                t,
                ReportKind.NOTICE,
                item.seq,
                f"item {item.seq}: helix speed limited to {speed:.2f} m/s by its radius",
            )
        return [entry, self._traverse(helix, speed, acc, entry.t_end)]

    def _helix_limits(self, helix: HelixLeg) -> tuple[float, float]:
        """Speed and tangential acceleration that keep the helix within every limit."""
        lim = self.limits
        speed = min(
            self._state.speed, math.sqrt(CENTRIPETAL_SHARE * lim.acceleration / helix.curvature)
        )
        acc = lim.acceleration * math.sqrt(1.0 - CENTRIPETAL_SHARE**2)
        if self._state.absolute_heading is None:
            k = abs(helix.turn_rate_per_metre)
            speed = min(speed, HEADING_SHARE * lim.yaw_rate / k)
            acc = min(acc, HEADING_SHARE * lim.yaw_acceleration / k)
        return speed, acc

    # -- DO and CONDITION items --------------------------------------------------------------

    def _start_do(self, t: float, index: int) -> None:
        item = self.mission.items[index]
        running = _Running(index, item, t)
        self._do, self._do_cursor = running, index
        st = self._state
        if isinstance(item, ChangeSpeed):
            self._apply_setting(item)
            if item.speed is not None and not self._planning and t < st.traverses[-1].t_end:
                self._emit(
                    t,
                    ReportKind.NOTICE,
                    item.seq,
                    f"item {item.seq}: {st.speed:g} m/s from the next leg on "
                    "(the leg in progress is planned whole)",
                )
        elif isinstance(item, ConditionYaw):
            self._start_yaw(t, running)
        elif isinstance(item, SetHome):
            self._set_home(t, item)
        elif isinstance(item, Skipped):
            self._warn_skipped(t, item)

    def _do_done(self, t: float) -> bool:
        running = self._do
        assert running is not None
        item = running.item
        if isinstance(item, ConditionDelay):
            return t >= running.since + item.seconds
        if isinstance(item, ConditionYaw):
            st = self._state
            if st.absolute_heading != running.heading:
                return True  # another item set a heading since: this one is over
            psi = self._fix.psi if self._fix is not None else math.nan
            settled = t >= st.heading.t_end
            return settled and abs(wrap_angle(psi - running.heading)) <= YAW_REACHED
        return True

    def _start_yaw(self, t: float, running: _Running) -> None:
        item = running.item
        assert isinstance(item, ConditionYaw)
        st = self._state
        plan = st.heading
        heading = wrap_angle(plan.at(t)[0] + item.heading) if item.relative else item.heading
        rate_limit = item.rate
        if rate_limit is not None and rate_limit > self.limits.yaw_rate:
            self._emit(
                t,
                ReportKind.NOTICE,
                item.seq,
                f"item {item.seq}: yaw rate {math.degrees(rate_limit):.1f} deg/s limited to "
                f"the vehicle's {math.degrees(self.limits.yaw_rate):.1f} deg/s",
            )
        st.absolute_heading = heading
        running.heading = heading
        begin = plan.steady_after(t)  # a turn under way first ends its ramp
        psi, rate, _ = plan.at(begin)
        target = FixedHeading(heading)
        st.heading = HeadingPlan.onto(target, psi, begin, self.limits, rate, rate_limit, plan)

    def _set_home(self, t: float, item: SetHome) -> None:
        if item.position is not None:
            home = item.position
        else:
            fix = self._fix
            where = (fix.x, fix.y, fix.z) if fix is not None else (math.nan,) * 3
            if not all(math.isfinite(v) for v in where):  # a dropout: the reference instead
                where = self._sample(t).pos[:3]
            home = (float(where[0]), float(where[1]), max(float(where[2]), 0.0))
        self.home = home
        x, y, z = home
        self._emit(
            t,
            ReportKind.HOME_SET,
            item.seq,
            f"Mission: item {item.seq} set home at {x:.1f} m N, {y:.1f} m E, {z:.1f} m deep",
            home,
        )

    def _warn_skipped(self, t: float, item: Skipped) -> None:
        self._emit(
            t,
            ReportKind.WARNING,
            item.seq,
            f"Mission: skipping item {item.seq} ({command_name(item.command)}): {item.reason}",
        )

    def _apply_setting(self, item: MissionItem) -> None:
        """The speed and heading mode an item puts in force (also replayed on a resume)."""
        st = self._state
        if isinstance(item, ChangeSpeed) and item.speed is not None:
            st.speed = min(item.speed, self.limits.max_speed)
        elif isinstance(item, ConditionYaw) and not item.relative:
            st.absolute_heading = item.heading
        elif isinstance(item, Waypoint) and not math.isnan(item.yaw):
            st.absolute_heading = item.yaw

    # -- reports and the reference -----------------------------------------------------------

    def _reach(self, t: float, seq: int) -> None:
        self._reached.append(ReachedItem(seq, t))
        self._emit(t, ReportKind.ITEM_REACHED, seq, f"mission item {seq} reached")

    def _finish(self, t: float, seq: int, text: str) -> None:
        self._finished = True
        self._nav = self._do = None
        self._do_cursor = None
        self._emit(t, ReportKind.MISSION_FINISHED, seq, text)

    def _emit(
        self, t: float, kind: ReportKind, seq: int, text: str, position: Vec3 | None = None
    ) -> None:
        self._reports.append(MissionReport(t, kind, seq, text, position))

    def _sample(self, t: float) -> ReferenceSample:
        st = self._state
        active = next((tr for tr in st.traverses if t <= tr.t_end), st.traverses[-1])
        pos, vel, acc = active.sample(t)
        psi, rate, yaw_acc = st.heading.at(t)
        return ReferenceSample(t, (*pos, psi), (*vel, rate), (*acc, yaw_acc))


def _resolve(position: Vec3, here: Vec3) -> Vec3:
    """A position whose x, y are NaN ("where the vehicle is") made concrete."""
    x, y, z = position
    if math.isnan(x) or math.isnan(y):
        return (here[0], here[1], z)
    return position


def _name(item: MissionItem) -> str:
    return type(item).__name__


def _distance(fix: NavFix, pos: Vec3) -> float:
    """3-D distance from the fix to a point; NaN (never within reach) while a channel drops."""
    return math.dist((fix.x, fix.y, fix.z), pos)
