"""The PID baseline: its velocity filter's poles, integral action, and honest bandwidth."""

import math

import numpy as np
import pytest

from autopilot.core.ladrc import AxisGains
from autopilot.core.pid import PidAxis

H = 0.01


def test_integral_rejects_a_constant_disturbance():
    b = 1 / 265
    pid = PidAxis(AxisGains(wc=2.0, w0=10.0, b0=b), H)
    y = v = 0.0
    for _ in range(4000):
        u = pid.compute(y, 0.5, 0.0, 0.0)
        pid.applied(u)
        a = -0.8 + b * u
        y, v = y + H * v + 0.5 * H * H * a, v + H * a
    assert y == pytest.approx(0.5, abs=1e-4)


def test_closed_loop_poles_are_a_triple_pole_at_minus_wc():
    wc = 2.0
    pid = PidAxis(AxisGains(wc=wc, w0=10.0, b0=1.0), H)
    poles = np.roots([1.0, pid.kd, pid.kp, pid.ki])
    assert np.allclose(poles, -wc, atol=1e-3)


def test_velocity_filter_converges_to_the_true_speed():
    pid = PidAxis(AxisGains(wc=2.0, w0=10.0, b0=1.0), H)
    for k in range(500):
        pid.compute(0.3 * k * H, 0.0, 0.0, 0.0)
        pid.applied(0.0)
    assert pid.estimate[1] == pytest.approx(0.3, rel=1e-6)
    assert math.isfinite(pid.estimate[2])
