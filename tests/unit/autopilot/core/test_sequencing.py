"""AP_Mission's walk: jumps followed and counted by the navigation queue, only followed by the
do queue, and loops that reach no item cut off as ArduPilot cuts them."""

from __future__ import annotations

from autopilot.core.mission import ChangeSpeed, Jump, Mission, Waypoint
from autopilot.core.sequencing import MAX_JUMPS_PER_WALK, next_item

WP = Waypoint(0, (0.0, 0.0, 1.0), 0.0, 0.5)


def mission(*items) -> Mission:
    return Mission(tuple(items), first_seq=1)


def test_a_jump_with_repeats_left_sends_the_walk_to_its_target_and_counts():
    m = mission(
        Waypoint(1, (1.0, 0.0, 1.0), 0.0, 0.5), Jump(2, 1, 2), Waypoint(3, (0, 0, 1), 0, 0.5)
    )
    counts: dict[int, int] = {}
    walks = [next_item(m, 1, counts, count=True) for _ in range(3)]
    assert [w.index for w in walks] == [0, 0, 2]  # twice to seq 1, then on past the jump
    assert counts == {2: 2}
    assert [w.notices for w in walks] == [["Mission: 2 Jump 1/2"], ["Mission: 2 Jump 2/2"], []]


def test_the_do_queue_follows_jumps_without_spending_them():
    m = mission(ChangeSpeed(1, 0.3), Jump(2, 1, 5), Waypoint(3, (0, 0, 1), 0, 0.5))
    counts: dict[int, int] = {}
    walk = next_item(m, 1, counts, count=False)
    assert walk.index == 0 and counts == {}
    assert next_item(m, 1, {2: 5}, count=False).index == 2  # a spent jump is stepped over


def test_a_walk_meeting_its_first_jump_again_stops_when_only_looking():
    m = mission(Jump(1, 2, 3), Jump(2, 1, 3))
    walk = next_item(m, 0, {}, count=False)
    assert walk.index is None and walk.looped


def test_endless_jumps_end_the_walk_after_ardupilots_64():
    m = mission(Jump(1, 2, -1), Jump(2, 1, -1), Waypoint(3, (0, 0, 1), 0, 0.5))
    walk = next_item(m, 0, {}, count=True)
    assert walk.index is None and walk.looped
    assert MAX_JUMPS_PER_WALK == 64


def test_the_end_of_the_mission_ends_the_walk():
    assert next_item(mission(WP), 1, {}, count=True).index is None
    assert not next_item(mission(WP), 1, {}, count=True).looped


def test_a_walk_says_where_it_ended():
    m = mission(Jump(1, 3, 100), WP, Jump(3, 1, 100))
    looped = next_item(m, 0, {}, count=True)
    assert looped.index is None and looped.looped and looped.last in (0, 2)
    spent = next_item(mission(Waypoint(1, (0, 0, 1), 0, 0.5), Jump(2, 1, 0)), 1, {}, count=True)
    assert spent.index is None and not spent.looped and spent.last == 1
