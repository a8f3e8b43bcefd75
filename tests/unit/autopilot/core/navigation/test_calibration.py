"""The calibration parameters as ArduPilot applies them, checked against the simulator's own
sensors: COMPASS_OFS = -hard_iron of the vehicle file gives the true heading, the IMU offsets
are subtracted, a compass not there or not used gives no heading."""

from __future__ import annotations

import math
import random

import pytest

from autopilot.core.navigation.calibration import GRAVITY, SensorCalibration
from autopilot.core.parameters import apply_parameter
from auvlink.nav_readings import ImuFrame
from auvlink.vehicle import load_vehicle
from sitl.nav_sensors.compass import Compass
from sitl.nav_sensors.faults import NavFaults
from tests.unit.autopilot.core.navigation.sensor_stream import FIELD_H

pytestmark = pytest.mark.timeout(60)


def test_the_simulators_compass_corrected_by_minus_its_hard_iron_gives_the_true_heading():
    spec = load_vehicle("auv").sensors.compass
    compass, faults = Compass(spec, random.Random(3)), NavFaults()
    raw, corrected = SensorCalibration(), SensorCalibration()
    for axis, bias in zip("XYZ", spec.hard_iron, strict=True):
        apply_parameter(corrected, f"COMPASS_OFS_{axis}", -bias)
    worst_raw = worst = 0.0
    for k in range(360):
        psi = math.remainder(math.radians(k), math.tau)
        frame = ImuFrame(k * 0.02, (0.0, 0.0, -GRAVITY), (0.0, 0.0, 0.0),
                         compass.measure(psi, faults))  # fmt: skip
        worst_raw = max(worst_raw, abs(math.remainder(raw.heading(frame).psi - psi, math.tau)))
        worst = max(worst, abs(math.remainder(corrected.heading(frame).psi - psi, math.tau)))
    assert worst_raw > 0.1  # the bias turns the heading by up to about 0.13 rad
    assert worst < 4.0 * 0.01  # what is left is the 0.01 rad noise


def test_imu_offsets_are_subtracted_and_gravity_added_back():
    cal = SensorCalibration()
    for axis, value in zip("XYZ", (0.1, -0.2, 0.3), strict=True):
        apply_parameter(cal, f"INS_ACCOFFS_{axis}", value)
    apply_parameter(cal, "INS_GYROFFS_Z", 0.01)
    sample = cal.imu_sample(ImuFrame(2.0, (0.1, -0.2, 0.3 - GRAVITY), (0.0, 0.0, 0.01), None))
    assert (sample.t, sample.r, sample.ax, sample.ay) == (2.0, 0.0, 0.0, 0.0)
    assert sample.az == pytest.approx(0.0, abs=1e-12)


def test_no_compass_in_use_no_heading_fused():
    cal = SensorCalibration()
    frame = ImuFrame(1.0, (0.0, 0.0, -GRAVITY), (0.0, 0.0, 0.0), (FIELD_H, 0.0, 0.4))
    assert cal.heading(frame) is not None
    apply_parameter(cal, "COMPASS_USE", 0)
    assert cal.heading(frame) is None
    apply_parameter(cal, "COMPASS_USE", 1)
    apply_parameter(cal, "COMPASS_DEV_ID", 0)  # no compass there
    assert cal.heading(frame) is None


def test_a_bad_calibration_value_is_refused():
    cal = SensorCalibration()
    with pytest.raises(ValueError, match="COMPASS_USE"):
        apply_parameter(cal, "COMPASS_USE", math.nan)
    assert cal.compass_used
