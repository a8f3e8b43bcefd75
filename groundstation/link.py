"""The ground station's side of the link: find the vehicle, then missions, commands, parameters.

Every exchange resends on silence (commands with ``confirmation`` incremented), so a lossy
link costs time, not the operation; what cannot be done ends in a UserError that says why.
The pieces a ``run`` command needs are here: ``upload_mission``, ``arm``, ``start_mission``
and ``follow_mission``, which yields the progress the vehicle reports until the last item.

The vehicle's HEARTBEAT says whose mission convention it keeps: an ArduPilot vehicle
(``MAV_AUTOPILOT_ARDUPILOTMEGA``) has home in item 0, which ``upload_file`` then adds to a
mission file that has none (a .plan, a generated mission); a generic one flies item 0. Every
seq here, sent or reported, is the MAVLink seq.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from typing import TypeVar

os.environ.setdefault("MAVLINK20", "1")  # mavutil picks the wire protocol from this

from pymavlink import mavutil  # noqa: E402 - needs MAVLINK20 set first
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from auvlink.cli import UserError  # noqa: E402
from auvlink.mavlink.identity import home_is_item_zero  # noqa: E402
from auvlink.mavlink.mission_items import MISSION, item_from_message, item_to_message, result_name
from auvlink.mavlink.modes import UnknownMode, mode_name, mode_number  # noqa: E402
from auvlink.mavlink.signing import load_signing_key  # noqa: E402
from auvlink.mavlink.statustext import NAV_FAILSAFE_TEXT, TextAssembler  # noqa: E402
from auvlink.mavlink.values import FORCE_ARM_DISARM, float32  # noqa: E402
from auvlink.records import RawMissionItem  # noqa: E402
from groundstation.missionfile import MissionFile, Position  # noqa: E402

DEFAULT_URL = "udpin:127.0.0.1:14550"
HEARTBEAT_WAIT_S = 5.0
"""How long to listen for the vehicle's HEARTBEAT before giving up."""
GCS_HEARTBEAT_S = 1.0
SOURCE_SYSTEM = 255
SOURCE_COMPONENT = mavlink.MAV_COMP_ID_MISSIONPLANNER

T = TypeVar("T")


_FAILSAFE_STATES = (mavlink.MAV_STATE_CRITICAL, mavlink.MAV_STATE_EMERGENCY)


@dataclass(frozen=True)
class Timing:
    """How patient the client is; the defaults suit a loopback or radio link."""

    answer_timeout: float = 0.5
    """Resend a request (command, parameter, download step) after this long without answer."""
    attempts: int = 10
    """Tries of one request, without progress, before the operation fails: at 20 % loss each
    way one try fails 36 % of the time, ten in a row 0.004 %."""
    item_timeout: float = 0.25
    """Download: re-request an item after this long (the mission protocol's item timeout)."""
    upload_silence: float = 1.0
    """Upload: resend the count (or the last item) after this long without a request or ACK."""
    param_list_idle: float = 0.7
    """Parameter list: ask for the missing ones after this long without a new PARAM_VALUE."""


@dataclass(frozen=True)
class ParamValue:
    """One parameter as the vehicle reported it."""

    name: str
    value: float
    type: int
    index: int
    count: int


@dataclass(frozen=True)
class StatusReport:
    """What ``status`` prints; fields the vehicle did not send in time are None."""

    mode: str
    custom_mode: int
    armed: bool
    mission_seq: int | None = None
    mission_total: int | None = None
    mission_state: int | None = None
    position: tuple[float, float, float] | None = None
    yaw_deg: float | None = None
    latlon: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class FlightUpdate:
    """Progress of a flown mission: ``kind`` is current, reached, mode, text or failsafe."""

    kind: str
    seq: int = -1
    total: int = 0
    text: str = ""
    holds: bool = False
    """A failsafe that holds the vehicle where it is until an operator acts (the navigation
    failsafe); the others fly on or change the mode, which a mode update says."""


def _enum_name(enum: str, value: int) -> str:
    entry = mavlink.enums[enum].get(value)
    return entry.name if entry is not None else f"{enum} {value}"


class VehicleLink:
    """A connection to one vehicle, opened once its HEARTBEAT is heard."""

    def __init__(
        self,
        url: str = DEFAULT_URL,
        signing_key: bytes | None = None,
        *,
        wait: float = HEARTBEAT_WAIT_S,
        timing: Timing | None = None,
    ) -> None:
        self.url = url
        self.timing = timing or Timing()
        try:
            self._conn = mavutil.mavlink_connection(
                url,
                source_system=SOURCE_SYSTEM,
                source_component=SOURCE_COMPONENT,
                dialect="common",
            )
        except Exception as exc:  # mavutil raises whatever its transport raises
            raise UserError(f"cannot open {url}: {exc}") from None
        if signing_key is not None:
            self._conn.setup_signing(signing_key, sign_outgoing=True)
        self._signing = signing_key is not None
        self._target: tuple[int, int] | None = None
        self._heartbeat: mavlink.MAVLink_message | None = None
        self._bad_signatures = 0
        self._vehicle_signs = False
        self._next_heartbeat = 0.0
        self._texts: list[str] = []
        self._assembler = TextAssembler()
        try:
            self._find_vehicle(wait)
        except BaseException:
            self.close()
            raise

    # --- plumbing ---------------------------------------------------------------------------

    def close(self) -> None:
        """Close the socket."""
        self._conn.close()

    def __enter__(self) -> VehicleLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def target(self) -> tuple[int, int]:
        """System and component id of the vehicle."""
        assert self._target is not None
        return self._target

    @property
    def home_first(self) -> bool:
        """The vehicle keeps ArduPilot's mission convention: item 0 is home, not flown."""
        assert self._heartbeat is not None
        return home_is_item_zero(self._heartbeat.autopilot)

    def _find_vehicle(self, wait: float) -> None:
        deadline = time.monotonic() + wait
        while (msg := self._recv(deadline)) is not None:
            if (
                msg.get_type() == "HEARTBEAT"
                and msg.type != mavlink.MAV_TYPE_GCS
                and msg.autopilot != mavlink.MAV_AUTOPILOT_INVALID
            ):
                self._target = (msg.get_srcSystem(), msg.get_srcComponent())
                self._heartbeat = msg
                return
        detail = ""
        if self._bad_signatures:
            detail = (
                f": {self._bad_signatures} messages had a bad or missing signature "
                "(check --signing-key)"
            )
        raise UserError(f"no vehicle heard on {self.url} within {wait:g} s{detail}")

    def _hint(self) -> str:
        if self._vehicle_signs and not self._signing:
            return " (the vehicle signs its messages: pass --signing-key)"
        if self._bad_signatures:
            return " (messages with a bad signature were dropped: check --signing-key)"
        return ""

    def _send(self, msg: mavlink.MAVLink_message) -> None:
        self._conn.mav.send(msg)

    def _recv(self, deadline: float) -> mavlink.MAVLink_message | None:
        """The next message from the vehicle (any, before it is found) for us, or None.

        None once ``deadline`` has passed, even while telemetry keeps arriving.
        """
        while True:
            now = time.monotonic()
            if now >= deadline:
                return None
            if now >= self._next_heartbeat:
                self._next_heartbeat = now + GCS_HEARTBEAT_S
                self._conn.mav.heartbeat_send(
                    mavlink.MAV_TYPE_GCS,
                    mavlink.MAV_AUTOPILOT_INVALID,
                    0,
                    0,
                    mavlink.MAV_STATE_ACTIVE,
                )
            msg = self._conn.recv_msg()
            if msg is None:
                self._conn.select(min(deadline - now, 0.05))
                continue
            if msg.get_type() == "BAD_DATA":
                if "signature" in str(getattr(msg, "reason", "")):
                    self._bad_signatures += 1
                continue
            if self._target is not None and (
                (msg.get_srcSystem(), msg.get_srcComponent()) != self._target
            ):
                continue
            if getattr(msg, "target_system", 0) not in (0, SOURCE_SYSTEM):
                continue
            if msg._header.incompat_flags & mavlink.MAVLINK_IFLAG_SIGNED:
                self._vehicle_signs = True
            if msg.get_type() == "STATUSTEXT":
                self._collect_text(msg)
            elif msg.get_type() == "HEARTBEAT" and self._target is not None:
                self._heartbeat = msg
            return msg

    def _collect_text(self, msg: mavlink.MAVLink_message) -> None:
        text = self._assembler.add(msg)
        if text is not None:
            self._texts.append(text)

    def _texts_since(self, mark: int, word: str = "") -> list[str]:
        """STATUSTEXTs received since ``mark`` (a length of ``_texts``) that mention ``word``."""
        return [t for t in self._texts[mark:] if word in t]

    def _exchange(
        self,
        make: Callable[[int], mavlink.MAVLink_message],
        accept: Callable[[mavlink.MAVLink_message], T | None],
        what: str,
        timeout: float | None = None,
    ) -> T:
        """Send ``make(attempt)`` until ``accept`` returns an answer (it may raise UserError)."""
        attempts = self.timing.attempts
        timeout = self.timing.answer_timeout if timeout is None else timeout
        for attempt in range(attempts):
            self._send(make(attempt))
            deadline = time.monotonic() + timeout
            while (msg := self._recv(deadline)) is not None:
                answer = accept(msg)
                if answer is not None:
                    return answer
        raise UserError(f"{what}: no answer from the vehicle after {attempts} tries{self._hint()}")

    # --- missions ---------------------------------------------------------------------------

    def upload_mission(self, items: Sequence[RawMissionItem]) -> None:
        """Upload ``items`` (renumbered 0..n-1); a refusal names the MAV_MISSION_* code and item.

        The vehicle drives the transfer with its requests; on silence this resends the count
        (or the last item, whose ACK may have been lost), and starts over if the vehicle gave up.
        """
        items = [replace(item, seq=i) for i, item in enumerate(items)]
        n = len(items)
        ts, tc = self.target
        count = mavlink.MAVLink_mission_count_message(ts, tc, n, MISSION)
        mark = len(self._texts)
        sent: set[int] = set()
        last_as_int = True
        tries = 1
        self._send(count)
        deadline = time.monotonic() + self.timing.upload_silence
        while True:
            msg = self._recv(deadline)
            if msg is None:
                if tries >= self.timing.attempts:
                    raise UserError(
                        f"mission upload: no answer from the vehicle after {tries} tries"
                        f" ({len(sent)} of {n} items sent){self._hint()}"
                    )
                tries += 1
                if n and n - 1 in sent:
                    self._send(item_to_message(items[-1], ts, tc, as_int=last_as_int))
                else:
                    self._send(count)
                deadline = time.monotonic() + self.timing.upload_silence
                continue
            kind = msg.get_type()
            if getattr(msg, "mission_type", None) != MISSION:
                continue
            if kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST") and 0 <= msg.seq < n:
                last_as_int = kind == "MISSION_REQUEST_INT"
                self._send(item_to_message(items[msg.seq], ts, tc, as_int=last_as_int))
                sent.add(msg.seq)
                tries = 1
                deadline = time.monotonic() + self.timing.upload_silence
            elif kind == "MISSION_ACK":
                if msg.type == mavlink.MAV_MISSION_ACCEPTED:
                    if n == 0 or n - 1 in sent:
                        return
                elif (
                    msg.type == mavlink.MAV_MISSION_OPERATION_CANCELLED
                    and tries < self.timing.attempts
                ):
                    tries += 1  # the vehicle timed out waiting for an item: start over
                    sent.clear()
                    self._send(count)
                    deadline = time.monotonic() + self.timing.upload_silence
                else:
                    texts = self._texts_since(mark)
                    detail = f": {texts[-1]}" if texts else ""
                    raise UserError(
                        f"vehicle refused the mission with {result_name(msg.type)}{detail}"
                    )

    def upload_file(self, mission: MissionFile) -> list[RawMissionItem]:
        """Upload a mission file as the vehicle's convention wants it (see ``MissionFile``):
        home added in item 0 for an ArduPilot vehicle if the file has none. The items sent."""
        items = mission.for_vehicle(self.home_first, self.home_position)
        self.upload_mission(items)
        return items

    def home_position(self) -> Position:
        """The vehicle's home (latitude, longitude, altitude), asked by REQUEST_MESSAGE."""
        ts, tc = self.target

        def home_of(msg: mavlink.MAVLink_message) -> Position | None:
            if msg.get_type() == "HOME_POSITION":
                return msg.latitude / 1e7, msg.longitude / 1e7, msg.altitude / 1e3
            return None

        return self._exchange(
            lambda attempt: mavlink.MAVLink_command_long_message(
                ts,
                tc,
                mavlink.MAV_CMD_REQUEST_MESSAGE,
                min(attempt, 255),
                mavlink.MAVLINK_MSG_ID_HOME_POSITION,
                0,
                0,
                0,
                0,
                0,
                0,
            ),
            home_of,
            "home position",
        )

    def download_mission(self) -> list[RawMissionItem]:
        """The vehicle's mission, item by item (MISSION_REQUEST_INT), then the final ACK."""
        ts, tc = self.target

        def count_of(msg: mavlink.MAVLink_message) -> int | None:
            if msg.get_type() == "MISSION_COUNT" and msg.mission_type == MISSION:
                return msg.count
            return None

        count = self._exchange(
            lambda _: mavlink.MAVLink_mission_request_list_message(ts, tc, MISSION),
            count_of,
            "mission download",
            self.timing.item_timeout,
        )
        items = []
        for seq in range(count):

            def item_of(msg: mavlink.MAVLink_message, seq: int = seq) -> RawMissionItem | None:
                kind = msg.get_type()
                if getattr(msg, "mission_type", None) != MISSION:
                    return None
                if kind in ("MISSION_ITEM_INT", "MISSION_ITEM") and msg.seq == seq:
                    return item_from_message(msg)
                if kind == "MISSION_ACK" and msg.type != mavlink.MAV_MISSION_ACCEPTED:
                    raise UserError(
                        f"mission download failed at item {seq}: {result_name(msg.type)}"
                    )
                return None

            items.append(
                self._exchange(
                    lambda _, seq=seq: mavlink.MAVLink_mission_request_int_message(
                        ts, tc, seq, MISSION
                    ),
                    item_of,
                    f"mission download (item {seq} of {count})",
                    self.timing.item_timeout,
                )
            )
        self._send(
            mavlink.MAVLink_mission_ack_message(ts, tc, mavlink.MAV_MISSION_ACCEPTED, MISSION)
        )
        return items

    def clear_mission(self) -> None:
        """Remove the vehicle's mission."""
        ts, tc = self.target

        def cleared(msg: mavlink.MAVLink_message) -> bool | None:
            if msg.get_type() != "MISSION_ACK" or msg.mission_type != MISSION:
                return None
            if msg.type == mavlink.MAV_MISSION_ACCEPTED:
                return True
            raise UserError(f"vehicle refused to clear the mission: {result_name(msg.type)}")

        self._exchange(
            lambda _: mavlink.MAVLink_mission_clear_all_message(ts, tc, MISSION),
            cleared,
            "mission clear",
        )

    def follow_mission(self, total: int, idle_timeout: float = 10.0) -> Iterator[FlightUpdate]:
        """Yield progress until the last item is reached or MISSION_CURRENT says complete.

        Mode/armed changes, STATUSTEXTs and failsafes are yielded too, so a caller can stop:
        entering one (HEARTBEAT system_status CRITICAL or EMERGENCY), and the navigation
        failsafe whenever it trips (``holds``: the vehicle will not go on by itself, though its
        mode stays); UserError if the vehicle is silent for ``idle_timeout``.
        """
        current: int | None = None
        state: tuple[int, bool] | None = None
        failsafe = False
        texts_seen = len(self._texts)
        while True:
            msg = self._recv(time.monotonic() + idle_timeout)
            if msg is None:
                raise UserError(f"nothing heard from the vehicle for {idle_timeout:g} s")
            kind = msg.get_type()
            if kind == "MISSION_CURRENT":
                if msg.seq != current:
                    current = msg.seq
                    yield FlightUpdate("current", msg.seq, msg.total)
                if msg.mission_state == mavlink.MISSION_STATE_COMPLETE:
                    return
            elif kind == "MISSION_ITEM_REACHED":
                yield FlightUpdate("reached", msg.seq, total)
                if msg.seq >= total - 1:
                    return
            elif kind == "HEARTBEAT":
                armed = bool(msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
                if (msg.custom_mode, armed) != state:
                    state = (msg.custom_mode, armed)
                    text = f"{mode_name(msg.custom_mode)}, {'armed' if armed else 'disarmed'}"
                    yield FlightUpdate("mode", text=text)
                in_failsafe = msg.system_status in _FAILSAFE_STATES
                if in_failsafe and not failsafe:
                    said = [t for t in self._texts[-5:] if t.lower().startswith("failsafe")]
                    said += self._texts[-1:]
                    reason = "; ".join(dict.fromkeys(said)) or "no message"
                    holds = any(t.startswith(NAV_FAILSAFE_TEXT) for t in said)
                    text = f"vehicle in failsafe ({reason})"
                    yield FlightUpdate("failsafe", text=text, holds=holds)
                failsafe = in_failsafe
            while texts_seen < len(self._texts):
                text = self._texts[texts_seen]
                texts_seen += 1
                yield FlightUpdate("text", text=text)
                if failsafe and text.startswith(NAV_FAILSAFE_TEXT):  # under another failsafe
                    yield FlightUpdate("failsafe", text=f"vehicle in failsafe ({text})", holds=True)

    # --- commands ---------------------------------------------------------------------------

    def command(self, command: int, *params: float) -> None:
        """COMMAND_LONG until COMMAND_ACK; resends carry confirmation 1, 2, ...

        A refusal is a UserError with the MAV_RESULT and the vehicle's latest STATUSTEXT.
        """
        if len(params) > 7:
            raise ValueError("COMMAND_LONG has 7 parameters")
        p = [float(v) for v in params] + [0.0] * (7 - len(params))
        ts, tc = self.target
        name = _enum_name("MAV_CMD", command)
        mark = len(self._texts)

        def acked(msg: mavlink.MAVLink_message) -> bool | None:
            if msg.get_type() != "COMMAND_ACK" or msg.command != command:
                return None
            if msg.result == mavlink.MAV_RESULT_ACCEPTED:
                return True
            if msg.result == mavlink.MAV_RESULT_IN_PROGRESS:
                return None
            texts = self._texts_since(mark)
            detail = f": {texts[-1]}" if texts else ""
            raise UserError(
                f"vehicle refused {name} with {_enum_name('MAV_RESULT', msg.result)}{detail}"
            )

        self._exchange(
            lambda attempt: mavlink.MAVLink_command_long_message(
                ts, tc, command, min(attempt, 255), *p
            ),
            acked,
            name,
        )

    def set_mode(self, mode: str | int) -> int:
        """Switch mode by ArduSub name (MANUAL, POSHOLD, AUTO, GUIDED, SURFACE) or number."""
        try:
            number = mode_number(mode) if isinstance(mode, str) else int(mode)
        except UnknownMode as exc:
            raise UserError(str(exc)) from None
        self.command(mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, number)
        return number

    def arm(self, force: bool = False) -> None:
        """Arm the thrusters."""
        self.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1, FORCE_ARM_DISARM if force else 0)

    def disarm(self, force: bool = False) -> None:
        """Disarm the thrusters."""
        self.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, FORCE_ARM_DISARM if force else 0)

    def start_mission(self) -> None:
        """MAV_CMD_MISSION_START: AUTO from item 0."""
        self.command(mavlink.MAV_CMD_MISSION_START, 0, 0)

    def status(self, wait: float = 1.5) -> StatusReport:
        """Mode and armed state from the HEARTBEAT, plus what the telemetry streams give."""
        wanted = {"MISSION_CURRENT", "LOCAL_POSITION_NED", "ATTITUDE", "GLOBAL_POSITION_INT"}
        latest: dict[str, mavlink.MAVLink_message] = {}
        deadline = time.monotonic() + wait
        while not wanted <= latest.keys() and (msg := self._recv(deadline)) is not None:
            latest[msg.get_type()] = msg
        hb = self._heartbeat
        assert hb is not None
        mc = latest.get("MISSION_CURRENT")
        pos = latest.get("LOCAL_POSITION_NED")
        att = latest.get("ATTITUDE")
        gpi = latest.get("GLOBAL_POSITION_INT")
        return StatusReport(
            mode=mode_name(hb.custom_mode),
            custom_mode=hb.custom_mode,
            armed=bool(hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED),
            mission_seq=mc.seq if mc else None,
            mission_total=mc.total if mc else None,
            mission_state=mc.mission_state if mc else None,
            position=(pos.x, pos.y, pos.z) if pos else None,
            yaw_deg=math.degrees(att.yaw) if att else None,
            latlon=(gpi.lat / 1e7, gpi.lon / 1e7, gpi.alt / 1e3) if gpi else None,
        )

    # --- parameters -------------------------------------------------------------------------

    def param_get(self, name: str) -> ParamValue:
        """One parameter by name."""
        _check_param_name(name)
        ts, tc = self.target
        unknown = f"Unknown parameter {name}"

        def value_of(msg: mavlink.MAVLink_message) -> ParamValue | None:
            if msg.get_type() == "PARAM_VALUE" and msg.param_id == name:
                return _param_value(msg)
            if msg.get_type() == "STATUSTEXT" and self._texts and self._texts[-1] == unknown:
                raise UserError(f"the vehicle has no parameter {name}")
            return None

        return self._exchange(
            lambda _: mavlink.MAVLink_param_request_read_message(ts, tc, name.encode(), -1),
            value_of,
            f"parameter {name}",
        )

    def param_set(self, name: str, value: float) -> ParamValue:
        """Set a parameter (its type read first); UserError with the reason if refused."""
        old = self.param_get(name)
        ts, tc = self.target
        mark = len(self._texts)

        def value_of(msg: mavlink.MAVLink_message) -> ParamValue | None:
            if msg.get_type() == "PARAM_VALUE" and msg.param_id == name:
                return _param_value(msg)
            return None

        new = self._exchange(
            lambda _: mavlink.MAVLink_param_set_message(
                ts, tc, name.encode(), float(value), old.type
            ),
            value_of,
            f"setting {name}",
        )
        if new.value != float32(float(value)):  # NaN is never equal: refused
            reasons = self._texts_since(mark, name)
            why = f": {reasons[-1]}" if reasons else ""
            raise UserError(f"vehicle refused {name} = {value:g} and kept {new.value:g}{why}")
        return new

    def param_list(self) -> list[ParamValue]:
        """Every parameter: PARAM_REQUEST_LIST, then missing ones re-read by index."""
        ts, tc = self.target
        got: dict[int, ParamValue] = {}
        total: int | None = None
        tries = 1
        self._send(mavlink.MAVLink_param_request_list_message(ts, tc))
        deadline = time.monotonic() + self.timing.param_list_idle
        while total is None or len(got) < total:
            msg = self._recv(deadline)
            if msg is None:
                if tries >= self.timing.attempts:
                    raise UserError(
                        f"parameter list: got {len(got)} of {total if total else '?'} "
                        f"after {tries} tries{self._hint()}"
                    )
                tries += 1
                if total is None:
                    self._send(mavlink.MAVLink_param_request_list_message(ts, tc))
                else:
                    for index in sorted(set(range(total)) - got.keys()):
                        self._send(mavlink.MAVLink_param_request_read_message(ts, tc, b"", index))
                deadline = time.monotonic() + self.timing.param_list_idle
                continue
            if msg.get_type() == "PARAM_VALUE" and msg.param_index < msg.param_count:
                total = msg.param_count
                if msg.param_index not in got:
                    got[msg.param_index] = _param_value(msg)
                    tries = 1
                    deadline = time.monotonic() + self.timing.param_list_idle
        return [got[i] for i in range(total)]


def _check_param_name(name: str) -> None:
    if not 0 < len(name) <= 16 or not name.isascii():
        raise UserError(f"parameter name {name!r}: 1 to 16 ASCII characters")


def _param_value(msg: mavlink.MAVLink_message) -> ParamValue:
    value = msg.param_value
    if msg.param_type != mavlink.MAV_PARAM_TYPE_REAL32 and math.isfinite(value):
        value = int(value)
    return ParamValue(msg.param_id, value, msg.param_type, msg.param_index, msg.param_count)


def add_link_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of every subcommand that talks to the vehicle."""
    parser.add_argument(
        "--wait",
        type=float,
        default=HEARTBEAT_WAIT_S,
        metavar="S",
        help=f"seconds to wait for the vehicle's HEARTBEAT (default {HEARTBEAT_WAIT_S:g})",
    )


def open_link(args: argparse.Namespace) -> VehicleLink:
    """The link the top-level --connect and --signing-key ask for."""
    key = load_signing_key(args.signing_key) if getattr(args, "signing_key", None) else None
    return VehicleLink(
        getattr(args, "connect", DEFAULT_URL), key, wait=getattr(args, "wait", HEARTBEAT_WAIT_S)
    )
