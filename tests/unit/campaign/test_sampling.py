"""Sampling: the designs, the inverse CDFs, and seeds that depend on nothing but the draw."""

from __future__ import annotations

import numpy as np
import pytest

from campaign.distributions import Distribution
from campaign.sampling import draws, run_seed, unit_points, value_of
from campaign.spec import parse_spec

SPEC = """\
seed = 11
draws = {draws}
sampling = "{sampling}"
duration = 10.0

[[event]]
at = 1.0
type = "current"
speed = {{ uniform = [0.0, 0.3] }}
towards_deg = {{ choice = [0.0, 90.0, 180.0, 270.0] }}

[[event]]
at = 2.0
type = "nav-noise"
x = {{ loguniform = [0.001, 0.1] }}
probability = 0.25
"""


def _spec(n: int, sampling: str = "random"):
    return parse_spec(SPEC.format(draws=n, sampling=sampling), "s.toml")


def test_random_draws_do_not_depend_on_how_many_there_are():
    few, many = draws(_spec(5)), draws(_spec(50))
    assert [d.inputs for d in few] == [d.inputs for d in many[:5]]
    assert [d.seed for d in few] == [d.seed for d in many[:5]]


def test_latin_hypercube_puts_one_point_in_each_stratum_of_each_input():
    u = unit_points("lhs", 3, 40, seed=2)
    for k in range(3):
        assert sorted(np.floor(u[:, k] * 40).astype(int)) == list(range(40))


def test_sobol_and_lhs_designs_repeat_with_their_seed():
    for method in ("lhs", "sobol"):
        a, b = unit_points(method, 4, 16, 9), unit_points(method, 4, 16, 9)
        assert np.array_equal(a, b)
        assert not np.array_equal(a, unit_points(method, 4, 16, 10))
        assert a.min() >= 0.0 and a.max() < 1.0


def test_an_events_presence_follows_its_probability():
    present = [d for d in draws(_spec(400, "lhs")) if len(d.events) == 2]
    assert abs(len(present) - 100) <= 1  # LHS: exactly a quarter of the strata, give or take one
    assert all(d.inputs["event2.nav-noise.present"] == 1.0 for d in present)


def test_drawn_values_stay_within_their_distributions():
    ds = draws(_spec(200, "sobol"))
    speeds = [d.inputs["event1.current.speed"] for d in ds]
    noise = [d.inputs["event2.nav-noise.x"] for d in ds]
    assert min(speeds) >= 0.0 and max(speeds) <= 0.3
    assert min(noise) >= 0.001 and max(noise) <= 0.1
    assert np.median(np.log10(noise)) == pytest.approx(-2.0, abs=0.15)  # log-uniform
    assert {d.inputs["event1.current.towards_deg"] for d in ds} == {0.0, 90.0, 180.0, 270.0}


def test_inverse_cdfs():
    assert value_of(Distribution("uniform", (2.0, 4.0)), 0.25) == pytest.approx(2.5)
    assert value_of(Distribution("normal", (1.0, 0.1)), 0.5) == pytest.approx(1.0)
    assert value_of(Distribution("normal", (1.0, 0.1)), 0.8413447) == pytest.approx(1.1, rel=1e-5)
    truncated = Distribution("normal", (1.0, 1.0), 0.5, 1.5)
    assert [0.5 <= value_of(truncated, u) <= 1.5 for u in (0.0, 1e-9, 0.5, 1.0)] == [True] * 4
    assert value_of(Distribution("loguniform", (1.0, 100.0)), 0.5) == pytest.approx(10.0)
    assert value_of(Distribution("choice", ("a", "b")), 0.49) == "a"
    assert value_of(Distribution("choice", ("a", "b")), 0.999) == "b"


def test_run_seeds_come_from_the_campaign_seed_and_the_draw_alone():
    assert run_seed(1, 7) == run_seed(1, 7)
    seeds = {run_seed(1, d) for d in range(1000)}
    assert len(seeds) == 1000
    assert run_seed(2, 7) != run_seed(1, 7)
    assert all(0 <= s < 2**31 for s in seeds)
