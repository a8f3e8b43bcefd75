"""The survey mission: a lawnmower at 30 m depth, as an AUV flies one over a site.

Down from the surface at the origin to SURVEY_DEPTH_M, then LEGS legs of LEG_M m north and
back, each SPACING_M m further east, at SURVEY_SPEED m/s; each waypoint reached within
ACCEPTANCE_M. Issue 20's mission for navigation: the GPS at the surface, then the USBL and
the DVL bound the position at depth. Flown by the autopilot's guidance (a ``Mission``).
"""

from __future__ import annotations

from autopilot.core.mission.items import ChangeSpeed, Mission, MissionItem, Waypoint

SURVEY_DEPTH_M = 30.0
LEGS = 4
LEG_M = 60.0
SPACING_M = 10.0
SURVEY_SPEED = 1.0
"""m/s, the cruise speed of the legs."""
ACCEPTANCE_M = 1.0
START_POSE = (0.0, 0.0, 0.0, 0.0)
"""At rest at the surface at the origin, heading north."""


def lawnmower() -> Mission:
    """The dive and the legs (module docstring)."""
    items: list[MissionItem] = [
        ChangeSpeed(0, SURVEY_SPEED),
        Waypoint(1, (0.0, 0.0, SURVEY_DEPTH_M), 0.0, ACCEPTANCE_M),
    ]
    for leg in range(LEGS):
        east = leg * SPACING_M
        for north in (0.0, LEG_M) if leg % 2 == 0 else (LEG_M, 0.0):
            items.append(Waypoint(len(items), (north, east, SURVEY_DEPTH_M), 0.0, ACCEPTANCE_M))
    return Mission(tuple(items))
