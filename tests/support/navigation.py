"""A Navigator at rest, fed by hand: the vehicle's estimator as the ground-station tests need it.

Pure and in simulation time: ``at_rest`` steps the IMU at 100 Hz from the Navigator's time to
``until`` and feeds the sensors chosen, each at a typical rate, all measuring the vehicle still
at (0, 0, ``depth``) heading north.
"""

from __future__ import annotations

from autopilot.core.navigation import Navigator
from auvlink.nav_readings import DepthReading, DvlReading, GpsFix, HeadingReading, ImuSample

H = 0.01
"""The IMU's period (s)."""
EVERY = {"compass": 5, "depth": 5, "dvl": 20, "gps": 20}
"""Each sensor's period in IMU samples: compass and depth 20 Hz, DVL and GPS 5 Hz."""


def at_rest(
    nav: Navigator,
    until: float,
    *,
    depth: float = 0.2,
    sensors: tuple[str, ...] = ("compass", "depth", "dvl", "gps"),
) -> Navigator:
    """Step ``nav`` to ``until`` (s) with the ``sensors`` named measuring the vehicle at rest."""
    steps = round((until - nav.t) / H)
    for _ in range(steps):
        t = nav.t + H
        nav.predict(ImuSample(t, 0.0, 0.0, 0.0, 0.0))
        k = round(t / H)
        due = {s for s in sensors if k % EVERY[s] == 0}
        if "compass" in due:
            nav.fuse_compass(HeadingReading(t, 0.0))
        if "depth" in due:
            nav.fuse_depth(DepthReading(t, depth))
        if "dvl" in due:
            nav.fuse_dvl(DvlReading(t, 0.0, 0.0, 0.0))
        if "gps" in due:
            nav.fuse_gps(GpsFix(t, 0.0, 0.0))
    return nav


def started(until: float = 2.0, **kwargs) -> Navigator:
    """A Navigator started at the origin at t = 0 and fed at rest to ``until``."""
    return at_rest(Navigator(0.0, 0.0, 0.0, 0.2, 0.0), until, **kwargs)
