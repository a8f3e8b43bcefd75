"""Mission items as the vehicle understands them, and the checks that turn raw items into them.

The mission protocol layer hands over ``RawMissionItem`` records exactly as MAVLink carried
them; ``interpret`` converts every frame to local NED metres about the geodetic origin and
refuses, with the MAV_MISSION_* code a ground station can show, anything the vehicle cannot
fly. A refused upload raises before anything is built, so the mission in force stays as it was.

Item 0. Under ArduPilot's convention (``home_item=True``, the ArduPilot identity) item 0 is
home: ground stations for ArduPilot (QGroundControl, Mission Planner) send it in row 0 and
AP_Mission stores it but never flies it, and answers a download of item 0 with the vehicle's
own home (AP_Mission::read_cmd_from_storage). It is checked only as ArduPilot checks it (its
coordinates are numbers, latitude and longitude in range), not as a place to go: QGC's planned
home often has a land altitude. Under the generic convention item 0 is the first real item.
Either way an item's ``seq`` is its MAVLink sequence number, the only number that crosses a
boundary (MISSION_CURRENT, MISSION_ITEM_REACHED, DO_JUMP targets, the status topic).

What this vehicle does with each command, read from ArduSub (commands_logic.cpp,
mode_auto.cpp) and ArduPilot's AP_Mission:
- flown: NAV_WAYPOINT, NAV_LOITER_UNLIM, NAV_LOITER_TIME, NAV_LOITER_TURNS (this vehicle's
  helix), NAV_RETURN_TO_LAUNCH, NAV_LAND (ArduSub surfaces), NAV_DELAY, CONDITION_DELAY,
  CONDITION_YAW, DO_CHANGE_SPEED, DO_JUMP, DO_SET_HOME;
- accepted and skipped with a STATUSTEXT when reached (``SKIPPED``): commands AP_Mission
  stores that ArduSub's start_command does not fly (takeoff, VTOL, fixed-wing items, DO_SET_MODE
  and the like, "Skipping invalid cmd" in ArduSub) and outputs this vehicle has not (servos,
  relays, cameras, gripper): a plan written for a BlueROV2 flies, and says what it left out;
- refused at upload with MAV_MISSION_UNSUPPORTED (``REFUSED``): commands ArduSub flies that
  this vehicle cannot, so that none is flown as something else (splines, ROI, camera mount,
  an external navigator), and every command AP_Mission does not know (ArduPilot refuses those
  the same way).

A position whose latitude and longitude are both 0 in a global frame means "where the vehicle
is when the item starts", as ArduSub reads it (do_nav_wp, do_loiter_unlimited, do_circle,
do_surface); it is kept as NaN x, y here. Altitude 0 is the surface, not ArduSub's "current
altitude": the interface fixes z as an altitude, negative below the surface.

Speed is always the speed along the path, in three dimensions: on a straight leg it is the
speed along the segment, on a helix the speed along the helix (horizontal and vertical motion
together).
"""

from autopilot.core.mission.items import (
    HOME_SEQ,
    MAX_REPEAT,
    REPEAT_FOREVER,
    ChangeSpeed,
    ConditionDelay,
    ConditionYaw,
    Jump,
    Land,
    Loiter,
    LoiterTurns,
    Mission,
    MissionItem,
    NavDelay,
    NavItem,
    ReturnToLaunch,
    SetHome,
    Skipped,
    Waypoint,
    is_nav,
    is_nav_command,
)
from autopilot.core.mission.limits import MissionLimits
from autopilot.core.mission.parse import REFUSED, SKIPPED, interpret
from autopilot.core.mission.reader import MissionError

__all__ = [
    "HOME_SEQ",
    "MAX_REPEAT",
    "REFUSED",
    "REPEAT_FOREVER",
    "SKIPPED",
    "ChangeSpeed",
    "ConditionDelay",
    "ConditionYaw",
    "Jump",
    "Land",
    "Loiter",
    "LoiterTurns",
    "Mission",
    "MissionError",
    "MissionItem",
    "MissionLimits",
    "NavDelay",
    "NavItem",
    "ReturnToLaunch",
    "SetHome",
    "Skipped",
    "Waypoint",
    "interpret",
    "is_nav",
    "is_nav_command",
]
