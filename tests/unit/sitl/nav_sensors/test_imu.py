"""The IMU: white noise of its density, its turn-on bias, its bias walk and a drift fault."""

import math
import random
from dataclasses import replace

import numpy as np

from auvlink.vehicle import ImuSpec
from sitl.dynamics import GRAVITY
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.imu import Imu
from sitl.nav_sensors.normal import BLOCK_ROWS
from tests.unit.sitl.nav_sensors.stats import assert_gaussian

PERIOD = 0.01
STILL = (0.0, 0.0, -GRAVITY)
N = 4000


def _readings(spec: ImuSpec, r: float = 0.0, faults: NavFaults | None = None, n: int = N):
    imu = Imu(spec, PERIOD, random.Random(3))
    return [imu.measure(r, STILL, faults or NavFaults()) for _ in range(n)]


def test_noise_has_the_density_per_root_hertz_and_the_bias_its_mean():
    spec = replace(ImuSpec(), gyro_bias_walk=0.0, accel_bias_walk=0.0)
    out = _readings(spec, r=0.1)
    gyro_sd = spec.gyro_noise / math.sqrt(PERIOD)
    accel_sd = spec.accel_noise / math.sqrt(PERIOD)
    for axis in range(3):
        rate = 0.1 if axis == 2 else 0.0
        assert_gaussian([g[axis] for _, g in out], rate + spec.gyro_bias[axis], gyro_sd)
        assert_gaussian([a[axis] for a, _ in out], STILL[axis] + spec.accel_bias[axis], accel_sd)


def test_the_biases_walk_by_their_random_walk_density():
    spec = replace(ImuSpec(), gyro_noise=0.0, accel_noise=0.0, gyro_bias_walk=1e-3,
                   accel_bias_walk=2e-3)  # fmt: skip
    steps, seeds = 100, 400
    gyro_end, accel_end = [], []
    for seed in range(seeds):
        imu = Imu(spec, PERIOD, random.Random(seed))
        for _ in range(steps):
            imu.measure(0.0, STILL, NavFaults())
        gyro_end.append(imu.gyro_bias[2] - spec.gyro_bias[2])
        accel_end.append(imu.accel_bias[0] - spec.accel_bias[0])
    elapsed = steps * PERIOD
    assert_gaussian(gyro_end, 0.0, spec.gyro_bias_walk * math.sqrt(elapsed))
    assert_gaussian(accel_end, 0.0, spec.accel_bias_walk * math.sqrt(elapsed))


def test_a_drift_fault_adds_to_the_bias():
    spec = replace(ImuSpec(), gyro_noise=0.0, accel_noise=0.0, gyro_bias_walk=0.0,
                   accel_bias_walk=0.0)  # fmt: skip
    faults = NavFaults(gyro_drift=(0.0, 0.0, 0.01), accel_drift=(0.05, 0.0, 0.0))
    accel, gyro = _readings(spec, faults=faults, n=1)[0]
    assert gyro[2] == spec.gyro_bias[2] + 0.01
    assert accel[0] == spec.accel_bias[0] + 0.05
    assert accel[2] == -GRAVITY + spec.accel_bias[2]


def test_block_drawn_readings_are_those_of_one_draw_at_a_time():
    """The noise is drawn a block of samples at once and the bias walk summed over the block:
    the readings are bit for bit those of drawing and adding one number at a time from the
    same stream, across block boundaries and with a drift fault."""
    spec = replace(ImuSpec(), gyro_bias_walk=1e-3, accel_bias_walk=2e-3)
    imu = Imu(spec, PERIOD, random.Random(11))
    stream = np.random.default_rng(random.Random(11).getrandbits(64))
    gyro_bias, accel_bias = list(spec.gyro_bias), list(spec.accel_bias)
    root = math.sqrt(PERIOD)
    faults = NavFaults(gyro_drift=(0.0, 1e-3, 0.0))
    for k in range(2 * BLOCK_ROWS + 3):
        accel = (0.1 * k, -0.2, -GRAVITY)
        force, gyro = imu.measure(0.05, accel, faults)
        n = [float(stream.standard_normal()) for _ in range(12)]
        sg, sa = spec.gyro_noise / root, spec.accel_noise / root
        drift = faults.gyro_drift
        want_gyro = (
            gyro_bias[0] + drift[0] + sg * n[0],
            gyro_bias[1] + drift[1] + sg * n[1],
            0.05 + gyro_bias[2] + drift[2] + sg * n[2],
        )
        want_force = tuple(accel[i] + accel_bias[i] + 0.0 + sa * n[3 + i] for i in range(3))
        assert (force, gyro) == (want_force, want_gyro), k
        for i in range(3):
            gyro_bias[i] += spec.gyro_bias_walk * root * n[6 + i]
            accel_bias[i] += spec.accel_bias_walk * root * n[9 + i]
        assert imu.gyro_bias == gyro_bias and imu.accel_bias == accel_bias
