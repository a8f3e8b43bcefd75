"""What the vehicle tells the ground station after a control tick, unasked.

Mission progress becomes MISSION_CURRENT, MISSION_ITEM_REACHED and STATUSTEXT, as ArduSub
reports it, every seq the MAVLink one; a DO_SET_HOME flown sends HOME_POSITION at once, as
ArduPilot does when home moves; a thruster the monitor convicted becomes a CRITICAL
STATUSTEXT numbered from 1, as ArduSub numbers motors, with the vehicle file's name of it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.guidance import ReportKind
from autopilot.mavlink.telemetry import home_position
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.statustext import statustext

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


def mission_progress(v: Onboard) -> list[mavlink.MAVLink_message]:
    out: list[mavlink.MAVLink_message] = []
    missions = v.missions
    for report in v.commander.pop_reports():
        if report.kind is ReportKind.ITEM_STARTED:
            missions.current = report.seq
            missions.state = mavlink.MISSION_STATE_ACTIVE
            out.append(missions.mission_current())
        elif report.kind is ReportKind.ITEM_REACHED:
            out.append(mavlink.MAVLink_mission_item_reached_message(report.seq))
        elif report.kind is ReportKind.MISSION_FINISHED:
            missions.state = mavlink.MISSION_STATE_COMPLETE
            out.append(missions.mission_current())
            surfacing = v.commander.mode is Mode.SURFACE  # MIS_END_ACTION 1
            action = "surfacing (MIS_END_ACTION 1)" if surfacing else "holding position"
            out += statustext(f"{report.text}: {action}", mavlink.MAV_SEVERITY_INFO)
        elif report.kind is ReportKind.HOME_SET:
            out.append(home_position.build(v))
            out += statustext(report.text, mavlink.MAV_SEVERITY_INFO)
        elif report.kind is ReportKind.WARNING:
            out += statustext(report.text, mavlink.MAV_SEVERITY_WARNING)
        else:
            out += statustext(report.text, mavlink.MAV_SEVERITY_INFO)
    return out


def thruster_failures(v: Onboard) -> list[mavlink.MAVLink_message]:
    out: list[mavlink.MAVLink_message] = []
    for failure in v.controller.pop_failures():
        names = [t.name for t in v.vehicle.thrusters]
        v.failed_thrusters = tuple(names[i] for i in v.controller.failed_thrusters)
        text = (
            f"thruster {failure.index + 1} ({names[failure.index]}) failed: allocation without it"
        )
        v.log.append(f"t={failure.t:.2f} s: {text}")
        out += statustext(text, mavlink.MAV_SEVERITY_CRITICAL)
    return out
