"""Sensor readings to the fix the controller flies on: the estimator in the loop (sensor mode).

``NavSource`` sits between a sensor link and the controller. Aiding readings (depth, DVL,
GPS, USBL) are held as they come (``take``); each IMU frame is the sample (``sample``): its
raw values are corrected by the calibration parameters (``calibration``), the Navigator
predicts to the frame's time, fuses the frame's compass heading and the held readings, and
the fix is the estimate's pose at the sample time. The simulator sends a sample's aiding
messages before the sample's IMU frame, so everything held is fused once the Navigator has
reached that time; a reading stamped after it is refused as ``future``. A refused IMU frame
(bad data) is used for nothing, its compass field neither: the fix stays the last one, and the
held readings wait for the next sample.

The start: the Navigator begins at the first GPS or USBL fix (with the compass's heading and
the depth sensor's depth when there are ones), not at the origin. The vehicle need not be
switched on at the origin (the geodetic origin is a chart's, the paper's offset case starts
1 m away), and ArduPilot's EKF also waits for a position before it sets its origin. Until
then there is no fix and the vehicle cannot fly: the navigation sensors are not ready.

The failsafe's clock: ``good_t`` is the time of the newest sample in which a position,
velocity or depth reading was fused, so that losing the aiding sensors (a navigation dropout)
ages the fix as a lost ODOMETRY stream does, and so does a stream of refused or gated
readings. The compass, inside the IMU frame, does not renew it.

``verdicts`` lists what became of each reading since the caller last cleared it (fused,
gated, or the reason it was refused, with its innovation and NIS), for the bus; the newest
VERDICTS_KEPT if nobody clears it. ``counts_line`` sums them up per sensor. Pure: no I/O,
no clock; the in-process closed loop can drive it exactly as the autopilot's link does.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque

from autopilot.core.navigation.calibration import SensorCalibration
from autopilot.core.navigation.estimator import COMPASS, FUTURE_SLACK_S, IMU, Navigator
from autopilot.core.navigation.gating import FUSED, GATED, SensorStats
from autopilot.core.navigation.history import DEPTH, DVL, GPS, USBL
from auvlink.nav_readings import (
    DepthReading,
    DvlReading,
    GpsFix,
    HeadingReading,
    ImuFrame,
    UsblFix,
)
from auvlink.records import NavFix
from auvlink.topics import NavInnovation

AidingReading = DepthReading | DvlReading | GpsFix | UsblFix
SENSOR_OF: dict[type, str] = {DepthReading: DEPTH, DvlReading: DVL, GpsFix: GPS, UsblFix: USBL}
VERDICTS_KEPT = 1000
"""The newest verdicts kept for a caller that does not clear them (a run without a bus):
about 13 s of every sensor at its default rate (76 readings a second)."""
HELD_MAX = 64
"""Aiding readings held for one sample at most this many (two seconds of every aiding sensor
at its default rate): a link that sends them and no IMU frame cannot fill the memory."""
START_VELOCITY_SD = 0.25
"""Velocity SD per axis at the start (m/s), at rest: wide enough that the first DVL ping of a
vehicle already under way at up to about 1.4 m/s passes its gate (5 SD in 3-D) and sets the
velocity, narrow enough that the start's velocity counts as good (sqrt(3) 0.25 = 0.43 m/s,
under NAV_VEL_ERR_MAX's 0.5), so a vehicle at rest may arm at once."""
NO_HEADING_SD = math.pi
"""Heading SD of a start without a compass in use (COMPASS_USE 0): not known at all."""


class NavSource:
    """The estimator in the loop: readings in, a fix per sample out (module docstring)."""

    def __init__(
        self, navigator: Navigator | None = None, calibration: SensorCalibration | None = None
    ) -> None:
        self.navigator = navigator or Navigator()
        self.calibration = calibration or SensorCalibration()
        self.started = False
        """The Navigator has had its first position fix."""
        self.fix: NavFix | None = None
        """The fix of the last sample, from the estimate; None before the start."""
        self.good_t = -math.inf
        """Time of the newest sample with a fused position, velocity or depth reading."""
        self.verdicts: deque[NavInnovation] = deque(maxlen=VERDICTS_KEPT)
        self._held: deque[AidingReading] = deque(maxlen=HELD_MAX)
        self._heading: HeadingReading | None = None
        self._depth: DepthReading | None = None

    def counts_line(self) -> str:
        """Per sensor fused/gated/refused, then the refusals by reason (the exit line)."""
        stats = self.navigator.stats
        counts = ", ".join(f"{k} {s.fused}/{s.gated}/{s.refused}" for k, s in stats.items())
        reasons: dict[str, int] = {}
        for s in stats.values():
            for reason, n in s.rejected.items():
                reasons[reason] = reasons.get(reason, 0) + n
        refused = ", ".join(f"{reason} {n}" for reason, n in reasons.items() if n) or "none"
        return f"fused/gated/refused {counts}; refused {refused}"

    def take(self, reading: AidingReading) -> None:
        """Hold an aiding reading until the next sample (the oldest dropped beyond HELD_MAX)."""
        self._held.append(reading)

    def restart(self) -> None:
        """Forget the estimate (the sensors' clock began again): wait for a new first fix."""
        self.started = False
        self.fix = None
        self.good_t = -math.inf
        self._held.clear()
        self._heading = self._depth = None

    def sample(self, frame: ImuFrame) -> NavFix | None:
        """Predict to the frame's time, fuse what it and the held readings carry; the fix."""
        if not self.started:
            return self._start(frame)
        nav = self.navigator
        t = frame.t
        calibration = self.calibration
        if not nav.predict(calibration.imu_sample(frame)):
            self._judged(t, IMU, t)
            return self.fix  # the frame refused, its compass too; what is held waits
        if frame.mag is not None:
            heading = calibration.heading(frame)
            if heading is not None:
                nav.fuse_compass(heading)
                self._judged(t, COMPASS, heading.t)
        held = self._held
        if held:
            aided = False
            for reading in held:
                kind, fused = self._fuse(reading)
                aided = fused or aided
                self._judged(t, kind, reading.t)
            held.clear()
            if aided:
                self.good_t = t
        self.fix = NavFix(nav.t, nav.horizontal.xn, nav.horizontal.xe, nav.vertical.z,
                          nav.heading.psi)  # fmt: skip
        return self.fix

    def _fuse(self, reading: AidingReading) -> tuple[str, bool]:
        """The reading's sensor and whether the Navigator fused it (a method, not a table of
        bound methods: compiled, those are Python calls)."""
        nav = self.navigator
        if isinstance(reading, DepthReading):
            return DEPTH, nav.fuse_depth(reading)
        if isinstance(reading, DvlReading):
            return DVL, nav.fuse_dvl(reading)
        if isinstance(reading, GpsFix):
            return GPS, nav.fuse_gps(reading)
        return USBL, nav.fuse_usbl(reading)

    def _judged(self, t: float, kind: str, stamp: float) -> None:
        s = self.navigator.stats[kind]
        judged = s.verdict in (FUSED, GATED)
        self.verdicts.append(
            NavInnovation(t, kind, stamp, s.verdict, s.innovation if judged else (),
                    s.nis if judged else math.nan, s.test_ratio if judged else math.nan)
        )  # fmt: skip

    def _refuse(self, t: float, kind: str, stamp: float, reason: str) -> None:
        self.navigator.stats[kind].refuse(reason)
        self._judged(t, kind, stamp)

    def _start(self, frame: ImuFrame) -> NavFix | None:
        """Before the first position fix: keep the newest good heading and depth, refuse what
        is not finite or is stamped after the sample, start at a GPS or USBL fix."""
        t = frame.t
        imu = self.calibration.imu_sample(frame)
        if not math.isfinite(imu.t + imu.r + imu.ax + imu.ay + imu.az):
            self._refuse(t, IMU, frame.t, "nonfinite")
            self._held.clear()
            return None
        heading = self.calibration.heading(frame)
        if heading is not None:
            if math.isfinite(heading.psi):
                self._heading = heading
            else:
                self._refuse(t, COMPASS, heading.t, "nonfinite")
        position: GpsFix | UsblFix | None = None
        for reading in self._held:
            kind = SENSOR_OF[type(reading)]
            values = [getattr(reading, f.name) for f in dataclasses.fields(reading)]
            if not math.isfinite(sum(v for v in values if not isinstance(v, bool))):
                self._refuse(t, kind, reading.t, "nonfinite")
            elif reading.t > t + FUTURE_SLACK_S:
                self._refuse(t, kind, reading.t, "future")
            elif isinstance(reading, DepthReading):
                self._depth = reading
            elif isinstance(reading, GpsFix | UsblFix):
                position = reading
        self._held.clear()
        if position is None or (self._heading is None and self.calibration.compass_used):
            return None
        self._begin(t, position)
        return self.fix

    def _begin(self, t: float, fix: GpsFix | UsblFix) -> None:
        nav = self.navigator
        if isinstance(fix, UsblFix):
            sd = nav.usbl_noise + nav.usbl_range_noise * abs(fix.slant_range)
            z, z_sd = fix.z, sd
        else:
            sd, z, z_sd = nav.gps_noise, 0.0, nav.gps_noise
        if self._depth is not None:
            z, z_sd = self._depth.z, nav.depth_noise
        initial = {"position": sd, "depth": z_sd, "velocity": START_VELOCITY_SD}
        psi = 0.0
        if self._heading is not None and self.calibration.compass_used:
            psi = self._heading.psi
        else:
            initial["heading"] = NO_HEADING_SD
        refused = {kind: dict(s.rejected) for kind, s in nav.stats.items()}
        nav.reset(t, fix.x, fix.y, z, psi, initial)
        for kind, counts in refused.items():
            nav.stats[kind] = SensorStats(rejected=counts)
        self.started = True
        self.good_t = t
        self.fix = NavFix(t, fix.x, fix.y, z, nav.heading.psi)
