"""`autopilot --udp`: the autopilot process, a MAVLink vehicle to any ground station.

The shell around the pure core: it owns the two links (simulator and ground station), the
clock and the signals, and drives the controller, the commander and the MAVLink services.

Real time: the loops run at ``--rate`` on the wall clock with absolute deadlines (sleep until
1 ms before, then spin: REFERENCES.md), on the latest fix. Lockstep (the simulator says so in
its HEARTBEAT): every fix is answered at once; a control tick runs when simulation time
reaches the next sample. A fix the simulator sends again (our answer was lost) gets the same
answer again, so the observers never see a sample twice.
"""

from __future__ import annotations

import math
import os
import select
import struct
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Commander, Outcome
from autopilot.core.controller import ControlOutput, make_controller
from autopilot.core.defaults import AXES, CONTROL_RATE_HZ
from autopilot.core.failsafe import Failsafes
from autopilot.core.guidance import EventKind
from autopilot.core.ladrc import AxisGains
from autopilot.core.mission import MissionError, MissionLimits, interpret
from autopilot.core.trajectory import ReferenceSample
from autopilot.mavlink.mission_service import MissionService
from autopilot.mavlink.mode_requests import ModeRequestError, base_mode_flags, decode_set_mode
from autopilot.mavlink.param_service import ParamService, standard_parameters
from autopilot.mavlink.streams import StreamScheduler
from autopilot.mission_store import MissionFileError, load_mission, save_mission
from autopilot.timing import LoopTimer
from auvlink.bus import (
    BATCH_WINDOW_S,
    STARTUP_HOLD_S,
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
from auvlink.describe import config_key, encode, strings
from auvlink.geo import DEFAULT_LAT, DEFAULT_LON, parse_origin
from auvlink.mavlink.endpoint import LinkAddress, LinkError, MavEndpoint, parse_host_port, parse_url
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.signing import load_signing_key, setup_signing
from auvlink.mavlink.simlink import (
    LOCKSTEP_FLAG,
    LOCKSTEP_SPIN,
    SIM_CLOCK_FLAG,
    SIM_COMPONENT,
    quaternion_yaw,
)
from auvlink.mavlink.statustext import statustext
from auvlink.mavlink.values import whole_number
from auvlink.records import NavFix, RawMissionItem
from auvlink.topics import (
    ControlCommand,
    ControlDisturbance,
    ControlSetpoint,
    NavEstimate,
    PoseInFrame,
    VehicleStatus,
)
from auvlink.vehicle import VehicleFileError, load_vehicle

SPIN_MARGIN = 0.001
"""Sleep until this long before a deadline, then spin (time.sleep oversleeps ~0.1 ms)."""
GCS_POLL = 0.002
"""In lockstep, how often the ground link and the failsafes are looked at (wall clock)."""
SIM_SILENT = 0.05
"""Seconds without a sample after which a lockstep autopilot stops polling for the next."""
CAPABILITIES = (
    mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
    | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
)


SIM_RESTART_S = 2.0
"""A sample this much older than the newest comes from a restarted simulator (its clock begins
again); a less old one is late, and is dropped rather than flown on as if it were fresh."""

SENSORS_OF_THE_FIX = (
    mavlink.MAV_SYS_STATUS_SENSOR_GPS  # the position fix
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG  # its heading
    | mavlink.MAV_SYS_STATUS_PREARM_CHECK  # arming needs a fresh fix (MAVSDK's is_armable)
)
"""SYS_STATUS bits that are healthy while fixes arrive. No gyro or accelerometer is claimed:
the simulated vehicle gives position and heading only."""
SENSORS_ALWAYS_HEALTHY = mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
SENSORS_PRESENT = SENSORS_OF_THE_FIX | SENSORS_ALWAYS_HEALTHY
NO_FENCE_BREACH = mavlink.MAV_SYS_STATUS_GEOFENCE
"""Healthy, never present: there is no fence, so none is breached (as ArduPilot reports it;
without the bit MAVProxy announces a 'fence breach' at every connect)."""


@dataclass
class Counters:
    """What the autopilot drops or refuses, reported on exit and in SYS_STATUS."""

    fixes: int = 0
    bad_fixes: int = 0
    foreign: int = 0
    resent_fixes: int = 0
    late_samples: int = 0
    """Samples older than the newest one (delayed or reordered on the link): dropped."""
    commands: int = 0
    refused_commands: int = 0
    failed_messages: int = 0
    """Ground-station messages whose handling failed (each said on stderr): a bug to report."""


class Autopilot:
    """One vehicle: links, services, controller and commander, driven by ``run``."""

    def __init__(self, args) -> None:
        self.sysid = 1 + args.instance
        try:
            self.vehicle = load_vehicle(args.vehicle)
        except VehicleFileError as exc:
            raise UserError(str(exc)) from None
        self.h = 1.0 / args.rate
        self.controller = make_controller(self.vehicle, args.controller, args.rate)
        self.allocator = self.controller.allocator
        self.state_dir = _usable_state_dir(Path(args.state_dir))
        gains = {a: self.controller.axes[a].gains for a in AXES}
        self.params = ParamService(
            standard_parameters(gains), self.state_dir / "params.json", system_id=self.sysid
        )
        for warning in self.params.warnings:
            print(f"autopilot: warning: {warning}", file=sys.stderr)
        self._retune_from_params()
        for axis in AXES:
            for gain in ("WC", "W0", "B0"):
                self.params.on_change(f"ADRC_{axis.upper()}_{gain}", self._on_gain_param)
        self.failsafes = Failsafes(
            self.params.get("FS_NAV_TIMEOUT"),
            self.params.get("FS_GCS_TIMEOUT"),
            int(self.params.get("FS_GCS_ENABLE")),
        )
        for name in ("FS_NAV_TIMEOUT", "FS_GCS_TIMEOUT", "FS_GCS_ENABLE"):
            self.params.on_change(name, self._on_failsafe_param)
        self.limits = MissionLimits.for_vehicle(self.vehicle)
        self.origin = args.origin
        self.commander = Commander(self.limits, self.failsafes)
        self.commander.surface_at_end = self.params.get("MIS_END_ACTION") == 1
        self.params.on_change(
            "MIS_END_ACTION", lambda _, v: setattr(self.commander, "surface_at_end", v == 1)
        )
        self.missions = MissionService(
            self._validate_mission,
            system_id=self.sysid,
            on_change=self._mission_changed,
            on_set_current=self._mission_set_current,
        )
        self._load_stored_mission()
        host, port = args.udp
        self.sim = MavEndpoint(LinkAddress("udpout", host, port), self.sysid, 1)
        self.gcs = MavEndpoint(args.gcs, self.sysid, 1)
        if args.signing_key:
            setup_signing(self.gcs.mav, args.signing_key)
        self.timer = LoopTimer(self.h)
        self.streams = StreamScheduler()
        self.counters = Counters()
        self.fix: NavFix | None = None
        self.out: ControlOutput | None = None
        self.lockstep = False
        self.sim_clock = False
        """Tick on simulation time, from the samples (lockstep, or a simulator run faster or
        slower than the wall clock), instead of on the wall clock."""
        self.stop_signal = StopSignal()
        """Checked once per loop pass once installed (``run`` then stops where counts agree)."""
        self.sim_t = 0.0
        self._next_sim_tick = 0.0
        self._answered_stamp = -1
        self._answer: mavlink.MAVLink_message | None = None
        self._controls: list[float] = []
        """The normalised thruster commands of the last answer, as published."""
        self._stamp = 0
        self._next_sim_heartbeat = 0.0
        self._stats = self.timer.stats()
        self._next_pose_t = 0.0
        self._unpublished: tuple[float, ReferenceSample | None, ControlOutput] | None = None
        self._failed_names: tuple[str, ...] = ()
        """Thrusters the controller dropped from the allocation, for the status topic."""
        self._thrusters_back = ""
        self._last_sim_wall = self._fix_wall = time.monotonic()
        try:
            self.bus = open_bus(BusConfig.from_args(args))
        except BusError as exc:
            self.sim.close()
            self.gcs.close()
            raise UserError(str(exc)) from None
        self.publisher = BusPublisher(
            self.bus, self.sysid, batch_window=BATCH_WINDOW_S, hold_for_subscribers=STARTUP_HOLD_S
        )
        self._kind = args.controller
        self.bus.serve(config_key(self.sysid, "autopilot"), self._describe)

    def _describe(self) -> bytes:
        """This autopilot on the bus, for a recorder (asked from a Zenoh thread: reads only)."""
        return encode(
            {
                "autopilot": strings(
                    {
                        "sysid": self.sysid,
                        "controller": self._kind,
                        "rate_hz": 1.0 / self.h,
                        "vehicle": self.vehicle.name,
                        "vehicle_source": self.vehicle.source,
                        "state_dir": str(self.state_dir),
                    }
                ),
                "parameters": strings(self.params.values()),
            }
        )

    # -- parameters ---------------------------------------------------------------------------

    def _gains_from_params(self) -> dict[str, AxisGains]:
        p = self.params.get
        return {
            a: AxisGains(
                p(f"ADRC_{a.upper()}_WC"), p(f"ADRC_{a.upper()}_W0"), p(f"ADRC_{a.upper()}_B0")
            )
            for a in AXES
        }

    def _retune_from_params(self) -> None:
        try:
            for axis, gains in self._gains_from_params().items():
                self.controller.axes[axis].retune(gains)
        except ValueError as exc:
            raise UserError(f"stored parameters cannot fly: {exc}") from None

    def _on_gain_param(self, name: str, value: float) -> None:
        axis = name.split("_")[1].lower()
        g = self._gains_from_params()[axis]
        self.controller.axes[axis].retune(g)  # raises ValueError: refused, old value kept

    def _on_failsafe_param(self, name: str, value: float) -> None:
        fs = self.failsafes
        if name == "FS_NAV_TIMEOUT":
            fs.nav_timeout = value
        elif name == "FS_GCS_TIMEOUT":
            fs.gcs_timeout = value
        else:
            fs.gcs_action = type(fs.gcs_action)(int(value))

    # -- missions -----------------------------------------------------------------------------

    def _validate_mission(self, items: Sequence[RawMissionItem]) -> None:
        interpret(list(items), self.origin, self.limits)

    def _mission_changed(self, items: tuple[RawMissionItem, ...]) -> None:
        self.commander.set_mission(interpret(list(items), self.origin, self.limits))
        path = self.state_dir / "mission.json"
        try:
            save_mission(path, items)
        except OSError as exc:  # a full or read-only disk: the mission flies, unsaved
            text = f"Mission not saved, lost on restart: cannot write {path} ({exc.strerror})"
            print(f"autopilot: warning: {text}", file=sys.stderr, flush=True)
            self._statustext(text)

    def _mission_set_current(self, seq: int) -> None:
        self.commander.mission_seq = seq
        if self.commander.mode is Mode.AUTO:
            self.commander.start_mission(seq)

    def _load_stored_mission(self) -> None:
        path = self.state_dir / "mission.json"
        try:
            items = load_mission(path)
            mission = interpret(items, self.origin, self.limits)
        except (MissionFileError, MissionError) as exc:
            print(f"autopilot: warning: stored mission ignored: {exc}", file=sys.stderr)
            return
        if items:
            self.missions.replace(items)
            self.commander.set_mission(mission)

    # -- the loop -----------------------------------------------------------------------------

    def run(self) -> None:
        next_tick = time.monotonic()
        stop = self.stop_signal
        while True:
            stop.check()
            now = time.monotonic()
            if self.lockstep:
                self._lockstep_slice(now + GCS_POLL)
            elif self.sim_clock:  # the samples tick the loop (_on_sample), as they come
                self._wait(now + GCS_POLL)
            else:
                if now >= next_tick:
                    self._tick(self.sim_t, scheduled=next_tick)
                    self._send_answer()
                    self._publish_tick()
                    next_tick += self.h
                    if now - next_tick > self.h:
                        next_tick += self.h * math.ceil((now - next_tick) / self.h)
                self._wait(next_tick)
            self._housekeeping(time.monotonic())

    def _lockstep_slice(self, deadline: float) -> None:
        """Answer the simulator until ``deadline``, polling for its next sample while it is
        talking (a silent simulator, e.g. a dead one, is waited for asleep)."""
        while self.lockstep:
            now = time.monotonic()
            spin = LOCKSTEP_SPIN if now - self._last_sim_wall < SIM_SILENT else 0.0
            for msg in self.sim.wait_recv(spin=spin):
                self._on_sim_message(msg)
            if time.monotonic() >= deadline:
                break
        self._serve_gcs(time.monotonic())

    def _wait(self, deadline: float) -> None:
        """Serve the links until ``deadline``; in real time spin the last millisecond."""
        socks = [self.sim.sock, self.gcs.sock]
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return
            ready, _, _ = select.select(socks, [], [], max(0.0, remaining - SPIN_MARGIN))
            if self.sim.sock in ready:
                self._serve_sim()
            if self.gcs.sock in ready:
                self._serve_gcs(time.monotonic())
            if not ready and remaining <= SPIN_MARGIN:
                while time.monotonic() < deadline:
                    pass
                return

    def _serve_sim(self) -> None:
        for msg in self.sim.recv():
            self._on_sim_message(msg)

    def _on_sim_message(self, msg) -> None:
        if (msg.get_srcSystem(), msg.get_srcComponent()) != (self.sysid, SIM_COMPONENT):
            self.counters.foreign += 1
            return
        kind = msg.get_type()
        if kind == "ODOMETRY":
            self._on_fix(msg)
        elif kind == "SYSTEM_TIME":
            self._on_sample(msg.time_unix_usec)
        elif kind == "HEARTBEAT":
            self.lockstep = bool(msg.custom_mode & LOCKSTEP_FLAG)
            self.sim_clock = self.lockstep or bool(msg.custom_mode & SIM_CLOCK_FLAG)
            self.publisher.set_blocking(self.lockstep)
        else:
            self.counters.foreign += 1

    def _on_fix(self, msg) -> None:
        # float32 fields: their sum is finite exactly when every one is (hot path)
        if not math.isfinite(msg.x + msg.y + msg.z + sum(msg.q)) or msg.time_usec < 0:
            self.counters.bad_fixes += 1
            return
        t = msg.time_usec * 1e-6
        self._on_sample(msg.time_usec, NavFix(t, msg.x, msg.y, msg.z, quaternion_yaw(msg.q)))

    def _on_sample(self, stamp: int, fix: NavFix | None = None) -> None:
        """A fix, or the simulator's clock alone (a navigation dropout): both move sim time."""
        self._last_sim_wall = time.monotonic()
        if stamp == self._answered_stamp and self._answer is not None:
            self.counters.resent_fixes += 1
            self.sim.send(self._answer)
            return
        t = stamp * 1e-6
        if self.sim_t - SIM_RESTART_S < t < self.sim_t:  # late, or overtaken on a bad link
            self.counters.late_samples += 1
            return
        if fix is not None:
            self.counters.fixes += 1
            self.fix = fix
            self._fix_wall = self._last_sim_wall
            self.failsafes.fix_received(self._last_sim_wall)
        self.sim_t = t
        self._stamp = stamp
        if self.sim_clock:
            if t >= self._next_sim_tick - 1e-9 or t < self._next_sim_tick - 10 * self.h:
                started = time.monotonic()
                self._tick(t, scheduled=started)
                self._next_sim_tick = t + self.h
            self._send_answer()
            self._publish_tick()

    def _fix_age(self, wall: float) -> float:
        """Seconds since the last fix: in simulation time in lockstep (however fast it runs),
        and never less than the wall-clock silence of the simulator (a dead simulator)."""
        if self.fix is None:
            return 0.0
        if self.sim_clock:
            return max(self.sim_t - self.fix.t, wall - self._last_sim_wall)
        return wall - self._fix_wall

    def _check_failsafes(self, wall: float) -> None:
        for event in self.failsafes.check(wall, self.commander.armed, self._fix_age(wall)):
            self.commander.failsafe(event)
            severity = mavlink.MAV_SEVERITY_CRITICAL if event.tripped else mavlink.MAV_SEVERITY_INFO
            self._statustext(event.text, severity)

    def _tick(self, t: float, scheduled: float) -> None:
        started = time.monotonic()
        self._check_failsafes(started)
        fix = self.fix
        if fix is not None:
            ref = self.commander.reference(t, fix)
            if ref is None:
                self.out = self.controller.observe(fix)
            else:
                self.out = self.controller.update(fix, ref)
            self.commander.observe(self.out.position)
            self._mission_events()
            self._thruster_events()
            self._unpublished = (t, ref, self.out)
        self.timer.record(scheduled, started, time.monotonic())

    def _publish_tick(self) -> None:
        """The bus topics of the last tick, all stamped with its simulation time.

        Called after the answer has gone: in lockstep the simulator integrates meanwhile, so
        publishing costs the pair nothing on its critical path.
        """
        if self._unpublished is None:
            return
        t, ref, out = self._unpublished
        self._unpublished = None
        pub = self.publisher.publish
        x, y, z, psi = out.position
        vx, vy, vz, r = out.velocity
        pub(NavEstimate(t, x, y, z, psi, vx, vy, vz, r))
        pub(ControlDisturbance(t, *out.disturbance))
        X, Y, Z, N = out.force_body
        pub(ControlCommand(t, X, Y, Z, N, tuple(self._controls), out.saturated))
        if ref is None:
            pub(ControlSetpoint.untracked(t))
        else:
            pub(ControlSetpoint(t, *ref.pos, *ref.vel, *ref.acc))
        c, stats = self.commander, self._stats
        seq = c.mission_seq if len(c.mission) else -1
        pub(
            VehicleStatus(
                t,
                c.mode.name,
                int(c.mode),
                c.armed,
                seq,
                self.failsafes.state,
                stats.period_p50,
                stats.period_p99,
                stats.overruns,
                self._failed_names,
            )
        )
        if t >= self._next_pose_t:
            pub(PoseInFrame.from_ned(t, x, y, z, psi))
            self._next_pose_t = t + 0.1
        if not self.lockstep:
            self.publisher.flush()  # real time: the tick's records leave together, now

    def _send_answer(self) -> None:
        thrust = self.out.thrust if self.out is not None and self.commander.armed else ()
        self._controls = self.allocator.normalised(thrust) if thrust else []
        controls = self._controls + [0.0] * (16 - len(self._controls))
        mode = mavlink.MAV_MODE_FLAG_SAFETY_ARMED if self.commander.armed else 0
        self._answer = mavlink.MAVLink_hil_actuator_controls_message(
            self._stamp, controls, mode | mavlink.MAV_MODE_FLAG_HIL_ENABLED, 0
        )
        self._answered_stamp = self._stamp
        self.sim.send(self._answer)

    # -- housekeeping: ground link, failsafes, telemetry --------------------------------------

    def _housekeeping(self, now: float) -> None:
        self._check_failsafes(now)
        self.publisher.flush_due()
        for out in (*self.missions.tick(now), *self.params.tick(now)):
            self.gcs.send(out)
        if now >= self._next_sim_heartbeat:
            self.sim.send(self._heartbeat())
            self._next_sim_heartbeat = now + 1.0
            self._stats = self.timer.stats()
        for name in self.streams.due(self.sim_t, now):
            msg = self._telemetry(name)
            if msg is not None:
                self.gcs.send(msg)

    def _serve_gcs(self, now: float) -> None:
        for msg in self.gcs.recv():
            try:
                self._on_gcs_message(msg, now)
            except Exception as exc:  # a message no check foresaw must not ground the vehicle
                self.counters.failed_messages += 1
                print(
                    f"autopilot: error: {msg.get_type()} from {msg.get_srcSystem()}/"
                    f"{msg.get_srcComponent()} dropped: {type(exc).__name__}: {exc}",
                    file=sys.stderr,
                    flush=True,
                )

    def _on_gcs_message(self, msg, now: float) -> None:
        target = getattr(msg, "target_system", 0)
        if target not in (0, self.sysid):
            self.counters.foreign += 1
            return
        kind = msg.get_type()
        if kind != "HEARTBEAT" and target == self.sysid:
            self.failsafes.gcs_heard(now)  # a ground station talking to us is in contact too:
            # an ARM after a silence must not be undone by the GCS failsafe the same instant
        if kind == "HEARTBEAT":
            if msg.type == mavlink.MAV_TYPE_GCS:
                self.failsafes.gcs_heard(now)
        elif kind in ("COMMAND_LONG", "COMMAND_INT"):
            self._on_command(msg)
        elif kind == "SET_MODE":
            outcome = self._set_mode(msg.base_mode, msg.custom_mode, 0)
            self._ack(mavlink.MAVLINK_MSG_ID_SET_MODE, outcome, msg)
        elif kind == "SET_POSITION_TARGET_LOCAL_NED":
            self._on_position_target(msg)
        elif kind.startswith("PARAM_"):
            for out in self.params.handle(msg, now):
                self.gcs.send(out)
        elif kind.startswith("MISSION_"):
            for out in self.missions.handle(msg, now):
                self.gcs.send(out)
            self._sync_mission_state()
        elif kind == "FILE_TRANSFER_PROTOCOL":
            self.gcs.send(ftp_refusal(msg))

    def _on_command(self, msg) -> None:
        self.counters.commands += 1
        cmd = msg.command
        c = self.commander
        if cmd == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            was_armed = c.armed
            if msg.param1 == 1.0:
                outcome = c.arm()
            elif msg.param1 == 0.0:
                outcome = c.disarm()
            else:  # NaN or 0.7 must not disarm a vehicle in flight (ArduPilot refuses too)
                outcome = Outcome(False, "Arm/disarm refused: param1 must be 1 or 0")
            if c.armed and not was_armed:
                self._clear_thruster_failures()
        elif cmd == mavlink.MAV_CMD_DO_SET_MODE:
            outcome = self._set_mode(msg.param1, msg.param2, msg.param3)
        elif cmd == mavlink.MAV_CMD_MISSION_START:
            first = whole_number(msg.param1)  # first item; 0 (the usual value) or junk: item 0
            outcome = c.start_mission(first if first is not None and first < len(c.mission) else 0)
        elif cmd == mavlink.MAV_CMD_DO_SET_MISSION_CURRENT:
            seq = whole_number(msg.param1)
            ok = seq is not None and self.missions.set_current(seq)
            outcome = Outcome(ok, "" if ok else "no such mission item")
        elif cmd == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
            outcome = self._set_message_interval(msg.param1, msg.param2)
        elif cmd == mavlink.MAV_CMD_GET_MESSAGE_INTERVAL:
            outcome = self._message_interval(msg.param1)
        elif cmd in (
            mavlink.MAV_CMD_REQUEST_MESSAGE,
            mavlink.MAV_CMD_GET_HOME_POSITION,
            mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
        ):
            outcome = self._request_message(cmd, msg.param1)
        else:
            self._ack(cmd, None, msg)
            return
        self._ack(cmd, outcome, msg)

    def _streamable(self, msgid_param: float) -> str | None:
        """The name of the message a MESSAGE_INTERVAL command means, if this vehicle can send
        it on its own (HEARTBEAT keeps its 1 Hz: ground stations time links out on it)."""
        name = _message_name(msgid_param)
        if not name or name == "HEARTBEAT":
            return None
        if name not in self.streams.defaults and self._telemetry(name) is None:
            return None
        return name

    def _set_message_interval(self, msgid: float, interval_us: float) -> Outcome:
        name = self._streamable(msgid)
        if name is None:  # the DENIED ack says it; clients ask for what PX4 has at each connect
            return Outcome(False)
        if interval_us == -1.0:
            self.streams.set_rate(name, 0.0)
        elif interval_us == 0.0:
            self.streams.set_rate(name, None)
        elif math.isfinite(interval_us) and interval_us > 0.0:
            self.streams.set_rate(name, 1e6 / interval_us)
        else:
            return Outcome(False, f"interval {interval_us:g} us is not an interval")
        return Outcome(True)

    def _message_interval(self, msgid: float) -> Outcome:
        name = self._streamable(msgid)
        if name is None:
            return Outcome(False)
        self.gcs.send(
            mavlink.MAVLink_message_interval_message(int(msgid), self.streams.interval_us(name))
        )
        return Outcome(True)

    def _request_message(self, cmd: int, param1: float) -> Outcome:
        if cmd == mavlink.MAV_CMD_GET_HOME_POSITION:
            name = "HOME_POSITION"
        elif cmd == mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            name = "AUTOPILOT_VERSION"
        else:
            name = _message_name(param1)
        msg = self._telemetry(name) if name else None
        if msg is None:
            return Outcome(False, f"cannot send message {param1:g}")
        self.gcs.send(msg)
        return Outcome(True)

    def _set_mode(self, base: float, custom: float, sub: float) -> Outcome:
        try:
            mode = decode_set_mode(base, custom, sub)
        except ModeRequestError as exc:
            return Outcome(False, str(exc))
        return self.commander.set_mode(mode)

    def _on_position_target(self, msg) -> None:
        if msg.coordinate_frame != mavlink.MAV_FRAME_LOCAL_NED:
            self._statustext("Position target refused: use MAV_FRAME_LOCAL_NED")
            return
        ignore_yaw = msg.type_mask & mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE
        yaw = math.nan if ignore_yaw else msg.yaw
        outcome = self.commander.guided_target(msg.x, msg.y, msg.z, yaw)
        if not outcome.accepted:
            self._statustext(outcome.text)

    def _ack(self, command: int, outcome: Outcome | None, msg) -> None:
        if outcome is None:
            result = mavlink.MAV_RESULT_UNSUPPORTED
        elif outcome.accepted:
            result = mavlink.MAV_RESULT_ACCEPTED
        else:
            result = mavlink.MAV_RESULT_DENIED
        if result != mavlink.MAV_RESULT_ACCEPTED:
            self.counters.refused_commands += 1
        if outcome is not None and outcome.text:  # the reason first, as ArduPilot sends it
            self._statustext(
                outcome.text,
                mavlink.MAV_SEVERITY_INFO if outcome.accepted else mavlink.MAV_SEVERITY_WARNING,
            )
        self.gcs.send(
            mavlink.MAVLink_command_ack_message(
                command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
            )
        )

    def _statustext(self, text: str, severity: int = mavlink.MAV_SEVERITY_WARNING) -> None:
        for msg in statustext(text, severity):
            self.gcs.send(msg)

    def _thruster_events(self) -> None:
        """Report a thruster the controller found failed (and now allocates without), or the
        ones a re-arm gave back. The number counts from 1, as ArduSub numbers motors, and the
        name is the vehicle file's."""
        if self._thrusters_back:
            text = f"Thrusters back in the allocation: {self._thrusters_back}"
            self._thrusters_back = ""
            print(f"autopilot: {text}", file=sys.stderr, flush=True)
            self._statustext(text, mavlink.MAV_SEVERITY_INFO)
        for failure in self.controller.pop_failures():
            names = [t.name for t in self.vehicle.thrusters]
            self._failed_names = tuple(names[i] for i in self.controller.failed_thrusters)
            text = (
                f"thruster {failure.index + 1} ({names[failure.index]}) failed: "
                "allocation without it"
            )
            print(f"autopilot: t={failure.t:.2f} s: {text}", file=sys.stderr, flush=True)
            self._statustext(text, mavlink.MAV_SEVERITY_CRITICAL)

    def _clear_thruster_failures(self) -> None:
        """A re-arm gives failed thrusters another chance, as a restart of the vehicle would;
        the ground station hears of it on the next tick, after the arming's COMMAND_ACK."""
        if self._failed_names:
            self._thrusters_back = ", ".join(self._failed_names)
        self.controller.clear_failures()
        self._failed_names = ()

    def _mission_events(self) -> None:
        for event in self.commander.pop_events():
            if event.kind is EventKind.ITEM_STARTED:
                self.missions.current = event.seq
                self.missions.state = mavlink.MISSION_STATE_ACTIVE
                self.gcs.send(self.missions.mission_current())
            elif event.kind is EventKind.ITEM_REACHED:
                self.gcs.send(mavlink.MAVLink_mission_item_reached_message(event.seq))
            elif event.kind is EventKind.MISSION_FINISHED:
                self.missions.state = mavlink.MISSION_STATE_COMPLETE
                self.gcs.send(self.missions.mission_current())
                surfacing = self.commander.mode is Mode.SURFACE  # MIS_END_ACTION 1
                action = "surfacing (MIS_END_ACTION 1)" if surfacing else "holding position"
                self._statustext(f"{event.text}: {action}", mavlink.MAV_SEVERITY_INFO)
            else:
                self._statustext(event.text, mavlink.MAV_SEVERITY_INFO)

    def _sync_mission_state(self) -> None:
        if self.commander.mode is not Mode.AUTO and self.missions.items:
            self.missions.state = mavlink.MISSION_STATE_NOT_STARTED

    # -- telemetry messages -------------------------------------------------------------------

    def _heartbeat(self) -> mavlink.MAVLink_heartbeat_message:
        c = self.commander
        state = mavlink.MAV_STATE_ACTIVE if c.armed else mavlink.MAV_STATE_STANDBY
        if self.failsafes.nav_latched or self.failsafes.gcs_lost:
            state = mavlink.MAV_STATE_CRITICAL  # a failsafe in force (a failed thruster is not
            # one: the mission flies on without it, STATUSTEXT and the bus say so)
        return mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_SUBMARINE,
            mavlink.MAV_AUTOPILOT_GENERIC,
            base_mode_flags(c.mode, c.armed),
            int(c.mode),
            state,
            3,
        )

    def _telemetry(self, name: str):
        boot_ms = int(self.sim_t * 1000) & 0xFFFFFFFF
        out, ref = self.out, self.commander.last_reference
        if name == "HEARTBEAT":
            return self._heartbeat()
        if name == "SYS_STATUS":
            stats = self.timer.stats()
            load = min(1000, int(1000 * stats.compute_p50 / (self.h * 1e3)))
            fix = SENSORS_OF_THE_FIX if self.failsafes.fix_fresh else 0
            healthy = SENSORS_ALWAYS_HEALTHY | NO_FENCE_BREACH | fix
            return mavlink.MAVLink_sys_status_message(
                SENSORS_PRESENT,
                SENSORS_PRESENT,
                healthy,
                load,
                16000,
                -1,
                -1,
                0,
                self.sim.bad_datagrams + self.gcs.bad_datagrams,
                0,
                0,
                0,
                0,
            )
        if name == "AUTOPILOT_VERSION":
            return mavlink.MAVLink_autopilot_version_message(
                CAPABILITIES, 0x00010000, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, self.sysid
            )
        if name == "GPS_GLOBAL_ORIGIN":
            return mavlink.MAVLink_gps_global_origin_message(
                round(self.origin.lat * 1e7),
                round(self.origin.lon * 1e7),
                0,
                int(self.sim_t * 1e6),  # message times are simulation time (INTERFACES)
            )
        if name == "HOME_POSITION":
            return mavlink.MAVLink_home_position_message(
                round(self.origin.lat * 1e7),
                round(self.origin.lon * 1e7),
                0,
                0.0,
                0.0,
                0.0,
                [1.0, 0.0, 0.0, 0.0],
                0.0,
                0.0,
                0.0,
                int(self.sim_t * 1e6),
            )
        if name == "MISSION_CURRENT":
            return self.missions.mission_current()  # also with no mission: state NO_MISSION
        if out is None:
            return None
        x, y, z, psi = out.position
        vx, vy, vz, r = out.velocity
        if name == "ATTITUDE":
            return mavlink.MAVLink_attitude_message(boot_ms, 0.0, 0.0, psi, 0.0, 0.0, r)
        if name == "LOCAL_POSITION_NED":
            return mavlink.MAVLink_local_position_ned_message(boot_ms, x, y, z, vx, vy, vz)
        if name == "GLOBAL_POSITION_INT":
            geo = self.origin.to_geodetic(x, y, z)
            heading = round(math.degrees(psi) % 360.0 * 100) % 36000
            return mavlink.MAVLink_global_position_int_message(
                boot_ms,
                round(geo.lat * 1e7),
                round(geo.lon * 1e7),
                round(geo.alt * 1e3),
                round(geo.alt * 1e3),
                round(vx * 100),
                round(vy * 100),
                round(vz * 100),
                heading,
            )
        if name == "POSITION_TARGET_LOCAL_NED":
            if ref is None:
                return None
            return mavlink.MAVLink_position_target_local_ned_message(
                boot_ms,
                mavlink.MAV_FRAME_LOCAL_NED,
                0b0000_0100_0000_0000,
                *ref.pos[:3],
                *ref.vel[:3],
                *ref.acc[:3],
                ref.pos[3],
                ref.vel[3],
            )
        return None

    def close(self) -> None:
        signing = self.gcs.mav.signing
        print(
            f"autopilot: {self.timer.stats().line()}; fixes {self.counters.fixes}, bad "
            f"{self.counters.bad_fixes}, resent {self.counters.resent_fixes}, late "
            f"{self.counters.late_samples}, foreign "
            f"{self.counters.foreign}, bad datagrams sim {self.sim.bad_datagrams} gcs "
            f"{self.gcs.bad_datagrams}, refused commands {self.counters.refused_commands}, "
            f"failed messages {self.counters.failed_messages}; "
            f"unsigned or badly signed {signing.reject_count + signing.badsig_count}; "
            f"published {self.publisher.counts_line()}",
            file=sys.stderr,
        )
        self.publisher.flush()
        self.sim.close()
        self.gcs.close()
        self.bus.close()


def _message_name(msgid_param: float) -> str:
    """The name of the message a command's float parameter gives the id of ("" if none)."""
    msgid = whole_number(msgid_param)
    entry = mavlink.mavlink_map.get(msgid) if msgid is not None else None
    return entry.msgname if entry is not None else ""


FTP_NAK, FTP_UNKNOWN_COMMAND = 129, 7


def ftp_refusal(request) -> mavlink.MAVLink_file_transfer_protocol_message:
    """The MAVLink FTP answer of a vehicle without files: a NAK (unknown command) to whatever
    is asked. MAVProxy tries FTP for the parameters at every connect and, unanswered, fell
    back to PARAM_REQUEST_LIST only after ~11 s; a NAK sends it there at once."""
    seq, session, opcode = struct.unpack_from("<HBB", bytes(request.payload[:4]))
    header = struct.pack("<HBBBBBBI", (seq + 1) & 0xFFFF, session, FTP_NAK, 1, opcode, 0, 0, 0)
    payload = header + bytes([FTP_UNKNOWN_COMMAND])
    return mavlink.MAVLink_file_transfer_protocol_message(
        0,
        request.get_srcSystem(),
        request.get_srcComponent(),
        list(payload + bytes(251 - len(payload))),
    )


def _usable_state_dir(path: Path) -> Path:
    """``path``, created if need be, once a file can be written there: a state directory
    that cannot hold the mission is said at start, not at the first upload."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise UserError(f"state directory {path}: {exc.strerror}") from None
    return path


def _default_state_dir(instance: int) -> str:
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(
        os.path.expanduser("~"), ".local", "state"
    )
    return os.path.join(base, "auv-ladrc", f"instance-{instance}")


def build_parser() -> Parser:
    p = Parser(prog="autopilot", description="The AUV autopilot: LADRC loops, a MAVLink vehicle.")
    p.add_argument(
        "--udp",
        nargs="?",
        const="127.0.0.1:4560",
        default="127.0.0.1:4560",
        metavar="HOST:PORT",
        help="the simulator link (default 127.0.0.1:4560)",
    )
    p.add_argument(
        "--gcs",
        default=None,
        metavar="URL",
        help="ground-station link (default udpout:127.0.0.1:14550)",
    )
    p.add_argument("--rate", type=float, default=CONTROL_RATE_HZ, help="control rate, Hz")
    p.add_argument("--controller", choices=("ladrc", "pid"), default="ladrc")
    p.add_argument("--vehicle", default="auv", help="vehicle file (thruster layout, b0)")
    p.add_argument(
        "--origin",
        default=f"{DEFAULT_LAT},{DEFAULT_LON}",
        metavar="LAT,LON",
        help=f"geodetic origin of the local frame (default {DEFAULT_LAT},"
        f"{DEFAULT_LON}, Monterey Bay)",
    )
    p.add_argument("--signing-key", metavar="KEYFILE", help="MAVLink 2 signing key file")
    p.add_argument("--instance", type=int, default=0, help="offset ports by 10*N, sysid by N")
    p.add_argument("--state-dir", help="where parameters and the mission are kept")
    add_bus_arguments(p)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def body() -> int:
        if args.instance < 0:
            raise UserError("--instance must be 0 or more")
        if not (math.isfinite(args.rate) and 1.0 <= args.rate <= 2000.0):
            raise UserError(f"--rate must be between 1 and 2000 Hz, got {args.rate:g}")
        try:
            host, port = parse_host_port(args.udp)
            if args.udp == "127.0.0.1:4560":
                port += 10 * args.instance
            args.udp = (host, port)
            args.gcs = parse_url(args.gcs or f"udpout:127.0.0.1:{14550 + 10 * args.instance}")
            args.origin = parse_origin(args.origin)
        except (LinkError, ValueError) as exc:
            raise UserError(str(exc)) from None
        if args.signing_key:
            args.signing_key = load_signing_key(args.signing_key)
        args.state_dir = args.state_dir or _default_state_dir(args.instance)
        try:
            autopilot = Autopilot(args)
        except LinkError as exc:
            raise UserError(str(exc)) from None
        raise_stop_on_signals()
        print(
            f"autopilot: system {autopilot.sysid}, simulator {host}:{port}, gcs {args.gcs}, "
            f"{args.controller} at {args.rate:g} Hz",
            file=sys.stderr,
            flush=True,
        )
        try:
            freeze_startup_objects()
            autopilot.stop_signal.install()
            autopilot.run()
        finally:
            autopilot.close()
        return 0

    return run_main("autopilot", body)


if __name__ == "__main__":
    sys.exit(main())
