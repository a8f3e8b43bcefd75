"""The in-process closed loop with the navigation sensors and the estimator (nav="sensors"):
station keeping at 30 m over a 60 m deep site (the DVL locked 30 m above the bottom, the USBL
fixes from 37 m away), the error split into control and navigation, the estimator's
consistency on a fault-free run, and each scenario sensor fault's effect and recovery.

The bounds, and why: the USBL's fix has an SD of 0.5 + 0.01 x 37 = 0.87 m per axis here, and
the estimator fuses it with the DVL's velocity, so once settled (30 s: in the start's
transient the filter is briefly overconfident, up to 4.0 of its SDs at 25 s) its horizontal error
stays under one fix SD (1 m) and within 4 of its own SDs; the depth sensor's 0.02 m noise,
fused at 20 Hz, keeps the depth within 3 of its SDs (0.06 m); the compass's 0.01 rad, its
offsets calibrated, keeps the heading within 0.03 rad. All in simulation time."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.stats import chi2

from autopilot.core.controller import make_controller
from autopilot.core.trajectory import HoldPose, PaperSpiral
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import RunLog, run_closed_loop
from sitl.dynamics import VehicleState
from sitl.events import (
    CompassBias,
    DvlLockLoss,
    GpsLoss,
    ImuBiasDrift,
    LinkFault,
    NavDropout,
    PositionNoise,
    UsblDropout,
    UsblOutliers,
)
from sitl.link_impairment import LinkSettings

pytestmark = pytest.mark.timeout(120)

SITE = dataclasses.replace(
    load_vehicle("auv"),
    sensors=dataclasses.replace(load_vehicle("auv").sensors, seafloor_depth=60.0),
)
POSE = (20.0, -10.0, 30.0, 0.5)
SETTLED = 30.0
HORIZONTAL_M, DEPTH_M, HEADING_RAD = 1.0, 0.06, 0.03
FAULT = (60.0, 30.0)
"""Every fault from 60 s for 30 s; the run ends at 130 s, 40 s after."""
DURATION = 130.0


def hold(events=(), pose=POSE, duration=DURATION) -> RunLog:
    start = VehicleState(0.0, *pose, 0.0, 0.0, 0.0, 0.0)
    controller = make_controller(SITE)
    return run_closed_loop(
        SITE, controller, HoldPose(pose), duration, start, events, seed=4, nav="sensors"
    )


def window(log: RunLog, a: float, b: float) -> np.ndarray:
    return (log.t >= a) & (log.t < b)


def readings(log: RunLog, sensor: str, a: float, b: float, verdict: str | None = None) -> list:
    return [
        i for i in log.innovations
        if i.sensor == sensor and a <= i.t < b and (verdict is None or i.verdict == verdict)
    ]  # fmt: skip


def position_sd(log: RunLog) -> np.ndarray:
    """The estimator's horizontal SD per axis at each tick (from its 10 Hz estimates)."""
    t = np.array([e.t for e in log.nav_estimates])
    sd = np.sqrt([e.var_x for e in log.nav_estimates])
    return np.interp(log.t, t, sd)


@pytest.fixture(scope="module")
def clean() -> RunLog:
    return hold()


def test_ideal_mode_has_no_navigation_error_and_the_split_adds_up(clean):
    start = VehicleState(0.0, *POSE, 0.0, 0.0, 0.0, 0.0)
    ideal = run_closed_loop(SITE, make_controller(SITE), HoldPose(POSE), 5.0, start)
    assert ideal.meta["nav"] == "ideal" and not ideal.innovations
    assert np.array_equal(ideal.navigation_error(), np.zeros_like(ideal.truth))
    assert np.array_equal(ideal.control_error(), ideal.tracking_error())
    split = clean.control_error() + clean.navigation_error()
    split[:, 3] = (split[:, 3] + np.pi) % (2 * np.pi) - np.pi
    assert np.allclose(split, clean.tracking_error(), atol=1e-9)
    assert np.abs(clean.navigation_error()[:, :2]).max() > 0.01  # a real estimate, not truth


def test_station_keeping_at_30_m_holds_with_the_navigation_error_bounded(clean):
    settled = clean.t >= SETTLED
    nav = np.abs(clean.navigation_error()[settled])
    assert nav[:, :2].max() < HORIZONTAL_M
    assert (nav[:, :2] < 4.0 * position_sd(clean)[settled, None]).all()
    assert nav[:, 2].max() < DEPTH_M
    assert nav[:, 3].max() < HEADING_RAD
    control = np.abs(clean.control_error()[settled])
    assert control[:, :3].max() < 0.3 and control[:, 3].max() < 0.05
    assert clean.meta["nav_counts"].endswith("refused none")


@pytest.mark.parametrize("sensor", ["compass", "depth", "dvl", "usbl"])
def test_fault_free_nis_lies_in_its_chi_square_interval(clean, sensor):
    """Mean NIS of every fused reading after the start's transient, against the 99 % interval
    of a chi-square of n x dof degrees over n (the readings taken as independent; the gated
    ones are the USBL's 1 % outliers, 20 m off, which no Gaussian model holds)."""
    judged = readings(clean, sensor, SETTLED, DURATION, "fused")
    n, dof = len(judged), len(judged[0].innovation)
    assert n >= 90
    mean = sum(i.nis for i in judged) / n
    low, high = chi2.ppf([0.005, 0.995], n * dof) / n
    assert low < mean < high, f"{sensor}: mean NIS {mean:.2f} of {n}, interval {low:.2f}-{high:.2f}"


def _recovered(log: RunLog) -> None:
    """40 s after the fault ends every error is back within the fault-free bounds."""
    after = log.t >= FAULT[0] + FAULT[1] + 20.0
    nav = np.abs(log.navigation_error()[after])
    assert nav[:, :2].max() < HORIZONTAL_M
    assert nav[:, 2].max() < DEPTH_M
    assert nav[:, 3].max() < HEADING_RAD


def _rms(log: RunLog, axis: int, a: float, b: float) -> float:
    e = log.navigation_error()[window(log, a, b), axis]
    return float(np.sqrt(np.mean(e * e)))


START, END = FAULT[0], FAULT[0] + FAULT[1]


def test_dvl_lock_loss_silences_the_dvl_the_position_degrades_and_recovers(clean):
    log = hold([DvlLockLoss(*FAULT)])
    assert not readings(log, "dvl", START, END)
    assert readings(log, "dvl", END, DURATION, "fused")
    assert _rms(log, 0, START, END) > 1.5 * _rms(clean, 0, START, END)
    _recovered(log)


def test_usbl_dropout_grows_the_position_uncertainty_until_the_fixes_return(clean):
    log = hold([UsblDropout(*FAULT)])
    assert not readings(log, "usbl", START, END)
    sd, sd_clean = position_sd(log), position_sd(clean)
    late = window(log, END - 1.0, END)
    assert sd[late].min() > 1.2 * sd_clean[late].max()
    assert len(readings(log, "usbl", END, DURATION, "gated")) == 0
    _recovered(log)


def test_usbl_outliers_are_gated_and_never_reach_the_fix(clean):
    log = hold([UsblOutliers(FAULT[0], 0.3, None, FAULT[1])])
    assert len(readings(log, "usbl", START, END, "gated")) >= 5
    assert len(readings(clean, "usbl", START, END, "gated")) <= 1
    nav = np.abs(log.navigation_error()[window(log, START, END), :2])
    assert nav.max() < HORIZONTAL_M
    assert not readings(log, "usbl", END + 5.0, DURATION, "gated")
    _recovered(log)


def test_a_compass_bias_step_turns_the_heading_and_its_end_returns_it(clean):
    """5 mGauss across the 0.23 G horizontal field is 0.022 rad: inside the compass gate, so
    the estimate follows the compass while it is biased and back when it is not."""
    log = hold([CompassBias(FAULT[0], 0.0, 5.0, 0.0, FAULT[1])])
    psi = np.abs(log.navigation_error()[:, 3])
    psi_clean = np.abs(clean.navigation_error()[:, 3])
    during = window(log, START + 10.0, END)
    assert psi[during].mean() > psi_clean[during].mean() + 0.005
    _recovered(log)


def test_a_large_compass_bias_step_is_gated_while_the_gyro_holds_the_heading(clean):
    """20 mGauss is 0.087 rad of heading, past the compass gate (5 SD of 0.01 rad): the biased
    readings are gated (but the few the noise brings inside), the gyro holds the heading, and
    the unbiased ones fuse again."""
    log = hold([CompassBias(FAULT[0], 0.0, 20.0, 0.0, FAULT[1])])
    during = readings(log, "compass", START + 1.0, END)
    gated = readings(log, "compass", START + 1.0, END, "gated")
    assert len(during) > 1000 and len(gated) >= 0.99 * len(during)
    assert np.abs(log.navigation_error()[window(log, START, END), 3]).max() < HEADING_RAD
    assert not readings(log, "compass", END + 1.0, DURATION, "gated")
    _recovered(log)


def test_imu_bias_drift_shows_in_the_depth_and_is_recovered_from(clean):
    log = hold([ImuBiasDrift(FAULT[0], (0.0, 0.0, 1e-4), (0.0, 0.0, 2e-3), FAULT[1])])
    assert _rms(log, 2, START, END) > 2.0 * _rms(clean, 2, START, END)
    _recovered(log)


def test_a_navigation_dropout_leaves_only_the_imu_and_is_recovered_from(clean):
    log = hold([NavDropout(FAULT[0], 20.0)])
    for sensor in ("depth", "dvl", "usbl"):
        assert not readings(log, sensor, START, START + 20.0)
        assert readings(log, sensor, START + 20.0, DURATION, "fused")
    assert readings(log, "compass", START, START + 20.0, "fused")
    assert _rms(log, 2, START, START + 20.0) > 3.0 * _rms(clean, 2, START, START + 20.0)
    _recovered(log)


def test_a_lossy_link_drops_and_reorders_readings_and_the_estimate_holds(clean):
    """20 % of the datagrams lost, 10 % duplicated, 10 % reordered on their way to the
    autopilot: frames that arrive after a newer one are dropped, duplicated readings refused
    as going backwards, and the fix stays within the fault-free bounds."""
    settings = LinkSettings(loss=0.2, duplicate=0.1, reorder=0.1)
    log = hold([LinkFault(FAULT[0], settings, "to-autopilot", FAULT[1])])
    assert log.meta["stale_frames"] > 0
    assert "backwards" in log.meta["nav_counts"].split("refused ")[-1]
    fused = len(readings(log, "dvl", START, END, "fused"))
    assert 0 < fused < 0.9 * len(readings(clean, "dvl", START, END, "fused"))
    nav = np.abs(log.navigation_error()[window(log, START, END)])
    assert nav[:, :2].max() < HORIZONTAL_M and nav[:, 3].max() < HEADING_RAD
    _recovered(log)


def test_gps_loss_at_the_surface_leaves_the_usbl():
    surface = (5.0, 5.0, 0.0, 0.0)
    log = hold([GpsLoss(20.0, 20.0)], pose=surface, duration=60.0)
    assert readings(log, "gps", 0.0, 20.0, "fused")
    assert not readings(log, "gps", 20.0, 40.0)
    assert readings(log, "gps", 40.0, 60.0, "fused")
    assert readings(log, "usbl", 20.0, 40.0, "fused")
    nav = np.abs(log.navigation_error()[window(log, 10.0, 60.0), :2])
    assert nav.max() < HORIZONTAL_M


def test_the_spiral_holds_on_the_estimate():
    spiral = PaperSpiral()
    p = spiral.sample(0.0).pos
    start = VehicleState(0.0, p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0, 0.0)
    log = run_closed_loop(SITE, make_controller(SITE), spiral, 60.0, start, nav="sensors")
    settled = log.t >= SETTLED
    assert np.abs(log.control_error()[settled, :3]).max() < 0.5
    assert np.abs(log.navigation_error()[settled, :2]).max() < HORIZONTAL_M
    assert np.abs(log.tracking_error()[settled, 2]).max() < DEPTH_M + 0.1


def test_ideal_fix_events_and_an_unknown_mode_are_refused():
    start = VehicleState(0.0, *POSE, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="PositionNoise at 1 s acts on the ideal fix only"):
        run_closed_loop(
            SITE, make_controller(SITE), HoldPose(POSE), 2.0, start, [PositionNoise(1.0, x=0.1)],
            nav="sensors",
        )  # fmt: skip
    with pytest.raises(ValueError, match="nav must be one of ideal, sensors, got 'perfect'"):
        run_closed_loop(SITE, make_controller(SITE), HoldPose(POSE), 2.0, start, nav="perfect")
