"""The commander: arming, flight modes and the reference each mode flies, failsafe reactions.

Pure (PX4's commander owns the same job): the process shell passes in decoded requests and
the time; ``reference(t, fix)`` gives what the loops track, or None for zero thrust.

Every mode that moves the vehicle (GUIDED targets, SURFACE, AUTO missions) is flown by
Guidance from the pose being tracked at that moment, so no mode change steps the references
the observers see. POSHOLD holds the pose held when it was entered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.core.failsafe import BatteryAction, FailsafeChange, Failsafes, GcsAction
from autopilot.core.guidance import Guidance, MissionReport, ReportKind
from autopilot.core.mission import Mission, MissionLimits, Waypoint
from autopilot.core.parameters import ParamSpec, declare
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
        if not len(self.mission):
            return Outcome(False, "Mission start refused: no mission")
        self.mission_seq = seq
        self.mode = Mode.AUTO
        self.failsafes.clear_latch()
        self._enter(Mode.AUTO, restart=True)
        return Outcome(True, f"Mission started at item {seq}")

    def set_mission(self, mission: Mission) -> None:
        """A new mission was accepted: AUTO flies it from the start (the old one is gone)."""
        self.mission = mission
        self.mission_seq = 0
        if self.mode is Mode.AUTO and self.armed:
            if len(mission):
                self._enter(Mode.AUTO, restart=True)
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
        """React to a failsafe: a lost fix zeroes thrust (see reference); GCS loss acts; a low
        or critical battery disarms or surfaces as BATT_FS_*_ACT say (ArduSub's
        handle_battery_failsafe; warn and none only announce)."""
        if event.tripped and event.kind == "battery" and self.armed:
            if self.failsafes.battery_action is BatteryAction.DISARM:
                self.disarm()
            elif self.failsafes.battery_action is BatteryAction.SURFACE:
                self.set_mode(Mode.SURFACE)
            return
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
                finished = any(e.kind is ReportKind.MISSION_FINISHED for e in reports)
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

    def _enter(self, mode: Mode, restart: bool = False) -> None:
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
            seq = 0 if restart else self.mission_seq
            if seq >= len(self.mission):
                seq = 0
            self._source = Guidance(self.mission, self._start_pose(), self.limits, seq)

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
