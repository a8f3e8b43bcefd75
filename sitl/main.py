"""`sitl --vehicle auv`: the simulated vehicle, speaking MAVLink to the autopilot.

The simulator listens on 127.0.0.1:4560 (+10 per instance) and answers whoever speaks to it.
It sends what a real vehicle's sensors give, stamped with simulation time. With ``--nav
sensors`` (the default) those are the navigation sensors' messages (sitl/nav_sensors/): each
sample's HIL_SENSOR (IMU and compass), and before it the aiding readings due then
(SCALED_PRESSURE2, VISION_POSITION_DELTA with DISTANCE_SENSOR, GPS_INPUT for the GPS and the
USBL), and no ODOMETRY. With ``--nav ideal`` (the paper's case) each sample is ODOMETRY with the
true position and heading (fields a navigation fix does not measure are NaN). Both send a
HEARTBEAT whose custom_mode carries the lockstep and simulation-clock flags. It applies the
HIL_ACTUATOR_CONTROLS it receives (normalised thrust per thruster, -1..1) through the thruster
model. A vehicle with a ``[battery]`` draws on it (sitl/battery.py) and sends BATTERY_STATUS
every ``BATTERY_PERIOD_S`` of simulation time, after the sample of that instant, as a smart
battery would; once the pack is empty its thrusters get nothing. Its electronics enclosure
(sitl/enclosure.py) reports every ``ENCLOSURE_PERIOD_S`` the internal barometer's
SCALED_PRESSURE and the leak detector's SYS_STATUS (auvlink/mavlink/enclosure.py).

Real time: physics advances with the wall clock times ``--speedup``. Lockstep: after each
sample (ODOMETRY or HIL_SENSOR) the simulator waits for the autopilot's answer before
integrating on, sends the sample again after 5 ms without one (a lost datagram never hangs
the pair), and free-runs holding zero thrust while no autopilot answers.
"""

from __future__ import annotations

from kernels import chosen  # first: it picks the compiled or the pure core before its import

# isort: split
import math
import random
import select
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from auvlink.bus import (
    BATCH_WINDOW_S,
    STARTUP_HOLD_S,
    Bus,
    BusConfig,
    BusError,
    BusPublisher,
    add_bus_arguments,
    open_bus,
)
from auvlink.cli import (
    Parser,
    StopSignal,
    UserError,
    freeze_startup_objects,
    raise_stop_on_signals,
    run_main,
)
from auvlink.describe import config_key, encode, scenario_record, strings, vehicle_record
from auvlink.geo import DEFAULT_LAT, DEFAULT_LON, GeoOrigin, parse_origin
from auvlink.mavlink import battery_status, enclosure
from auvlink.mavlink.endpoint import LinkAddress, LinkError, MavEndpoint
from auvlink.mavlink.nav_sensors import encode_imu
from auvlink.mavlink.simlink import (
    BATTERY_PERIOD_S,
    ENCLOSURE_PERIOD_S,
    LOCKSTEP_FLAG,
    LOCKSTEP_SPIN,
    NAN21,
    SIM_CLOCK_FLAG,
    SIM_COMPONENT,
    yaw_quaternion,
)
from auvlink.topics import SimTruth
from auvlink.vehicle import VehicleFileError, VehicleParams, load_vehicle
from sitl.battery import Battery
from sitl.dynamics import VehicleModel
from sitl.events import EventPlayer
from sitl.nav_sensors.messages import NavMessages
from sitl.nav_sensors.schedule import NavSensors
from sitl.scenario import Scenario, ScenarioError, load_scenario
from sitl.sensors import NavSensor

ANSWER_TIMEOUT = 0.005
"""Seconds the lockstep simulator waits for an answer before sending the sample again: a
healthy exchange takes well under a millisecond, and on a lossy link every lost datagram
costs this long."""
LINK_POLL = 0.002
"""Longest wait between two looks at the delayed datagrams of an impaired link."""
AUTOPILOT_LOST = 1.0
"""Seconds without any answer after which the simulator free-runs with zero thrust."""
NAV_MODES = ("sensors", "ideal")
"""``--nav``: the navigation sensors' messages, or the ideal fix in ODOMETRY (the paper's)."""
TRUTH = (SimTruth,)
"""The record of every sample, counted unbuilt while nobody subscribes (BusPublisher.heard)."""
LOAD_PERIOD_S = 0.05
"""Simulation seconds between two samples of the thrusters' draw on the battery (and two looks
at whether the pack still powers them)."""


@dataclass
class SimCounters:
    """What the simulator counts, reported on exit."""

    fixes_sent: int = 0
    """Samples sent: ODOMETRY fixes (``--nav ideal``) or HIL_SENSOR frames (``sensors``)."""
    aiding_sent: int = 0
    """Aiding readings sent (``--nav sensors``): pressure, DVL pings, GPS and USBL fixes."""
    foreign: int = 0
    dropped_fixes: int = 0
    answers: int = 0
    resends: int = 0
    rejected_commands: int = 0


class Simulator:
    """The simulator process: model, sensor, link, clock."""

    def __init__(
        self,
        vehicle: VehicleParams,
        link: MavEndpoint,
        sensor_rate: float,
        lockstep: bool,
        speedup: float,
        seed: int,
        current: tuple[float, float, float] = (0.0, 0.0, 0.0),
        noise: float = 0.0,
        bus: Bus | None = None,
        sysid: int = 1,
        scenario: Scenario | None = None,
        nav: str = "ideal",
        origin: GeoOrigin | None = None,
    ) -> None:
        steps = vehicle.physics_rate / sensor_rate
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise UserError(
                f"--sensor-rate {sensor_rate:g} Hz must divide the physics rate "
                f"{vehicle.physics_rate:g} Hz"
            )
        if any(math.isinf(t.max_thrust) for t in vehicle.thrusters):
            raise UserError(f"vehicle '{vehicle.name}': every thruster needs a finite max_thrust")
        self.vehicle = vehicle
        self.model = VehicleModel(vehicle)
        self.model.current = current
        limits = [t.max_thrust for t in vehicle.thrusters]
        self.battery = Battery(vehicle.battery, limits) if vehicle.battery else None
        self._next_battery_t = 0.0
        self._next_enclosure_t = 0.0
        self._next_load_t = 0.0
        self._powered = True
        self.sensor = NavSensor(seed, (noise, noise, noise, 0.0))
        self.link = link
        self.steps_per_fix = round(steps)
        self.period = 1.0 / sensor_rate
        self.lockstep = lockstep
        self.speedup = speedup
        self.armed = False
        self.counters = SimCounters()
        self._last_answer_wall = -math.inf
        self._next_heartbeat = 0.0
        self.publisher = (
            BusPublisher(
                bus,
                sysid,
                block=lockstep,
                batch_window=BATCH_WINDOW_S,
                hold_for_subscribers=STARTUP_HOLD_S,
            )
            if bus is not None
            else None
        )
        self.autopilot_id = (sysid, 1)
        self.stop_signal = StopSignal()
        """Checked between turns once installed (``run`` then stops where counts agree)."""
        """Only this (system, component) commands the thrusters: the autopilot of our vehicle."""
        self.scenario = scenario
        self.player = EventPlayer(
            scenario.events if scenario else (), self.model, self.sensor, random.Random(seed),
            scenario.time_base if scenario else "simulation", battery=self.battery,
        )  # fmt: skip
        self.nav_sensors = (
            NavSensors(
                vehicle.sensors, self.period, seed, self.player.nav_faults,
                scenario.seafloor_depth if scenario else None,
            )
            if nav == "sensors"
            else None
        )  # fmt: skip
        """The navigation sensors (``--nav sensors``), None for the ideal fix."""
        self.nav_messages = NavMessages(origin or GeoOrigin())

    @property
    def autopilot_present(self) -> bool:
        return time.monotonic() - self._last_answer_wall < AUTOPILOT_LOST

    def run(self) -> None:
        next_wall = time.monotonic()
        stop = self.stop_signal
        while True:
            stop.check()
            now = time.monotonic()
            if now >= self._next_heartbeat:
                self._send_heartbeat()
                self._next_heartbeat = now + 1.0
            if self.lockstep and self.autopilot_present:
                self._lockstep_exchange()
                next_wall = time.monotonic()
            else:
                self._wait_until(next_wall)
                next_wall += self.period / self.speedup
                if time.monotonic() - next_wall > 0.5:
                    next_wall = time.monotonic()  # stalled: do not try to catch up in a burst
                self._send_sample()
            if not self.autopilot_present:
                self._command([0.0] * len(self.vehicle.thrusters))
            self.model.advance(self.period)
            if self.battery is not None:
                self.battery.advance(self.period)

    def _lockstep_exchange(self) -> None:
        """Send the sample of this instant and wait for its answer, re-sending on timeout."""
        stamp = self._send_sample()
        deadline = time.monotonic() + ANSWER_TIMEOUT
        while self.autopilot_present:
            wait = min(max(0.0, deadline - time.monotonic()), LINK_POLL)
            if self._handle(self.link.wait_recv(wait, spin=LOCKSTEP_SPIN), stamp):
                return
            self._flush_outgoing()
            if self.publisher is not None:
                self.publisher.flush_due()
            self.stop_signal.check()
            if time.monotonic() >= deadline:
                self.counters.resends += 1
                self._transmit(self._last_sample)
                deadline = time.monotonic() + ANSWER_TIMEOUT

    def _wait_until(self, wall: float) -> None:
        while True:
            remaining = wall - time.monotonic()
            if remaining <= 0:
                return
            self._poll(min(remaining, LINK_POLL), None)
            self._flush_outgoing()
            self.stop_signal.check()

    def _poll(self, timeout: float, stamp: int | None) -> bool:
        """Handle what arrives within ``timeout``; True once the answer to ``stamp`` came."""
        ready, _, _ = select.select([self.link.sock], [], [], timeout)
        return self._handle(self.link.recv() if ready else [], stamp)

    def _handle(self, msgs: list, stamp: int | None) -> bool:
        """Apply actuator commands that come through the (impaired) link; True if one answers
        the sample stamped ``stamp``."""
        answered = False
        for msg in self.player.link_from_autopilot.pass_through(msgs, time.monotonic()):
            if (msg.get_srcSystem(), msg.get_srcComponent()) != self.autopilot_id:
                self.counters.foreign += 1
            elif msg.get_type() == "HIL_ACTUATOR_CONTROLS":
                self._apply_controls(msg)
                answered = answered or (stamp is not None and msg.time_usec == stamp)
        return answered

    def _apply_controls(self, msg) -> None:
        n = len(self.vehicle.thrusters)
        controls = msg.controls[:n]
        if not (math.isfinite(sum(controls)) and min(controls) >= -1.0 and max(controls) <= 1.0):
            self.counters.rejected_commands += 1
            return
        if not self.autopilot_present:
            self._next_heartbeat = 0.0  # a new autopilot learns at once that we wait for it
        self._last_answer_wall = time.monotonic()
        self.counters.answers += 1
        self.armed = bool(msg.mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
        limits = [t.max_thrust for t in self.vehicle.thrusters]
        self._command([c * m for c, m in zip(controls, limits, strict=True)])

    def _command(self, newtons: list[float]) -> None:
        """Thrust commands to the thrusters, and their draw to the battery (an empty pack
        powers nothing).

        The draw is sampled every ``LOAD_PERIOD_S`` of simulation time rather than at every
        command: the charge integral hardly notices, and the lockstep hot path does.
        """
        model = self.model
        battery = self.battery
        if battery is None:
            model.command_thrust(newtons)
            return
        sample = model.t >= self._next_load_t
        if sample:
            self._next_load_t = model.t + LOAD_PERIOD_S
            self._powered = not battery.depleted
        model.command_thrust(newtons if self._powered else [0.0] * len(newtons))
        if sample:
            battery.load(model.thrust_command, model.efficiency)

    def _send_sample(self) -> int:
        """What the sensors give at this instant: the navigation sensors' readings, or the
        ideal fix, during a dropout only the clock.

        The beacon (SYSTEM_TIME stamped with simulation time) keeps a lockstep autopilot
        ticking on simulation time, so it notices a dropout however fast the run goes.
        """
        self.player.update(self.model.t, self.armed)
        state = self.model.state
        stamp = round(state.t * 1e6)
        if self.nav_sensors is not None:
            msg = self._sensor_messages(state)
        else:
            msg = self._ideal_fix(state, stamp)
        self._last_sample = msg
        self._transmit(msg)
        if self.battery is not None and state.t >= self._next_battery_t:
            self._next_battery_t = state.t + BATTERY_PERIOD_S
            reading = self.battery.reading(state.t)
            self._transmit(battery_status.encode(reading, reading.charge_state))
        if state.t >= self._next_enclosure_t:
            self._next_enclosure_t = state.t + ENCLOSURE_PERIOD_S
            box = self.player.enclosure
            self._transmit(enclosure.encode_baro(state.t, box.pressure_pa, box.temperature_c))
            self._transmit(enclosure.encode_leak(box.wet))
        publisher = self.publisher
        if publisher is not None and not publisher.heard():
            publisher.count(TRUTH)
        elif publisher is not None:  # after the fix has gone: off the critical path
            publisher.publish(
                SimTruth(
                    state.t,
                    state.x,
                    state.y,
                    state.z,
                    state.psi,
                    state.u,
                    state.v,
                    state.w,
                    state.r,
                )
            )
            if not self.lockstep:
                publisher.flush()  # real time: no reason to hold it
        return stamp

    def _ideal_fix(self, state, stamp: int):
        """The sample of ``--nav ideal``: ODOMETRY with the fix, or the clock beacon."""
        fix = self.player.measure(state)
        if fix is None:
            self.counters.dropped_fixes += 1
            return mavlink.MAVLink_system_time_message(stamp, (stamp // 1000) & 0xFFFFFFFF)
        self.counters.fixes_sent += 1
        return mavlink.MAVLink_odometry_message(
            stamp, mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_BODY_FRD,
            fix.x, fix.y, fix.z, yaw_quaternion(fix.psi),
            math.nan, math.nan, math.nan, math.nan, math.nan, math.nan,
            NAN21, NAN21, 0, mavlink.MAV_ESTIMATOR_TYPE_NAIVE, 100,
        )  # fmt: skip

    def _sensor_messages(self, state) -> mavlink.MAVLink_hil_sensor_message:
        """Send the aiding readings due now and return the sample's HIL_SENSOR (sent last, by
        the caller, as the sample the autopilot answers)."""
        sensors = self.nav_sensors
        assert sensors is not None
        readings = sensors.sample(state, self.model.specific_force())
        if sensors.faults.aiding_lost:
            self.counters.dropped_fixes += 1
        encode = self.nav_messages.of
        for reading in readings[:-1]:
            self.counters.aiding_sent += 1
            for msg in encode(reading):
                self._transmit(msg)
        self.counters.fixes_sent += 1
        return encode_imu(readings[-1])

    def _transmit(self, msg) -> None:
        for due in self.player.link_to_autopilot.pass_through([msg], time.monotonic()):
            self.link.send(due)

    def _flush_outgoing(self) -> None:
        for msg in self.player.link_to_autopilot.pop_due(time.monotonic()):
            self.link.send(msg)

    def _send_heartbeat(self) -> None:
        self.link.send(
            mavlink.MAVLink_heartbeat_message(
                mavlink.MAV_TYPE_SUBMARINE,
                mavlink.MAV_AUTOPILOT_INVALID,
                mavlink.MAV_MODE_FLAG_HIL_ENABLED,
                (LOCKSTEP_FLAG if self.lockstep else 0)
                | (SIM_CLOCK_FLAG if self.lockstep or self.speedup != 1.0 else 0),
                mavlink.MAV_STATE_ACTIVE,
                3,
            )
        )


def _battery_report(sim: Simulator) -> str:
    """The battery at the end: voltage, charge used and left (nothing without a battery)."""
    b = sim.battery
    if b is None:
        return ""
    return f"battery {b.voltage:.2f} V, {b.used_ah:.3f} Ah used, {b.charge * 100:.1f} % left; "


def _link_report(sim: Simulator) -> str:
    """What the scenario's link impairment did, each way (lost, duplicated, reordered)."""
    parts = []
    for way, link in (
        ("to autopilot", sim.player.link_to_autopilot),
        ("from autopilot", sim.player.link_from_autopilot),
    ):
        c = link.counters
        parts.append(f" {way} lost {c.lost}, duplicated {c.duplicated}, reordered {c.reordered}")
    return ";".join(parts)


def _triple(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise UserError(f"'{text}' is not three numbers N,E,D") from None
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise UserError(f"'{text}' is not three finite numbers N,E,D")
    return values  # type: ignore[return-value]


def build_parser() -> Parser:
    p = Parser(prog="sitl", description="Simulate the AUV and speak MAVLink to the autopilot.")
    p.add_argument("--vehicle", default="auv", help="bundled vehicle name or a vehicle file")
    p.add_argument("--lockstep", action="store_true", help="wait for each actuator answer")
    p.add_argument("--speedup", type=float, default=1.0, help="real time times X (default 1)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    p.add_argument("--instance", type=int, default=0, help="offset ports by 10*N, sysid by N")
    p.add_argument("--port", type=int, help="simulator link port (default 4560 + 10*instance)")
    p.add_argument(
        "--scenario", metavar="NAME|FILE",
        help="timed events (TOML): bundled paper-robustness, current-0.3, thruster-failure, "
             "lossy-link, example; or a file",
    )  # fmt: skip
    p.add_argument(
        "--nav", choices=NAV_MODES, default="sensors",
        help="sensors: the navigation sensors' messages (HIL_SENSOR, DVL, GPS, USBL, depth; "
             "the default); ideal: the true pose in ODOMETRY (the paper's case)",
    )  # fmt: skip
    p.add_argument(
        "--origin", default=f"{DEFAULT_LAT},{DEFAULT_LON}", metavar="LAT,LON",
        help=f"geodetic origin of the local frame, as the autopilot's (default {DEFAULT_LAT},"
             f"{DEFAULT_LON}, Monterey Bay): the GPS and USBL fixes' latitude and longitude",
    )  # fmt: skip
    p.add_argument(
        "--sensor-rate", type=float, default=100.0,
        help="sample rate (ODOMETRY or HIL_SENSOR), Hz",
    )  # fmt: skip
    p.add_argument("--position-noise", type=float, default=0.0, help="ideal fix's noise std dev, m")
    p.add_argument(
        "--current", default="0,0,0", help="constant ocean current N,E,D in m/s (default 0,0,0)"
    )
    add_bus_arguments(p)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def body() -> int:
        if not (math.isfinite(args.speedup) and args.speedup > 0):
            raise UserError(f"--speedup must be a positive number, got {args.speedup}")
        if not (math.isfinite(args.sensor_rate) and args.sensor_rate > 0):
            raise UserError("--sensor-rate must be a positive number of Hz")
        if not (math.isfinite(args.position_noise) and args.position_noise >= 0):
            raise UserError("--position-noise must be a non-negative number of metres")
        if args.instance < 0:
            raise UserError("--instance must be 0 or more")
        if args.position_noise and args.nav != "ideal":
            raise UserError(
                "--position-noise is the ideal fix's noise: it needs --nav ideal (the sensors' "
                "noise is in the vehicle file's [sensors])"
            )
        try:
            origin = parse_origin(args.origin)
        except ValueError as exc:
            raise UserError(str(exc)) from None
        try:
            vehicle = load_vehicle(args.vehicle)
        except VehicleFileError as exc:
            raise UserError(str(exc)) from None
        try:
            scenario = load_scenario(args.scenario, vehicle) if args.scenario else None
        except ScenarioError as exc:
            raise UserError(str(exc)) from None
        if scenario is not None and not scenario.events:
            print(f"sitl: warning: scenario {args.scenario} has no events", file=sys.stderr)
        port = args.port or 4560 + 10 * args.instance
        if not 0 < port < 65536:
            raise UserError(f"simulator link port {port} is not a UDP port (1-65535)")
        try:
            link = MavEndpoint(
                LinkAddress("udpin", "127.0.0.1", port),
                1 + args.instance,
                SIM_COMPONENT,
                peer_system=1 + args.instance,
            )
        except LinkError as exc:
            raise UserError(str(exc)) from None
        raise_stop_on_signals()
        try:
            bus = open_bus(BusConfig.from_args(args))
        except BusError as exc:
            link.close()
            raise UserError(str(exc)) from None
        sim = Simulator(
            vehicle,
            link,
            args.sensor_rate,
            args.lockstep,
            args.speedup,
            args.seed,
            _triple(args.current),
            args.position_noise,
            bus,
            1 + args.instance,
            scenario,
            args.nav,
            origin,
        )
        sysid = 1 + args.instance
        description = encode(
            {
                "vehicle": vehicle_record(vehicle, sysid),
                "scenario": scenario_record(scenario, sysid),
                "simulator": strings(
                    {
                        "sysid": sysid,
                        "lockstep": args.lockstep,
                        "speedup": args.speedup,
                        "seed": args.seed,
                        "sensor_rate_hz": args.sensor_rate,
                        "nav": args.nav,
                        "origin": f"{origin.lat},{origin.lon}",
                        "position_noise_m": args.position_noise,
                        "current_m_s": list(_triple(args.current)),
                        "port": port,
                    }
                ),
            }
        )
        bus.serve(config_key(sysid, "sim"), lambda: description)
        print(
            f"sitl: vehicle '{vehicle.name}' on udp 127.0.0.1:{port}, "
            f"{'lockstep' if args.lockstep else f'real time x{args.speedup:g}'}, nav {args.nav}"
            f"{f', scenario {scenario.name}' if scenario else ''}, core {chosen.RUNS}",
            file=sys.stderr,
            flush=True,
        )
        try:
            freeze_startup_objects()
            sim.stop_signal.install()
            sim.run()
        finally:
            c = sim.counters
            print(
                f"sitl: stopped at t={sim.model.t:.2f} s; fixes {c.fixes_sent}, aiding "
                f"{c.aiding_sent}, dropped {c.dropped_fixes}, foreign {c.foreign}, answers "
                f"{c.answers}, resends {c.resends}, bad datagrams {link.bad_datagrams}, "
                f"rejected commands {c.rejected_commands}; {_battery_report(sim)}"
                f"link{_link_report(sim)}; published "
                f"{sim.publisher.counts_line() if sim.publisher else 'nothing'}",
                file=sys.stderr,
            )
            if sim.publisher is not None:
                sim.publisher.flush()
            link.close()
            bus.close()
        return 0

    return run_main("sitl", body)


if __name__ == "__main__":
    sys.exit(main())
