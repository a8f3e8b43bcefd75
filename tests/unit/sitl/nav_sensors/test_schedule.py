"""The sensor suite: each sensor at its rate in simulation time, the aiding readings before the
sample's IMU frame, the USBL's fix after its travel time, dropouts, and one seed one run."""

import collections
import math
from dataclasses import replace

import pytest

from autopilot.core.navigation.estimator import PARAMETERS
from auvlink.nav_readings import ImuFrame
from auvlink.vehicle import SensorsSpec, load_vehicle
from sitl.dynamics import VehicleModel, VehicleState
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.readings import DvlPing, GpsReading, PressureReading, UsblReading
from sitl.nav_sensors.schedule import NavSensors

AUV = load_vehicle("auv")
PERIOD = 0.01


def _fly(sensors: NavSensors, start: VehicleState, seconds: float, thrust=None):
    """(delivery time, reading) of every reading over ``seconds`` of a real model's flight."""
    model = VehicleModel(AUV, start)
    if thrust is not None:
        model.command_thrust(thrust)
    out = []
    for _ in range(round(seconds / PERIOD)):
        out += [(model.t, r) for r in sensors.sample(model.state, model.specific_force())]
        model.advance(PERIOD)
    return out


def _at_depth(z: float) -> VehicleState:
    return VehicleState(0.0, 0.0, 0.0, z, 0.0, 0.0, 0.0, 0.0, 0.0)


def test_each_sensor_at_its_rate_and_the_imu_frame_last():
    out = _fly(NavSensors(AUV.sensors, PERIOD, seed=1), _at_depth(0.1), 10.0)
    kinds = collections.Counter(type(r) for _, r in out)
    assert kinds[ImuFrame] == 1000
    assert kinds[PressureReading] == 200
    assert kinds[DvlPing] == 0  # 79.9 m above the bottom: beyond the DVL's 50 m
    assert kinds[GpsReading] == 50
    assert kinds[UsblReading] in (9, 10)  # the last is still on its way at 10 s
    frames = [r for _, r in out if isinstance(r, ImuFrame)]
    assert sum(f.mag is not None for f in frames) == 500  # 50 Hz of 100
    by_sample = collections.defaultdict(list)
    for t, r in out:
        by_sample[t].append(r)
    assert all(isinstance(rs[-1], ImuFrame) and rs[-1].t == t for t, rs in by_sample.items())
    assert all(not isinstance(r, ImuFrame) for rs in by_sample.values() for r in rs[:-1])


def test_at_rest_the_accelerometer_reads_minus_g_up():
    out = _fly(NavSensors(AUV.sensors, PERIOD), _at_depth(30.0), 5.0)
    az = [r.accel[2] for _, r in out if isinstance(r, ImuFrame)]
    assert sum(az) / len(az) == pytest.approx(-9.80665 + AUV.sensors.imu.accel_bias[2], abs=0.01)


def test_the_dvl_pings_at_its_rate_with_lock_and_gps_goes_on_diving():
    dive = [0.0] * 4 + [150.0] * 4
    out = _fly(NavSensors(AUV.sensors, PERIOD, seafloor_depth=30.0), _at_depth(0.0), 20.0, dive)
    gps = [r for _, r in out if isinstance(r, GpsReading)]
    dvl = [r for _, r in out if isinstance(r, DvlPing)]
    assert gps and len(gps) < 20 * 5
    assert dvl and min(p.altitude for p in dvl) > 0.05
    assert all(p.altitude <= 50.0 for p in dvl) and len(dvl) == 20 * 5


def test_an_acoustic_fix_arrives_its_travel_time_late():
    spec = replace(AUV.sensors, usbl=replace(AUV.sensors.usbl, outlier_probability=0.0))
    out = _fly(NavSensors(spec, PERIOD), _at_depth(600.0), 6.0)
    fixes = [(t, r) for t, r in out if isinstance(r, UsblReading)]
    assert len(fixes) == 6  # at 0..5 s, each 0.5 s on its way
    for delivered, fix in fixes:
        delay = fix.reading.slant_range / 1500.0 + 0.1
        assert fix.t + delay - 1e-9 <= delivered < fix.t + delay + PERIOD
        assert fix.t == pytest.approx(round(fix.t))  # measured on the second


def test_a_navigation_dropout_silences_the_aiding_sensors_not_the_imu():
    sensors = NavSensors(AUV.sensors, PERIOD, faults=NavFaults(aiding_lost=True),
                         seafloor_depth=40.0)  # fmt: skip
    out = _fly(sensors, _at_depth(0.1), 3.0)
    assert {type(r) for _, r in out} == {ImuFrame}
    assert sum(r.mag is not None for _, r in out) == 150


def test_one_seed_gives_the_same_readings_and_another_seed_others():
    def run(seed):
        return _fly(NavSensors(AUV.sensors, PERIOD, seed=seed, seafloor_depth=20.0),
                    _at_depth(0.2), 3.0, [20.0] * 8)  # fmt: skip

    first, again, other = run(7), run(7), run(8)
    assert first == again
    assert len(first) == len(other) and first != other
    assert [type(r) for _, r in first] == [type(r) for _, r in other]


def test_the_defaults_are_the_estimators_noise():
    """The filter's model is the truth's on the default vehicle (NAV_* against [sensors])."""
    nav = {p.name: p.default for p in PARAMETERS}
    s = SensorsSpec()
    assert s.imu.gyro_noise == nav["NAV_GYR_NSE"]
    assert s.imu.gyro_bias_walk == nav["NAV_GBIAS_PNSE"]
    assert s.imu.accel_noise == nav["NAV_ACC_NSE"]
    assert s.imu.accel_bias_walk == nav["NAV_ABIAS_PNSE"]
    assert s.dvl.noise == nav["NAV_DVL_NSE"]
    assert s.pressure.noise == nav["NAV_DPTH_NSE"]
    assert s.gps.noise == nav["NAV_GPS_NSE"]
    assert (s.usbl.noise, s.usbl.range_noise) == (nav["NAV_USBL_NSE"], nav["NAV_USBL_RNSE"])
    horizontal = math.hypot(s.compass.earth_field[0], s.compass.earth_field[1])
    assert math.isclose(s.compass.noise / 1000.0 / horizontal, nav["NAV_MAG_NSE"], rel_tol=0.01)
