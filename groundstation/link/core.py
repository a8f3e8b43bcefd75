"""The link core every feature of the ground station's link shares: find the vehicle, keep
the GCS HEARTBEAT going, and the exchange that resends on silence.

Every exchange resends on silence (commands with ``confirmation`` incremented), so a lossy
link costs time, not the operation; what cannot be done ends in a UserError that says why.
The features (missions, commands, parameters, status) are classes over this core, one module
each, as MAVProxy's modules share its state; ``groundstation.link.VehicleLink`` has them all.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Self, TypeVar

os.environ.setdefault("MAVLINK20", "1")  # mavutil picks the wire protocol from this

from pymavlink import mavutil  # noqa: E402 - needs MAVLINK20 set first
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from auvlink.cli import UserError  # noqa: E402
from auvlink.mavlink.identity import home_is_item_zero  # noqa: E402
from auvlink.mavlink.statustext import TextAssembler  # noqa: E402

DEFAULT_URL = "udpin:127.0.0.1:14550"
HEARTBEAT_WAIT_S = 5.0
"""How long to listen for the vehicle's HEARTBEAT before giving up."""
GCS_HEARTBEAT_S = 1.0
SOURCE_SYSTEM = 255
SOURCE_COMPONENT = mavlink.MAV_COMP_ID_MISSIONPLANNER

T = TypeVar("T")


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


class LinkCore:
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

    def close(self) -> None:
        """Close the socket."""
        self._conn.close()

    def __enter__(self) -> Self:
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

    def _recv_or_retry(
        self, deadline: float, tries: int, failure: Callable[[int], str]
    ) -> tuple[mavlink.MAVLink_message | None, int]:
        """For a transfer the vehicle drives: its next message and ``tries`` as they were, or
        None and the number of the next try after a silence (the caller resends), or
        UserError(``failure(tries)`` and a hint) once the last try has gone unanswered."""
        msg = self._recv(deadline)
        if msg is not None:
            return msg, tries
        if tries >= self.timing.attempts:
            raise UserError(f"{failure(tries)}{self._hint()}")
        return None, tries + 1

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
