"""The navigation estimator: three decoupled Kalman filters, gated and checked, in plain floats.

``Navigator`` takes an IMU sample each tick (``predict``) and whatever sensor readings arrived
(``fuse_*``), and gives the estimate, its variances and a health summary (``estimate``,
``health``). Heading (psi, gyro bias, compass offset), horizontal (north and east position and
velocity, one shared covariance) and vertical (depth, vertical velocity, heave accelerometer
bias) are separate filters: docs/navigation.md says what cross-correlations that gives up and
why they are small in 4 DOF. USBL fixes are fused at their measurement time (``history``).

Every reading is checked before its innovation is looked at: non-finite fields, a stamp not
after the last fused one of its sensor, a stamp after now, a value beyond a physical bound,
a DVL without bottom lock, a delayed fix beyond NAV_DELAY_MAX. What passes is gated on its NIS
(``gating``). A refused or gated reading changes nothing but its sensor's counters.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from autopilot.core.navigation.gating import SensorStats, chi2_gate
from autopilot.core.navigation.heading import HeadingFilter
from autopilot.core.navigation.history import (
    CHECKPOINT_S,
    DEPTH,
    DVL,
    GPS,
    USBL,
    Event,
    History,
    covariance_of,
    fold,
    innovate,
    state_of,
)
from autopilot.core.navigation.horizontal import HorizontalFilter
from autopilot.core.navigation.vertical import VerticalFilter
from autopilot.core.parameters import ParamSpec, apply_defaults, declare
from auvlink.nav_readings import (
    DepthReading,
    DvlReading,
    GpsFix,
    HeadingReading,
    ImuSample,
    UsblFix,
)

COMPASS, IMU = "compass", "imu"
SENSORS = (IMU, COMPASS, DEPTH, DVL, GPS, USBL)
FUTURE_SLACK_S = 1e-9
"""A stamp this far after now is still now (float rounding of the tick times)."""
SURFACE_MARGIN_M = 5.0
"""A depth reading above -5 m (out of the water by more than a wave) is absurd."""

PARAMETERS = (
    declare("NAV_GYR_NSE", 2e-4, 1e-7, 0.1, "rad/s/rtHz", "gyro rate noise density",
            field="gyro_noise"),
    declare("NAV_GBIAS_PNSE", 1e-6, 0.0, 0.01, "rad/s/rts", "gyro bias random walk",
            field="gyro_bias_walk"),
    declare("NAV_MAGOFS_PNSE", 1e-4, 0.0, 0.1, "rad/rts", "compass offset random walk",
            field="compass_offset_walk"),
    declare("NAV_MAG_NSE", 0.01, 1e-4, 0.5, "rad", "compass heading noise",
            field="compass_noise"),
    declare("NAV_ACC_NSE", 0.005, 1e-5, 1.0, "m/s^2/rtHz", "accelerometer noise density",
            field="accel_noise"),
    declare("NAV_ABIAS_PNSE", 1e-4, 0.0, 0.1, "m/s^2/rts", "heave accelerometer bias walk",
            field="accel_bias_walk"),
    declare("NAV_DVL_NSE", 0.02, 1e-4, 1.0, "m/s", "DVL velocity noise per axis",
            field="dvl_noise"),
    declare("NAV_DPTH_NSE", 0.02, 1e-4, 5.0, "m", "pressure depth noise", field="depth_noise"),
    declare("NAV_GPS_NSE", 2.0, 0.01, 50.0, "m", "GPS horizontal position noise per axis",
            field="gps_noise"),
    declare("NAV_USBL_NSE", 0.5, 0.01, 50.0, "m", "USBL position noise per axis at zero range",
            field="usbl_noise"),
    declare("NAV_USBL_RNSE", 0.01, 0.0, 0.2, "", "USBL noise per axis per metre of slant range",
            field="usbl_range_noise"),
    declare("NAV_MAG_GATE", 5.0, 1.0, 30.0, "SD", "compass innovation gate",
            field="compass_gate"),
    declare("NAV_VEL_GATE", 5.0, 1.0, 30.0, "SD", "DVL velocity innovation gate",
            field="velocity_gate"),
    declare("NAV_POS_GATE", 5.0, 1.0, 30.0, "SD", "GPS and USBL position innovation gate",
            field="position_gate"),
    declare("NAV_HGT_GATE", 5.0, 1.0, 30.0, "SD", "depth innovation gate", field="depth_gate"),
    declare("NAV_DELAY_MAX", 2.5, 0.1, 10.0, "s", "oldest USBL fix fused; older are refused",
            field="max_delay"),
    declare("NAV_VEL_MAX", 5.0, 0.1, 50.0, "m/s", "physical speed bound of velocity and depth",
            field="speed_bound"),
    declare("NAV_ACC_MAX", 20.0, 0.1, 200.0, "m/s^2", "physical bound of the IMU accelerations",
            field="accel_bound"),
    declare("NAV_RATE_MAX", 5.0, 0.1, 50.0, "rad/s", "physical bound of the IMU yaw rate",
            field="rate_bound"),
    declare("NAV_POS_ERR_MAX", 5.0, 0.01, 1000.0, "m", "horizontal position SD judged bad",
            field="position_sd_limit"),
    declare("NAV_VEL_ERR_MAX", 0.5, 0.001, 10.0, "m/s", "velocity SD judged bad",
            field="velocity_sd_limit"),
    declare("NAV_HDG_ERR_MAX", 0.1, 0.001, 3.2, "rad", "heading SD judged bad",
            field="heading_sd_limit"),
)  # fmt: skip

INITIAL_SD = {
    "position": 1.0, "depth": 0.1, "velocity": 0.1, "heading": 0.05, "gyro_bias": 0.01,
    "compass_offset": 0.05, "accel_bias": 0.05,
}  # fmt: skip
"""Standard deviations of the start (m, m, m/s, rad, rad/s, rad, m/s^2): a pose known about
as well as a surface GPS fix and a calibrated compass give it, the vehicle at rest."""


@dataclass(slots=True)
class NavEstimate:
    """The estimate at time t: pose, earth and body velocity, yaw rate, sensor biases, and the
    variance of each (the covariance diagonal; u and v take the earth velocity's, isotropic)."""

    t: float
    x: float
    y: float
    z: float
    psi: float
    vn: float
    ve: float
    u: float
    v: float
    w: float
    r: float
    gyro_bias: float
    compass_offset: float
    accel_bias: float
    var_x: float
    var_y: float
    var_z: float
    var_psi: float
    var_vn: float
    var_ve: float
    var_w: float
    var_gyro_bias: float
    var_compass_offset: float
    var_accel_bias: float


@dataclass(slots=True)
class NavHealth:
    """What ArduPilot's EKF_STATUS_REPORT carries: test ratios (innovation / gate) of the last
    update of each kind, flags, and one uncertainty figure for a failsafe threshold (as
    ArduSub's FS_EKF_THRESH): the largest of the heading, velocity and horizontal position
    standard deviations over their NAV_*_ERR_MAX; 1 or more means the estimate is not usable."""

    velocity_variance: float
    pos_horiz_variance: float
    pos_vert_variance: float
    compass_variance: float
    attitude_ok: bool
    velocity_ok: bool
    position_ok: bool
    uncertainty: float


class Navigator:
    """The estimator. Build it at a known pose; then each tick ``predict`` and ``fuse_*``."""

    gyro_noise: float
    gyro_bias_walk: float
    compass_offset_walk: float
    compass_noise: float
    accel_noise: float
    accel_bias_walk: float
    dvl_noise: float
    depth_noise: float
    gps_noise: float
    usbl_noise: float
    usbl_range_noise: float
    speed_bound: float
    accel_bound: float
    rate_bound: float
    position_sd_limit: float
    velocity_sd_limit: float
    heading_sd_limit: float

    def __init__(
        self, t: float = 0.0, x: float = 0.0, y: float = 0.0, z: float = 0.0, psi: float = 0.0
    ) -> None:
        self._thresholds: dict[str, float] = {}
        self._gates: dict[str, float] = {}
        self.heading = HeadingFilter()
        self.horizontal = HorizontalFilter()
        self.vertical = VerticalFilter()
        self.history = History(0.0)
        apply_defaults(self)
        self.reset(t, x, y, z, psi)

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def reset(
        self, t: float, x: float, y: float, z: float, psi: float,
        initial_sd: Mapping[str, float] | None = None,
    ) -> None:  # fmt: skip
        """Start again at this pose, at rest, with the INITIAL_SD uncertainties (or those of
        ``initial_sd`` it names); counters zero."""
        for value in (t, x, y, z, psi):
            if not math.isfinite(value):
                raise ValueError(f"the start pose must be finite, got {(t, x, y, z, psi)}")
        sd = {**INITIAL_SD, **(initial_sd or {})}
        unknown = set(sd) - set(INITIAL_SD)
        bad = [name for name, value in sd.items() if not (math.isfinite(value) and value > 0.0)]
        if unknown or bad:
            raise ValueError(f"initial SDs: unknown {sorted(unknown)}, not positive {bad}")
        self.t = t
        self.r = 0.0
        self._last_depth = z
        self.heading.reset(psi, 0.0, 0.0, sd["heading"] ** 2, sd["gyro_bias"] ** 2,
                           sd["compass_offset"] ** 2)  # fmt: skip
        self.horizontal.reset(x, y, 0.0, 0.0, sd["position"] ** 2, sd["velocity"] ** 2)
        self.vertical.reset(z, 0.0, 0.0, sd["depth"] ** 2, sd["velocity"] ** 2,
                            sd["accel_bias"] ** 2)  # fmt: skip
        self.stats = {name: SensorStats() for name in SENSORS}
        self.history.clear(t, self.horizontal, self.vertical)

    def _set_gate(self, kind: str, sigmas: float, dof: int) -> None:
        if not (math.isfinite(sigmas) and sigmas > 0.0):
            raise ValueError(f"a gate must be a positive number of SD, got {sigmas!r}")
        self._gates[kind] = sigmas
        self._thresholds[kind] = chi2_gate(sigmas, dof)

    # The gates (SD): setting one sets the NIS threshold of each of its measurement kinds, for
    # that kind's number of dimensions. Properties, not a descriptor class: compiled, a class
    # attribute of a native class is an instance attribute's default, not a descriptor.
    @property
    def compass_gate(self) -> float:
        return self._gates[COMPASS]

    @compass_gate.setter
    def compass_gate(self, sigmas: float) -> None:
        self._set_gate(COMPASS, sigmas, 1)

    @property
    def velocity_gate(self) -> float:
        return self._gates[DVL]

    @velocity_gate.setter
    def velocity_gate(self, sigmas: float) -> None:
        self._set_gate(DVL, sigmas, 3)

    @property
    def position_gate(self) -> float:
        return self._gates[GPS]

    @position_gate.setter
    def position_gate(self, sigmas: float) -> None:
        self._set_gate(GPS, sigmas, 2)
        self._set_gate(USBL, sigmas, 3)

    @property
    def depth_gate(self) -> float:
        return self._gates[DEPTH]

    @depth_gate.setter
    def depth_gate(self, sigmas: float) -> None:
        self._set_gate(DEPTH, sigmas, 1)

    @property
    def max_delay(self) -> float:
        return self.history.span

    @max_delay.setter
    def max_delay(self, seconds: float) -> None:
        if not (math.isfinite(seconds) and seconds > 0.0):
            raise ValueError(f"NAV_DELAY_MAX must be a positive time, got {seconds!r}")
        self.history.span = seconds

    # The tick.
    def predict(self, imu: ImuSample) -> bool:
        """Propagate every filter to imu.t; False (and nothing changed) if the sample is refused."""
        t, r, ax, ay, az = imu.t, imu.r, imu.ax, imu.ay, imu.az
        dt = t - self.t
        rate, bound = self.rate_bound, self.accel_bound
        if not (
            0.0 < dt < math.inf
            and -rate <= r <= rate
            and -bound <= ax <= bound
            and -bound <= ay <= bound
            and -bound <= az <= bound
        ):  # one chain of comparisons on the hot path; NaN fails every one
            return self._refuse_imu(imu)
        self.stats[IMU].fused += 1
        heading = self.heading
        psi = heading.psi
        c, s = math.cos(psi), math.sin(psi)
        an, ae = c * ax - s * ay, s * ax + c * ay
        heading.predict(r, dt)
        self.horizontal.predict(an, ae, dt)
        self.vertical.predict(az, dt)
        self.t = t
        self.r = r
        history = self.history
        history.inputs.append((t, dt, an, ae, az))
        if t - history.events[-1].t >= CHECKPOINT_S:
            self._sync_translation()
            history.checkpoint(t, self.horizontal, self.vertical)
        return True

    def _refuse_imu(self, imu: ImuSample) -> bool:
        """Count a refused sample under the first check it fails."""
        stats = self.stats[IMU]
        if not math.isfinite(imu.t + imu.r + imu.ax + imu.ay + imu.az):
            return stats.refuse("nonfinite")
        if imu.t - self.t <= 0.0:
            return stats.refuse("backwards")
        return stats.refuse("jump")

    def _sync_heading(self) -> None:
        self.heading.sync(self.gyro_noise**2, self.gyro_bias_walk**2, self.compass_offset_walk**2)

    def _sync_translation(self) -> None:
        q_a = self.accel_noise**2
        self.horizontal.sync(q_a)
        self.vertical.sync(q_a, self.accel_bias_walk**2)

    def _admit(self, stats: SensorStats, t: float, total: float) -> bool:
        """The checks every reading passes first: finite (``total``, the sum of its stamp and
        values, is finite when they all are), after the last fused, not future."""
        if stats.last_t < t <= self.t + FUTURE_SLACK_S and math.isfinite(total):
            return True
        if not math.isfinite(total):
            return stats.refuse("nonfinite")
        if t <= stats.last_t:
            return stats.refuse("backwards")
        return stats.refuse("future")

    def fuse_compass(self, reading: HeadingReading) -> bool:
        """Fold in a compass heading; True if fused."""
        stats = self.stats[COMPASS]
        if not self._admit(stats, reading.t, reading.t + reading.psi):
            return False
        self._sync_heading()
        e, s = self.heading.innovation(reading.psi, self.compass_noise**2)
        if not stats.judge((e,), e * e / s, self._thresholds[COMPASS]):
            return False
        stats.last_t = reading.t
        self.heading.apply(e, s)
        return True

    def fuse_depth(self, reading: DepthReading) -> bool:
        """Fold in a pressure depth; True if fused."""
        stats = self.stats[DEPTH]
        if not self._admit(stats, reading.t, reading.t + reading.z):
            return False
        if reading.z < -SURFACE_MARGIN_M or (
            stats.last_t > -math.inf
            and abs(reading.z - self._last_depth)
            > self.speed_bound * (reading.t - stats.last_t) + 5.0 * self.depth_noise
        ):
            return stats.refuse("jump")
        return self._fuse_now(DEPTH, stats, reading.t, (reading.z, self.depth_noise**2))

    def fuse_dvl(self, reading: DvlReading) -> bool:
        """Fold in a DVL velocity, rotated to the earth frame by the heading; True if fused."""
        stats = self.stats[DVL]
        u, v, w = reading.u, reading.v, reading.w
        if not self._admit(stats, reading.t, reading.t + u + v + w):
            return False
        if not reading.valid:
            return stats.refuse("invalid")
        if u * u + v * v + w * w > self.speed_bound**2:
            return stats.refuse("jump")
        psi = self.heading.psi
        c, s = math.cos(psi), math.sin(psi)
        r = self.dvl_noise**2
        return self._fuse_now(DVL, stats, reading.t, (c * u - s * v, s * u + c * v, w, r, r))

    def fuse_gps(self, fix: GpsFix) -> bool:
        """Fold in a GPS horizontal position; True if fused."""
        stats = self.stats[GPS]
        if not self._admit(stats, fix.t, fix.t + fix.x + fix.y):
            return False
        return self._fuse_now(GPS, stats, fix.t, (fix.x, fix.y, self.gps_noise**2))

    def _fuse_now(self, kind: str, stats: SensorStats, t: float, m: tuple[float, ...]) -> bool:
        self._sync_translation()
        h, v = self.horizontal, self.vertical
        e, nis, sh, sv = innovate(kind, m, h, v)
        if not stats.judge(e, nis, self._thresholds[kind]):
            return False
        stats.last_t = t
        if kind == DEPTH:
            self._last_depth = m[0]
        before = state_of(h, v)
        fold(kind, e, sh, sv, h, v)
        self.history.record(self.t, kind, m, before, h, v)
        return True

    def fuse_usbl(self, fix: UsblFix) -> bool:
        """Fold in an acoustic fix at its measurement time fix.t (now or up to NAV_DELAY_MAX
        before); True if fused."""
        stats = self.stats[USBL]
        if not self._admit(stats, fix.t, fix.t + fix.x + fix.y + fix.z + fix.slant_range):
            return False
        history = self.history
        if fix.t < self.t - self.max_delay or fix.t < history.oldest():
            return stats.refuse("too_old")
        sd = self.usbl_noise + self.usbl_range_noise * abs(fix.slant_range)
        m = (fix.x, fix.y, fix.z, sd * sd, sd * sd)
        history.q_a = self.accel_noise**2
        history.q_b = self.accel_bias_walk**2
        h, v, index = history.state_at(fix.t)
        e, nis, sh, sv = innovate(USBL, m, h, v)
        if not stats.judge(e, nis, self._thresholds[USBL]):
            return False
        stats.last_t = fix.t
        before = state_of(h, v)
        fold(USBL, e, sh, sv, h, v)
        event = Event(fix.t, USBL, m, before, state_of(h, v), covariance_of(h, v))
        history.insert_and_replay(index, event, self.horizontal, self.vertical, self.t)
        return True

    # The outputs.
    def estimate(self) -> NavEstimate:
        """The estimate now, with the covariance brought up to date."""
        self._sync_heading()
        self._sync_translation()
        hd, h, vt = self.heading, self.horizontal, self.vertical
        c, s = math.cos(hd.psi), math.sin(hd.psi)
        return NavEstimate(
            self.t, h.xn, h.xe, vt.z, hd.psi, h.vn, h.ve,
            c * h.vn + s * h.ve, -s * h.vn + c * h.ve, vt.w, self.r - hd.bias,
            hd.bias, hd.offset, vt.bias,
            h.p00, h.p00, vt.p00, hd.p00, h.p11, h.p11, vt.p11, hd.p11, hd.p22, vt.p22,
        )  # fmt: skip

    def health(self) -> NavHealth:
        self._sync_heading()
        self._sync_translation()
        st = self.stats
        heading_sd = math.sqrt(self.heading.p00)
        velocity_sd = math.sqrt(2.0 * self.horizontal.p11 + self.vertical.p11)
        position_sd = math.sqrt(2.0 * self.horizontal.p00)
        ratios = (
            heading_sd / self.heading_sd_limit,
            velocity_sd / self.velocity_sd_limit,
            position_sd / self.position_sd_limit,
        )
        return NavHealth(
            velocity_variance=st[DVL].test_ratio,
            pos_horiz_variance=max(st[GPS].test_ratio, st[USBL].test_ratio),
            pos_vert_variance=st[DEPTH].test_ratio,
            compass_variance=st[COMPASS].test_ratio,
            attitude_ok=ratios[0] < 1.0,
            velocity_ok=ratios[1] < 1.0,
            position_ok=ratios[2] < 1.0,
            uncertainty=max(ratios),
        )
