"""DroneKit 2 (dronekit2, DroneKit-Python's maintained fork) as its documentation writes
scripts, against the real `sitl` and `autopilot` with the default (ArduPilot) identity:
connect with wait_ready=True, parameters read and set, an attribute listener, arm and GUIDED
with simple_goto to a point, and a mission uploaded with commands.upload() and flown in AUTO
to its end; with the navigation sensors (`sitl --nav sensors`), the examples' wait
`while not vehicle.is_armable` and an arm on the estimate.

DroneKit's calls take timeouts (connect's timeout and heartbeat_timeout, upload's and
wait_for's timeout): every wait here has one. The simulator runs in lockstep; nothing here
measures wall-clock time, only whether things happen within a bound.
"""

import math
import threading
import time

import pytest
from dronekit import Command, LocationGlobalRelative, VehicleMode, connect
from pymavlink import mavutil

from tools.stack import Stack

M = mavutil.mavlink
WAIT_S = 60.0
"""The bound on each wait for the vehicle to do something (wall seconds; lockstep is faster)."""


def dronekit_connect(stack):
    """DroneKit's documented connect, listening where the vehicle sends."""
    return connect(
        f"udpin:127.0.0.1:{stack.gcs_port}", wait_ready=True, timeout=60, heartbeat_timeout=30
    )


@pytest.fixture
def vehicle(stack):
    v = dronekit_connect(stack)
    yield v
    v.close()


@pytest.fixture
def sensor_vehicle(tmp_path):
    """The vehicle flying on its estimator: the simulator sends the navigation sensors."""
    stack = Stack(tmp_path, nav="sensors")
    stack.sitl("--lockstep")
    stack.autopilot()
    v = dronekit_connect(stack)
    yield v
    v.close()
    stack.close()


def metres_between(a, b) -> float:
    """Ground distance of two locations (DroneKit's examples' get_distance_metres)."""
    dlat, dlon = b.lat - a.lat, b.lon - a.lon
    return math.hypot(dlat, dlon * math.cos(math.radians(a.lat))) * 1.113195e5


def offset(location, north_m: float, east_m: float, alt: float) -> LocationGlobalRelative:
    """DroneKit's examples' get_location_metres, with the altitude given (negative below)."""
    earth = 6378137.0
    lat = location.lat + math.degrees(north_m / earth)
    lon = location.lon + math.degrees(east_m / (earth * math.cos(math.radians(location.lat))))
    return LocationGlobalRelative(lat, lon, alt)


def arm_in(vehicle, mode: str) -> None:
    """The examples' arm_and_takeoff without the takeoff: mode, arm, wait until armed."""
    vehicle.mode = VehicleMode(mode)
    vehicle.wait_for(lambda: vehicle.mode.name == mode, timeout=WAIT_S)
    deadline = time.monotonic() + WAIT_S
    while not vehicle.armed:  # the first fix may still be on its way
        assert time.monotonic() < deadline, "never armed"
        vehicle.armed = True
        time.sleep(0.5)


def test_connect_waits_ready_and_reads_what_the_vehicle_is(vehicle):
    assert vehicle.gps_0.fix_type == 0 and vehicle.gps_0.satellites_visible == 0  # no GPS
    assert vehicle.version.autopilot_type == M.MAV_AUTOPILOT_ARDUPILOTMEGA
    assert vehicle.version.vehicle_type == M.MAV_TYPE_SUBMARINE
    assert vehicle.is_armable is False  # the ideal pose: no GPS (docs/clients.md)
    vehicle.wait_for(lambda: vehicle.location.global_frame.alt is not None, timeout=WAIT_S)
    assert vehicle.location.global_frame.alt == pytest.approx(0.0, abs=0.01)  # at the surface
    assert vehicle.location.global_relative_frame.lat == pytest.approx(36.7, abs=0.01)


def test_parameters_are_read_and_set_and_an_attribute_listener_fires(vehicle):
    before = vehicle.parameters["ADRC_Z_WC"]
    assert before is not None and before > 0
    wanted = round(before * 1.5, 3)
    heard = threading.Event()

    def listener(_, name, value):
        if value == pytest.approx(wanted, rel=1e-6):
            heard.set()

    vehicle.parameters.add_attribute_listener("ADRC_Z_WC", listener)
    vehicle.parameters["ADRC_Z_WC"] = wanted
    assert vehicle.parameters["ADRC_Z_WC"] == pytest.approx(wanted, rel=1e-6)
    assert heard.wait(WAIT_S)
    modes = []
    vehicle.add_attribute_listener("mode", lambda _, name, value: modes.append(value.name))
    vehicle.mode = VehicleMode("ALT_HOLD")
    vehicle.wait_for(lambda: "ALT_HOLD" in modes, timeout=WAIT_S)


def test_guided_simple_goto_reaches_the_point(vehicle):
    arm_in(vehicle, "GUIDED")
    here = vehicle.location.global_relative_frame
    target = offset(here, 8.0, -6.0, -3.0)
    vehicle.simple_goto(target)
    vehicle.wait_for(
        lambda: (
            metres_between(vehicle.location.global_relative_frame, target) < 0.3
            and abs(vehicle.location.global_relative_frame.alt - target.alt) < 0.3
        ),
        timeout=WAIT_S * 3,
        errmsg="simple_goto never got there",
    )


def test_a_mission_uploaded_with_commands_upload_is_flown_in_auto_to_its_end(vehicle):
    cmds = vehicle.commands
    cmds.download()
    cmds.wait_ready(timeout=WAIT_S)
    here = vehicle.location.global_relative_frame
    cmds.clear()
    frame, wp = M.MAV_FRAME_GLOBAL_RELATIVE_ALT, M.MAV_CMD_NAV_WAYPOINT
    cmds.add(Command(0, 0, 0, frame, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 0, 0, 10))
    points = [offset(here, 6.0, 0.0, -2.0), offset(here, 6.0, 6.0, -3.0), offset(here, 0, 6, -2)]
    for p in points:
        cmds.add(Command(0, 0, 0, frame, wp, 0, 0, 0, 0, 0, 0, p.lat, p.lon, p.alt))
    cmds.upload(timeout=WAIT_S)
    cmds.download()
    cmds.wait_ready(timeout=WAIT_S)
    assert cmds.count == 4  # takeoff (skipped when reached) and the three waypoints
    reached = []
    vehicle.add_message_listener("MISSION_ITEM_REACHED", lambda _, n, m: reached.append(m.seq))
    arm_in(vehicle, "AUTO")
    vehicle.wait_for(lambda: 4 in reached, timeout=WAIT_S * 3, errmsg="mission not finished")
    end = vehicle.location.global_relative_frame
    assert metres_between(end, points[-1]) < 0.5 and end.alt == pytest.approx(-2.0, abs=0.3)


def test_with_the_navigation_sensors_is_armable_returns_at_the_surface_and_the_vehicle_arms(
    sensor_vehicle,
):
    """The examples' arm_and_takeoff: wait until armable, then arm; at the surface the GPS has a
    fix and the estimate its absolute position (EKF_PRED_POS_HORIZ_ABS)."""
    v = sensor_vehicle
    deadline = time.monotonic() + WAIT_S
    while not v.is_armable:
        assert time.monotonic() < deadline, "never armable"
        time.sleep(0.5)
    assert v.gps_0.fix_type == 3 and v.ekf_ok
    assert (v.gps_0.satellites_visible, v.gps_0.eph) == (10, 100)  # the receiver's GPS_INPUT
    arm_in(v, "STABILIZE")
    assert v.armed
