"""Which item comes next: AP_Mission's walk through a mission, DO_JUMPs and their counts.

ArduPilot runs a mission as two queues (AP_Mission::update): one navigation item at a time,
and beside it the DO and CONDITION items that lie between it and the one before. Both find
their next item with the same walk (AP_Mission::get_next_cmd), which follows DO_JUMPs: a jump
with repeats left sends the walk to its target and, when the navigation queue is the one
walking, counts one repeat; a jump repeated forever always jumps and is never counted; a spent
jump lets the walk go on to the item after it. The other queue only looks: it follows jumps
without counting, and stops where it meets a jump a second time.

Counts live in ``JumpCounts``, kept by whoever owns the mission's run (the commander), so that
resuming AUTO or moving to another item keeps them, and restarting the mission clears them,
as AP_Mission::reset and set_current_cmd(0) do.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from autopilot.core.mission.items import REPEAT_FOREVER, Jump, Mission

MAX_JUMPS_PER_WALK = 64
"""Jumps one walk may follow before it gives up: AP_Mission's guard against endless loops.
The upload checks refuse the loops that could reach it; nested jumps still could."""

JumpCounts = dict[int, int]
"""Repeats done, by the DO_JUMP's seq."""


@dataclass
class Walk:
    """Where a walk ended: the index of the next item that is not a jump (None at the end of
    the mission, or when ``looped``), and what the jumps it counted should say."""

    index: int | None
    looped: bool = False
    notices: list[str] = field(default_factory=list)
    last: int | None = None
    """The index of the last item the walk looked at: where a mission that ends here ended."""


def next_item(mission: Mission, start: int, counts: JumpCounts, count: bool) -> Walk:
    """The first item at or after index ``start`` that is not a DO_JUMP, following jumps.

    ``count`` is True for the navigation queue, which spends the jumps it follows.
    """
    items = mission.items
    index = start
    first_jump: int | None = None
    budget = MAX_JUMPS_PER_WALK
    notices: list[str] = []
    while index < len(items):
        item = items[index]
        if not isinstance(item, Jump):
            return Walk(index, notices=notices, last=index)
        budget -= 1
        if budget < 0 or (not count and first_jump == index):
            return Walk(None, looped=True, notices=notices, last=index)
        if first_jump is None:
            first_jump = index
        target = mission.index_of(item.target)
        if target is None:  # refused at upload; never jump out of the mission
            return Walk(None, looped=True, notices=notices, last=index)
        if item.repeat == REPEAT_FOREVER:
            index = target
            continue
        done = counts.get(item.seq, 0)
        if done < item.repeat:
            if count:
                counts[item.seq] = done + 1
                notices.append(f"Mission: {item.seq} Jump {done + 1}/{item.repeat}")
            index = target
        else:
            index += 1
    return Walk(None, notices=notices, last=len(items) - 1 if items else None)
