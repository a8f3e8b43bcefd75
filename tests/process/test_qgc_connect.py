"""QGroundControl's initial connect against the real `sitl` and `autopilot`, over real UDP, as
its sources do it (tools/qgc_connect.py replays them; mavlink/qgroundcontrol 5.x):

1. REQUEST_MESSAGE AUTOPILOT_VERSION (src/Vehicle/InitialConnectStateMachine.cc,
   _stateRequestAutopilotVersion): the firmware version decides which ArduSub pages QGC
   shows (src/AutoPilotPlugins/APM/APMAutoPilotPlugin.cc) and whether it nags
   (src/FirmwarePlugin/FirmwarePlugin.cc, OFFICIAL builds only);
2. REQUEST_MESSAGE AVAILABLE_MODES (StandardModes.cc), COMPONENT_METADATA and
   COMPONENT_INFORMATION (ComponentInformationManager.cc), each sent up to 3 times
   (Vehicle::_mavCommandMaxRetryCount) until acked;
3. the parameters as one MAVLink FTP download of ``@PARAM/param.pck``
   (src/FactSystem/ParameterLoadStateMachine.cc, ParameterManager.cc) by FTPManager's state
   machine (src/Vehicle/FTPManager.cc): OpenFileRO, BurstReadFile of 239 bytes, ReadFile per
   hole, ResetSessions, each answer awaited _ackOrNakTimeoutMsecs = 1000 ms and a request
   resent _maxRetry = 3 times (src/Vehicle/FTPManager.h).

QGroundControl speaks every STATUSTEXT of NOTICE or worse aloud (src/Vehicle/Vehicle.cc), so
the whole connect must send none with a severity of 5 (NOTICE) or less.
"""

from __future__ import annotations

import numpy as np
from pymavlink import mavutil

from tools.qgc_connect import (
    ROUTINE_REQUESTS,
    FtpClient,
    decode_param_pck,
    param_request_list,
    request_message,
)
from tools.stack import Stack

mav = mavutil.mavlink
QGC_SUB_PAGE_PARAMETERS = {
    # src/AutoPilotPlugins/APM/APMPowerComponent.qml and APMPowerComponentSummary.qml read
    # BATT_MONITOR (a missing one is reported); with the monitor on and no BATT_CAPACITY the
    # page asks for a reboot, and the older APMPowerComponent.cc reads BATT_CAPACITY for
    # setupComplete (it must not be 0).
    "BATT_MONITOR": 7,
    "BATT_CAPACITY": 60_000,
    # APMSafetyComponentSub.qml / APMSafetyComponentSummarySub.qml (QGC 4.x, 5.0) and
    # APMFlightSafetyComponentSub.qml / APMFailsafesComponentSummarySub.qml (5.x master)
    # read these with reportMissing; BATT_FS_LOW_ACT, BATT_LOW_VOLT, BATT_LOW_MAH without it.
    # ARMING_CHECK is reported missing by the 4.x/5.0 page (its Arming Checks bitmask, "all"
    # first), not by master's.
    "FS_GCS_ENABLE": None,
    "FS_EKF_ACTION": 1,
    "FS_EKF_THRESH": None,
    "ARMING_CHECK": 1,
    "FS_LEAK_ENABLE": 1,
    "LEAK1_PIN": -1,
    "LEAK1_LOGIC": 0,
    "FS_PILOT_INPUT": None,
    "FS_PILOT_TIMEOUT": None,
    "FS_PRESS_ENABLE": 0,
    "FS_PRESS_MAX": 105_000,
    "FS_TEMP_ENABLE": 0,
    "FS_TEMP_MAX": 62,
    "BATT_FS_LOW_ACT": None,
    "BATT_LOW_VOLT": None,
    "BATT_LOW_MAH": None,
    # APMSubFrameComponent.qml and APMSubFrameComponentSummary.qml: FRAME_CONFIG, 2 is
    # "Vectored-6DOF", the bundled vehicle's frame.
    "FRAME_CONFIG": 2,
}
"""What QGroundControl's ArduSub pages read (its sources, files named), with the bundled
vehicle's value where this vehicle fixes or defaults it to ArduSub's (None: any)."""
PARAM_KINDS = {mav.MAV_PARAM_TYPE_INT32: 3, mav.MAV_PARAM_TYPE_REAL32: 4}
"""PARAM_VALUE's type and the AP_Param type param.pck gives the same parameter."""


def connect(stack: Stack):
    """The pair started in lockstep and a ground station heard by the vehicle: (autopilot,
    link, every STATUSTEXT the link hears from now on as (severity, text))."""
    stack.sitl("--lockstep")
    ap = stack.autopilot()
    link = stack.gcs()
    texts: list[tuple[int, str]] = []
    link.message_hooks.append(
        lambda _, msg: msg.get_type() == "STATUSTEXT" and texts.append((msg.severity, msg.text))
    )
    stack.wait_heartbeat()
    stack.send_gcs_heartbeat()
    return ap, link, texts


def test_qgroundcontrol_connects_quietly_and_loads_every_parameter_in_one_ftp_transfer(stack):
    ap, link, texts = connect(stack)

    ack, version = request_message(
        link, stack.sysid, mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION, "AUTOPILOT_VERSION"
    )
    assert ack.result == mav.MAV_RESULT_ACCEPTED and version is not None
    sw = version.flight_sw_version
    assert (sw >> 24, sw >> 16 & 0xFF) >= (4, 0)
    assert sw & 0xFF == mav.FIRMWARE_VERSION_TYPE_DEV
    assert version.capabilities & mav.MAV_PROTOCOL_CAPABILITY_FTP

    for msgid in ROUTINE_REQUESTS:
        ack, _ = request_message(link, stack.sysid, msgid)
        assert ack is not None and ack.result == mav.MAV_RESULT_FAILED, msgid

    download = FtpClient(link, stack.sysid).download()
    assert download.error == "" and download.requests["OpenFileRO"] == 1, download
    packed = decode_param_pck(download.data)

    listed = param_request_list(link, stack.sysid)
    assert packed.count == packed.total == len(listed) == len(packed.params)
    for index, entry in enumerate(packed.params):
        value, kind, at, _ = listed[entry.name]
        assert at == index and PARAM_KINDS[kind] == entry.kind, entry
        assert np.float32(entry.value) == np.float32(value), entry

    assert not [t for t in texts if t[0] <= mav.MAV_SEVERITY_NOTICE], texts
    assert ap.alive()


def test_every_parameter_qgroundcontrols_sub_pages_read_is_there_with_ardusubs_meaning(stack):
    stack.sitl("--lockstep")
    stack.autopilot()
    link = stack.gcs()
    stack.wait_heartbeat()
    listed = param_request_list(link, stack.sysid)
    missing = sorted(set(QGC_SUB_PAGE_PARAMETERS) - set(listed))
    assert not missing, missing
    for name, expected in QGC_SUB_PAGE_PARAMETERS.items():
        if expected is not None:
            assert listed[name][0] == expected, (name, listed[name])
            assert listed[name][1] == mav.MAV_PARAM_TYPE_INT32, name  # ArduSub's are integers


def sensors_page_needs_calibration(params: dict[str, float]) -> dict[str, bool]:
    """What QGroundControl's Sensors page decides from the parameters
    (src/AutoPilotPlugins/APM/APMSensorsComponent.cc, compassSetupNeeded and
    accelSetupNeeded): a compass that is there (COMPASS_DEV_IDn not 0) and used
    (COMPASS_USEn) needs calibration if any of its COMPASS_OFSn_X/Y/Z is exactly 0; the
    accelerometer if INS_ACCOFFS_X, _Y and _Z are all 0. Every parameter read must exist."""
    compass = False
    for n in ("", "2", "3"):
        if params[f"COMPASS_DEV_ID{n}"] != 0 and params[f"COMPASS_USE{n}"] != 0:
            compass |= any(params[f"COMPASS_OFS{n}_{axis}"] == 0.0 for axis in "XYZ")
    accel = all(params[f"INS_ACCOFFS_{axis}"] == 0.0 for axis in "XYZ")
    return {"compass": compass, "accel": accel}


def test_with_the_navigation_sensors_qgroundcontrol_finds_them_calibrated_and_hears_no_alarm(
    tmp_path,
):
    """The default simulator (the navigation sensors): the connect's parameter download holds
    every parameter the Sensors page reads, its compass is there and calibrated, its
    accelerometer calibrated (so QGC opens no setup page), and nothing is said above INFO."""
    stack = Stack(tmp_path, nav="sensors")
    try:
        ap, link, texts = connect(stack)
        download = FtpClient(link, stack.sysid).download()
        assert download.error == "", download
        params = {e.name: e.value for e in decode_param_pck(download.data).params}
        assert params["COMPASS_DEV_ID"] != 0 and params["COMPASS_USE"] == 1
        assert sensors_page_needs_calibration(params) == {"compass": False, "accel": False}
        assert not [t for t in texts if t[0] <= mav.MAV_SEVERITY_NOTICE], texts
        assert ap.alive()
    finally:
        stack.close()
