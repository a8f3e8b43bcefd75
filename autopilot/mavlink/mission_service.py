"""The vehicle side of the MAVLink mission protocol: upload, download, clear, set current.

Pure: ``handle(msg, now)`` takes a decoded pymavlink message and the time, ``tick(now)`` runs
the timers, and both return the messages to send. No sockets and no clock inside, so the
autopilot drives it from its loop and the tests drive it over any link they like.

Upload: MISSION_COUNT -> MISSION_REQUEST_INT(seq) ... MISSION_ITEM_INT (or the float
MISSION_ITEM) ... -> MISSION_ACK. With ``request_int`` False (the ArduPilot identity) the
vehicle asks with MISSION_REQUEST, as ArduPilot's MissionItemProtocol::queued_request_send
does, and takes MISSION_ITEM or MISSION_ITEM_INT back: DroneKit's ``commands.upload()``
answers MISSION_REQUEST only. The vehicle always asks for the lowest missing item, re-asks
after ``ITEM_TIMEOUT_S`` up to ``ITEM_RETRIES`` times (1.5 s of silence in all), ignores
duplicates, and keeps early (out-of-order) items. Only the item asked for restarts that timer,
and an item beyond the count is MAV_MISSION_INVALID_SEQUENCE: a sender cannot keep an upload
(and with it every other ground station's upload, DENIED meanwhile) alive for ever. The stored
mission is replaced only when every item has arrived and the validator accepts the whole list;
otherwise the old one stays. Another ground station cannot end an upload: its MISSION_CLEAR_ALL
is DENIED meanwhile, as ArduPilot's MissionItemProtocol refuses a clear while it receives
(ArduPilot answers MAV_MISSION_ERROR, to the uploader's own clear too; here the uploader may
still clear, which ends its upload).

A MISSION_ITEM (or _INT) with ``current`` = 2 is no part of an upload: it is ArduPilot's guided
"go here" (DroneKit's ``simple_goto``), handed to ``on_guided`` and answered with MISSION_ACK,
ACCEPTED or the code ``on_guided`` gives, as GCS_MAVLINK::handle_mission_item answers it.

Under ArduPilot's convention (``home`` given) item 0 is home: stored as uploaded, but a
download of item 0 gets the vehicle's home as it is now, and can be read even without a
mission, as MissionItemProtocol_Waypoints::get_item answers it.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.mission_items import MISSION, item_from_message, item_to_message
from auvlink.mavlink.statustext import statustext
from auvlink.records import RawMissionItem

log = logging.getLogger(__name__)

ITEM_TIMEOUT_S = 0.25
"""Re-request an item not received within this time (MAVLink mission protocol default)."""
ITEM_RETRIES = 5
"""Re-requests of one item before the upload is abandoned: 0.25 s x (1 + 5) = 1.5 s."""
MAX_ITEMS = 1000
"""Larger uploads are refused with MAV_MISSION_NO_SPACE."""

GUIDED_REQUEST = 2
"""MISSION_ITEM.current that makes the item a guided go-to (ArduPilot's convention)."""

GuidedRequest = Callable[[RawMissionItem], tuple[int, str]]
"""Flies one guided item: the MAV_MISSION_* result and a text saying why it was refused."""

Validator = Callable[[list[RawMissionItem]], None]
"""Checks a whole uploaded mission; raises to refuse it, with ``code`` (the MAV_MISSION_*
result) and ``seq`` (the item at fault) when it can say which (the core's MissionError)."""


@dataclass
class _Upload:
    partner: tuple[int, int]
    count: int
    requested: int = 0
    sent_at: float = 0.0
    retries: int = 0
    use_int: bool = True
    items: dict[int, RawMissionItem] = field(default_factory=dict)

    def lowest_missing(self) -> int:
        return next(seq for seq in range(self.count) if seq not in self.items)


@dataclass(frozen=True)
class _Finished:
    """The last completed upload, so a repeated last item (its ACK was lost) is re-acked."""

    partner: tuple[int, int]
    count: int
    result: int


def _partner(msg: mavlink.MAVLink_message) -> tuple[int, int]:
    return msg.get_srcSystem(), msg.get_srcComponent()


class MissionService:
    """The stored mission and the protocol around it.

    The mission executor reads ``items`` and keeps ``current``, ``state`` (MISSION_STATE_*) and
    ``mission_mode`` up to date so that ``mission_current()`` reports them; ``on_change`` is
    called with the new items after an accepted upload or a clear, ``on_set_current`` with the
    new seq (and whether to clear the jump counts) after MISSION_SET_CURRENT and
    DO_SET_MISSION_CURRENT. ``home`` gives item 0 for downloads (ArduPilot's convention).
    """

    def __init__(
        self,
        validate: Validator,
        *,
        system_id: int = 1,
        component_id: int = 1,
        on_change: Callable[[tuple[RawMissionItem, ...]], None] | None = None,
        on_set_current: Callable[[int, bool], None] | None = None,
        home: Callable[[], RawMissionItem] | None = None,
        item_timeout: float = ITEM_TIMEOUT_S,
        retries: int = ITEM_RETRIES,
        max_items: int = MAX_ITEMS,
        warn: Callable[[str], None] = log.warning,
        request_int: bool = True,
    ) -> None:
        self.validate = validate
        self.system_id = system_id
        self.component_id = component_id
        self.on_change = on_change
        self.on_set_current = on_set_current
        self.home = home
        self.item_timeout = item_timeout
        self.retries = retries
        self.max_items = max_items
        self.warn = warn
        """Where the service's warnings go (the autopilot's shared warning lines)."""
        self.on_guided: GuidedRequest | None = None
        """Flies a MISSION_ITEM with current = 2 (None: such items are refused)."""
        self.request_int = request_int
        """Ask for items with MISSION_REQUEST_INT (answering a float MISSION_ITEM in kind);
        False: always MISSION_REQUEST, as ArduPilot asks."""
        self._items: tuple[RawMissionItem, ...] = ()
        self.current = 0
        self.state = mavlink.MISSION_STATE_NO_MISSION
        self.mission_mode = 0
        self._upload: _Upload | None = None
        self._finished: _Finished | None = None
        self._handlers: dict[str, Callable[[mavlink.MAVLink_message, float], list]] = {
            "MISSION_COUNT": self._on_count,
            "MISSION_ITEM_INT": self._on_item,
            "MISSION_ITEM": self._on_item,
            "MISSION_REQUEST_LIST": self._on_request_list,
            "MISSION_REQUEST_INT": self._on_request,
            "MISSION_REQUEST": self._on_request,
            "MISSION_CLEAR_ALL": self._on_clear,
            "MISSION_SET_CURRENT": self._on_set_current,
            "MISSION_ACK": self._on_ack,
        }

    @property
    def messages(self) -> frozenset[str]:
        """The message types this service answers."""
        return frozenset(self._handlers)

    @property
    def items(self) -> tuple[RawMissionItem, ...]:
        """The stored (accepted) mission."""
        return self._items

    @property
    def uploading(self) -> bool:
        """True while an upload is in progress."""
        return self._upload is not None

    def handle(self, msg: mavlink.MAVLink_message, now: float) -> list[mavlink.MAVLink_message]:
        """Answer one received message; messages for another system/component are ignored."""
        handler = self._handlers.get(msg.get_type())
        if handler is None or not self._for_us(msg):
            return []
        return handler(msg, now)

    def tick(self, now: float) -> list[mavlink.MAVLink_message]:
        """Re-request an overdue item, or abandon the upload after the last retry."""
        up = self._upload
        if up is None or now - up.sent_at < self.item_timeout:
            return []
        if up.retries >= self.retries:
            self._upload = None
            self.warn(f"mission upload abandoned: no item {up.requested} from {up.partner}")
            return [
                *statustext(f"Mission upload timed out at item {up.requested}"),
                self._ack(up.partner, mavlink.MAV_MISSION_OPERATION_CANCELLED),
            ]
        up.retries += 1
        return [self._request(up, up.requested, now)]

    def set_current(self, seq: int, reset_jumps: bool = False) -> bool:
        """Make ``seq`` the current item (MISSION_SET_CURRENT, DO_SET_MISSION_CURRENT)."""
        if not 0 <= seq < len(self._items):
            return False
        self.current = seq
        if self.on_set_current is not None:
            self.on_set_current(seq, reset_jumps)
        return True

    def mission_current(self) -> mavlink.MAVLink_mission_current_message:
        """MISSION_CURRENT for the stream: current item, total, state and mode."""
        return mavlink.MAVLink_mission_current_message(
            self.current, len(self._items), self.state, self.mission_mode
        )

    def replace(self, items: Sequence[RawMissionItem]) -> None:
        """Store a mission that has passed validation (also for one loaded at start)."""
        self._items = tuple(items)
        self.current = 0
        self.state = (
            mavlink.MISSION_STATE_NOT_STARTED if self._items else mavlink.MISSION_STATE_NO_MISSION
        )
        if self.on_change is not None:
            self.on_change(self._items)

    # --- message handlers -------------------------------------------------------------------

    def _for_us(self, msg: mavlink.MAVLink_message) -> bool:
        ts = getattr(msg, "target_system", 0)
        tc = getattr(msg, "target_component", 0)
        return ts in (0, self.system_id) and tc in (0, self.component_id)

    def _on_count(self, msg: mavlink.MAVLink_message, now: float) -> list:
        partner = _partner(msg)
        if msg.mission_type != MISSION:
            return [self._ack(partner, mavlink.MAV_MISSION_UNSUPPORTED, msg.mission_type)]
        if self._upload is not None and self._upload.partner != partner:
            return [self._ack(partner, mavlink.MAV_MISSION_DENIED)]
        self._upload = None
        if msg.count == 0:
            self.replace(())
            self._finished = _Finished(partner, 0, mavlink.MAV_MISSION_ACCEPTED)
            return [self._ack(partner, mavlink.MAV_MISSION_ACCEPTED)]
        if msg.count > self.max_items:
            return [
                *statustext(f"Mission of {msg.count} items: at most {self.max_items}"),
                self._ack(partner, mavlink.MAV_MISSION_NO_SPACE),
            ]
        self._upload = _Upload(partner, msg.count, use_int=self.request_int)
        return [self._request(self._upload, 0, now)]

    def _on_item(self, msg: mavlink.MAVLink_message, now: float) -> list:
        if msg.mission_type != MISSION:
            return []
        partner = _partner(msg)
        if msg.current == GUIDED_REQUEST:
            return self._guided(partner, item_from_message(msg))
        up = self._upload
        if up is None or up.partner != partner:
            done = self._finished
            if done and done.partner == partner and done.count and msg.seq == done.count - 1:
                return [self._ack(partner, done.result)]
            return []
        if msg.seq >= up.count:  # not stored; the upload and its timer go on as they were
            return [self._ack(partner, mavlink.MAV_MISSION_INVALID_SEQUENCE)]
        if msg.seq in up.items:
            return []  # a duplicate: the pending request (and its timer) stays as it is
        up.items[msg.seq] = item_from_message(msg)
        up.use_int = self.request_int and msg.get_type() == "MISSION_ITEM_INT"
        if len(up.items) == up.count:
            return self._finish(up)
        if msg.seq != up.requested:  # early: kept, the item asked for asked for again
            return [self._request_message(up, up.requested)]
        up.retries = 0
        return [self._request(up, up.lowest_missing(), now)]

    def _guided(self, partner: tuple[int, int], item: RawMissionItem) -> list:
        if self.on_guided is None:
            result, why = mavlink.MAV_MISSION_UNSUPPORTED, "guided items are not flown"
        else:
            result, why = self.on_guided(item)
        said = statustext(why) if result != mavlink.MAV_MISSION_ACCEPTED and why else []
        return [*said, self._ack(partner, result)]

    def _finish(self, up: _Upload) -> list:
        self._upload = None
        items = [up.items[seq] for seq in range(up.count)]
        try:
            self.validate(items)
        except Exception as exc:  # any refusal, even a validator bug, keeps the old mission
            code = getattr(exc, "code", mavlink.MAV_MISSION_ERROR)
            if not isinstance(code, int) or code == mavlink.MAV_MISSION_ACCEPTED:
                code = mavlink.MAV_MISSION_ERROR
            seq = getattr(exc, "seq", None)
            where = f"item {seq}" if seq is not None else ""
            if not hasattr(exc, "code"):
                log.exception("mission validator failed")
            self._finished = _Finished(up.partner, up.count, code)
            reason = str(exc)
            head = "Mission refused" if reason.startswith(where) else f"Mission {where} refused"
            return [*statustext(f"{head}: {reason}"), self._ack(up.partner, code)]
        self.replace(items)
        self._finished = _Finished(up.partner, up.count, mavlink.MAV_MISSION_ACCEPTED)
        return [self._ack(up.partner, mavlink.MAV_MISSION_ACCEPTED)]

    def _on_request_list(self, msg: mavlink.MAVLink_message, now: float) -> list:
        count = len(self._items) if msg.mission_type == MISSION else 0
        sys_id, comp_id = _partner(msg)
        return [mavlink.MAVLink_mission_count_message(sys_id, comp_id, count, msg.mission_type)]

    def _on_request(self, msg: mavlink.MAVLink_message, now: float) -> list:
        partner = _partner(msg)
        items = self._items if msg.mission_type == MISSION else ()
        as_int = msg.get_type() == "MISSION_REQUEST_INT"
        if msg.mission_type == MISSION and msg.seq == 0 and self.home is not None:
            home = self.home()
            return [item_to_message(home, *partner, as_int=as_int, current=self.current == 0)]
        if not 0 <= msg.seq < len(items):
            return [self._ack(partner, mavlink.MAV_MISSION_INVALID_SEQUENCE, msg.mission_type)]
        return [
            item_to_message(
                items[msg.seq],
                *partner,
                as_int=as_int,
                current=msg.seq == self.current,
            )
        ]

    def _on_clear(self, msg: mavlink.MAVLink_message, now: float) -> list:
        partner, up = _partner(msg), self._upload
        clears_mission = msg.mission_type in (MISSION, mavlink.MAV_MISSION_TYPE_ALL)
        if clears_mission and up is not None and up.partner != partner:
            return [
                *statustext(f"Mission clear refused: an upload from {up.partner} is in progress"),
                self._ack(partner, mavlink.MAV_MISSION_DENIED, msg.mission_type),
            ]
        if clears_mission:
            self._upload = None
            self.replace(())
        return [self._ack(partner, mavlink.MAV_MISSION_ACCEPTED, msg.mission_type)]

    def _on_set_current(self, msg: mavlink.MAVLink_message, now: float) -> list:
        if self.set_current(msg.seq):
            return [self.mission_current()]
        return [
            *statustext(f"Mission item {msg.seq} does not exist ({len(self._items)} items)"),
            self.mission_current(),
        ]

    def _on_ack(self, msg: mavlink.MAVLink_message, now: float) -> list:
        """A ground station cancels its upload with an error ACK; download ACKs need nothing."""
        up = self._upload
        if (
            up is not None
            and up.partner == _partner(msg)
            and msg.mission_type == MISSION
            and msg.type != mavlink.MAV_MISSION_ACCEPTED
        ):
            self._upload = None
        return []

    # --- message construction ---------------------------------------------------------------

    def _request(self, up: _Upload, seq: int, now: float) -> mavlink.MAVLink_message:
        """Ask for item ``seq``, restarting the item timer."""
        up.requested = seq
        up.sent_at = now
        return self._request_message(up, seq)

    @staticmethod
    def _request_message(up: _Upload, seq: int) -> mavlink.MAVLink_message:
        cls = (
            mavlink.MAVLink_mission_request_int_message
            if up.use_int
            else mavlink.MAVLink_mission_request_message
        )
        return cls(up.partner[0], up.partner[1], seq, MISSION)

    def _ack(
        self, partner: tuple[int, int], result: int, mission_type: int = MISSION
    ) -> mavlink.MAVLink_mission_ack_message:
        return mavlink.MAVLink_mission_ack_message(partner[0], partner[1], result, mission_type)
