"""A MAVSDK user's script against the default (ArduPilot) identity: MissionRaw uploads a
global-frame mission with home in item 0, downloads it back, arms, and tries start_mission().

Run as its own process by the tests (MAVSDK is a native library). Prints what it saw:
"downloaded N", "item 0 LAT LON ALT" (the vehicle's home as it answers a download of item 0),
"armed", and "start_mission: RESULT" (MAVSDK cannot put an ArduPilot submarine in AUTO).
"""

import sys

from mavsdk.plugins.mission_raw import MissionItem, MissionRaw, MissionRawError
from mavsdk_session import arm_when_ready, first_autopilot
from pymavlink.dialects.v20 import common as mavlink

from auvlink.geo import GeoOrigin

PLANNED_HOME = (37.0, -122.0, 15.0)
"""Not where the vehicle is: it keeps its own home, as ArduPilot does."""


def item(seq: int, frame: int, lat: float, lon: float, alt: float) -> MissionItem:
    current = 1 if seq == 0 else 0  # MAVSDK wants exactly one current item
    return MissionItem(
        seq,
        frame,
        mavlink.MAV_CMD_NAV_WAYPOINT,
        current,
        1,
        0.0,
        0.5,
        0.0,
        0.0,
        round(lat * 1e7),
        round(lon * 1e7),
        alt,
        mavlink.MAV_MISSION_TYPE_MISSION,
    )


def main(port: int) -> int:
    _sdk, system = first_autopilot(port)
    if system is None:
        print("no autopilot")
        return 1
    origin = GeoOrigin()
    rel = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    first, second = origin.to_geodetic(4.0, 0.0, 2.0), origin.to_geodetic(4.0, 4.0, 2.0)
    mission = MissionRaw(system)
    mission.upload_mission(
        [
            item(0, mavlink.MAV_FRAME_GLOBAL_INT, *PLANNED_HOME),
            item(1, rel, first.lat, first.lon, first.alt),
            item(2, rel, second.lat, second.lon, second.alt),
        ]
    )
    got = mission.download_mission()
    print(f"downloaded {len(got)}")
    print(f"item 0 {got[0].x / 1e7:.7f} {got[0].y / 1e7:.7f} {got[0].z:g}")
    arm_when_ready(system)
    print("armed")
    try:
        mission.start_mission()
        print("start_mission: accepted")
    except MissionRawError as exc:
        print(f"start_mission: refused ({str(exc).split(';')[0]})")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1])))
