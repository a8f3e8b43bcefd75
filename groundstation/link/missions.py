"""Missions over the link: upload, download, clear, and following a flown mission.

The vehicle's HEARTBEAT says whose mission convention it keeps: an ArduPilot vehicle
(``MAV_AUTOPILOT_ARDUPILOTMEGA``) has home in item 0, which ``upload_file`` then adds to a
mission file that has none (a .plan, a generated mission); a generic one flies item 0. Every
seq here, sent or reported, is the MAVLink seq.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace

from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from auvlink.mavlink.mission_items import MISSION, item_from_message, item_to_message, result_name
from auvlink.mavlink.modes import mode_name
from auvlink.mavlink.statustext import NAV_FAILSAFE_TEXT
from auvlink.records import RawMissionItem
from groundstation.link.core import LinkCore
from groundstation.missionfile import MissionFile, Position

_FAILSAFE_STATES = (mavlink.MAV_STATE_CRITICAL, mavlink.MAV_STATE_EMERGENCY)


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


class Missions(LinkCore):
    """The mission protocol (MISSION_COUNT/REQUEST_INT/ITEM_INT/ACK) and mission progress."""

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
            msg, tries = self._recv_or_retry(
                deadline,
                tries,
                lambda t: (
                    f"mission upload: no answer from the vehicle after {t} tries"
                    f" ({len(sent)} of {n} items sent)"
                ),
            )
            if msg is None:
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
