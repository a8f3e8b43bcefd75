"""The navigation estimator on a synthetic 4-DOF run: convergence, consistency, biases, DVL
loss, delayed and bad fixes. All in simulation time (100 Hz ticks)."""

import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from autopilot.core.navigation import Navigator
from autopilot.core.parameters import apply_parameter, field_of
from auvlink import nav_readings as sensors
from tests.unit.autopilot.core.navigation.truth import Run

pytestmark = pytest.mark.timeout(60)

DOF = {"compass": 1, "depth": 1, "dvl": 3, "usbl": 3}


def _fly_collecting_nis(run: Run, seconds: float, settle: float) -> dict[str, list[float]]:
    nis: dict[str, list[float]] = {k: [] for k in DOF}
    for _ in range(round(seconds / 0.01)):
        counts = {k: run.nav.stats[k].fused for k in DOF}
        run.step()
        for k in DOF:
            if run.nav.stats[k].fused != counts[k] and run.truth.t > settle:
                nis[k].append(run.nav.stats[k].nis)
    return nis


def test_converges_with_every_sensors_nis_inside_its_chi_square_bounds():
    run = Run(seed=3)
    nis = _fly_collecting_nis(run, 300.0, settle=60.0)
    for kind, values in nis.items():
        n, k = len(values), DOF[kind]
        assert n > 200, kind
        lo, hi = scipy_stats.chi2.ppf([0.025, 0.975], n * k) / n
        assert lo < np.mean(values) < hi, (kind, np.mean(values), lo, hi)
    est, tr = run.nav.estimate(), run.truth
    for err, var in ((est.x - tr.x, est.var_x), (est.y - tr.y, est.var_y),
                     (est.z - tr.z, est.var_z), (est.vn - tr.vn, est.var_vn),
                     (est.w - tr.w, est.var_w)):  # fmt: skip
        assert abs(err) < 4.0 * math.sqrt(var)
    assert math.sqrt(est.var_x) < 0.5
    assert all(s.gated == 0 for s in run.nav.stats.values())
    health = run.nav.health()
    assert health.attitude_ok and health.velocity_ok and health.position_ok
    assert health.uncertainty < 1.0
    assert 0.0 < health.velocity_variance < 1.0 and 0.0 < health.compass_variance < 1.0


def test_a_constant_gyro_bias_is_estimated():
    run = Run(seed=5)
    run.truth.gyro_bias = 0.003
    run.fly(200.0)
    est = run.nav.estimate()
    assert est.gyro_bias == pytest.approx(0.003, abs=2e-4)
    assert abs(est.gyro_bias - 0.003) < 4.0 * math.sqrt(est.var_gyro_bias)
    assert abs(math.remainder(est.psi - run.truth.psi, math.tau)) < 0.01


def test_a_compass_offset_step_is_absorbed_without_a_storm_of_gated_readings():
    """The compass reads psi + c: after a step of c the filter's psi + c follows the compass
    again; which of the two takes the step the compass cannot say (docs/navigation.md)."""
    run = Run(seed=4)
    run.fly(60.0)
    run.truth.compass_offset += 0.02
    run.fly(60.0)
    est, tr = run.nav.estimate(), run.truth
    predicted = est.psi + est.compass_offset
    assert abs(math.remainder(predicted - (tr.psi + tr.compass_offset), math.tau)) < 0.005
    assert run.nav.stats["compass"].gated == 0
    assert abs(run.nav.stats["compass"].innovation[0]) < 0.05


def test_dvl_loss_grows_the_position_covariance_and_a_usbl_fix_bounds_it():
    run = Run(seed=6)
    run.fly(30.0)
    fix_var = run.nav.estimate().var_x
    run.dvl_valid = False
    run.usbl_period = 1000.0
    run.pending.clear()
    variances = []
    for _ in range(6):
        run.fly(5.0)
        variances.append(run.nav.estimate().var_x)
    assert all(b > a for a, b in zip([fix_var, *variances], variances, strict=False))
    assert variances[-1] > 3.0 * fix_var
    assert run.nav.stats["dvl"].rejected["invalid"] >= 6 * 5 * 6 - 6
    tr = run.truth
    assert run.nav.fuse_usbl(sensors.UsblFix(tr.t, tr.x + 0.3, tr.y - 0.2, tr.z, 100.0))
    sd = run.nav.usbl_noise + run.nav.usbl_range_noise * 100.0
    assert run.nav.estimate().var_x < sd * sd


def _fix_at(run: Run) -> sensors.UsblFix:
    tr = run.truth
    return sensors.UsblFix(tr.t, tr.x + 1.2, tr.y - 0.8, tr.z + 0.3, 150.0)


@pytest.mark.parametrize("delay", [0.5, 1.5, 2.4])
def test_a_delayed_fix_fused_at_its_time_gives_the_undelayed_estimate(delay):
    now, late = Run(seed=7, usbl_period=1000.0), Run(seed=7, usbl_period=1000.0)
    now.fly(30.0)
    late.fly(30.0)
    fix = _fix_at(now)
    assert now.nav.fuse_usbl(fix)
    now.fly(delay)
    late.fly(delay)
    assert late.nav.fuse_usbl(fix)
    a, b = now.nav.estimate(), late.nav.estimate()
    unfused = Run(seed=7, usbl_period=1000.0)
    unfused.fly(30.0 + delay)
    c = unfused.nav.estimate()
    assert abs(a.x - c.x) > 0.05  # the fix moved the estimate: the comparison means something
    for name in ("x", "y", "z", "vn", "ve", "w", "var_x", "var_vn", "var_z", "accel_bias"):
        assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-6, abs=1e-9), name


def test_a_fix_older_than_the_delay_bound_is_refused_and_counted():
    run = Run(seed=8, usbl_period=1000.0)
    run.fly(10.0)
    old = _fix_at(run)
    run.fly(run.nav.max_delay + 0.1)
    before = run.nav.estimate()
    assert not run.nav.fuse_usbl(old)
    assert run.nav.stats["usbl"].rejected["too_old"] == 1
    assert run.nav.estimate() == before


def test_a_50_m_outlier_is_gated_and_counted():
    run = Run(seed=9, usbl_period=1000.0)
    run.fly(30.0)
    tr = run.truth
    before = run.nav.estimate()
    assert not run.nav.fuse_usbl(sensors.UsblFix(tr.t - 0.5, tr.x + 50.0, tr.y, tr.z, 150.0))
    usbl = run.nav.stats["usbl"]
    assert (usbl.gated, usbl.fused) == (1, 0)
    assert usbl.test_ratio > 1.0 and usbl.nis > 100.0
    assert run.nav.estimate() == before
    assert run.nav.fuse_usbl(sensors.UsblFix(tr.t, tr.x + 0.5, tr.y, tr.z, 150.0))


def _bad_readings(nav: Navigator):
    t = nav.t
    nan = math.nan
    return [
        ("compass", "nonfinite", lambda: nav.fuse_compass(sensors.HeadingReading(t, nan))),
        ("compass", "future", lambda: nav.fuse_compass(sensors.HeadingReading(t + 0.5, 0.3))),
        ("compass", "backwards", lambda: nav.fuse_compass(sensors.HeadingReading(t - 1.0, 0.3))),
        ("depth", "nonfinite", lambda: nav.fuse_depth(sensors.DepthReading(t, math.inf))),
        ("depth", "backwards", lambda: nav.fuse_depth(sensors.DepthReading(t - 1.0, 30.0))),
        ("depth", "jump", lambda: nav.fuse_depth(sensors.DepthReading(t, 300.0))),
        ("dvl", "nonfinite", lambda: nav.fuse_dvl(sensors.DvlReading(t, nan, 0.0, 0.0))),
        ("dvl", "jump", lambda: nav.fuse_dvl(sensors.DvlReading(t, 30.0, 0.0, 0.0))),
        ("dvl", "future", lambda: nav.fuse_dvl(sensors.DvlReading(t + 1.0, 0.1, 0.0, 0.0))),
        ("dvl", "backwards", lambda: nav.fuse_dvl(sensors.DvlReading(t - 1.0, 0.1, 0.0, 0.0))),
        ("dvl", "invalid", lambda: nav.fuse_dvl(sensors.DvlReading(t, 0.1, 0.0, 0.0, valid=False))),
        ("gps", "nonfinite", lambda: nav.fuse_gps(sensors.GpsFix(t, nan, 0.0))),
        ("gps", "future", lambda: nav.fuse_gps(sensors.GpsFix(t + 0.1, 0.0, 0.0))),
        ("usbl", "nonfinite", lambda: nav.fuse_usbl(sensors.UsblFix(t, 0.0, 0.0, nan, 100.0))),
        ("usbl", "future", lambda: nav.fuse_usbl(sensors.UsblFix(t + 0.2, 0.0, 0.0, 0.0, 100.0))),
        (
            "usbl",
            "backwards",
            lambda: nav.fuse_usbl(sensors.UsblFix(t - 0.6, 0.0, 0.0, 0.0, 100.0)),
        ),
        ("imu", "nonfinite", lambda: nav.predict(sensors.ImuSample(t + 0.01, nan, 0.0, 0.0, 0.0))),
        ("imu", "backwards", lambda: nav.predict(sensors.ImuSample(t - 0.01, 0.0, 0.0, 0.0, 0.0))),
        ("imu", "jump", lambda: nav.predict(sensors.ImuSample(t + 0.01, 0.0, 500.0, 0.0, 0.0))),
    ]


def test_bad_readings_are_refused_counted_and_change_nothing():
    run = Run(seed=10)
    run.fly(20.3)
    nav = run.nav
    for case in range(len(_bad_readings(nav))):
        sensor, reason, feed = _bad_readings(nav)[case]
        before = nav.estimate()
        count = nav.stats[sensor].rejected[reason]
        assert feed() is False, (sensor, reason)
        assert nav.stats[sensor].rejected[reason] == count + 1, (sensor, reason)
        assert nav.estimate() == before, (sensor, reason)
    assert all(s.gated == 0 for s in nav.stats.values())


def test_every_parameter_is_bound_and_a_bad_gate_is_refused():
    nav = Navigator()
    for spec in nav.parameters():
        assert spec.name.startswith("NAV_")
        apply_parameter(nav, spec.name, spec.max)
        assert field_of(nav, spec.name) == spec.max
    with pytest.raises(ValueError, match="gate"):
        apply_parameter(nav, "NAV_POS_GATE", -1.0)
    assert nav.position_gate == nav.parameters()[13].max


def test_a_bad_start_is_refused():
    with pytest.raises(ValueError, match="finite"):
        Navigator(0.0, math.nan, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="initial SDs"):
        Navigator().reset(0.0, 0.0, 0.0, 0.0, 0.0, {"heading": -1.0})
