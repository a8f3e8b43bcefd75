"""The scalar filters against their matrix forms: propagation, composition, updates (property
tests over covariances, steps and noises)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from autopilot.core.navigation.heading import HeadingFilter
from autopilot.core.navigation.horizontal import HorizontalFilter
from autopilot.core.navigation.vertical import VerticalFilter
from tests.unit.autopilot.core.navigation.reference import propagate, spd, update

pytestmark = pytest.mark.timeout(60)

entries = st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9)
steps = st.floats(1e-3, 2.0)
noises = st.floats(1e-8, 1.0)


def _with_covariance(f, P: np.ndarray):
    f.p00, f.p01, f.p02, f.p11, f.p12, f.p22 = P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2]
    return f


def _covariance(f) -> np.ndarray:
    return np.array([[f.p00, f.p01, f.p02], [f.p01, f.p11, f.p12], [f.p02, f.p12, f.p22]])


def _vertical(P: np.ndarray) -> VerticalFilter:
    f = VerticalFilter()
    f.reset(1.0, 0.5, 0.1, 1.0, 1.0, 1.0)
    return _with_covariance(f, P)


def _heading(P: np.ndarray) -> HeadingFilter:
    f = HeadingFilter()
    f.reset(0.2, 0.01, 0.03, 1.0, 1.0, 1.0)
    return _with_covariance(f, P)


def _van_loan(F_c: np.ndarray, G_Q_G: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation of x' = F_c x + w, E[w w'] = G_Q_G (Van Loan 1978), by a fine
    midpoint sum over 4000 steps (the steps' terms in one array: a loop of 4000 matrix products
    per example made each of these tests several seconds)."""
    n = 4000
    h = dt / n
    s = ((np.arange(n) + 0.5) * h)[:, None, None]
    Phi = np.eye(len(F_c)) + F_c * s + F_c @ F_c * s * s / 2.0
    Q = (Phi @ G_Q_G @ Phi.transpose(0, 2, 1)).sum(axis=0) * h
    return np.eye(len(F_c)) + F_c * dt + F_c @ F_c * dt * dt / 2.0, Q


@settings(max_examples=40, deadline=None)
@given(entries, steps, noises, noises)
def test_vertical_sync_is_the_exact_discretisation(values, dt, q_a, q_b):
    P = spd(values, 3)
    f = _vertical(P)
    f.predict(0.0, dt)
    f.sync(q_a, q_b)
    F_c = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [0.0, 0.0, 0.0]])
    F, Q = _van_loan(F_c, np.diag([0.0, q_a, q_b]), dt)
    assert np.allclose(_covariance(f), propagate(P, F, Q), rtol=1e-5, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(entries, steps, noises, noises, noises)
def test_heading_sync_is_the_exact_discretisation(values, dt, q_g, q_b, q_c):
    P = spd(values, 3)
    f = _heading(P)
    f.predict(0.0, dt)
    f.sync(q_g, q_b, q_c)
    F_c = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    F, Q = _van_loan(F_c, np.diag([q_g, q_b, q_c]), dt)
    assert np.allclose(_covariance(f), propagate(P, F, Q), rtol=1e-5, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4), steps, noises)
def test_horizontal_sync_is_the_exact_discretisation(values, dt, q_a):
    P = spd(values, 2)
    f = HorizontalFilter()
    f.reset(0.0, 0.0, 0.0, 0.0, P[0, 0], P[1, 1])
    f.p01 = P[0, 1]
    f.predict(0.0, 0.0, dt)
    f.sync(q_a)
    F, Q = _van_loan(np.array([[0.0, 1.0], [0.0, 0.0]]), np.diag([0.0, q_a]), dt)
    got = np.array([[f.p00, f.p01], [f.p01, f.p11]])
    assert np.allclose(got, propagate(P, F, Q), rtol=1e-5, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(entries, st.integers(1, 50), st.floats(1e-3, 0.1), noises, noises)
def test_many_short_syncs_equal_one_long_one(values, n, dt, q_a, q_b):
    """What lets the covariance be propagated lazily and the history replay by events."""
    P = spd(values, 3)
    ticks, once = _vertical(P), _vertical(P)
    for _ in range(n):
        ticks.predict(0.02, dt)
        ticks.sync(q_a, q_b)
        once.predict(0.02, dt)
    once.sync(q_a, q_b)
    assert np.allclose(_covariance(ticks), _covariance(once), rtol=1e-9, atol=1e-12)
    assert (ticks.z, ticks.w) == pytest.approx((once.z, once.w), rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(entries, st.floats(-2.0, 2.0), st.floats(1e-4, 1.0))
def test_the_scalar_updates_are_the_kalman_update(values, z, r):
    P = spd(values, 3)
    x = np.array([1.0, 0.5, 0.1])
    for H, apply in ((np.array([[1.0, 0.0, 0.0]]), "apply_depth"),
                     (np.array([[0.0, 1.0, 0.0]]), "apply_velocity")):  # fmt: skip
        f = _vertical(P)
        e = z - (H @ x).item()
        getattr(f, apply)(e, (H @ P @ H.T).item() + r)
        x_ref, P_ref = update(P, x, H, r, z)
        assert np.allclose([f.z, f.w, f.bias], x_ref, rtol=1e-9, atol=1e-12)
        assert np.allclose(_covariance(f), P_ref, rtol=1e-7, atol=1e-12)
    f = _heading(P)
    H = np.array([[1.0, 0.0, 1.0]])
    m = 0.2 + 0.03 + 0.1 * z
    e, s = f.innovation(m, r)
    f.apply(e, s)
    x_ref, P_ref = update(P, np.array([0.2, 0.01, 0.03]), H, r, m)
    assert np.allclose([f.psi, f.bias, f.offset], x_ref, rtol=1e-9, atol=1e-12)
    assert np.allclose(_covariance(f), P_ref, rtol=1e-7, atol=1e-12)
