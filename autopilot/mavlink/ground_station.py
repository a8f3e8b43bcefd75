"""The vehicle's side of the ground-station link: routing, contact, telemetry and the timers.

Pure, as the protocol services it routes to: ``handle(msg, now)`` takes one decoded message
and the wall-clock time, ``tick(now)`` runs the mission and parameter timers and the telemetry
streams, and both return the messages to send. The shell owns the socket.

A message addressed to another system is counted and dropped. Any message from the ground
station whose system id is SYSID_MYGCS is contact for the GCS failsafe, as ArduPilot counts
it: an ARM after a silence must not be undone by the failsafe in the same instant. A message
whose handling fails on something no check foresaw is dropped and counted, never the end of
the process.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink import data_streams, ftp, position_targets, telemetry
from autopilot.mavlink.command_service import CommandService
from autopilot.mavlink.commands import HANDLERS
from autopilot.mavlink.commands.modes import set_mode_message
from autopilot.mavlink.pilot_input import PilotInputService
from auvlink.mavlink.modes import Mode

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

Route = Callable[[mavlink.MAVLink_message, float], list[mavlink.MAVLink_message]]


class GroundStationService:
    """Routes what ground stations send and produces what they hear."""

    def __init__(self, onboard: Onboard) -> None:
        self.onboard = onboard
        self.commands = CommandService(onboard, HANDLERS)
        self.pilot = PilotInputService(onboard)
        self.ftp = ftp.FtpServer(onboard.params)
        self.foreign = 0
        """Messages addressed to another system."""
        self.failed = 0
        """Messages whose handling failed (each logged): a bug to report."""
        v = onboard
        self._routes: dict[str, Route] = {
            "COMMAND_LONG": lambda msg, now: self.commands.handle(msg),
            "COMMAND_INT": lambda msg, now: self.commands.handle(msg),
            "SET_MODE": lambda msg, now: self.commands.acknowledge(
                mavlink.MAVLINK_MSG_ID_SET_MODE, set_mode_message(v, msg), msg
            ),
            "SET_POSITION_TARGET_LOCAL_NED": lambda msg, now: position_targets.local_ned(
                v, msg, now
            ),
            "SET_POSITION_TARGET_GLOBAL_INT": lambda msg, now: position_targets.global_int(
                v, msg, now
            ),
            "SET_ATTITUDE_TARGET": lambda msg, now: position_targets.attitude(v, msg, now),
            "MANUAL_CONTROL": self.pilot.manual_control,
            "RC_CHANNELS_OVERRIDE": self.pilot.rc_override,
            "FILE_TRANSFER_PROTOCOL": self.ftp.handle,
            "REQUEST_DATA_STREAM": lambda msg, now: data_streams.request_data_stream(v, msg),
        }
        for name in v.params.messages:
            self._routes[name] = v.params.handle
        for name in v.missions.messages:
            self._routes[name] = self._mission
        v.missions.on_guided = lambda item: position_targets.guided_item(v, item)

    def handle(self, msg: mavlink.MAVLink_message, now: float) -> list[mavlink.MAVLink_message]:
        """Answer one message from a ground station."""
        target = getattr(msg, "target_system", 0)
        if target not in (0, self.onboard.sysid):
            self.foreign += 1
            return []
        kind = msg.get_type()
        if msg.get_srcSystem() == self.onboard.commander.pilot.my_gcs:
            self.onboard.failsafes.gcs_heard(now)
        route = self._routes.get(kind)
        if route is None:
            return []
        try:
            return route(msg, now)
        except Exception as exc:  # a message no check foresaw must not ground the vehicle
            self.failed += 1
            self.onboard.log.append(
                f"error: {kind} from {msg.get_srcSystem()}/{msg.get_srcComponent()} dropped: "
                f"{type(exc).__name__}: {exc}"
            )
            return []

    def tick(self, now: float) -> list[mavlink.MAVLink_message]:
        """Timers of the mission and parameter protocols, and the telemetry that is due."""
        v = self.onboard
        out = [*v.missions.tick(now), *v.params.tick(now)]
        for name in v.streams.due(v.sim_t, now, v):
            msg = telemetry.build(name, v)
            if msg is not None:
                out.append(msg)
        return out

    def _mission(self, msg: mavlink.MAVLink_message, now: float) -> list:
        v = self.onboard
        out = v.missions.handle(msg, now)
        if v.commander.mode is not Mode.AUTO and v.missions.items:
            v.missions.state = mavlink.MISSION_STATE_NOT_STARTED
        return out
