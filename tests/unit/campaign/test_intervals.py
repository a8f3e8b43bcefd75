"""The report's intervals cover what they say they cover: checked by simulation, seeded."""

from __future__ import annotations

import math

import numpy as np
import pytest

from campaign.intervals import fewest_runs, quantile_interval, quantile_lower_bound, wilson

SAMPLES = 4000
"""Simulated campaigns per case: the coverage is known to within about 0.35 % (1 sigma)."""


def _simulated_coverage(n: int, lower: int, upper: int | None, seed: int) -> float:
    """How often [X(lower), X(upper)] of n exponential draws holds their true p95."""
    rng = np.random.default_rng(seed)
    truth = -math.log(0.05)  # the p95 of the unit exponential
    ordered = np.sort(rng.exponential(size=(SAMPLES, n)), axis=1)
    high = np.inf if upper is None else ordered[:, upper]
    return float(np.mean((ordered[:, lower] <= truth) & (truth <= high)))


def _within_monte_carlo_error(simulated: float, stated: float) -> bool:
    return abs(simulated - stated) < 4.0 * math.sqrt(stated * (1.0 - stated) / SAMPLES)


@pytest.mark.parametrize("n", [59, 100, 240, 1000])
def test_the_p95_interval_covers_what_it_states(n):
    interval = quantile_interval(n, 0.95, 0.95)
    assert interval is not None
    assert 0.95 <= interval.coverage < 0.96  # at least the asked, and near it
    assert interval.lower < interval.upper <= n - 1
    simulated = _simulated_coverage(n, interval.lower, interval.upper, seed=n)
    assert _within_monte_carlo_error(simulated, interval.coverage), (simulated, interval)


@pytest.mark.parametrize("n", [5, 24, 58])
def test_too_few_runs_give_no_interval_and_a_lower_bound_that_covers(n):
    assert quantile_interval(n, 0.95, 0.95) is None
    bound = quantile_lower_bound(n, 0.95, 0.95)
    assert bound is not None and bound.upper is None and bound.coverage >= 0.95
    simulated = _simulated_coverage(n, bound.lower, None, seed=n)
    assert _within_monte_carlo_error(simulated, bound.coverage), (simulated, bound)


def test_a_p95_takes_59_runs_for_a_95_percent_interval():
    assert fewest_runs(0.95, 0.95) == 59  # 0.95 ** 59 = 0.048 < 0.05 < 0.95 ** 58
    assert quantile_interval(58) is None and quantile_interval(59) is not None
    assert fewest_runs(0.5, 0.95) == 6  # a median: 1 - 2 * 0.5 ** 6 = 0.969
    assert quantile_lower_bound(1, 0.95, 0.99) is None  # a single draw is below the p95 at 95 %


def test_a_median_interval_from_few_runs_is_the_narrowest_that_covers():
    """Of 10 draws, [X(3), X(8)] holds the median with 89.1 %: short of 90 %; one order
    statistic wider on either side holds it with 93.5 %."""
    interval = quantile_interval(10, 0.5, 0.9)
    assert interval is not None
    assert interval.upper - interval.lower == 6
    assert interval.coverage == pytest.approx(0.9346, abs=1e-4)
    assert quantile_interval(10, 0.5, 0.89).coverage == pytest.approx(0.8906, abs=1e-4)


def test_wilson():
    lo, hi = wilson(0, 20)
    assert lo == 0.0 and 0.1 < hi < 0.2
    lo, hi = wilson(10, 100)
    assert lo < 0.1 < hi
    assert all(math.isnan(x) for x in wilson(0, 0))
