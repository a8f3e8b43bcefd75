"""What the vehicle reports of itself: mode, armed state and the telemetry streams."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.modes import mode_name
from groundstation.link.core import LinkCore


@dataclass(frozen=True)
class StatusReport:
    """What ``status`` prints; fields the vehicle did not send in time are None."""

    mode: str
    custom_mode: int
    armed: bool
    mission_seq: int | None = None
    mission_total: int | None = None
    mission_state: int | None = None
    position: tuple[float, float, float] | None = None
    yaw_deg: float | None = None
    latlon: tuple[float, float, float] | None = None


class Status(LinkCore):
    """The ``status`` snapshot, from the latest HEARTBEAT and telemetry."""

    def status(self, wait: float = 1.5) -> StatusReport:
        """Mode and armed state from the HEARTBEAT, plus what the telemetry streams give."""
        wanted = {"MISSION_CURRENT", "LOCAL_POSITION_NED", "ATTITUDE", "GLOBAL_POSITION_INT"}
        latest: dict[str, mavlink.MAVLink_message] = {}
        deadline = time.monotonic() + wait
        while not wanted <= latest.keys() and (msg := self._recv(deadline)) is not None:
            latest[msg.get_type()] = msg
        hb = self._heartbeat
        assert hb is not None
        mc = latest.get("MISSION_CURRENT")
        pos = latest.get("LOCAL_POSITION_NED")
        att = latest.get("ATTITUDE")
        gpi = latest.get("GLOBAL_POSITION_INT")
        return StatusReport(
            mode=mode_name(hb.custom_mode),
            custom_mode=hb.custom_mode,
            armed=bool(hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED),
            mission_seq=mc.seq if mc else None,
            mission_total=mc.total if mc else None,
            mission_state=mc.mission_state if mc else None,
            position=(pos.x, pos.y, pos.z) if pos else None,
            yaw_deg=math.degrees(att.yaw) if att else None,
            latlon=(gpi.lat / 1e7, gpi.lon / 1e7, gpi.alt / 1e3) if gpi else None,
        )
