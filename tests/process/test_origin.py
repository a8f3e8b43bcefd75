"""`autopilot --origin LAT,LON`: the geodetic origin of the local frame, in every message that
carries a latitude and longitude (wrong values: tests/process/test_command_lines.py)."""

from __future__ import annotations

import pytest

from auvlink.geo import GeoOrigin

SYDNEY = GeoOrigin(-33.86, 151.21)


def _global_messages(stack) -> dict:
    """GPS_GLOBAL_ORIGIN, HOME_POSITION, a LOCAL_POSITION_NED and the next
    GLOBAL_POSITION_INT."""
    got = {
        name: stack.recv(name, 15.0)
        for name in ("GPS_GLOBAL_ORIGIN", "HOME_POSITION", "LOCAL_POSITION_NED")
    }
    local = got["LOCAL_POSITION_NED"]
    got["GLOBAL_POSITION_INT"] = stack.recv(
        "GLOBAL_POSITION_INT", 15.0, lambda m: m.time_boot_ms >= local.time_boot_ms
    )
    assert all(got.values()), got
    return got


def _assert_about(stack, origin: GeoOrigin) -> None:
    got = _global_messages(stack)
    for name in ("GPS_GLOBAL_ORIGIN", "HOME_POSITION"):
        m = got[name]
        assert (m.latitude, m.longitude) == (round(origin.lat * 1e7), round(origin.lon * 1e7))
    local, fix = got["LOCAL_POSITION_NED"], got["GLOBAL_POSITION_INT"]
    expected = origin.to_geodetic(local.x, local.y, local.z)
    # the vehicle rests (disarmed, no current): both instants are the same place to 1 cm
    assert fix.lat == pytest.approx(expected.lat * 1e7, abs=1.0)
    assert fix.lon == pytest.approx(expected.lon * 1e7, abs=1.5)
    assert fix.relative_alt == pytest.approx(expected.alt * 1e3, abs=10)


def test_the_global_messages_follow_the_origin_given(stack):
    """Given as --origin=LAT,LON (a southern latitude starts with '-')."""
    stack.sitl("--lockstep")
    stack.autopilot(f"--origin={SYDNEY.lat},{SYDNEY.lon}")
    stack.wait_heartbeat()
    _assert_about(stack, SYDNEY)


@pytest.mark.xfail(
    strict=True,
    reason="autopilot/main.py: argparse takes '--origin -33.86,151.21' for an option "
    "('expected one argument'): a southern origin must be written --origin=-33.86,151.21",
)
def test_a_southern_origin_can_be_given_as_a_separate_argument(stack):
    stack.sitl("--lockstep")
    ap = stack.autopilot("--origin", f"{SYDNEY.lat},{SYDNEY.lon}")
    hb = None
    for _ in range(60):  # 30 s at most, less once the process has exited
        if hb is not None or not ap.alive():
            break
        hb = stack.recv("HEARTBEAT", 0.5)
    assert hb is not None, ap.output()
    _assert_about(stack, SYDNEY)
