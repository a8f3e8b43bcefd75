"""Guidance: a Mission turned into the reference the four loops track, plus mission progress.

The package is split as ArduPilot splits the job: ``profile`` (AP_Math's SCurve: the
rest-to-rest speed profile of every move), ``paths`` (AC_WPNav: straight legs and helices
flown along a profile), ``heading`` (the heading target and the turns onto it), ``reports``
(what the commander hears), and the ``executor`` that runs the items through their family's
table of start and verify functions (``nav_items``, ``do_items``: ArduSub's
commands_logic.cpp).

Items run as ArduPilot's AP_Mission runs them (``autopilot/core/sequencing.py``): one
navigation item at a time, done when its reference has arrived, the vehicle's fix is within the
acceptance radius, its hold time has passed and the heading has settled; beside it, one at a
time, the DO and CONDITION items that lie between it and the navigation item before. Those
that take effect at once (DO_CHANGE_SPEED, DO_SET_HOME) run in the same instant the navigation
item begins, before its legs are planned, as ArduSub's 400 Hz loop runs them within
milliseconds; a CONDITION_DELAY or a CONDITION_YAW holds back the items after it until it is
done, and the navigation item flies meanwhile. Items still waiting when the navigation item is
done are dropped, as in AP_Mission (said in a STATUSTEXT here). Two differences, both because
each leg is planned whole: a speed change that arrives during a leg takes effect from the next
leg (ArduSub changes the leg in progress), and a navigation item also waits for a heading turn
in progress to end (ArduSub lets the turn go on into the next leg). After the last item the
last pose is held.
"""

from autopilot.core.guidance.executor import Guidance
from autopilot.core.guidance.profile import RestToRestProfile
from autopilot.core.guidance.reports import (
    MissionProgress,
    MissionReport,
    ReachedItem,
    ReportKind,
)

__all__ = [
    "Guidance",
    "MissionProgress",
    "MissionReport",
    "ReachedItem",
    "ReportKind",
    "RestToRestProfile",
]
