"""What a ground station does on a stack's link beyond tools/stack.py's commands."""

from __future__ import annotations

from pymavlink import mavutil

from tests.support.bus import wait_for


def param_set(stack, name: str, value: float):
    """PARAM_SET, resent until its PARAM_VALUE comes back (as ground stations do); the
    reply, or None."""
    m = stack.gcs()
    for _ in range(10):
        m.mav.param_set_send(
            stack.sysid, 1, name.encode(), value, mavutil.mavlink.MAV_PARAM_TYPE_REAL32
        )
        reply = stack.recv("PARAM_VALUE", 1.0, lambda p: p.param_id == name)
        if reply is not None:
            return reply
    return None


def fly_until(stack, sim_seconds: float, timeout: float = 120.0) -> None:
    """Let the vehicle run until its telemetry says ``sim_seconds`` of simulation time have
    passed (LOCAL_POSITION_NED.time_boot_ms): a run of a known length whatever the wall clock
    and the machine's load; ``timeout`` (wall) is only a hang guard."""
    msg = stack.recv("LOCAL_POSITION_NED", timeout, lambda m: m.time_boot_ms >= 1000 * sim_seconds)
    assert msg is not None, f"simulation time did not reach {sim_seconds:g} s"


def start_recorder(stack, path, *extra: str, timeout: float = 60.0):
    """`groundstation record` on the stack's bus, once it records: its file begun, so its bus
    is open and its subscription follows at once. (Something listening on the rendezvous is
    not enough: on a loaded machine the recorder was still starting when the test stopped it,
    and a recorder stopped before it records exits 0 with no file.)"""
    recorder = stack.recorder(path, *extra)
    begun = wait_for(lambda: path.exists() and path.stat().st_size > 0, timeout, period=0.05)
    assert begun, f"the recorder did not begin {path}: {recorder.output()[-2000:]}"
    return recorder
