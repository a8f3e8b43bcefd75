"""A MAVSDK user's script: upload a local-NED mission with MissionRaw, arm, start, wait.

Run as its own process by the tests (MAVSDK is a native library: its teardown belongs to a
process of its own). Prints "progress CURRENT/TOTAL" and exits 0 when the mission finished.
"""

import sys
import time

from mavsdk.plugins.mission_raw import MissionItem, MissionRaw
from mavsdk_session import arm_when_ready, first_autopilot
from pymavlink.dialects.v20 import common as mavlink


def main(port: int) -> int:
    _sdk, system = first_autopilot(port)
    if system is None:
        print("no autopilot")
        return 1
    mission = MissionRaw(system)
    nan = float("nan")
    mission.upload_mission(
        [
            MissionItem(
                0,
                mavlink.MAV_FRAME_LOCAL_NED,
                mavlink.MAV_CMD_NAV_WAYPOINT,
                1,
                1,
                0,
                0.5,
                0,
                nan,
                40000,
                0,
                2.0,
                0,
            ),
            MissionItem(
                1,
                mavlink.MAV_FRAME_LOCAL_NED,
                mavlink.MAV_CMD_NAV_WAYPOINT,
                0,
                1,
                0,
                0.5,
                0,
                nan,
                40000,
                30000,
                3.0,
                0,
            ),
        ]
    )
    arm_when_ready(system)
    mission.start_mission()  # DO_SET_MODE(1, 4, 4): PX4's AUTO/MISSION
    deadline = time.time() + 90
    while time.time() < deadline and not mission.is_mission_finished():
        time.sleep(0.2)
    progress = mission.mission_progress()
    print(f"progress {progress.current}/{progress.total}")
    return 0 if mission.is_mission_finished() else 1


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1])))
