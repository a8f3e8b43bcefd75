"""One LADRC axis: eq. (35) error dynamics, yaw across +-pi, no windup, unstable gains refused."""

import math

import numpy as np
import pytest

from autopilot.core.ladrc import AxisGains, LadrcAxis
from autopilot.core.observer import ObserverConfigError

H = 0.01


def fly(axis, b, ref, steps, y0=0.0, limit=math.inf, f=0.0, wrap=False, stuck_until=-1.0):
    """ZOH double integrator y'' = f + b sat(u) under ``axis``; returns times, outputs, inputs.

    Until ``stuck_until`` the body is held still (against a wall) whatever force is applied.
    """
    y, v = y0, 0.0
    ys, us = [], []
    for k in range(steps):
        r, rd, rdd = ref(k * H)
        meas = (y + math.pi) % (2 * math.pi) - math.pi if wrap else y
        u = axis.compute(meas, r, rd, rdd)
        u = max(-limit, min(limit, u))
        axis.applied(u)
        ys.append(y)
        us.append(u)
        a = f + b * u
        y, v = y + H * v + 0.5 * H * H * a, v + H * a
        if k * H < stuck_until:
            y, v = y0, 0.0
    return np.arange(steps) * H, np.array(ys), np.array(us)


def test_error_follows_eq_35_when_b0_is_exact():
    wc, b = 2.0, 1 / 215
    axis = LadrcAxis(AxisGains(wc=wc, w0=20.0, b0=b), H)
    axis.reset(0.0)
    t, y, _ = fly(axis, b, lambda t: (1.0, 0.0, 0.0), 800)
    error = 1.0 - y
    expected = (1.0 + wc * t) * np.exp(-wc * t)
    assert np.max(np.abs(error - expected)) < 0.02


def test_constant_force_disturbance_is_rejected():
    b = 1 / 265
    axis = LadrcAxis(AxisGains(wc=2.0, w0=10.0, b0=b), H)
    t, y, u = fly(axis, b, lambda t: (0.5, 0.0, 0.0), 2000, f=-0.8)
    assert abs(y[-1] - 0.5) < 1e-6
    assert u[-1] == pytest.approx(0.8 / b, rel=1e-4)


def test_yaw_turns_the_short_way_across_pi():
    b = 1 / 80
    axis = LadrcAxis(AxisGains(wc=2.0, w0=10.0, b0=b), H, angular=True)
    start = math.radians(170)
    target = math.radians(-170)
    axis.reset(start)
    t, y, _ = fly(axis, b, lambda t: (target, 0.0, 0.0), 1000, y0=start, wrap=True)
    assert np.all(y >= start - 1e-6)  # never swings back through 0
    assert (y[-1] - (target + 2 * math.pi)) == pytest.approx(0.0, abs=1e-4)


def _recovery_after_being_held(seconds):
    b, limit = 1 / 265, 200.0
    axis = LadrcAxis(AxisGains(wc=2.0, w0=10.0, b0=b), H)
    axis.reset(0.0)
    steps = int((seconds + 15.0) / H)
    t, y, u = fly(axis, b, lambda t: (1.0, 0.0, 0.0), steps, limit=limit, stuck_until=seconds)
    held = t < seconds
    assert np.all(np.abs(u[held][100:]) >= limit - 1e-9)  # saturated the whole time held
    free = ~held
    return t[free] - seconds, y[free]


def test_no_windup_after_long_saturation():
    t_short, y_short = _recovery_after_being_held(2.0)
    t_long, y_long = _recovery_after_being_held(60.0)
    # The observer is told the force that was applied, so a long saturation leaves no memory:
    # the motion after release is the same as after a short one, and settles promptly.
    assert np.max(np.abs(y_long - y_short)) < 1e-3
    settle = t_long[np.flatnonzero(np.abs(y_long - 1.0) > 0.05)[-1] + 1]
    assert settle < 5.0
    assert np.max(y_long) < 1.2


def test_retune_is_bumpless():
    b = 1 / 215
    axis = LadrcAxis(AxisGains(wc=2.0, w0=10.0, b0=b), H)
    fly(axis, b, lambda t: (1.0, 0.0, 0.0), 1000, f=0.3)
    u_before = axis.compute(1.0, 1.0, 0.0, 0.0)
    axis.applied(u_before)
    axis.retune(AxisGains(wc=3.0, w0=25.0, b0=1 / 260))
    u_after = axis.compute(1.0, 1.0, 0.0, 0.0)
    assert u_after == pytest.approx(u_before, rel=1e-3)


@pytest.mark.parametrize("wc", [float("nan"), 0.0, -2.0, 250.0])
def test_unstable_or_meaningless_wc_is_refused(wc):
    with pytest.raises(ObserverConfigError, match="wc"):
        LadrcAxis(AxisGains(wc=wc, w0=10.0, b0=0.01), H)
