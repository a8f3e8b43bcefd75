"""The autopilot process: the vehicle's core and MAVLink services between two links and a bus.

Composition only: ``Onboard`` holds the core and the protocol services (the navigation
estimator among them, fed by the simulator link in sensor mode), ``SimulatorLink`` the
simulator's end, a ``MavEndpoint`` the ground station's, ``BusOutput`` the Zenoh topics,
``StateDir`` the files, and ``Scheduler`` decides when each runs. One control tick: check the
failsafes, take the mode's reference, run the four loops, report what the mission and the
thruster monitor have to say; then answer the simulator, then publish.
"""

from __future__ import annotations

import math
import os
import select
import socket
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from autopilot.bus_output import BusOutput
from autopilot.core.controller import ControlOutput
from autopilot.core.mission import MissionError
from autopilot.core.trajectory import ReferenceSample
from autopilot.ground_inbox import GroundInbox
from autopilot.mavlink import reports, telemetry
from autopilot.mavlink.ground_station import GroundStationService
from autopilot.mavlink.onboard import Onboard
from autopilot.scheduler import Ready, Scheduler, Timebase
from autopilot.sim_link import SimulatorLink
from autopilot.state_dir import StateDir, StateFileError
from autopilot.timing import LoopTimer
from auvlink.bus import Bus
from auvlink.describe import encode, strings
from auvlink.geo import GeoOrigin
from auvlink.mavlink.endpoint import LinkAddress, MavEndpoint
from auvlink.mavlink.identity import Identity
from auvlink.mavlink.signing import setup_signing
from auvlink.mavlink.statustext import statustext
from auvlink.records import BatteryReading
from auvlink.vehicle import VehicleParams

CRITICAL = mavlink.MAV_SEVERITY_CRITICAL
SIM_HEARTBEAT_S = 1.0
"""Wall seconds between the autopilot's HEARTBEATs to the simulator (and refreshes of the
loop's timing statistics)."""
PARAMS_SAVE_INTERVAL_S = 0.25
"""Least wall time between two writes of the parameter file: a change is written at once,
those that follow it within this time together at its end (a PARAM_SET flood otherwise keeps
the writer thread, and the interpreter lock, busy)."""


@dataclass(frozen=True)
class Settings:
    """What the command line decides, checked."""

    sysid: int
    identity: Identity
    vehicle: VehicleParams
    controller: str
    rate_hz: float
    origin: GeoOrigin
    sim: tuple[str, int]
    gcs: LinkAddress
    signing_key: bytes | None
    state_dir: Path


class AutopilotProcess:
    """One vehicle: links, services, controller and commander, driven by its scheduler."""

    def __init__(self, settings: Settings, bus: Bus) -> None:
        s = settings
        self.settings = s
        self.h = 1.0 / s.rate_hz
        self.state = StateDir(s.state_dir, home_item=s.identity == "ardupilot")
        self._params_unsaved: dict[str, float] | None = None
        self._params_save_at = -math.inf
        self.onboard = Onboard.build(
            s.vehicle,
            sysid=s.sysid,
            identity=s.identity,
            controller=s.controller,
            rate_hz=s.rate_hz,
            origin=s.origin,
            on_mission_stored=self.state.save_mission,
            on_params_stored=self._params_changed,
        )
        v = self.onboard
        self._restore()
        self.ground = GroundStationService(v)
        self.inbox: GroundInbox[mavlink.MAVLink_message] = GroundInbox(self.h)
        self.gcs_dropped = 0
        """Ground-link datagrams the system dropped (the socket's buffer full)."""
        self._reported_backlog = (0, 0)
        self.timer = LoopTimer(self.h)
        self._stats = self.timer.stats()
        host, port = s.sim
        self.gcs = MavEndpoint(s.gcs, s.sysid, 1)
        self._gcs_datagram = self.gcs.recv_datagram
        """One ground datagram's messages, None when none waits: the inbox's reader."""
        if s.signing_key:
            setup_signing(self.gcs.mav, s.signing_key)
        self.bus = bus
        self.output = BusOutput(bus, s.sysid, self._describe)
        self.sim = SimulatorLink(
            MavEndpoint(LinkAddress("udpout", host, port), s.sysid, 1),
            s.sysid,
            on_fix=v.failsafes.fix_received,
            on_lockstep=self.output.set_lockstep,
            on_battery=self._battery_received,
            on_leak=v.failsafes.leak_received,
            on_baro=v.failsafes.baro_received,
            nav=v.nav_source,
            origin=s.origin,
            depth_of=v.depth_sensor.depth_m,
        )
        self.scheduler = Scheduler(self, self.h)
        self._unpublished: tuple[float, ReferenceSample | None, ControlOutput] | None = None
        self._unpublished_battery: BatteryReading | None = None
        self._next_sim_heartbeat = 0.0

    def _restore(self) -> None:
        """The parameters and the mission of the last run, where they can still fly."""
        v = self.onboard
        stored, warnings = self.state.load_params()
        warnings += [f"stored parameter: {w}" for w in v.params.load(stored)]
        try:
            items = self.state.load_mission()
            v.interpret(items)
        except (StateFileError, MissionError) as exc:
            warnings.append(f"stored mission ignored: {exc}")
            items = []
        if items:
            v.missions.replace(items)
        for warning in warnings:
            print(f"autopilot: warning: {warning}", file=sys.stderr, flush=True)

    def _describe(self) -> bytes:
        """This autopilot on the bus, for a recorder (asked from a Zenoh thread: reads only)."""
        s = self.settings
        return encode(
            {
                "autopilot": strings(
                    {
                        "sysid": s.sysid,
                        "identity": s.identity,
                        "controller": s.controller,
                        "rate_hz": s.rate_hz,
                        "vehicle": s.vehicle.name,
                        "vehicle_source": s.vehicle.source,
                        "state_dir": str(s.state_dir),
                    }
                ),
                "parameters": strings(self.onboard.params.values()),
            }
        )

    # -- what the scheduler runs (autopilot.scheduler.Scheduled) -------------------------------

    def timebase(self) -> Timebase:
        sim = self.sim
        if sim.lockstep:
            return Timebase.LOCKSTEP
        return Timebase.SIM if sim.sim_clock else Timebase.WALL

    def wait(self, timeout: float, gcs: bool = True) -> Ready:
        """The ground link counts as ready when its waiting messages may be handled; it is
        not listened to while its backlog is full (autopilot/ground_inbox.py)."""
        sim = self.sim.endpoint.sock
        if not gcs:
            ready, _, _ = select.select([sim], [], [], timeout)
            return Ready(bool(ready), False)
        inbox, gcs_sock = self.inbox, self.gcs.sock
        pending = inbox.handle_in()
        if pending is not None:
            timeout = min(timeout, pending)
        socks = [sim, gcs_sock] if inbox.has_room else [sim]
        ready, _, _ = select.select(socks, [], [], timeout)
        return Ready(sim in ready, gcs_sock in ready or inbox.handle_in() == 0.0)

    def receive(self, timeout: float = 0.0, spin: float = 0.0) -> Iterator[float]:
        endpoint = self.sim.endpoint
        msgs = endpoint.wait_recv(timeout, spin) if timeout > 0.0 else endpoint.recv()
        for msg in msgs:
            if self.sim.take(msg, time.monotonic()):
                yield self.sim.sim_t

    # -- the control tick ---------------------------------------------------------------------

    def tick(self, t: float, scheduled: float) -> None:
        started = time.monotonic()
        v = self.onboard
        self._check_failsafes(started)
        nav = v.nav_source
        v.navigator = nav.navigator if nav.started else None
        v.gps_report = self.sim.gps_report
        fix = self.sim.fix
        if fix is not None:
            c = v.commander
            ref = c.reference(t, fix, started)
            if ref is None:
                out = v.controller.observe(fix)
            else:
                out = v.controller.update(fix, ref, c.pilot_forces)
            v.output = out
            v.fix = fix
            v.sim_t = t
            c.observe(out.position)
            self._send(reports.mission_progress(v))
            self._send(reports.thruster_failures(v))
            self._unpublished = (t, ref, out)
        else:
            v.output = None  # no estimate (the sensors' estimator not started): no thrust
        self.timer.record(scheduled, started, time.monotonic())

    def _answer(self) -> None:
        """The actuator answer to the newest sample (zero thrust unless armed and flying)."""
        v = self.onboard
        armed = v.commander.armed
        thrust = v.output.thrust if v.output is not None and armed else ()
        v.thruster_commands = v.controller.allocator.normalised(thrust) if thrust else []
        self.sim.answer(v.thruster_commands, armed)

    def _params_changed(self, values: dict[str, float]) -> None:
        """The values to keep: written now, or with the next ones once the interval is over."""
        self._params_unsaved = values
        self._save_params(time.monotonic())

    def _save_params(self, now: float) -> None:
        if self._params_unsaved is not None and now >= self._params_save_at:
            self.state.save_params(self._params_unsaved)
            self._params_unsaved = None
            self._params_save_at = now + PARAMS_SAVE_INTERVAL_S

    def _battery_received(self, reading: BatteryReading) -> None:
        """A reading of the simulator's smart battery: for the telemetry, the failsafe (at the
        next check) and the bus."""
        v = self.onboard
        v.battery = reading
        v.failsafes.battery_received(reading)
        self._unpublished_battery = reading

    def publish(self) -> None:
        """The answer to the newest sample, then the bus topics of the last tick (after the
        answer: off the critical path)."""
        self._answer()
        if self._unpublished_battery is not None:
            reading, self._unpublished_battery = self._unpublished_battery, None
            self.output.publish_power(reading, self.onboard.failsafes.battery.level)
        verdicts = self.onboard.nav_source.verdicts
        if verdicts:
            self.output.publish_innovations(verdicts)
            verdicts.clear()
        if self._unpublished is None:
            return
        t, ref, out = self._unpublished
        self._unpublished = None
        v = self.onboard
        self.output.publish_tick(t, ref, out, v.thruster_commands, v, self._stats)

    # -- between ticks ------------------------------------------------------------------------

    def serve_gcs(self, now: float) -> None:
        """The ground stations' messages, within the turn's budget (autopilot/ground_inbox.py)."""
        inbox = self.inbox
        inbox.fill(self._gcs_datagram)
        for msg in inbox.due():
            self._send(self.ground.handle(msg, now))

    def housekeeping(self, now: float) -> None:
        v = self.onboard
        v.sim_t = self.sim.sim_t
        self._check_failsafes(now)
        self._save_params(now)
        self.output.flush_due()
        self._send(self.ground.tick(now))
        if now >= self._next_sim_heartbeat:
            self._next_sim_heartbeat = now + SIM_HEARTBEAT_S
            self.sim.endpoint.send(telemetry.build("HEARTBEAT", v))
            self._stats = self.timer.stats()
            v.load_permille = min(1000, int(1000 * self._stats.compute_p50 / (self.h * 1e3)))
            v.link_errors = self.sim.endpoint.bad_datagrams + self.gcs.bad_datagrams
            for problem in self.state.problems():
                v.log.append(f"warning: {problem}")
                self._send(statustext(problem))
            self.gcs_dropped = udp_drops(self.gcs.sock)
            self._report_backlog()
        self._print_log()

    def _report_backlog(self) -> None:
        """A line when ground-station traffic was deferred or dropped since the last one."""
        counts = (self.inbox.deferred, self.gcs_dropped)
        deferred, dropped = (a - b for a, b in zip(counts, self._reported_backlog, strict=True))
        if deferred or dropped:
            self.onboard.log.append(
                f"warning: ground link over its budget: {deferred} messages deferred, "
                f"{dropped} datagrams dropped ({len(self.inbox)} messages waiting)"
            )
        self._reported_backlog = counts

    def _check_failsafes(self, wall: float) -> None:
        v = self.onboard
        for change in v.failsafes.check(wall, v.commander.armed, self.sim.fix_age(wall)):
            v.commander.failsafe(change)
            self._send(statustext(change.text, change.severity))

    def _send(self, messages: list[mavlink.MAVLink_message]) -> None:
        for msg in messages:
            self.gcs.send(msg)

    def _print_log(self) -> None:
        log = self.onboard.log
        if log:
            for line in log:
                print(f"autopilot: {line}", file=sys.stderr, flush=True)
            log.clear()

    # -- the end ------------------------------------------------------------------------------

    def _navigation_line(self) -> str:
        """The estimator's counts, with the navigation sensors (nothing with the ideal pose)."""
        if not self.sim.counters.sensor_samples:
            return ""
        return f"navigation samples {self.sim.counters.sensor_samples}, " + (
            f"{self.onboard.nav_source.counts_line()}; "
        )

    def close(self) -> None:
        """Say what happened in one line, send what is held, write what is queued."""
        self._print_log()
        self._save_params(math.inf)
        self.gcs_dropped = udp_drops(self.gcs.sock)
        signing = self.gcs.mav.signing
        c = self.sim.counters
        print(
            f"autopilot: {self.timer.stats().line()}; fixes {c.fixes}, bad {c.bad_fixes}, "
            f"resent {c.resent}, late {c.late}, foreign {c.foreign + self.ground.foreign}, "
            f"bad datagrams sim {self.sim.endpoint.bad_datagrams} gcs "
            f"{self.gcs.bad_datagrams}, refused commands {self.ground.commands.refused}, "
            f"failed messages {self.ground.failed}, "
            f"ground link deferred {self.inbox.deferred} dropped {self.gcs_dropped}; "
            f"unsigned or badly signed {signing.reject_count + signing.badsig_count}; "
            f"{self._navigation_line()}published {self.output.counts_line()}",
            file=sys.stderr,
        )
        self.output.close()
        self.sim.endpoint.close()
        self.gcs.close()
        self.state.close()


def udp_drops(sock: socket.socket) -> int:
    """Datagrams the system dropped for this UDP socket, its receive buffer full (Linux's
    /proc/net/udp ``drops``, found by the socket's inode); 0 where that is not to be read."""
    inode = str(os.fstat(sock.fileno()).st_ino)
    try:
        lines = Path("/proc/net/udp").read_text().splitlines()[1:]
    except OSError:
        return 0
    for line in lines:
        fields = line.split()
        if len(fields) >= 13 and fields[9] == inode:
            return int(fields[12])
    return 0
