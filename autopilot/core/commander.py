"""The commander: arming, the flight mode and what it flies, failsafe reactions.

Pure (PX4's commander owns the same job): the shell passes in decoded requests and the time;
``reference(t, fix)`` gives what the loops track, or None for zero thrust, and
``pilot_forces`` the pilot's body-frame forces on the axes the mode leaves to the sticks.
Each mode is its own module in ``autopilot/core/modes/``; every one starts from the pose
being tracked at that moment, so no mode change steps the references the observers see.

Missions as ArduPilot runs them: ``mission_seq`` is a MAVLink seq (where AUTO resumes and what
the status topic shows); entering AUTO resumes there (MIS_RESTART 0, ArduPilot's default) and
MAV_CMD_MISSION_START restarts; DO_JUMP counts (``jumps``) survive a resume or a move to another
item and are cleared by a restart, a new mission or a move to item 0, as AP_Mission's
set_current_cmd(0) clears them. ``home`` (NED m; the origin at the surface until a DO_SET_HOME
moves it) is where RETURN_TO_LAUNCH goes and what HOME_POSITION reports. The navigation
failsafe's latch ends the flight; the mode entered to recover (AUTO again included) starts
from the vehicle's estimate, so AUTO restarts the current item from where the vehicle is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from autopilot.core.arming_checks import ArmingChecks
from autopilot.core.ekf_failsafe import EkfAction
from autopilot.core.enclosure_failsafe import LeakAction
from autopilot.core.failsafe import (
    BatteryAction,
    FailsafeChange,
    Failsafes,
    GcsAction,
    PilotAction,
)
from autopilot.core.geometry import Vec3
from autopilot.core.guidance import MissionReport, ReportKind
from autopilot.core.guidance.heading import WP_YAW_BEHAVIOR, WpYawBehavior
from autopilot.core.mission import Mission, MissionLimits
from autopilot.core.modes import ModeContext
from autopilot.core.modes.alt_hold import AltHold
from autopilot.core.modes.auto import Auto
from autopilot.core.modes.guided import Guided, GuidedTarget
from autopilot.core.modes.manual import Manual
from autopilot.core.modes.pilot_axes import SURFACE_DEPTH
from autopilot.core.modes.poshold import Poshold
from autopilot.core.modes.stabilize import Stabilize
from autopilot.core.modes.surface import Surface
from autopilot.core.parameters import ParamSpec, declare
from autopilot.core.pilot import PilotInput
from autopilot.core.sequencing import JumpCounts
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix

PARAMETERS = (
    declare(
        "MIS_END_ACTION",
        0,
        0,
        1,
        "",
        "what AUTO does once the mission is complete: 0 hold position, 1 surface",
        integer=True,
        field="surface_at_end",
        convert=bool,
    ),
)

PILOT_MODES = {
    Mode.MANUAL: Manual,
    Mode.STABILIZE: Stabilize,
    Mode.ALT_HOLD: AltHold,
    Mode.POSHOLD: Poshold,
    Mode.SURFACE: Surface,
    Mode.GUIDED: Guided,
}
"""The modes entered from the pose being tracked alone (AUTO needs the mission too)."""
Flight = Manual | Stabilize | AltHold | Poshold | Surface | Guided | Auto
NO_FORCE: Axes = (0.0, 0.0, 0.0, 0.0)
DEPTH_ABOVE_SURFACE_M = 1.0
"""A target this far above the surface is taken as the surface; higher is refused."""


@dataclass(frozen=True)
class Outcome:
    """The answer to a request: accepted or not, and the text to tell the ground station."""

    accepted: bool
    text: str = ""


class Commander:
    """Arming state, the mode and its flight, the stored mission, the pilot's sticks."""

    def __init__(
        self,
        limits: MissionLimits,
        failsafes: Failsafes,
        pilot: PilotInput | None = None,
        capacity: Axes = NO_FORCE,
    ) -> None:
        self.limits = limits
        self.failsafes = failsafes
        self.arming = ArmingChecks(failsafes)
        self.pilot = pilot or PilotInput()
        self.context = ModeContext(limits, self.pilot, capacity)
        self.mode = Mode.MANUAL
        self.armed = False
        self.mission = Mission()
        self.mission_seq = 0
        self.jumps: JumpCounts = {}
        self.home: Vec3 = (0.0, 0.0, 0.0)
        self._complete = False
        """The mission ran to its end: AUTO entered again starts it over (AP_Mission::resume)."""
        self.surface_at_end = False
        """MIS_END_ACTION: what AUTO does once the mission is complete (hold, or surface)."""
        self.pilot_forces: Axes | None = None
        """The pilot's body-frame forces of the last reference (NaN where a loop drives)."""
        self._flight: Flight | None = None
        self._last_ref: ReferenceSample | None = None
        self._pose: Axes = (0.0, 0.0, 0.0, 0.0)
        self._reports: list[MissionReport] = []

    def parameters(self) -> tuple[ParamSpec, ...]:
        return (*PARAMETERS, WP_YAW_BEHAVIOR)

    @property
    def wp_yaw_behavior(self) -> WpYawBehavior:
        """WP_YAW_BEHAVIOR, in the mode context: AUTO flies it from its next entry."""
        return self.context.wp_yaw_behavior

    @wp_yaw_behavior.setter
    def wp_yaw_behavior(self, behavior: WpYawBehavior) -> None:
        self.context = replace(self.context, wp_yaw_behavior=behavior)

    # -- inputs -----------------------------------------------------------------------------

    def observe(self, estimate: Axes) -> None:
        """The observers' latest pose: where references start when nothing is tracked."""
        self._pose = estimate

    def arm(self, force: bool = False) -> Outcome:
        """Arm once the pre-arm checks ARMING_CHECK enables pass (``arming_checks``: a fresh
        fix, a good estimate, a battery above its failsafe thresholds), or when forced
        (ArduPilot's 21196 skips its pre-arm checks), as a pilot may."""
        if self.armed:
            return Outcome(True, "already armed")
        problem = None if force else self.arming.problem()
        if problem is not None:
            return Outcome(False, problem)
        self.armed = True
        self.failsafes.clear_latch()
        self._enter(self.mode)
        return Outcome(True, "Armed")

    def disarm(self) -> Outcome:
        self.armed = False
        self._flight = None
        self._last_ref = None
        self.pilot.neutral()
        return Outcome(True, "Disarmed")

    def set_mode(self, mode: Mode) -> Outcome:
        if mode is Mode.AUTO and not len(self.mission):
            return Outcome(False, "AUTO refused: no mission")
        self.failsafes.clear_latch()
        if mode is self.mode and mode is Mode.AUTO and self._flight is not None:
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
            else:  # nothing left to fly: AUTO holds where it is
                self._flight = Poshold(self.context, self._start_pose())

    def guided_target(self, x: float, y: float, z: float, yaw: float) -> Outcome:
        """A GUIDED position target (NaN yaw: along the leg)."""
        return self.guided(GuidedTarget(position=(x, y, z), yaw=yaw))

    def guided(self, target: GuidedTarget, now: float | None = None) -> Outcome:
        """A GUIDED target of any kind, checked before anything changes."""
        if self.mode is not Mode.GUIDED or not isinstance(self._flight, Guided):
            return Outcome(False, "Position target ignored: not in GUIDED")
        problem = self.target_problem(target)
        if problem:
            return Outcome(False, f"Position target refused: {problem}")
        if now is None:
            now = self._last_ref.t if self._last_ref is not None else 0.0
        self._flight.fly(_at_or_below_surface(target), now)
        return Outcome(True)

    def heading_target(self, psi: float) -> Outcome:
        """SET_ATTITUDE_TARGET's heading: held in STABILIZE, ALT_HOLD, POSHOLD and GUIDED."""
        if not math.isfinite(psi):
            return Outcome(False, "Attitude target refused: the heading must be finite")
        if not hasattr(self._flight, "heading_target"):
            return Outcome(False, f"Attitude target ignored in {self.mode.name}")
        self._flight.heading_target(psi)
        return Outcome(True)

    def depth_target(self, z: float) -> Outcome:
        """A depth alone (SET_POSITION_TARGET_GLOBAL_INT with only z): ALT_HOLD, POSHOLD,
        GUIDED."""
        if not hasattr(self._flight, "depth_target"):
            return Outcome(False, f"Depth target ignored in {self.mode.name}")
        problem = self.target_problem(GuidedTarget(depth=z))
        if problem:
            return Outcome(False, f"Depth target refused: {problem}")
        self._flight.depth_target(max(z, SURFACE_DEPTH))
        return Outcome(True)

    def set_home(self, home: Vec3) -> Outcome:
        """DO_SET_HOME as a command: where RETURN_TO_LAUNCH goes from now on (NED m)."""
        if not all(math.isfinite(v) for v in home):
            return Outcome(False, "Home refused: not a position")
        x, y, z = home
        problem = self._home_problem(home)
        if problem:
            return Outcome(False, f"Home refused: {problem}")
        self.home = home
        if isinstance(self._flight, Auto):
            self._flight.guidance.home = home
        return Outcome(True, f"Home set at {x:.1f} m N, {y:.1f} m E, {z:.1f} m deep")

    def failsafe(self, change: FailsafeChange) -> None:
        """React to a failsafe: a lost fix zeroes thrust (see reference); GCS and pilot loss
        act as their parameters say; a low or critical battery disarms or surfaces as
        BATT_FS_*_ACT say (ArduSub's handle_battery_failsafe; warn and none only announce); a
        bad estimate disarms with FS_EKF_ACTION 2 (failsafe_ekf_check); a leak surfaces with
        FS_LEAK_ENABLE 2 (failsafe_leak_check). The internal pressure and temperature only
        warn."""
        if not change.tripped:
            return
        if change.kind == "leak":
            if self.failsafes.enclosure.leak.action is LeakAction.SURFACE and self.armed:
                self.set_mode(Mode.SURFACE)
            return
        if change.kind == "ekf":
            if self.failsafes.ekf.action is EkfAction.DISARM and self.armed:
                self.disarm()
            return
        if change.kind == "battery" and self.armed:
            if self.failsafes.battery_action is BatteryAction.DISARM:
                self.disarm()
            elif self.failsafes.battery_action is BatteryAction.SURFACE:
                self.set_mode(Mode.SURFACE)
            return
        if change.kind == "pilot":
            self.pilot.neutral()
            if self.failsafes.pilot_action is PilotAction.DISARM and self.armed:
                self.disarm()
            return
        if change.kind != "gcs" or not self.armed:
            return
        action = self.failsafes.gcs_action
        if action is GcsAction.DISARM:
            self.disarm()
        elif action is GcsAction.HOLD:
            self.set_mode(Mode.ALT_HOLD)
        elif action is GcsAction.SURFACE:
            self.set_mode(Mode.SURFACE)

    # -- the control tick --------------------------------------------------------------------

    def reference(self, t: float, fix: NavFix, now: float | None = None) -> ReferenceSample | None:
        """What the loops track now (None: thrusters at zero); ``pilot_forces`` goes with it.
        ``now`` is the clock GUIDED's velocity targets expire on (default ``t``)."""
        flight = self._flight
        if self.armed and self.failsafes.nav_latched:
            # The latch ends the flight: its plan's clock must not run on, and the reference it
            # tracked is no longer where the vehicle is. Recovery enters the mode afresh from
            # the estimate, as ArduSub restarts the current item from the vehicle's position.
            self._flight = self._last_ref = flight = None
        if not self.armed or flight is None:
            self.pilot_forces = None
            return None
        if isinstance(flight, Auto):
            setpoint = flight.run(t, fix)
            reports = flight.pop_reports()
            self._reports.extend(reports)
            self.mission_seq = flight.current_seq
            self.home = flight.home
            finished = any(r.kind is ReportKind.MISSION_FINISHED for r in reports)
            self._complete = self._complete or finished
            if finished and self.surface_at_end:
                self.set_mode(Mode.SURFACE)
        elif isinstance(flight, Guided):
            setpoint = flight.run(t, fix, t if now is None else now)
        else:
            setpoint = flight.run(t, fix)
        self.pilot_forces = setpoint.pilot
        self._last_ref = setpoint.ref
        return setpoint.ref

    def pop_reports(self) -> list[MissionReport]:
        reports, self._reports = self._reports, []
        return reports

    @property
    def last_reference(self) -> ReferenceSample | None:
        return self._last_ref

    # -- internals ---------------------------------------------------------------------------

    def _start_pose(self) -> Axes:
        """The reference being tracked, axis by axis; the estimate where none is."""
        if self._last_ref is None:
            return self._pose
        return tuple(
            r if math.isfinite(r) else p
            for r, p in zip(self._last_ref.pos, self._pose, strict=True)
        )

    def _enter(self, mode: Mode) -> None:
        if not self.armed:
            return
        start = self._start_pose()
        if mode is Mode.AUTO:
            if self._complete:  # AP_Mission::resume of a complete mission starts it over
                self.mission_seq, self._complete = 0, False
                self.jumps.clear()
            seq = self.mission_seq if self._is_start(self.mission_seq) else 0
            self._flight = Auto(self.context, start, self.mission, seq, self.home, self.jumps)
        else:
            self._flight = PILOT_MODES[mode](self.context, start)

    def _home_problem(self, home: Vec3) -> str:
        """Which limit a home breaks ("" if none): each named, as it is the one to fix."""
        x, y, z = home
        lim = self.limits
        distance = max(abs(x), abs(y))
        if distance > lim.max_range:
            return f"{distance:.0f} m from the origin is beyond the {lim.max_range:g} m range"
        if z < 0.0:
            return f"home {-z:g} m above the surface: home is at or below it"
        if z > lim.max_depth:
            return f"home depth {z:g} m is beyond the {lim.max_depth:g} m depth limit"
        return ""

    def _is_start(self, seq: int) -> bool:
        """An item a mission may start or go on at: one of its items, or 0 (the first)."""
        return seq == 0 or self.mission.index_of(seq) is not None

    def target_problem(self, target: GuidedTarget) -> str:
        """Why a target cannot be flown ("" if it can), asked before anything changes (by a
        command that would change the mode for it, too)."""
        lim = self.limits
        values = [v for v in (target.position, target.velocity) if v is not None]
        numbers = [x for v in values for x in v]
        numbers += [v for v in (target.yaw_rate, target.depth) if v is not None]
        if not all(math.isfinite(v) for v in numbers):
            return "values must be finite"
        depth = target.position[2] if target.position is not None else target.depth
        if depth is not None and not -DEPTH_ABOVE_SURFACE_M <= depth <= lim.max_depth:
            return f"depth {depth:g} m out of range"
        if target.position is not None and max(map(abs, target.position[:2])) > lim.max_range:
            return f"beyond the {lim.max_range:g} m range"
        return ""


def _at_or_below_surface(target: GuidedTarget) -> GuidedTarget:
    """A target a little above the surface is the surface."""
    if target.position is None or target.position[2] >= SURFACE_DEPTH:
        return target
    x, y, _ = target.position
    return GuidedTarget((x, y, SURFACE_DEPTH), target.velocity, target.yaw, target.yaw_rate)
