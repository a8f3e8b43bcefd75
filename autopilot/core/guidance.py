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
motion. Offsets take the short way round, so turns across +-pi are as smooth as any other.

Items run in order. A DO item takes effect at once; a nav item is reached when its reference
has arrived and the vehicle's fix is within the acceptance radius, and is done after the hold
time and once the heading has settled. After the last item the last pose is held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

from autopilot.core.mission import (
    ChangeSpeed,
    ConditionYaw,
    LoiterTurns,
    Mission,
    MissionItem,
    MissionLimits,
    Waypoint,
)
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.geo import wrap_angle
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


@dataclass(frozen=True)
class FixedHeading:
    """An absolute heading (rad)."""

    psi: float
    max_rate: float = 0.0
    max_acc: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        return self.psi, 0.0, 0.0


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


@dataclass(frozen=True)
class HeadingPlan:
    """Heading = target + an offset removed from rest to rest from ``t0`` (the turn onto it)."""

    target: HeadingTarget
    offset: float
    turn: RestToRestProfile
    t0: float

    @classmethod
    def onto(
        cls, target: HeadingTarget, psi: float, t: float, limits: MissionLimits
    ) -> HeadingPlan:
        """Turn from heading ``psi`` at rest onto ``target`` the short way, within limits."""
        offset = wrap_angle(psi - target.at(t)[0])
        turn = RestToRestProfile.plan(
            abs(offset),
            limits.yaw_rate - target.max_rate,
            limits.yaw_acceleration - target.max_acc,
            limits.yaw_jerk,
        )
        return cls(target, offset, turn, t)

    @property
    def t_end(self) -> float:
        return self.t0 + self.turn.duration

    def at(self, t: float) -> tuple[float, float, float]:
        psi, rate, acc = self.target.at(t)
        done, turn_rate, turn_acc = self.turn.at(t - self.t0)
        sign = math.copysign(1.0, self.offset)
        return (
            wrap_angle(psi + self.offset - sign * done),
            rate - sign * turn_rate,
            acc - sign * turn_acc,
        )


class ReportKind(Enum):
    """What happened; the autopilot maps each to a MAVLink message."""

    ITEM_STARTED = "item_started"  # MISSION_CURRENT(seq)
    ITEM_REACHED = "item_reached"  # MISSION_ITEM_REACHED(seq)
    MISSION_FINISHED = "mission_finished"  # STATUSTEXT, MISSION_CURRENT state complete
    NOTICE = "notice"  # STATUSTEXT (info): e.g. a helix slowed down by its radius


@dataclass(frozen=True)
class MissionReport:
    """Something the ground station should hear of, at simulation time ``t``."""

    t: float
    kind: ReportKind
    seq: int
    text: str


@dataclass(frozen=True)
class ReachedItem:
    """An item reached, and when."""

    seq: int
    t: float


@dataclass(frozen=True)
class MissionProgress:
    """Where the mission stands: the current item's seq (-1 for an empty mission)."""

    current_seq: int
    reached: tuple[ReachedItem, ...]
    finished: bool


@dataclass
class _NavTarget:
    """The point a nav item must reach, and the reach/hold bookkeeping."""

    pos: Vec3
    radius: float
    hold: float
    reached_at: float | None = None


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
    of the first ``reference`` call, at item ``start_seq`` (to resume); the speed and heading
    set by the items before it are in force.
    """

    def __init__(
        self,
        mission: Mission,
        start_pose: Axes,
        limits: MissionLimits,
        start_seq: int = 0,
    ) -> None:
        if not all(math.isfinite(v) for v in start_pose):
            raise ValueError(f"start_pose must be four finite numbers, got {start_pose}")
        if len(mission) and not 0 <= start_seq < len(mission):
            raise ValueError(
                f"start_seq {start_seq} is not an item of a {len(mission)}-item mission"
            )
        self.mission = mission
        self.limits = limits
        self._start_pose = start_pose
        self._index = start_seq
        self._state = _State(limits.cruise_speed, None)
        for item in mission.items[:start_seq]:
            self._apply_setting(item)
        self._reports: list[MissionReport] = []
        self._reached: list[ReachedItem] = []
        self._started = False
        self._finished = False

    @property
    def progress(self) -> MissionProgress:
        seq = self.mission.items[self._index].seq if len(self.mission) else -1
        return MissionProgress(seq, tuple(self._reached), self._finished)

    @property
    def finished(self) -> bool:
        return self._finished

    def pop_reports(self) -> list[MissionReport]:
        """The reports since the last call, oldest first."""
        reports, self._reports = self._reports, []
        return reports

    def reference(self, t: float, fix: NavFix) -> ReferenceSample:
        """The reference at ``t`` (call with non-decreasing t); ``fix`` decides items reached."""
        if not self._started:
            self._start(t)
        self._advance(t, fix)
        return self._sample(t)

    def _start(self, t: float) -> None:
        self._started = True
        x, y, z, psi = self._start_pose
        st = self._state
        st.traverses = [_at_rest((x, y, z), t)]
        st.heading = HeadingPlan.onto(FixedHeading(wrap_angle(psi)), psi, t, self.limits)
        if not len(self.mission):
            self._finish(t, -1, "mission empty")
            return
        self._begin(t)

    def _advance(self, t: float, fix: NavFix) -> None:
        while not self._finished and self._item_done(t, fix):
            item = self.mission.items[self._index]
            if self._index + 1 == len(self.mission):
                self._finish(t, item.seq, f"mission complete at item {item.seq}")
                return
            self._index += 1
            self._begin(t)

    def _item_done(self, t: float, fix: NavFix) -> bool:
        st = self._state
        nav = st.nav
        if nav is None:
            return True
        if nav.reached_at is None:
            arrived = t >= st.traverses[-1].t_end
            if not (arrived and _distance(fix, nav.pos) <= nav.radius):
                return False
            nav.reached_at = t
            self._reach(t, self.mission.items[self._index].seq)
        return t >= nav.reached_at + nav.hold and t >= st.heading.t_end

    def _begin(self, t: float) -> None:
        item = self.mission.items[self._index]
        self._emit(t, ReportKind.ITEM_STARTED, item.seq, f"mission item {item.seq} started")
        st = self._state
        st.nav = None
        self._apply_setting(item)
        here = st.traverses[-1].end
        psi = st.heading.at(t)[0]
        if isinstance(item, Waypoint):
            leg = StraightLeg(here, item.position)
            st.traverses = [self._traverse(leg, st.speed, self.limits.acceleration, t)]
            st.nav = _NavTarget(item.position, item.acceptance_radius, item.hold)
        elif isinstance(item, LoiterTurns):
            st.traverses = self._helix_traverses(item, here, psi, t)
            st.nav = _NavTarget(st.traverses[-1].end, self.limits.acceptance_radius, 0.0)
        st.heading = HeadingPlan.onto(self._heading_target(psi), psi, t, self.limits)
        if st.nav is None:
            self._reach(t, item.seq)

    def _apply_setting(self, item: MissionItem) -> None:
        """The speed and heading mode an item puts in force."""
        st = self._state
        if isinstance(item, ChangeSpeed) and item.speed is not None:
            st.speed = min(item.speed, self.limits.max_speed)
        elif isinstance(item, ConditionYaw):
            st.absolute_heading = item.heading
        elif isinstance(item, Waypoint) and not math.isnan(item.yaw):
            st.absolute_heading = item.yaw

    def _heading_target(self, psi: float) -> HeadingTarget:
        st = self._state
        if st.absolute_heading is not None:
            return FixedHeading(st.absolute_heading)
        path_traverse = st.traverses[-1]
        if path_traverse.path.heading(0.0) is None:
            return FixedHeading(psi)
        return PathHeading(path_traverse)

    def _traverse(self, path: Path, speed: float, acc: float, t0: float) -> Traverse:
        profile = RestToRestProfile.plan(path.length, speed, acc, self.limits.jerk)
        return Traverse(path, profile, t0)

    def _helix_traverses(
        self, item: LoiterTurns, here: Vec3, psi: float, t: float
    ) -> list[Traverse]:
        """A straight entry out (or in) to the circle at the current bearing, then the helix."""
        cx, cy = item.centre
        dx, dy = here[0] - cx, here[1] - cy
        bearing = math.atan2(dy, dx) if math.hypot(dx, dy) > 1e-9 else psi
        r = abs(item.radius)
        start = (cx + r * math.cos(bearing), cy + r * math.sin(bearing), here[2])
        entry = self._traverse(
            StraightLeg(here, start), self._state.speed, self.limits.acceleration, t
        )
        helix = HelixLeg(item.centre, item.radius, item.turns, bearing, here[2], item.end_depth)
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

    def _reach(self, t: float, seq: int) -> None:
        self._reached.append(ReachedItem(seq, t))
        self._emit(t, ReportKind.ITEM_REACHED, seq, f"mission item {seq} reached")

    def _finish(self, t: float, seq: int, text: str) -> None:
        self._finished = True
        self._emit(t, ReportKind.MISSION_FINISHED, seq, text)

    def _emit(self, t: float, kind: ReportKind, seq: int, text: str) -> None:
        self._reports.append(MissionReport(t, kind, seq, text))

    def _sample(self, t: float) -> ReferenceSample:
        st = self._state
        active = next((tr for tr in st.traverses if t <= tr.t_end), st.traverses[-1])
        pos, vel, acc = active.sample(t)
        psi, rate, yaw_acc = st.heading.at(t)
        return ReferenceSample(t, (*pos, psi), (*vel, rate), (*acc, yaw_acc))


def _distance(fix: NavFix, pos: Vec3) -> float:
    """3-D distance from the fix to a point; NaN (never within reach) while a channel drops."""
    return math.dist((fix.x, fix.y, fix.z), pos)
