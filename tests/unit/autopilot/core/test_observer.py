"""The discrete LESO: pole placement, exact disturbance estimation, bumpless retuning, wrap."""

import math

import numpy as np
import pytest

from autopilot.core.observer import ExtendedStateObserver, ObserverConfigError

H = 0.01


@pytest.mark.parametrize("w0", [1.0, 10.0, 60.0, 250.0])
def test_all_three_poles_sit_at_exp_minus_w0_h(w0):
    eso = ExtendedStateObserver(w0, 1 / 215, H)
    beta = math.exp(-w0 * H)
    # A triple eigenvalue is ill-conditioned numerically; the characteristic polynomial is not.
    assert np.allclose(np.poly(eso.error_matrix()), np.poly([beta] * 3), atol=1e-9)


def _double_integrator(eso, b, f, u_of_k, steps, y0=0.0, v0=0.0):
    """Exact ZOH simulation of y'' = f + b u, observed by ``eso``."""
    y, v = y0, v0
    for k in range(steps):
        eso.correct(y)
        u = u_of_k(k)
        eso.predict(u)
        a = f + b * u
        y, v = y + H * v + 0.5 * H * H * a, v + H * a
    return y, v


def test_constant_disturbance_is_estimated_exactly():
    b0, f = 1 / 265, -0.37
    eso = ExtendedStateObserver(12.0, b0, H)
    eso.reset(0.0)
    y, v = _double_integrator(eso, b0, f, lambda k: 50.0 * math.sin(0.01 * k), 3000)
    z1, z2, z3 = eso.correct(y)
    assert z3 == pytest.approx(f, abs=1e-9)
    assert z2 == pytest.approx(v, abs=1e-9)
    assert z1 == pytest.approx(y, abs=1e-12)


def test_b0_error_becomes_part_of_the_total_disturbance():
    eso = ExtendedStateObserver(12.0, 1 / 200, H)
    b_true, u = 1 / 250, 100.0
    _double_integrator(eso, b_true, 0.0, lambda k: u, 3000)
    assert eso.z3 == pytest.approx((b_true - 1 / 200) * u, rel=1e-6)


def test_retuning_bandwidth_and_b0_keeps_the_estimate():
    eso = ExtendedStateObserver(10.0, 1 / 215, H)
    u = 80.0
    y, _ = _double_integrator(eso, 1 / 215, 0.2, lambda k: u, 2000)
    before = eso.b0 * u + eso.z3
    eso.set_bandwidth(20.0)
    eso.set_b0(1 / 300)
    assert eso.b0 * u + eso.z3 == pytest.approx(before, rel=1e-12)
    z1 = eso.correct(y)[0]
    assert z1 == pytest.approx(y, abs=1e-9)


def test_yaw_estimate_crosses_pi_without_a_jump():
    eso = ExtendedStateObserver(10.0, 1 / 80, H, angular=True)
    rate = 0.5
    psi = 3.0
    eso.reset(psi, rate)
    estimates = []
    for _ in range(200):
        wrapped = (psi + math.pi) % (2 * math.pi) - math.pi
        estimates.append(eso.correct(wrapped)[0])
        eso.predict(0.0)
        psi += rate * H
    steps = np.diff(estimates)
    assert np.all(np.abs(steps - rate * H) < 1e-9)
    assert estimates[-1] > math.pi


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"w0": float("nan")}, "w0"),
        ({"w0": -1.0}, "w0"),
        ({"w0": 400.0}, "w0"),
        ({"b0": 0.0}, "b0"),
        ({"b0": float("inf")}, "b0"),
        ({"h": 0.0}, "sample time"),
    ],
)
def test_bad_configuration_is_refused_naming_the_field(kwargs, field):
    args = {"w0": 10.0, "b0": 1 / 215, "h": H} | kwargs
    with pytest.raises(ObserverConfigError, match=field):
        ExtendedStateObserver(**args)
