"""AUTO (3): fly the stored mission with guidance, from an item on.

Entering AUTO starts the mission, or resumes it at the current item after another mode; the
mission's reports (items started and reached, the end) go to the commander, which keeps the
current item and tells the ground station.
"""

from __future__ import annotations

from autopilot.core.guidance import Guidance, MissionReport
from autopilot.core.mission import Mission
from autopilot.core.modes import ModeContext, Setpoint
from autopilot.core.trajectory import Axes
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix


class Auto:
    number = Mode.AUTO

    def __init__(self, ctx: ModeContext, start: Axes, mission: Mission, seq: int = 0) -> None:
        self.guidance = Guidance(mission, start, ctx.limits, seq if seq < len(mission) else 0)

    def run(self, t: float, fix: NavFix) -> Setpoint:
        return Setpoint(self.guidance.reference(t, fix))

    def pop_reports(self) -> list[MissionReport]:
        return self.guidance.pop_reports()

    @property
    def current_seq(self) -> int:
        return self.guidance.progress.current_seq
