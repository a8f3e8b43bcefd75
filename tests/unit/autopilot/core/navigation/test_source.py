"""The estimator in the loop: raw readings in, the fix flown on out. A constant-velocity run
at 30 m converges and its innovations are consistent; the start waits for a position fix;
bad data of every kind is refused, counted and changes nothing; the calibration parameters
correct the raw sensors. All in simulation time (100 Hz samples), seeded."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from autopilot.core.navigation.calibration import GRAVITY
from autopilot.core.navigation.source import HELD_MAX, NavSource
from autopilot.core.parameters import apply_parameter
from auvlink.nav_readings import DepthReading, DvlReading, GpsFix, ImuFrame, UsblFix
from tests.unit.autopilot.core.navigation.sensor_stream import FIELD_H, Stream, feed, fly

pytestmark = pytest.mark.timeout(60)

DOF = {"compass": 1, "depth": 1, "dvl": 3, "usbl": 3}


def test_a_constant_velocity_run_converges_with_consistent_innovations():
    source, stream = NavSource(), Stream(seed=11)
    nis: dict[str, list[float]] = {k: [] for k in DOF}
    for _ in range(round(200.0 / 0.01)):
        fix = feed(source, *stream.step())
        if stream.t > 30.0:
            for v in source.verdicts:
                if v.sensor in DOF and v.verdict == "fused":
                    nis[v.sensor].append(v.nis)
        source.verdicts.clear()
    for kind, values in nis.items():
        n, k = len(values), DOF[kind]
        assert n > 150, kind
        lo, hi = scipy_stats.chi2.ppf([0.025, 0.975], n * k) / n
        assert lo < np.mean(values) < hi, (kind, np.mean(values), lo, hi)
    assert fix is not None and fix.t == pytest.approx(stream.t)
    assert math.hypot(fix.x - stream.x, fix.y - stream.y) < 0.5
    assert abs(fix.z - stream.z) < 0.05
    assert abs(math.remainder(fix.psi - stream.psi, math.tau)) < 0.02
    est = source.navigator.estimate()
    assert est.vn == pytest.approx(stream.vn, abs=0.02)
    assert est.ve == pytest.approx(stream.ve, abs=0.02)
    assert all(s.gated == 0 and s.refused == 0 for s in source.navigator.stats.values())
    assert source.good_t == pytest.approx(stream.t)  # depth fused in the last samples


def test_no_fix_until_a_position_fix_then_the_start_is_at_that_fix():
    source, stream = NavSource(), Stream(seed=2)
    fixes = [feed(source, *stream.step()) for _ in range(49)]  # the first USBL fix at 0.5 s
    assert fixes == [None] * 49 and not source.started
    while not source.started:
        fix = feed(source, *stream.step())
    assert fix is not None and fix.t == pytest.approx(stream.t)
    usbl_sd = 0.5 + 0.01 * 55.0
    assert math.hypot(fix.x - stream.x, fix.y - stream.y) < 4.0 * usbl_sd
    assert fix.z == pytest.approx(stream.z, abs=0.1)  # the depth sensor's, not the fix's
    assert fix.psi == pytest.approx(stream.psi, abs=0.05)  # the compass's
    assert source.good_t == fix.t
    est = source.navigator.estimate()
    assert math.sqrt(est.var_x) == pytest.approx(usbl_sd, rel=0.1)
    health = source.navigator.health()  # good at once: a vehicle at rest may arm
    assert health.attitude_ok and health.velocity_ok and health.position_ok


def test_a_gps_fix_at_the_surface_starts_it_too():
    source = NavSource()
    frame = ImuFrame(1.0, (0.0, 0.0, -GRAVITY), (0.0, 0.0, 0.0), (0.0, -FIELD_H, 0.4))
    fix = feed(source, [GpsFix(1.0, 3.0, 4.0), DepthReading(1.0, 0.2)], frame)
    assert fix is not None and (fix.x, fix.y, fix.z) == (3.0, 4.0, 0.2)
    assert fix.psi == pytest.approx(math.pi / 2)  # field along -y: heading east
    assert source.navigator.estimate().var_x == pytest.approx(source.navigator.gps_noise**2)


def test_before_the_start_bad_readings_are_counted_and_not_started_from():
    source = NavSource()
    frame = ImuFrame(1.0, (0.0, 0.0, -GRAVITY), (0.0, 0.0, 0.0), (FIELD_H, 0.0, 0.4))
    assert feed(source, [GpsFix(1.0, math.nan, 4.0), GpsFix(1.5, 1.0, 1.0)], frame) is None
    assert not source.started
    assert source.navigator.stats["gps"].rejected["nonfinite"] == 1
    assert source.navigator.stats["gps"].rejected["future"] == 1
    fix = feed(
        source,
        [GpsFix(1.01, 1.0, 2.0)],
        ImuFrame(1.01, frame.accel, frame.gyro, frame.mag),
    )
    assert fix is not None and (fix.x, fix.y) == (1.0, 2.0)
    assert source.navigator.stats["gps"].rejected["nonfinite"] == 1  # kept through the start
    assert [v.verdict for v in source.verdicts] == ["nonfinite", "future"]


def _settled(seed: int) -> tuple[NavSource, Stream]:
    source, stream = NavSource(), Stream(seed=seed)
    fly(source, stream, 20.0)
    source.verdicts.clear()
    return source, stream


def test_bad_data_of_every_kind_is_refused_counted_and_changes_nothing():
    """Two sources fed the same run; one gets bad readings besides (and a NaN field for its
    compass, and two bad IMU frames the other never sees): their estimates stay equal."""
    bad, stream = _settled(seed=5)
    good, twin = _settled(seed=5)
    injected: list[str] = []
    for i in range(500):
        readings, frame = stream.step()
        twin.step()
        t = frame.t
        if 100 <= i < 480:  # no acoustic fix for 3.8 s: one measured 3 s ago is too old
            readings = [r for r in readings if not isinstance(r, UsblFix)]
        extra: list = []
        if i == 10:
            extra = [DepthReading(t, math.nan), DepthReading(t - 5.0, 30.0),
                     DepthReading(t + 1.0, 30.0), DepthReading(t, 300.0)]  # fmt: skip
            injected += ["depth nonfinite", "depth backwards", "depth future", "depth jump"]
        elif i == 20:
            extra = [DvlReading(t, 0.2, 0.1, 0.0, valid=False), DvlReading(t, 9.0, 0.0, 0.0),
                     DvlReading(t, math.inf, 0.0, 0.0)]  # fmt: skip
            injected += ["dvl invalid", "dvl jump", "dvl nonfinite"]
        elif i == 30:
            extra = [UsblFix(t - 5.0, 1.0, 2.0, 30.0, 40.0), UsblFix(t + 0.5, 1.0, 2.0, 30.0, 40.0),
                     GpsFix(t, math.nan, 1.0)]  # fmt: skip
            injected += ["usbl backwards", "usbl future", "gps nonfinite"]
        elif i == 470:
            extra = [UsblFix(t - 3.0, 1.0, 2.0, 30.0, 40.0)]
            injected.append("usbl too_old")
        elif i == 40 and frame.mag is not None:
            bad_frame = ImuFrame(t, frame.accel, frame.gyro, (math.nan, 0.0, 0.4))
            feed(good, readings, ImuFrame(t, frame.accel, frame.gyro, None))
            feed(bad, readings, bad_frame)
            injected.append("compass nonfinite")
            continue
        elif i in (50, 60):
            # a frame of garbage between two samples: the other source never sees it
            garbage = (ImuFrame(t - 0.005, (math.nan, 0.0, -GRAVITY), (0.0, 0.0, 0.0), None)
                       if i == 50 else ImuFrame(t - 0.005, (0.0, 0.0, -GRAVITY),
                                                (0.0, 0.0, 40.0), None))  # fmt: skip
            bad.sample(garbage)
            injected.append("imu nonfinite" if i == 50 else "imu jump")
        feed(good, readings, frame)
        feed(bad, readings + extra, frame)
    assert good.navigator.estimate() == bad.navigator.estimate()
    assert good.fix == bad.fix
    refused = [f"{v.sensor} {v.verdict}" for v in bad.verdicts if v.verdict not in ("fused",)]
    assert sorted(refused) == sorted(injected)
    for kind_reason in injected:
        kind, reason = kind_reason.split()
        assert bad.navigator.stats[kind].rejected[reason] >= 1
    total = sum(s.refused for s in bad.navigator.stats.values())
    assert total == len(injected)
    assert sum(s.refused for s in good.navigator.stats.values()) == 0
    assert all(not v.innovation and math.isnan(v.nis) for v in bad.verdicts
               if v.verdict not in ("fused", "gated"))  # fmt: skip
    line = bad.counts_line()
    assert "depth " in line and "nonfinite 4" in line and "too_old 1" in line


def test_the_failsafe_clock_follows_fused_aiding_readings_not_the_compass():
    source, stream = _settled(seed=7)
    good_t = source.good_t
    for _ in range(200):  # 2 s of IMU and compass only: a navigation dropout
        _, frame = stream.step()
        fix = source.sample(frame)
    assert source.good_t == good_t and fix.t == pytest.approx(stream.t)
    stream.delayed.clear()
    for _ in range(5):  # depth again at the fifth sample
        fix = feed(source, *stream.step())
    assert source.good_t == pytest.approx(stream.t)


def test_a_restart_waits_for_a_new_first_fix():
    source, stream = _settled(seed=8)
    source.restart()
    assert source.fix is None and not source.started
    assert source.sample(stream.step()[1]) is None


def test_compass_offsets_of_minus_the_bias_give_the_heading_without_it():
    """COMPASS_OFS (mGauss) is added to the raw field: set to minus the simulator's hard-iron
    bias it removes the heading error that bias makes."""
    bias = (0.04, 0.06)  # gauss, across the field: about 15 degrees of heading error
    biased, corrected = NavSource(), NavSource()
    for axis, b in zip("XY", bias, strict=True):
        apply_parameter(corrected.calibration, f"COMPASS_OFS_{axis}", -b * 1000.0)
    stream_a, stream_b = Stream(seed=9, mag_bias=bias), Stream(seed=9, mag_bias=bias)
    fly(biased, stream_a, 20.0)
    fly(corrected, stream_b, 20.0)
    raw = math.atan2(-(-FIELD_H * math.sin(0.6) + bias[1]), FIELD_H * math.cos(0.6) + bias[0])
    assert abs(raw - 0.6) > 0.15
    assert abs(math.remainder(corrected.fix.psi - stream_b.psi, math.tau)) < 0.02
    assert abs(math.remainder(biased.fix.psi - raw, math.tau)) < 0.05  # flies on the bias


def test_a_start_under_way_takes_its_velocity_from_the_dvl_without_gating_it():
    source, stream = NavSource(), Stream(seed=12, vn=1.2, ve=-0.5)
    fly(source, stream, 10.0)
    dvl = source.navigator.stats["dvl"]
    assert dvl.gated == 0 and dvl.fused >= 45
    est = source.navigator.estimate()
    assert (est.vn, est.ve) == pytest.approx((1.2, -0.5), abs=0.03)


def test_readings_without_samples_are_held_in_bounded_memory_the_newest_kept():
    source, stream = _settled(seed=13)
    t = stream.t
    for k in range(10_000):
        source.take(DepthReading(t - 1.0 + k * 1e-4, 30.0))
    source.verdicts.clear()
    source.sample(stream.step()[1])
    depth = [v for v in source.verdicts if v.sensor == "depth"]
    assert len(depth) == HELD_MAX
    assert depth[0].stamp == pytest.approx(t - 1.0 + (10_000 - HELD_MAX) * 1e-4)
