"""A MAVSDK user's script for a vehicle it takes for PX4 (the generic identity): arm,
hold(), then goto_location() to a point 6 m north-east and 3 m deep of the default origin.

Run as its own process by the tests. Prints "hold ok", then "at N E D" (metres, from the
vehicle's own LOCAL_POSITION_NED through MAVSDK) once it is within half a metre, and exits 0.
"""

import math
import sys
import time

from mavsdk.plugins.action import Action
from mavsdk.plugins.telemetry import Telemetry
from mavsdk_session import arm_when_ready, first_autopilot

from auvlink.geo import GeoOrigin

TARGET = (6.0, 6.0, 3.0)


def main(port: int) -> int:
    _sdk, system = first_autopilot(port)
    if system is None:
        print("no autopilot")
        return 1
    action, telemetry = Action(system), Telemetry(system)
    arm_when_ready(system)
    action.hold()  # DO_SET_MODE(1, 4, 3): PX4's AUTO/LOITER, POSHOLD here
    print("hold ok", flush=True)
    goal = GeoOrigin().to_geodetic(*TARGET)
    action.goto_location(goal.lat, goal.lon, goal.alt, math.nan)  # MAV_CMD_DO_REPOSITION
    deadline = time.time() + 90
    while time.time() < deadline:
        p = telemetry.position_velocity_ned().position
        here = (p.north_m, p.east_m, p.down_m)
        if math.dist(here, TARGET) < 0.5:
            print("at {:.2f} {:.2f} {:.2f}".format(*here), flush=True)
            return 0
        time.sleep(0.2)
    print(f"not there: {here}")
    return 1


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1])))
