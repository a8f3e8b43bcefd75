"""The autopilot's end of the simulator link: samples in, actuator answers out.

The simulator sends one of two navigations (auvlink/mavlink/nav_sensors.py):
- the ideal pose, the paper's case: ODOMETRY (the fix, stamped with simulation time), or
  SYSTEM_TIME (its clock alone, during a navigation dropout); no estimator then;
- the navigation sensors: HIL_SENSOR (the IMU and compass sample), and before it the aiding
  readings of that sample (SCALED_PRESSURE2 depth, the DVL's VISION_POSITION_DELTA and
  DISTANCE_SENSOR, GPS_INPUT of the GPS and the USBL), which go to the estimator in the loop
  (autopilot/core/navigation/source.py); the fix is its estimate at the sample time.
Besides, a HEARTBEAT whose flags say whether it runs in lockstep and whether its clock is
the wall's, and the battery's BATTERY_STATUS, the enclosure's internal SCALED_PRESSURE and
leak SYS_STATUS (no samples: they are taken at the newest sample's time and handed on).
Each sample (ODOMETRY, SYSTEM_TIME or HIL_SENSOR) is answered with HIL_ACTUATOR_CONTROLS
carrying the sample's stamp.

Rules for samples the link delivers out of turn:
- the same stamp again (our answer was lost): the same answer again, so the observers never
  see a sample twice;
- an older stamp (delayed, duplicated or reordered on the link): dropped and counted, never
  flown on as if it were fresh, which would send the estimate back in time;
- a stamp more than ``SIM_RESTART_S`` older than the newest: a restarted simulator, whose clock
  begins again (the estimator starts again too, at its next position fix).

The navigation failsafe's clock is the newest fix (ODOMETRY) or, with the sensors, the newest
sample in which the estimator fused a position, velocity or depth reading.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.navigation.source import NavSource
from auvlink.geo import GeoOrigin
from auvlink.mavlink import battery_status, enclosure, nav_sensors
from auvlink.mavlink.endpoint import MavEndpoint
from auvlink.mavlink.simlink import LOCKSTEP_FLAG, SIM_CLOCK_FLAG, SIM_COMPONENT, quaternion_yaw
from auvlink.nav_readings import DepthReading
from auvlink.records import BatteryReading, NavFix

SIM_RESTART_S = 2.0
"""A sample this much older than the newest comes from a restarted simulator."""
SIM_DEAD_S = 5.0
"""On the simulation clock, wall seconds of silence after which the simulator is taken for
dead (its clock stopped with it). Shorter silences are stalls of a loaded machine, which
stop the vehicle's time too, so they must not trip the navigation failsafe."""
CONTROL_CHANNELS = 16
"""HIL_ACTUATOR_CONTROLS carries 16 channels; the thrusters take the first ones."""
ARMED_HIL = mavlink.MAV_MODE_FLAG_SAFETY_ARMED | mavlink.MAV_MODE_FLAG_HIL_ENABLED
AIDING = frozenset(("GPS_INPUT", "VISION_POSITION_DELTA", "SCALED_PRESSURE2", "DISTANCE_SENSOR"))
"""The navigation sensors' messages other than the sample (HIL_SENSOR)."""


@dataclass
class SimLinkCounters:
    """What the link dropped or repeated, for the exit line."""

    fixes: int = 0
    bad_fixes: int = 0
    sensor_samples: int = 0
    foreign: int = 0
    resent: int = 0
    late: int = 0


class SimulatorLink:
    """Samples from the simulator, their clock and flags, and the answers to them."""

    def __init__(
        self,
        endpoint: MavEndpoint,
        sysid: int,
        on_fix: Callable[[float], None],
        on_lockstep: Callable[[bool], None],
        on_battery: Callable[[BatteryReading], None] | None = None,
        on_leak: Callable[[float, bool], None] | None = None,
        on_baro: Callable[[float, float, float], None] | None = None,
        nav: NavSource | None = None,
        origin: GeoOrigin | None = None,
        depth_of: Callable[[float], float] | None = None,
    ) -> None:
        self.endpoint = endpoint
        self.source = (sysid, SIM_COMPONENT)
        self.on_fix = on_fix
        """Called with the wall-clock time of each fix (the navigation failsafe's clock)."""
        self.on_lockstep = on_lockstep
        """Called with the lockstep flag of each simulator HEARTBEAT."""
        self.on_battery = on_battery
        """Called with each battery reading."""
        self.on_leak = on_leak
        """Called with (time, wet) of each leak detector reading."""
        self.on_baro = on_baro
        """Called with (time, Pa, degC) of each internal barometer reading."""
        self.nav = nav if nav is not None else NavSource()
        """The estimator the navigation sensors' readings go to."""
        self.origin = origin or GeoOrigin()
        """The local frame's geodetic origin, for GPS_INPUT's latitude and longitude."""
        self.depth_of = depth_of
        """Depth (m) of the depth sensor's pressure (hPa), as the vehicle's water has it."""
        self.altitude: tuple[float, float] | None = None
        """(time, m) of the DVL's newest altitude above the bottom."""
        self.gps_report: nav_sensors.GpsReport | None = None
        """The GPS receiver's newest report of its fix (satellites, dilution, accuracy)."""
        self.counters = SimLinkCounters()
        self.lockstep = False
        self.sim_clock = False
        """Tick on simulation time, from the samples (lockstep, or a simulator run faster or
        slower than the wall clock), instead of on the wall clock."""
        self.fix: NavFix | None = None
        self.sim_t = 0.0
        self.stamp = 0
        self.last_wall = -math.inf
        """Wall-clock time of the newest sample, fix or clock alone."""
        self.fix_wall = -math.inf
        self.fix_t = -math.inf
        """Simulation time of the newest good fix: the navigation failsafe's clock."""
        self._answered_stamp = -1
        self._taken_stamp = -1
        self._answer: mavlink.MAVLink_message | None = None

    def take(self, msg: mavlink.MAVLink_message, wall: float) -> bool:
        """Take one message from the simulator; True when it is a new sample (time moved on)."""
        if (msg.get_srcSystem(), msg.get_srcComponent()) != self.source:
            self.counters.foreign += 1
            return False
        kind = msg.get_type()
        if kind == "ODOMETRY":
            # float32 fields: their sum is finite exactly when every one is (hot path)
            if not math.isfinite(msg.x + msg.y + msg.z + sum(msg.q)) or msg.time_usec < 0:
                self.counters.bad_fixes += 1
                return False
            fix = NavFix(msg.time_usec * 1e-6, msg.x, msg.y, msg.z, quaternion_yaw(msg.q))
            if not self._sample(msg.time_usec, wall):
                return False
            self.fix = fix
            self._renewed(fix.t, wall)
            return True
        if kind == "SYSTEM_TIME":
            return self._sample(msg.time_unix_usec, wall)
        if kind == "HIL_SENSOR":
            return self._sensor_sample(msg, wall)
        if kind in AIDING:
            self._aiding(kind, msg)
            return False
        if kind == "HEARTBEAT":
            self.lockstep = bool(msg.custom_mode & LOCKSTEP_FLAG)
            self.sim_clock = self.lockstep or bool(msg.custom_mode & SIM_CLOCK_FLAG)
            self.on_lockstep(self.lockstep)
            return False
        if kind == "BATTERY_STATUS" and self.on_battery is not None:
            self.on_battery(battery_status.decode(msg, self.sim_t))
            return False
        if kind == "SCALED_PRESSURE" and self.on_baro is not None:
            self.on_baro(self.sim_t, *enclosure.decode_baro(msg))
            return False
        if kind == "SYS_STATUS" and self.on_leak is not None:
            wet = enclosure.decode_leak(msg)
            if wet is not None:
                self.on_leak(self.sim_t, wet)
                return False
        self.counters.foreign += 1
        return False

    def _sample(self, stamp: int, wall: float) -> bool:
        """The sample rules (module docstring): True when ``stamp`` moves time on."""
        self.last_wall = wall
        if stamp == self._answered_stamp and self._answer is not None:
            self.counters.resent += 1
            self.endpoint.send(self._answer)
            return False
        t = stamp * 1e-6
        if self.sim_t - SIM_RESTART_S < t < self.sim_t:
            self.counters.late += 1
            return False
        if t < self.sim_t:
            self.nav.restart()
        self.sim_t = t
        self.stamp = stamp
        return True

    def _renewed(self, good_t: float, wall: float) -> None:
        """A good fix at simulation time ``good_t``: the failsafe's clock starts again."""
        self.counters.fixes += 1
        self.fix_t = good_t
        self.fix_wall = wall
        self.on_fix(wall)

    def _sensor_sample(self, msg: mavlink.MAVLink_message, wall: float) -> bool:
        """HIL_SENSOR: the sample; the estimator's fix once it has started (none before, nor
        after a restart until it starts again, so nothing flies on the old clock's). The same stamp
        twice before it was answered (a duplicated datagram) is late: the IMU must not be
        taken twice."""
        stamp = msg.time_usec
        if stamp == self._taken_stamp and stamp != self._answered_stamp:
            self.counters.late += 1
            return False
        if stamp < 0 or not self._sample(stamp, wall):
            return False
        self._taken_stamp = stamp
        self.counters.sensor_samples += 1
        nav = self.nav
        self.fix = fix = nav.sample(nav_sensors.decode_imu(msg))
        if fix is not None and nav.good_t != self.fix_t:
            self._renewed(nav.good_t, wall)
        return True

    def _aiding(self, kind: str, msg: mavlink.MAVLink_message) -> None:
        """An aiding reading for the estimator's next sample."""
        if kind == "GPS_INPUT":
            fix = nav_sensors.decode_position(msg, self.origin)
            if fix is not None:
                self.nav.take(fix)
            report = nav_sensors.decode_gps_report(msg)
            if report is not None:
                self.gps_report = report
        elif kind == "VISION_POSITION_DELTA":
            self.nav.take(nav_sensors.decode_dvl(msg))
        elif kind == "SCALED_PRESSURE2":
            t, pressure, _ = nav_sensors.decode_pressure(msg)
            depth = self.depth_of(pressure) if self.depth_of is not None else math.nan
            self.nav.take(DepthReading(t, depth))
        else:
            self.altitude = nav_sensors.decode_altitude(msg)

    def fix_age(self, wall: float) -> float:
        """Seconds since the last fix: in simulation time on the simulation clock (however
        fast it runs), or the wall-clock silence of a simulator silent for ``SIM_DEAD_S``
        (a dead one); on the wall clock otherwise."""
        if self.fix is None:
            return 0.0
        if self.sim_clock:
            silence = wall - self.last_wall
            return max(self.sim_t - self.fix_t, silence if silence > SIM_DEAD_S else 0.0)
        return wall - self.fix_wall

    def answer(self, controls: list[float], armed: bool) -> None:
        """HIL_ACTUATOR_CONTROLS for the newest sample: normalised thrust per thruster."""
        padded = controls + [0.0] * (CONTROL_CHANNELS - len(controls))
        mode = ARMED_HIL if armed else mavlink.MAV_MODE_FLAG_HIL_ENABLED
        self._answer = mavlink.MAVLink_hil_actuator_controls_message(self.stamp, padded, mode, 0)
        self._answered_stamp = self.stamp
        self.endpoint.send(self._answer)
