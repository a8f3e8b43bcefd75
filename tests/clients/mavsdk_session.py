"""What every MAVSDK script of the client tests does first: find the autopilot, and arm it
once it has its first navigation fix (ArduSub's arming check refuses before)."""

import time

from mavsdk import ComponentType, Configuration, Mavsdk, System
from mavsdk.plugins.action import Action, ActionError


def first_autopilot(port: int) -> tuple[Mavsdk, System | None]:
    """MAVSDK listening on udpin 127.0.0.1:``port``, and the first autopilot it hears within
    30 s (keep the Mavsdk as long as the System)."""
    sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
    return sdk, sdk.first_autopilot(timeout_s=30)


def arm_when_ready(system: System, timeout: float = 20.0) -> None:
    """Arm, retrying while the vehicle refuses for want of its first fix."""
    action = Action(system)
    deadline = time.time() + timeout
    while True:
        try:
            action.arm()
            return
        except ActionError:
            if time.time() > deadline:
                raise
            time.sleep(0.5)
