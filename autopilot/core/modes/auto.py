"""AUTO (3): fly the stored mission with guidance, from an item on.

Entering AUTO starts the mission, or resumes it at the current item (a MAVLink seq) after
another mode; the mission's reports (items started and reached, the end, a new home) go to the
commander, which keeps the current item, home and the jump counts, and tells the ground
station.
"""

from __future__ import annotations

from autopilot.core.geometry import ORIGIN3, Vec3
from autopilot.core.guidance.executor import Guidance
from autopilot.core.guidance.reports import MissionReport
from autopilot.core.mission.items import Mission
from autopilot.core.modes import ModeContext, Setpoint
from autopilot.core.sequencing import JumpCounts
from autopilot.core.trajectory import Axes
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix


class Auto:
    """None: the mission flies every axis."""

    number = Mode.AUTO

    def __init__(
        self,
        ctx: ModeContext,
        start: Axes,
        mission: Mission,
        seq: int = 0,
        home: Vec3 = ORIGIN3,
        jumps: JumpCounts | None = None,
    ) -> None:
        self.guidance = Guidance(mission, start, ctx.limits, seq, home, jumps, ctx.wp_yaw_behavior)

    def run(self, t: float, fix: NavFix) -> Setpoint:
        return Setpoint(self.guidance.reference(t, fix))

    def pop_reports(self) -> list[MissionReport]:
        return self.guidance.pop_reports()

    @property
    def current_seq(self) -> int:
        return self.guidance.progress.current_seq

    @property
    def home(self) -> Vec3:
        """Home as the mission's DO_SET_HOME items leave it."""
        return self.guidance.home
