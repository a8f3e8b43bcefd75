"""The chi-square gates: the tail of a g-sigma 1-D gate, in k dimensions."""

import math

import pytest
from scipy import stats

from autopilot.core.navigation.gating import SensorStats, chi2_gate

pytestmark = pytest.mark.timeout(60)


@pytest.mark.parametrize("sigmas", [2.0, 3.0, 5.0, 10.0])
@pytest.mark.parametrize("dof", [1, 2, 3])
def test_the_gate_has_the_tail_of_its_one_dimensional_sigmas(sigmas, dof):
    tail = math.erfc(sigmas / math.sqrt(2.0))
    assert chi2_gate(sigmas, dof) == pytest.approx(stats.chi2.isf(tail, dof), rel=1e-9)


def test_judging_counts_fused_and_gated_and_reports_the_test_ratio():
    s = SensorStats()
    assert s.judge((1.0,), 4.0, 25.0) and s.fused == 1
    assert s.test_ratio == pytest.approx(0.4)
    assert not s.judge((9.0,), 81.0, 25.0) and s.gated == 1
    assert s.test_ratio == pytest.approx(1.8)
    assert not s.refuse("future") and s.rejected["future"] == 1 and s.refused == 1
