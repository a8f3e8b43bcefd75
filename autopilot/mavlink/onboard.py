"""The vehicle as its MAVLink services see it: the core's objects and the latest state.

``Onboard.build`` composes the pure core (controller, failsafes, commander) with the mission
and parameter services, wiring each parameter to the object that reads it and each accepted
mission to the commander. It does no I/O: the process shell adds the links, the clock and
the files around it, and the tests build one on its own.

The identity chooses the mission convention: with ``ardupilot`` (``home_item``) item 0 is
home, not flown, and a download of it gives the vehicle's home, as ArduPilot's; with
``generic`` item 0 is the first real item, as PX4 has it.

The shell updates the live fields (simulation time, the last fix and control output, the
thruster commands sent, the battery's reading, the loop's load) as it runs; the telemetry
builders and the command handlers read them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from autopilot.core.commander import Commander
from autopilot.core.controller import (
    ControllerKind,
    ControlOutput,
    MotionController,
    make_controller,
)
from autopilot.core.depth_sensor import DepthSensor
from autopilot.core.failsafe import Failsafes
from autopilot.core.frame import Frame
from autopilot.core.mission import Mission, MissionLimits, interpret
from autopilot.core.navigation import Navigator
from autopilot.core.navigation.calibration import SensorCalibration
from autopilot.core.navigation.source import NavSource
from autopilot.core.parameters import ParamSpec
from autopilot.core.pilot import PilotInput
from autopilot.mavlink.mission_service import MissionService
from autopilot.mavlink.param_service import ParamService
from autopilot.mavlink.streams import StreamScheduler
from autopilot.mavlink.telemetry import DEFAULT_STREAMS
from auvlink.geo import GeoOrigin, GeoPoint
from auvlink.mavlink.identity import Identity
from auvlink.mavlink.mission_items import home_item as home_mission_item
from auvlink.mavlink.nav_sensors import GpsReport
from auvlink.records import BatteryReading, NavFix, RawMissionItem

if TYPE_CHECKING:
    from auvlink.vehicle import VehicleParams  # the type only: loading a vehicle is I/O


@dataclass
class Onboard:
    """Everything the ground-station services read and act on, in one place."""

    sysid: int
    identity: Identity
    vehicle: VehicleParams
    origin: GeoOrigin
    limits: MissionLimits
    controller: MotionController
    failsafes: Failsafes
    commander: Commander
    missions: MissionService
    params: ParamService
    depth_sensor: DepthSensor
    nav_source: NavSource = field(default_factory=NavSource)
    """The navigation sensors' estimator in the loop (its Navigator's and the calibration's
    parameters are the vehicle's whichever the simulator sends)."""
    navigator: Navigator | None = None
    """The estimator the controller flies on: set once the simulator sends the navigation
    sensors and the first position fix started it; None with the ideal pose (ODOMETRY)."""
    gps_report: GpsReport | None = None
    """The GPS receiver's newest report besides its position (GPS_RAW_INT's satellites and
    accuracies); None before a GPS has spoken."""
    home_item: bool = False
    """ArduPilot's mission convention (the ArduPilot identity): item 0 is home, not flown."""
    streams: StreamScheduler = field(default_factory=lambda: StreamScheduler(DEFAULT_STREAMS))
    sim_t: float = 0.0
    """Simulation time of the newest sample, s: every message's time field."""
    fix: NavFix | None = None
    """The navigation fix of the last control step: as measured with the ideal pose (the
    depth sensor's depth), the estimator's at the sample time with the navigation sensors."""
    output: ControlOutput | None = None
    """The last control step: the estimate the telemetry reports."""
    thruster_commands: list[float] = field(default_factory=list)
    """The normalised commands (-1..1) of the last answer to the simulator, in the vehicle
    file's thruster order; empty while disarmed (every thruster at zero)."""
    battery: BatteryReading | None = None
    """The battery's newest reading (from the simulator's smart battery)."""
    load_permille: int = 0
    """The control loop's median compute time as a share of its period (SYS_STATUS load)."""
    link_errors: int = 0
    """Datagrams that did not parse, on both links (SYS_STATUS errors_comm)."""
    failed_thrusters: tuple[str, ...] = ()
    """Names of the thrusters the allocation flies without (status topic, STATUSTEXT)."""
    log: list[str] = field(default_factory=list)
    """Lines for the process's stderr, drained by the shell."""

    @classmethod
    def build(
        cls,
        vehicle: VehicleParams,
        *,
        sysid: int = 1,
        identity: Identity = "ardupilot",
        controller: ControllerKind = "ladrc",
        rate_hz: float = 100.0,
        origin: GeoOrigin | None = None,
        on_mission_stored: Callable[[tuple[RawMissionItem, ...]], None] | None = None,
        on_params_stored: Callable[[dict[str, float]], None] | None = None,
    ) -> Onboard:
        """The vehicle's core and services, wired: parameters to their owners, accepted
        missions to the commander (and to ``on_mission_stored``, to keep them)."""
        origin = origin or GeoOrigin()
        limits = MissionLimits.for_vehicle(vehicle)
        motion = make_controller(vehicle, controller, rate_hz)
        failsafes = Failsafes(battery=vehicle.battery)
        depth_sensor = DepthSensor()
        nav_source = NavSource(calibration=SensorCalibration(vehicle.sensors.calibration))
        pilot = PilotInput()
        commander = Commander(limits, failsafes, pilot, motion.capacity)
        home_item = identity == "ardupilot"

        def validate(items: Sequence[RawMissionItem]) -> None:
            interpret(list(items), origin, limits, home_item)

        def stored(items: tuple[RawMissionItem, ...]) -> None:
            commander.set_mission(interpret(list(items), origin, limits, home_item))
            if on_mission_stored is not None:
                on_mission_stored(items)

        missions = MissionService(
            validate, system_id=sysid, on_change=stored, request_int=not home_item
        )
        frame = Frame(vehicle.frame_config)
        owners = (motion, failsafes, failsafes.battery, failsafes.enclosure, failsafes.ekf,
                  frame, commander, commander.arming)  # fmt: skip
        params = ParamService.for_owners(
            (
                *owners,
                pilot,
                pilot.buttons,
                depth_sensor,
                nav_source.navigator,
                nav_source.calibration,
            ),  # fmt: skip
            system_id=sysid,
            on_stored_change=on_params_stored,
        )
        onboard = cls(
            sysid,
            identity,
            vehicle,
            origin,
            limits,
            motion,
            failsafes,
            commander,
            missions,
            params,
            depth_sensor,
            nav_source,
            home_item=home_item,
        )
        failsafes.ekf.navigator_of = lambda: onboard.navigator
        missions.on_set_current = onboard.set_current_item
        missions.warn = onboard.warn
        if home_item:
            missions.home = onboard.home_mission_item
        return onboard

    def warn(self, text: str) -> None:
        """A warning for the process's stderr (``autopilot: warning: ...``)."""
        self.log.append(f"warning: {text}")

    def interpret(self, items: Sequence[RawMissionItem]) -> Mission:
        """Raw items as this vehicle flies them; MissionError for one it cannot fly."""
        return interpret(list(items), self.origin, self.limits, self.home_item)

    def set_current_item(self, seq: int, reset_jumps: bool = False) -> None:
        """MISSION_SET_CURRENT and DO_SET_MISSION_CURRENT: AUTO goes on from ``seq``."""
        self.commander.set_current(seq, reset_jumps)

    @property
    def home(self) -> GeoPoint:
        """Home (the commander's, NED about the origin) as latitude, longitude and altitude."""
        return self.origin.to_geodetic(*self.commander.home)

    def home_mission_item(self) -> RawMissionItem:
        """Item 0 as an ArduPilot vehicle answers its download: the home it has now."""
        return home_mission_item(*self.home)

    @property
    def time_boot_ms(self) -> int:
        """Simulation time as MAVLink's time_boot_ms fields carry it (wrapping at 2^32)."""
        return int(self.sim_t * 1000) & 0xFFFFFFFF

    def parameter_specs(self) -> tuple[ParamSpec, ...]:
        """Every parameter the vehicle has, in the order the protocol lists them."""
        return self.params.specs
