"""The impaired link: what it loses, holds, repeats and swaps, and that a seed repeats it."""

import random

import pytest

from sitl.link_impairment import REORDER_HOLD_LIMIT, LinkImpairment, LinkSettings


def _through(settings: LinkSettings, n: int = 10_000, seed: int = 1, period: float = 0.01):
    """Push 0..n-1 at ``period`` intervals, popping as the sender goes; then drain."""
    link = LinkImpairment(random.Random(seed), settings)
    out: list[int] = []
    for i in range(n):
        link.push(i, i * period)
        out += link.pop_due(i * period)
    out += link.pop_due(n * period + settings.delay + REORDER_HOLD_LIMIT + 1.0)
    return out, link


def test_a_perfect_link_passes_everything_at_once_in_order():
    link = LinkImpairment(random.Random(0))
    for i in range(5):
        link.push(bytes([i]), 1.0)
    assert link.pop_due(1.0) == [bytes([i]) for i in range(5)]
    assert len(link) == 0


def test_20_percent_loss_drops_about_a_fifth():
    out, link = _through(LinkSettings(loss=0.2))
    assert 0.18 < 1 - len(out) / 10_000 < 0.22
    assert link.counters.lost == 10_000 - len(out)
    assert out == sorted(out)  # loss alone keeps the order


def test_same_seed_same_losses_other_seed_others():
    a, _ = _through(LinkSettings(loss=0.2, duplicate=0.1, reorder=0.1), n=2000, seed=7)
    b, _ = _through(LinkSettings(loss=0.2, duplicate=0.1, reorder=0.1), n=2000, seed=7)
    c, _ = _through(LinkSettings(loss=0.2, duplicate=0.1, reorder=0.1), n=2000, seed=8)
    assert a == b
    assert a != c


def test_duplication_does_not_change_which_datagrams_are_lost():
    lossy, _ = _through(LinkSettings(loss=0.3), n=2000, seed=3)
    both, _ = _through(LinkSettings(loss=0.3, duplicate=0.5), n=2000, seed=3)
    assert sorted(set(both)) == lossy


def test_delay_holds_each_datagram_for_the_delay():
    link = LinkImpairment(random.Random(0), LinkSettings(delay=0.5))
    link.push(b"a", 10.0)
    link.push(b"b", 10.2)
    assert link.pop_due(10.49) == []
    assert link.pop_due(10.5) == [b"a"]
    assert link.pop_due(10.69) == []
    assert link.pop_due(10.7) == [b"b"]


def test_duplication_emits_twice_back_to_back():
    out, link = _through(LinkSettings(duplicate=1.0), n=4)
    assert out == [0, 0, 1, 1, 2, 2, 3, 3]
    rate, _ = _through(LinkSettings(duplicate=0.3))
    assert 1.28 < len(rate) / 10_000 < 1.32


def test_reordering_swaps_neighbours():
    out, link = _through(LinkSettings(reorder=1.0), n=6)
    assert out == [1, 0, 3, 2, 5, 4]
    some, link = _through(LinkSettings(reorder=0.1))
    assert sorted(some) == list(range(10_000))  # nothing lost or repeated
    swapped = sum(1 for a, b in zip(some, some[1:], strict=False) if a > b)
    assert swapped == link.counters.reordered
    assert 0.07 < swapped / 10_000 < 0.1


def test_a_held_datagram_is_released_when_nothing_follows():
    link = LinkImpairment(random.Random(0), LinkSettings(reorder=1.0))
    link.push(b"last", 0.0)
    assert link.pop_due(0.0) == []
    assert len(link) == 1
    assert link.pop_due(REORDER_HOLD_LIMIT) == [b"last"]


def test_settings_change_mid_stream_and_back_to_perfect():
    link = LinkImpairment(random.Random(0), LinkSettings(delay=1.0))
    link.push(b"slow", 0.0)
    link.settings = LinkSettings()
    link.push(b"fast", 0.1)
    assert link.pop_due(0.1) == [b"fast"]
    assert link.pop_due(1.0) == [b"slow"]


def test_pass_through_waits_for_what_is_still_in_flight_when_the_link_turns_perfect():
    link = LinkImpairment(random.Random(0), LinkSettings(delay=1.0))
    assert link.pass_through([b"slow"], 0.0) == []
    link.settings = LinkSettings()
    assert link.pass_through([b"fast"], 0.1) == [b"fast"]  # a perfect link delays nothing
    assert link.pass_through([b"next"], 0.5) == [b"next"]
    assert link.pass_through([b"last"], 1.0) == [b"slow", b"last"]  # the delayed one is due
    assert link.pass_through([b"a", b"b"], 2.0) == [b"a", b"b"]
    assert link.counters.pushed == 6 and len(link) == 0


def test_pass_through_applies_loss_like_push_and_pop():
    lossy = LinkSettings(loss=0.2)
    a = LinkImpairment(random.Random(3), lossy)
    b = LinkImpairment(random.Random(3), lossy)
    via_pass = [x for i in range(1000) for x in a.pass_through([i], i * 0.01)]
    via_push = []
    for i in range(1000):
        b.push(i, i * 0.01)
        via_push += b.pop_due(i * 0.01)
    assert via_pass == via_push and 700 < len(via_pass) < 900


@pytest.mark.parametrize(
    "bad",
    [
        {"loss": 1.5},
        {"loss": -0.1},
        {"duplicate": 2.0},
        {"reorder": -1.0},
        {"delay": -0.1},
        {"delay": float("inf")},
        {"loss": float("nan")},
    ],
)
def test_impossible_settings_are_refused(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        LinkSettings(**bad)
