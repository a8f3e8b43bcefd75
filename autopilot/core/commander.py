"""The commander: arming, flight modes and the reference each mode flies, failsafe reactions.

Pure (PX4's commander owns the same job): the process shell passes in decoded requests and
the time; ``reference(t, fix)`` gives what the loops track, or None for zero thrust.

Every mode that moves the vehicle (GUIDED targets, SURFACE, AUTO missions) is flown by
Guidance from the pose being tracked at that moment, so no mode change steps the references
the observers see. POSHOLD holds the pose held when it was entered.

Missions as ArduPilot runs them: ``mission_seq`` is a MAVLink seq (where AUTO resumes and what
the status topic shows); entering AUTO resumes there (MIS_RESTART 0, ArduPilot's default) and
MAV_CMD_MISSION_START restarts; DO_JUMP counts (``jumps``) survive a resume or a move to another
item and are cleared by a restart, a new mission or a move to item 0, as AP_Mission's
set_current_cmd(0) clears them. ``home`` (NED m; the origin at the surface until a DO_SET_HOME
moves it) is where RETURN_TO_LAUNCH goes and what HOME_POSITION reports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.core.failsafe import FailsafeChange, Failsafes, GcsAction
from autopilot.core.guidance import Guidance, MissionReport, ReportKind, Vec3
from autopilot.core.mission import Mission, MissionLimits, Waypoint
from autopilot.core.parameters import ParamSpec, declare
from autopilot.core.sequencing import JumpCounts
from autopilot.core.trajectory import Axes, HoldPose, ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix

SURFACE_DEPTH = 0.0

PARAMETERS = (
    declare(
        "MIS_END_ACTION",
        0,
        0,
        1,
        "",
        "what AUTO does once the mission is complete: 0 hold position, 1 surface",
        integer=True,
    ),
)


@dataclass(frozen=True)
class Outcome:
    """The answer to a request: accepted or not, and the text to tell the ground station."""

    accepted: bool
    text: str = ""


class Commander:
    """Arming state, the mode, the stored mission, and the reference source of the mode."""

    def __init__(self, limits: MissionLimits, failsafes: Failsafes) -> None:
        self.limits = limits
        self.failsafes = failsafes
        self.mode = Mode.MANUAL
        self.armed = False
        self.mission = Mission()
        self.mission_seq = 0
        self.jumps: JumpCounts = {}
        self.home: Vec3 = (0.0, 0.0, 0.0)
        self._complete = False
        """The mission ran to its end: AUTO entered again starts it over (AP_Mission::resume)."""
        self._source: Guidance | HoldPose | None = None
        self._guided: tuple[Waypoint, Guidance | HoldPose | None] | None = None
        """The GUIDED target being flown and the guidance flying it (a target sent again
        while that guidance still flies must not restart the move from rest)."""
        self._last_ref: ReferenceSample | None = None
        self._pose: Axes = (0.0, 0.0, 0.0, 0.0)
        self._reports: list[MissionReport] = []
        self.surface_at_end = False
        """MIS_END_ACTION: what AUTO does once the mission is complete (hold, or surface)."""

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def apply_parameter(self, name: str, value: float) -> None:
        self.surface_at_end = value == 1

    # -- inputs -----------------------------------------------------------------------------

    def observe(self, estimate: Axes) -> None:
        """The observers' latest pose: where references start when nothing is tracked."""
        self._pose = estimate

    def arm(self) -> Outcome:
        if self.armed:
            return Outcome(True, "already armed")
        if not self.failsafes.fix_fresh:
            return Outcome(False, "Arming refused: no navigation fix")
        self.armed = True
        self.failsafes.clear_latch()
        self._enter(self.mode)
        return Outcome(True, "Armed")

    def disarm(self) -> Outcome:
        self.armed = False
        self._source = None
        self._last_ref = None
        return Outcome(True, "Disarmed")

    def set_mode(self, mode: Mode) -> Outcome:
        if mode is Mode.AUTO and not len(self.mission):
            return Outcome(False, "AUTO refused: no mission")
        self.failsafes.clear_latch()
        if mode is Mode.AUTO and self.mode is Mode.AUTO and self._source is not None:
            return Outcome(True)
        self.mode = mode
        self._enter(mode)
        return Outcome(True, f"Mode {mode.name}")

    def start_mission(self, seq: int = 0) -> Outcome:
        """MAV_CMD_MISSION_START: AUTO from item ``seq`` (0: the first item), jumps cleared."""
        if not len(self.mission):
            return Outcome(False, "Mission start refused: no mission")
        if not self._is_start(seq):
            return Outcome(False, f"Mission start refused: the mission has no item {seq}")
        self.mission_seq = seq
        self.jumps.clear()
        self._complete = False
        self.mode = Mode.AUTO
        self.failsafes.clear_latch()
        self._enter(Mode.AUTO)
        return Outcome(True, f"Mission started at item {seq}")

    def set_current(self, seq: int, reset_jumps: bool = False) -> Outcome:
        """MISSION_SET_CURRENT and DO_SET_MISSION_CURRENT: go on from item ``seq``, at once in
        AUTO, else when AUTO is entered; item 0 (or ``reset_jumps``) clears the jump counts."""
        if not self._is_start(seq):
            return Outcome(False, f"the mission has no item {seq}")
        self.mission_seq = seq
        self._complete = False
        if seq == 0 or reset_jumps:
            self.jumps.clear()
        if self.mode is Mode.AUTO and self.armed:
            self._enter(Mode.AUTO)
        return Outcome(True)

    def set_mission(self, mission: Mission) -> None:
        """A new mission was accepted: AUTO flies it from the start (the old one is gone)."""
        self.mission = mission
        self.mission_seq = 0
        self.jumps.clear()
        self._complete = False
        if self.mode is Mode.AUTO and self.armed:
            if len(mission):
                self._enter(Mode.AUTO)
            else:
                self._hold()

    def guided_target(self, x: float, y: float, z: float, yaw: float) -> Outcome:
        if self.mode is not Mode.GUIDED:
            return Outcome(False, "Position target ignored: not in GUIDED")
        if not all(math.isfinite(v) for v in (x, y, z)):
            return Outcome(False, "Position target refused: x, y, z must be finite")
        if not -1.0 <= z <= self.limits.max_depth:
            return Outcome(False, f"Position target refused: depth {z:g} m out of range")
        if max(abs(x), abs(y)) > self.limits.max_range:
            return Outcome(
                False, f"Position target refused: beyond the {self.limits.max_range:g} m range"
            )
        target = Waypoint(
            0,
            (x, y, max(z, SURFACE_DEPTH)),
            0.0,
            self.limits.acceptance_radius,
            yaw if math.isfinite(yaw) else math.nan,
        )
        flying = self._guided
        if flying is not None and flying[1] is self._source and _same_target(flying[0], target):
            return Outcome(True)  # re-sent, as scripts stream it at 1-20 Hz: the move goes on
        self._fly(Mission((target,)))
        self._guided = (target, self._source)
        return Outcome(True)

    def failsafe(self, event: FailsafeChange) -> None:
        """React to a failsafe: a lost fix zeroes thrust (see reference); GCS loss acts."""
        if not (event.tripped and event.kind == "gcs" and self.armed):
            return
        action = self.failsafes.gcs_action
        if action is GcsAction.DISARM:
            self.disarm()
        elif action is GcsAction.HOLD:
            self.set_mode(Mode.POSHOLD)
        elif action is GcsAction.SURFACE:
            self.set_mode(Mode.SURFACE)

    # -- the control tick --------------------------------------------------------------------

    def reference(self, t: float, fix: NavFix) -> ReferenceSample | None:
        """What the loops track now; None means thrusters at zero."""
        if not self.armed or self.failsafes.nav_latched or self._source is None:
            return None
        if isinstance(self._source, Guidance):
            ref = self._source.reference(t, fix)
            reports = self._source.pop_reports()
            if self.mode is Mode.AUTO:
                self._reports.extend(reports)
                self.mission_seq = self._source.progress.current_seq
                self.home = self._source.home
                finished = any(e.kind is ReportKind.MISSION_FINISHED for e in reports)
                self._complete = self._complete or finished
                if finished and self.surface_at_end:
                    self.set_mode(Mode.SURFACE)
        else:
            ref = self._source.sample(t)
        self._last_ref = ref
        return ref

    def pop_reports(self) -> list[MissionReport]:
        reports, self._reports = self._reports, []
        return reports

    @property
    def last_reference(self) -> ReferenceSample | None:
        return self._last_ref

    # -- internals ---------------------------------------------------------------------------

    def _start_pose(self) -> Axes:
        return self._last_ref.pos if self._last_ref is not None else self._pose

    def _enter(self, mode: Mode) -> None:
        if not self.armed:
            return
        if mode is Mode.MANUAL:
            self._source = None
        elif mode is Mode.POSHOLD:
            self._source = HoldPose(self._start_pose())
        elif mode is Mode.GUIDED:
            self._hold()
        elif mode is Mode.SURFACE:
            x, y, _, _ = self._start_pose()
            up = Waypoint(0, (x, y, SURFACE_DEPTH), 0.0, self.limits.acceptance_radius)
            self._fly(Mission((up,)))
        elif mode is Mode.AUTO:
            if self._complete:
                self.mission_seq, self._complete = 0, False
                self.jumps.clear()
            seq = self.mission_seq if self._is_start(self.mission_seq) else 0
            self._source = Guidance(
                self.mission, self._start_pose(), self.limits, seq, self.home, self.jumps
            )

    def _is_start(self, seq: int) -> bool:
        """An item a mission may start or go on at: one of its items, or 0 (the first)."""
        return seq == 0 or self.mission.index_of(seq) is not None

    def _hold(self) -> None:
        self._source = HoldPose(self._start_pose())

    def _fly(self, mission: Mission) -> None:
        self._source = Guidance(mission, self._start_pose(), self.limits)


def _same_target(a: Waypoint, b: Waypoint) -> bool:
    """The same GUIDED target, to a centimetre and a milliradian (NaN yaw equals NaN yaw)."""
    if max(abs(p - q) for p, q in zip(a.position, b.position, strict=True)) > 0.01:
        return False
    if math.isnan(a.yaw) or math.isnan(b.yaw):
        return math.isnan(a.yaw) and math.isnan(b.yaw)
    return abs(a.yaw - b.yaw) <= 1e-3
