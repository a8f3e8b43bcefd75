"""The confidence intervals a campaign's report states: of a proportion (Wilson) and of a
quantile (distribution-free, from order statistics), each with the coverage it really has.

A quantile's interval: of n independent draws of a continuous metric, sorted X(1) < ... < X(n),
the q-quantile xi lies in [X(r), X(s)] exactly when r <= B < s, B ~ Binomial(n, q) the number of
draws below xi, whatever the metric's distribution (Hahn & Meeker, *Statistical Intervals*,
2nd ed., sec. 5.2). The coverage comes in steps, so the interval is the narrowest pair (fewest
order statistics apart) that reaches the asked coverage, and of those the one whose coverage
is nearest it: its real coverage is stated beside it. [X(1), X(n)] is the widest there is, of
coverage 1 - q^n - (1 - q)^n: a p95 needs 59 draws for a 95 % interval. Below that only a
one-sided lower bound exists (the p95 is at least X(r)), nothing from above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

_SLACK = 1e-12
"""Rounding of the binomial CDF: a coverage this close below the asked one reaches it."""


def wilson(successes: int, n: int, coverage: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a proportion; (nan, nan) of no trials."""
    if n == 0:
        return (math.nan, math.nan)
    ci = stats.binomtest(successes, n).proportion_ci(coverage, method="wilson")
    return float(ci.low), float(ci.high)


@dataclass(frozen=True)
class QuantileInterval:
    """Order statistics that bracket the q-quantile of n draws, and their real coverage."""

    n: int
    q: float
    lower: int
    """0-based index of the lower end in the sorted draws."""
    upper: int | None
    """0-based index of the upper end; None: a one-sided bound, unbounded above."""
    coverage: float
    """P(X(lower) <= xi <= X(upper)) of every continuous distribution."""

    def bounds(self, ordered: np.ndarray) -> tuple[float, float]:
        """The interval's ends in the sorted draws (inf above a one-sided bound)."""
        high = math.inf if self.upper is None else float(ordered[self.upper])
        return float(ordered[self.lower]), high


def fewest_runs(q: float = 0.95, coverage: float = 0.95) -> int:
    """The fewest draws with a two-sided interval of the q-quantile at ``coverage``."""
    n = 1
    while 1.0 - q**n - (1.0 - q) ** n < coverage - _SLACK:
        n += 1
    return n


def quantile_interval(n: int, q: float = 0.95, coverage: float = 0.95) -> QuantileInterval | None:
    """The two-sided interval of the q-quantile of n draws; None when n is too few for it."""
    cdf = np.concatenate(([0.0], stats.binom.cdf(np.arange(n + 1), n, q)))  # cdf[k + 1] = F(k)
    for width in range(1, n):
        r = np.arange(1, n - width + 1)  # 1-based lower order statistic, upper r + width
        cover = cdf[r + width] - cdf[r]  # F(s - 1) - F(r - 1)
        enough = cover >= coverage - _SLACK
        if not enough.any():
            continue
        below, above = cdf[r], 1.0 - cdf[r + width]  # P(B < r), P(B >= s): the tails missed
        order = np.lexsort((np.abs(below - above), np.where(enough, cover, np.inf)))
        best = int(order[0])
        return QuantileInterval(
            n, q, int(r[best]) - 1, int(r[best] + width) - 1, float(cover[best])
        )
    return None


def quantile_lower_bound(
    n: int, q: float = 0.95, coverage: float = 0.95
) -> QuantileInterval | None:
    """The one-sided lower bound X(r) of the q-quantile, r the largest with P(B >= r) at least
    ``coverage``; None when even the smallest draw is not low enough."""
    at_least = 1.0 - np.concatenate(([0.0], stats.binom.cdf(np.arange(n), n, q)))  # P(B >= r)
    ok = np.nonzero(at_least >= coverage - _SLACK)[0]
    ok = ok[ok >= 1]
    if not ok.size:
        return None
    r = int(ok[-1])
    return QuantileInterval(n, q, r - 1, None, float(at_least[r]))
