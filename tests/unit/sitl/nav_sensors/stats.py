"""Bounds on a sample's mean and standard deviation for its size, for the sensors' noise."""

from __future__ import annotations

import math
from collections.abc import Sequence

SIGMAS = 5.0
"""How many standard errors a seeded sample's statistic may lie from its expectation."""


def assert_gaussian(samples: Sequence[float], mean: float, sd: float) -> None:
    """The sample mean within SIGMAS standard errors (sd / sqrt(n)) of ``mean``, the sample SD
    within SIGMAS standard errors (about sd / sqrt(2 (n - 1))) of ``sd``."""
    n = len(samples)
    m = sum(samples) / n
    s = math.sqrt(sum((x - m) ** 2 for x in samples) / (n - 1))
    assert abs(m - mean) <= SIGMAS * sd / math.sqrt(n), (m, mean, sd, n)
    assert abs(s - sd) <= SIGMAS * sd / math.sqrt(2.0 * (n - 1)), (s, sd, n)


def binomial_bounds(n: int, p: float) -> tuple[float, float]:
    """The count of ``n`` trials of probability ``p`` expected within SIGMAS SDs."""
    sd = math.sqrt(n * p * (1.0 - p))
    return n * p - SIGMAS * sd, n * p + SIGMAS * sd
