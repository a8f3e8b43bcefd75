"""REQUEST_DATA_STREAM: ArduPilot's stream groups, applied to the messages this vehicle has.

ArduPilot's ground stations set telemetry rates by group: MAVProxy at every connect (its
``streamrate``, 4 Hz for all), Mission Planner, QGroundControl's ArduPilot plugin, and the
pymavlink scripts of ArduSub's docs. Each MAV_DATA_STREAM_* sets the rate of every message
ArduSub puts in that group (``STREAM_*_msgs`` in ArduSub's GCS_Mavlink.cpp), as
``GCS_MAVLINK::handle_request_data_stream`` does: start_stop 0 stops the group, 1 streams it
at req_message_rate Hz (0 Hz stops it too), any other value is ignored; MAV_DATA_STREAM_ALL
sets every group (not the parameter stream, which ArduPilot keeps to itself); a group ArduSub
has no messages in (RAW_CONTROLLER) or does not know is ignored. Rates are in simulation time
under each message's wall-clock cap, as SET_MESSAGE_INTERVAL's (``streams.py``); the latest of
the two requests for a message wins, as in ArduPilot.

Messages in no group keep their rates: HEARTBEAT (ArduPilot sends it at 1 Hz on its own),
HOME_POSITION, GPS_GLOBAL_ORIGIN and POSITION_TARGET_LOCAL_NED, which ArduSub streams in
none. A rate above ``MAX_RATE_HZ`` is refused with a STATUSTEXT and changes nothing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.statustext import statustext

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

GROUPS: dict[int, tuple[str, ...]] = {
    # RAW_IMU, SCALED_IMU2/3, SCALED_PRESSURE, SCALED_PRESSURE3 in ArduSub: none here
    mavlink.MAV_DATA_STREAM_RAW_SENSORS: ("SCALED_PRESSURE2",),
    # and POWER_STATUS, MEMINFO, NAV_CONTROLLER_OUTPUT, FENCE_STATUS, NAMED_VALUE
    mavlink.MAV_DATA_STREAM_EXTENDED_STATUS: ("SYS_STATUS", "GPS_RAW_INT", "MISSION_CURRENT"),
    mavlink.MAV_DATA_STREAM_POSITION: ("GLOBAL_POSITION_INT", "LOCAL_POSITION_NED"),
    mavlink.MAV_DATA_STREAM_RC_CHANNELS: ("SERVO_OUTPUT_RAW",),  # and RC_CHANNELS
    mavlink.MAV_DATA_STREAM_EXTRA1: ("ATTITUDE",),  # and SIMSTATE, AHRS2/3, PID_TUNING
    mavlink.MAV_DATA_STREAM_EXTRA2: ("VFR_HUD",),
    # and AHRS, HWSTATUS, SYSTEM_TIME, RANGEFINDER, VIBRATION, ...
    mavlink.MAV_DATA_STREAM_EXTRA3: ("BATTERY_STATUS", "EKF_STATUS_REPORT"),
}
MAX_RATE_HZ = 50
"""The most a group may be asked for: ArduPilot's SRn_ stream-rate parameters stop at 50 Hz."""


def request_data_stream(
    v: Onboard, msg: mavlink.MAVLink_request_data_stream_message
) -> list[mavlink.MAVLink_message]:
    """Set the rates of one group (or all); a STATUSTEXT when the rate is refused."""
    if msg.start_stop not in (0, 1):
        return []
    rate = msg.req_message_rate if msg.start_stop == 1 else 0
    if not (isinstance(rate, int) and 0 <= rate <= MAX_RATE_HZ):
        return statustext(
            f"REQUEST_DATA_STREAM refused: {rate} Hz is not 0..{MAX_RATE_HZ} Hz",
            mavlink.MAV_SEVERITY_WARNING,
        )
    if msg.req_stream_id == mavlink.MAV_DATA_STREAM_ALL:
        names = [name for group in GROUPS.values() for name in group]
    else:
        names = list(GROUPS.get(msg.req_stream_id, ()))
    for name in names:
        v.streams.set_rate(name, float(rate))
    return []
