"""The rest-to-rest speed profile stays within its speed, acceleration and jerk."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from autopilot.core.guidance.profile import RestToRestProfile


@given(
    st.one_of(st.just(0.0), st.floats(1e-6, 200.0)),
    st.floats(0.05, 1.5),
    st.floats(0.05, 1.0),
    st.floats(0.05, 1.0),
)
def test_rest_to_rest_profile_respects_its_limits(length, speed, acc, jerk):
    p = RestToRestProfile.plan(length, speed, acc, jerk)
    tau = np.linspace(-1.0, p.duration + 1.0, 4001)
    s, v, a = np.array([p.at(x) for x in tau]).T
    assert s[0] == 0.0 and s[-1] == length and v[-1] == 0.0
    assert np.all(np.diff(s) >= -1e-12)
    assert v.max() <= speed + 1e-12 and np.abs(a).max() <= acc + 1e-12
    if p.duration > 0:
        assert np.abs(np.diff(a) / np.diff(tau)).max() <= jerk * 1.001
