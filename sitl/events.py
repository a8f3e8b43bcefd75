"""Timed events that change the simulated world: currents, parameters, faults of sensors (the
ideal fix's and the navigation sensors'), thrusters, the battery, the link and the electronics
enclosure.

Events are frozen data; an ``EventPlayer`` makes them happen. Two kinds:
- instant events act once on the world the player drives (``apply``): a parameter change, a
  displacement, a new measurement noise, charge taken from the battery;
- lasting events are in force from their time ``t`` for their ``duration`` (``None``: for the
  rest of the run) and end by themselves. The player composes what the lasting events in force
  add up to (``contribute``) whenever that set changes, or at every update while a current
  varies in time: currents add up (the latest constant ``OceanCurrent`` is the base, sinusoids
  and gusts add to it), and so does an enclosure's heat, while for a thruster's efficiency,
  the navigation bias, a compass bias step, the USBL's outliers, a battery fault and each
  direction of the link the latest event in force wins, and when it ends the one before it (if
  still in force) is back. A leak wets the detector, and a DVL lock loss, a GPS loss or a USBL
  dropout silences its sensor, while any is in force; IMU bias drifts add up.

The same player drives the in-process runner (sitl/closed_loop.py) and the ``sitl`` process
(scenarios load into it, sitl/scenario.py): each step, ``update(t, armed)`` with the simulation
time, then ``measure(state)`` for the navigation fix (``None`` during a dropout), the
``nav_faults`` the navigation sensors read (sitl/nav_sensors/, ``--nav sensors``), and the two
``LinkImpairment`` queues for what crosses the simulator link.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

from auvlink.geo import wrap_angle
from auvlink.records import NavFix
from sitl.battery import Battery
from sitl.dynamics import VehicleModel, VehicleState
from sitl.enclosure import Enclosure
from sitl.link_impairment import PERFECT, LinkImpairment, LinkSettings
from sitl.nav_sensors.faults import NavFaults
from sitl.sensors import NavSensor

TimeBase = Literal["armed", "simulation"]
"""What event times count from: the moment the vehicle is first armed, or t = 0."""

LinkDirection = Literal["both", "to-autopilot", "from-autopilot"]

TIME_TOLERANCE = 1e-9
"""An event at t is due at an update at t - TIME_TOLERANCE (steps are sums of floats)."""

Vector3 = tuple[float, float, float]
Pose4 = tuple[float, float, float, float]


@dataclass(frozen=True)
class OceanCurrent:
    """Set a constant earth-frame current (m/s, NED): under a player, the base current that
    sinusoids and gusts add to, until the next OceanCurrent."""

    t: float
    north: float = 0.0
    east: float = 0.0
    down: float = 0.0

    def apply(self, world: EventPlayer) -> None:
        world.model.current = (self.north, self.east, self.down)

    @property
    def duration(self) -> None:
        """A constant current lasts until the next one replaces it."""
        return None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.current = (self.north, self.east, self.down)


@dataclass(frozen=True)
class ParameterScale:
    """Scale masses or damping of the plant, e.g. the paper's +20 % (eqs. 37-38)."""

    t: float
    factors: tuple[tuple[str, float], ...]

    def apply(self, world: EventPlayer) -> None:
        world.model.set_params(world.model.params.scaled(**dict(self.factors)))


@dataclass(frozen=True)
class Displacement:
    """Move the vehicle instantly (the paper's 15 m heave step at 300 s)."""

    t: float
    dx: float = 0.0
    dy: float = 0.0
    dz: float = 0.0
    dpsi: float = 0.0

    def apply(self, world: EventPlayer) -> None:
        world.model.displace(self.dx, self.dy, self.dz, self.dpsi)


@dataclass(frozen=True)
class PositionNoise:
    """White Gaussian noise (standard deviation, m or rad) on the measured pose from t on."""

    t: float
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    psi: float = 0.0

    def apply(self, world: EventPlayer) -> None:
        world.sensor.noise = (self.x, self.y, self.z, self.psi)


@dataclass(frozen=True)
class CurrentSinusoid:
    """A slowly varying current added to the base: ``amplitude * sin(2 pi s / period + phase)``
    per axis (NED, m/s; s since the event's time), e.g. a tidal or internal-wave current."""

    t: float
    amplitude: Vector3
    period: Vector3
    phase: float = 0.0
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        w = 2.0 * math.pi * elapsed
        for i in range(3):
            a = self.amplitude[i]
            if a:
                effects.extra_current[i] += a * math.sin(w / self.period[i] + self.phase)


@dataclass(frozen=True)
class CurrentGust:
    """A temporary extra current (NED, m/s) on top of the base, for ``duration`` seconds."""

    t: float
    duration: float
    north: float = 0.0
    east: float = 0.0
    down: float = 0.0

    def contribute(self, effects: Effects, elapsed: float) -> None:
        extra = effects.extra_current
        extra[0] += self.north
        extra[1] += self.east
        extra[2] += self.down


@dataclass(frozen=True)
class NavBias:
    """A step of the navigation fix's error (m, rad): a mis-surveyed beacon, a compass offset."""

    t: float
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    psi: float = 0.0
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.bias = (self.x, self.y, self.z, self.psi)


@dataclass(frozen=True)
class NavDropout:
    """No navigation fix at all for ``duration`` seconds (``None``: never again); with the
    navigation sensors, no aiding sensor (pressure, DVL, GPS, USBL), the IMU still running."""

    t: float
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.dropout = True
        effects.nav.aiding_lost = True


@dataclass(frozen=True)
class DvlLockLoss:
    """The DVL loses bottom lock (a soft bottom, a steep slope, bubbles) for ``duration``."""

    t: float
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.nav.dvl_lock_lost = True


@dataclass(frozen=True)
class CompassBias:
    """A step of the compass's hard-iron bias (mGauss, body FRD): a magnetised tool, a battery
    swapped, a thruster's field."""

    t: float
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.nav.compass_bias = (self.x, self.y, self.z)


@dataclass(frozen=True)
class GpsLoss:
    """No GPS fix even at the surface (a flooded antenna, a jammed receiver)."""

    t: float
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.nav.gps_lost = True


@dataclass(frozen=True)
class UsblOutliers:
    """USBL fixes off by ``size`` m (None: the vehicle's outlier_size) with ``probability``:
    multipath off the surface or a hull."""

    t: float
    probability: float
    size: float | None = None
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.nav.usbl_outlier_probability = self.probability
        effects.nav.usbl_outlier_size = self.size


@dataclass(frozen=True)
class UsblDropout:
    """No USBL fix (the acoustic path shadowed, the transceiver down)."""

    t: float
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.nav.usbl_lost = True


@dataclass(frozen=True)
class ImuBiasDrift:
    """The IMU's biases drift: ``gyro`` (rad/s per s) and ``accel`` (m/s^2 per s), body FRD,
    grow from the event's time on; the drift is gone when it ends (a recalibrated unit)."""

    t: float
    gyro: Vector3 = (0.0, 0.0, 0.0)
    accel: Vector3 = (0.0, 0.0, 0.0)
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        nav = effects.nav
        g, a = self.gyro, self.accel
        gx, gy, gz = nav.gyro_drift
        ax, ay, az = nav.accel_drift
        nav.gyro_drift = (gx + g[0] * elapsed, gy + g[1] * elapsed, gz + g[2] * elapsed)
        nav.accel_drift = (ax + a[0] * elapsed, ay + a[1] * elapsed, az + a[2] * elapsed)


@dataclass(frozen=True)
class ThrusterFault:
    """A thruster that delivers ``efficiency`` of its commanded thrust: 0 failed, 0.5 weakened.

    ``thruster`` is the name in the vehicle file or the index in its thruster list (from 0, the
    order of the actuator channels).
    """

    t: float
    thruster: int | str
    efficiency: float = 0.0
    duration: float | None = None

    def index_in(self, names: Sequence[str]) -> int:
        """The thruster's index among ``names``; ValueError if the vehicle has no such one."""
        if isinstance(self.thruster, str):
            if self.thruster not in names:
                raise ValueError(
                    f"no thruster '{self.thruster}' (the vehicle has {', '.join(names)})"
                )
            return list(names).index(self.thruster)
        if not 0 <= self.thruster < len(names):
            raise ValueError(f"no thruster {self.thruster} (the vehicle has 0..{len(names) - 1})")
        return self.thruster

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.efficiency[self.index_in(effects.thruster_names)] = self.efficiency


@dataclass(frozen=True)
class LinkFault:
    """Impair the simulator link: loss, delay, duplication, reordering (see LinkImpairment).

    ``direction``: ``to-autopilot`` (navigation fixes and clock beacons), ``from-autopilot``
    (actuator commands) or ``both``.
    """

    t: float
    settings: LinkSettings
    direction: LinkDirection = "both"
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        if self.direction != "from-autopilot":
            effects.link_to_autopilot = self.settings
        if self.direction != "to-autopilot":
            effects.link_from_autopilot = self.settings


@dataclass(frozen=True)
class BatteryDrain:
    """Leave ``remaining`` (0..1) of the battery's capacity at once: charge lost to a shorted
    cell group, or a run that starts on a half-used pack."""

    t: float
    remaining: float

    def apply(self, world: EventPlayer) -> None:
        assert world.battery is not None  # the player refuses battery events without one
        world.battery.set_charge(self.remaining)


@dataclass(frozen=True)
class BatteryFault:
    """A failing pack: ``voltage_drop`` V off the terminals (a dead cell) and ``extra_current``
    A drawn besides the load (a short, a leak into a housing)."""

    t: float
    voltage_drop: float = 0.0
    extra_current: float = 0.0
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.battery_fault = (self.voltage_drop, self.extra_current)


@dataclass(frozen=True)
class Leak:
    """Water in the electronics enclosure: its leak detector is wet for ``duration`` seconds
    (``None``: for the rest of the run)."""

    t: float
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        effects.leak = True


@dataclass(frozen=True)
class EnclosureOverheat:
    """Heat in the electronics enclosure: its air warms by ``rise`` degC over ``ramp`` seconds
    (0: at once) and stays so for ``duration`` seconds (``None``: for the rest of the run)."""

    t: float
    rise: float
    ramp: float = 0.0
    duration: float | None = None

    def contribute(self, effects: Effects, elapsed: float) -> None:
        share = 1.0 if elapsed >= self.ramp else elapsed / self.ramp
        effects.enclosure_heat += self.rise * share

    def ramping(self, elapsed: float) -> bool:
        return elapsed < self.ramp


InstantEvent = ParameterScale | Displacement | PositionNoise | BatteryDrain
LastingEvent = (
    OceanCurrent | CurrentSinusoid | CurrentGust | NavBias | NavDropout | ThrusterFault
    | LinkFault | BatteryFault | Leak | EnclosureOverheat | DvlLockLoss | CompassBias | GpsLoss
    | UsblOutliers | UsblDropout | ImuBiasDrift
)  # fmt: skip
Event = InstantEvent | LastingEvent
_INSTANT = (ParameterScale, Displacement, PositionNoise, BatteryDrain)
BATTERY_EVENTS = (BatteryDrain, BatteryFault)


def paper_robustness(step_time: float = 300.0, noise_time: float = 500.0) -> list[Event]:
    """Table 3 with eqs. 37-38: +20 % on m11, m33, d11, d33 from the start, a 15 m heave
    displacement at 300 s, 0.02 m white noise on the surge position from 500 s."""
    return [
        ParameterScale(0.0, (("m11", 1.2), ("m33", 1.2), ("d11", 1.2), ("d33", 1.2))),
        Displacement(step_time, dz=15.0),
        PositionNoise(noise_time, x=0.02),
    ]


def disturbing_event(events: Sequence[Event]) -> Event | None:
    """The latest event that is not measurement noise: what a run recovers from (noise never
    ends, so there is nothing to recover from); None if there is none."""
    found = [e for e in events if not isinstance(e, PositionNoise)]
    return sorted(found, key=lambda e: e.t)[-1] if found else None


@dataclass
class Effects:
    """What the lasting events in force add up to at one instant (composed afresh each time)."""

    current: Vector3
    thruster_names: tuple[str, ...]
    extra_current: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    efficiency: list[float] = field(default_factory=list)
    bias: Pose4 = (0.0, 0.0, 0.0, 0.0)
    dropout: bool = False
    link_to_autopilot: LinkSettings = PERFECT
    link_from_autopilot: LinkSettings = PERFECT
    battery_fault: tuple[float, float] = (0.0, 0.0)
    """Volts dropped and extra amps drawn (BatteryFault)."""
    leak: bool = False
    enclosure_heat: float = 0.0
    """degC over ambient in the electronics enclosure (EnclosureOverheat)."""
    nav: NavFaults = field(default_factory=NavFaults)
    """The navigation sensors' faults."""

    def __post_init__(self) -> None:
        if not self.efficiency:
            self.efficiency = [1.0] * len(self.thruster_names)


@dataclass
class SensorFaults:
    """The sensor-side faults in force: a bias on the fix, or no fix at all."""

    bias: Pose4 = (0.0, 0.0, 0.0, 0.0)
    dropout: bool = False

    def corrupt(self, fix: NavFix) -> NavFix | None:
        """The fix the vehicle gets: biased, or ``None`` during a dropout."""
        if self.dropout:
            return None
        bx, by, bz, bpsi = self.bias
        if not (bx or by or bz or bpsi):
            return fix
        psi = wrap_angle(fix.psi + bpsi) if bpsi else fix.psi
        return NavFix(fix.t, fix.x + bx, fix.y + by, fix.z + bz, psi)


class EventPlayer:
    """Makes timed events happen to a model, a sensor and the two directions of the link.

    ``time_base`` "simulation" counts event times from t = 0; "armed" from the first update
    with ``armed`` true (later disarming and re-arming does not restart the clock). Events due
    before the first update happen at it, in order. A lasting event shorter than the time
    between two updates may start and end within one and never be seen. The model's current
    when the player is made is the base current until an ``OceanCurrent`` event replaces it.
    Link randomness comes from two generators seeded from ``rng``. Battery events need a
    ``battery`` (the in-process runner has none): without one they are refused.
    """

    def __init__(
        self,
        events: Sequence[Event],
        model: VehicleModel,
        sensor: NavSensor,
        rng: random.Random,
        time_base: TimeBase = "simulation",
        battery: Battery | None = None,
    ) -> None:
        if battery is None and any(isinstance(e, BATTERY_EVENTS) for e in events):
            raise ValueError("battery events need a simulated battery (a vehicle [battery])")
        self.model = model
        self.sensor = sensor
        self.battery = battery
        self.enclosure = Enclosure()
        """The electronics enclosure the leak and overheat events act on."""
        self.time_base = time_base
        self.armed_at: float | None = None
        self.faults = SensorFaults()
        self.nav_faults = NavFaults()
        """The navigation sensors' faults in force (the object NavSensors reads)."""
        self.link_to_autopilot: LinkImpairment = LinkImpairment(random.Random(rng.getrandbits(64)))
        self.link_from_autopilot: LinkImpairment = LinkImpairment(
            random.Random(rng.getrandbits(64))
        )
        self._names = tuple(t.name for t in model.params.thrusters)
        for e in events:
            if isinstance(e, ThrusterFault):
                e.index_in(self._names)
        self._pending = sorted(events, key=lambda e: e.t)
        self._next = 0
        self._active: list[LastingEvent] = []
        self._base_current: Vector3 = model.current
        self._varying = False
        self._next_end = math.inf

    def clock(self, t: float) -> float | None:
        """Event time of simulation time ``t`` (None while an "armed" clock has not started)."""
        if self.time_base == "simulation":
            return t
        return None if self.armed_at is None else t - self.armed_at

    def update(self, t: float, armed: bool = True) -> None:
        """Start and end every event due by simulation time ``t``; vary the current."""
        if self.armed_at is None and armed:
            self.armed_at = t
        now = self.clock(t)
        if now is None:
            return
        changed = False
        pending = self._pending
        while self._next < len(pending) and pending[self._next].t <= now + TIME_TOLERANCE:
            e = pending[self._next]
            self._next += 1
            if isinstance(e, _INSTANT):
                e.apply(self)
            else:
                self._active.append(e)
                changed = True
        if changed or now >= self._next_end - TIME_TOLERANCE:
            self._active = [e for e in self._active if not _ended(e, now)]
            ends = [e.t + e.duration for e in self._active if e.duration is not None]
            self._next_end = min(ends, default=math.inf)
            changed = True
        if changed or self._varying:
            self._compose(now)

    def measure(self, state: VehicleState) -> NavFix | None:
        """The navigation fix of ``state`` with the faults in force (None: no fix this time).

        The sensor is sampled even during a dropout, so its noise sequence is the same with and
        without one.
        """
        return self.faults.corrupt(self.sensor.measure(state))

    @property
    def finished(self) -> bool:
        """True once every event has started and every lasting one has ended."""
        return self._next == len(self._pending) and all(e.duration is None for e in self._active)

    def _compose(self, now: float) -> None:
        fx = Effects(self._base_current, self._names)
        for e in self._active:
            e.contribute(fx, now - e.t)
        ex = fx.extra_current
        self.model.current = (fx.current[0] + ex[0], fx.current[1] + ex[1], fx.current[2] + ex[2])
        if fx.efficiency != self.model.efficiency:
            self.model.set_efficiency(fx.efficiency)
        self.faults.bias = fx.bias
        self.faults.dropout = fx.dropout
        self.link_to_autopilot.settings = fx.link_to_autopilot
        self.link_from_autopilot.settings = fx.link_from_autopilot
        if self.battery is not None:
            self.battery.set_fault(*fx.battery_fault)
        self.enclosure.wet = fx.leak
        self.enclosure.heat = fx.enclosure_heat
        nav = self.nav_faults
        for name in NavFaults.__slots__:
            setattr(nav, name, getattr(fx.nav, name))
        self._varying = any(
            isinstance(e, CurrentSinusoid | ImuBiasDrift)
            or (isinstance(e, EnclosureOverheat) and e.ramping(now - e.t))
            for e in self._active
        )


def _ended(e: LastingEvent, now: float) -> bool:
    return e.duration is not None and now >= e.t + e.duration - TIME_TOLERANCE
