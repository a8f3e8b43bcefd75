"""VFR_HUD: QGroundControl's speed, heading, throttle, depth and climb, filled as ArduSub fills
them (ArduPilot's GCS_MAVLINK::send_vfr_hud with GCS_MAVLINK_Sub's throttle and altitude).

- airspeed: ArduPilot sends the ground speed where it has no airspeed sensor (no sub has one);
- groundspeed: the estimate's horizontal speed over ground;
- heading: whole degrees 0..359 (ArduPilot's ``(yaw_sensor / 100) % 360`` of centidegrees);
- throttle: ArduSub's ``motors.get_throttle() * 100``, the vertical thrust demand as a throttle
  0..1 with 0.5 for none and up above it: 50 at zero vertical thrust, 100 full up, 0 full
  down; 0 while disarmed, where ArduSub's modes set the throttle to 0;
- alt: -depth, m (up positive); climb: -w, m/s (up positive).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard
    from auvlink.vehicle import VehicleParams

MESSAGE = "VFR_HUD"
STREAM = Stream(MESSAGE, 4.0)


def heave_capacity(vehicle: VehicleParams) -> float:
    """The largest vertical force the thrusters give, N (either way)."""
    return sum(abs(t.generalised_force()[2]) * t.max_thrust for t in vehicle.thrusters)


def throttle_percent(heave_force: float, capacity: float) -> int:
    """ArduSub's VFR_HUD throttle for a heave force demand (N, down positive)."""
    up = 0.0 if not capacity > 0.0 else max(-1.0, min(1.0, -heave_force / capacity))
    return int(50.0 * (1.0 + up))  # ArduSub truncates: (int16_t)(throttle * 100)


def heading_degrees(psi: float) -> int:
    """Whole degrees 0..359 of a yaw in radians, as ArduPilot truncates centidegrees."""
    centidegrees = int(math.degrees(psi) * 100.0) % 36000
    return centidegrees // 100


def build(v: Onboard) -> mavlink.MAVLink_vfr_hud_message | None:
    out = v.output
    if out is None:
        return None
    _, _, z, psi = out.position
    vx, vy, vz, _ = out.velocity
    speed = math.hypot(vx, vy)
    throttle = (
        throttle_percent(out.force_request[2], heave_capacity(v.vehicle))
        if v.commander.armed
        else 0
    )
    return mavlink.MAVLink_vfr_hud_message(speed, speed, heading_degrees(psi), throttle, -z, -vz)
