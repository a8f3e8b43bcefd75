"""From a spec's random inputs to each draw's values and seed.

Every input is drawn from a point of the unit hypercube through its distribution's inverse
CDF, so one design serves every kind of distribution and an event's presence alike (present
when its coordinate is below the probability). The points:

- ``random``: draw d's point comes from a generator seeded with (campaign seed, d) alone, so it
  is the same however many draws there are;
- ``lhs`` and ``sobol`` (``scipy.stats.qmc``): one design of all the draws, made from the
  campaign seed; a point depends on the number of draws, which is part of the spec.

A run's seed (sensor noise, link randomness) comes from (campaign seed, draw) through NumPy's
SeedSequence: the controllers and gain points of a draw fly the same noise (paired), and no
result depends on the order in which runs are flown, on which worker, or on a resumption.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats
from scipy.stats import qmc

from campaign.distributions import Distribution, substitute
from campaign.inputs import Input
from campaign.sensors import concrete
from campaign.spec import CampaignSpec

_EDGE = 1e-12
"""Unit coordinates are kept this far inside (0, 1): the normal's inverse CDF is infinite at the
ends (Sobol's first point is 0)."""


def unit_points(method: str, dimensions: int, draws: int, seed: int) -> np.ndarray:
    """A (draws, dimensions) array of points in [0, 1)."""
    if dimensions == 0:
        return np.zeros((draws, 0))
    if method == "random":
        return np.array([np.random.default_rng([seed, d]).random(dimensions) for d in range(draws)])
    if method == "lhs":
        return qmc.LatinHypercube(d=dimensions, rng=np.random.default_rng(seed)).random(draws)
    if method == "sobol":
        with warnings.catch_warnings():  # draws need not be a power of 2: a spec's choice
            warnings.simplefilter("ignore", UserWarning)
            sampler = qmc.Sobol(d=dimensions, scramble=True, rng=np.random.default_rng(seed))
            return sampler.random(draws)
    raise ValueError(f"unknown sampling {method!r}")


def value_of(dist: Distribution, u: float) -> float | str:
    """The value of ``dist`` at unit coordinate ``u`` (its inverse CDF)."""
    u = min(max(float(u), _EDGE), 1.0 - _EDGE)
    p = dist.params
    if dist.kind == "uniform":
        return float(p[0] + u * (p[1] - p[0]))
    if dist.kind == "loguniform":
        return float(math.exp(math.log(p[0]) + u * (math.log(p[1]) - math.log(p[0]))))
    if dist.kind == "normal":
        mean, sd = p
        if math.isinf(dist.low) and math.isinf(dist.high):
            return float(stats.norm.ppf(u, mean, sd))
        a, b = (dist.low - mean) / sd, (dist.high - mean) / sd
        return float(stats.truncnorm.ppf(u, a, b, loc=mean, scale=sd))
    if dist.kind == "choice":
        choice = p[min(int(u * len(p)), len(p) - 1)]
        return choice if isinstance(choice, str) else float(choice)
    raise ValueError(f"unknown distribution {dist.kind!r}")


def run_seed(campaign_seed: int, draw: int) -> int:
    """The seed of every run of draw ``draw`` (a 31-bit integer, as ``sitl --seed`` takes)."""
    state = np.random.SeedSequence([campaign_seed, draw]).generate_state(1, dtype=np.uint32)
    return int(state[0] >> 1)


@dataclass(frozen=True)
class Draw:
    """One draw: the value of every input, and the event tables they make."""

    index: int
    seed: int
    inputs: dict[str, float | str]
    """Input name -> value (an event's presence as 1.0 or 0.0)."""
    events: tuple[dict, ...]
    """Concrete scenario event tables: the base scenario's events are not among them."""
    initial: dict[str, float]
    sensors: dict = field(default_factory=dict)
    """The vehicle's sensor fields of this draw (campaign/sensors.py), concrete."""


def draws(spec: CampaignSpec) -> list[Draw]:
    """Every draw of the campaign, in order."""
    points = unit_points(spec.sampling, len(spec.inputs), spec.draws, spec.seed)
    return [_draw(spec, d, points[d]) for d in range(spec.draws)]


def _draw(spec: CampaignSpec, index: int, point: np.ndarray) -> Draw:
    values: dict[tuple, Any] = {}
    named: dict[str, float | str] = {}
    present: dict[int, bool] = {}
    for u, inp in zip(point, spec.inputs, strict=True):
        named[inp.name] = _value(inp, u)
        if inp.distribution is None:
            present[inp.path[1]] = named[inp.name] == 1.0
        else:
            values[inp.path] = named[inp.name]
    events = []
    for template in spec.events:
        if not present.get(template.number, True):
            continue
        events.append(
            {
                k: substitute(v, values, ("event", template.number, k))
                for k, v in template.table.items()
            }
        )
    initial = {k: float(substitute(v, values, ("initial", k))) for k, v in spec.initial.items()}
    sensors = concrete(spec.sensors, values)
    return Draw(index, run_seed(spec.seed, index), named, tuple(events), initial, sensors)


def _value(inp: Input, u: float) -> float | str:
    if inp.distribution is None:
        return 1.0 if u < inp.probability else 0.0
    return value_of(inp.distribution, u)
