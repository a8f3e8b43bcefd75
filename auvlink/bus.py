"""The Zenoh bus: loopback by default, no multicast scouting, explicit endpoints.

Processes meet on one loopback endpoint (``tcp/127.0.0.1:7447``) whatever order they start in:
the first to bind it listens there as a Zenoh router; the others see the port taken and
connect to it as clients, which the router brokers between. Zenoh clients keep retrying their
endpoint, so when the listening process dies, a client takes over: it binds the endpoint itself
in a standby router session, and every client (its own session included) reconnects there. A
process started later finds the port taken and connects. Any outside session that connects to
the endpoint (a default peer, Foxglove's bridge, ...) therefore sees every topic.

``--zenoh-connect`` (routers elsewhere) or ``--zenoh-config`` (a full Zenoh config file)
replace the rendezvous, for spanning machines through routers.

Close sessions explicitly (``Bus.close`` or ``with open_bus(...)``): a process with an open
session that has a Python-callback subscriber hangs at exit. Puts made before a remote
subscription has arrived are lost: ``BusPublisher.wait_matched`` waits for subscribers.
"""

from __future__ import annotations

import argparse
import contextlib
import ipaddress
import json
import re
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import zenoh

from auvlink.topics import RECORD_TYPES, Record

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
OPEN_TIMEOUT_S = 10.0
TAKEOVER_AFTER_S = 0.5
_ENDPOINT_RE = re.compile(r"^(tcp|udp|tls|quic|ws)/(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9.\-]+):(\d{1,5})$")

Role = Literal["listener", "client", "configured"]


class BusError(RuntimeError):
    """The bus cannot be opened as asked (bad endpoint or config file, nothing reachable)."""


def check_endpoint(endpoint: str) -> str:
    """``endpoint`` if it reads like ``tcp/HOST:PORT``, else ValueError with the reason."""
    m = _ENDPOINT_RE.match(endpoint)
    if not m or not 0 < int(m.group(3)) < 65536:
        raise ValueError(
            f"not a Zenoh endpoint (PROTO/HOST:PORT, e.g. {DEFAULT_ENDPOINT}): {endpoint!r}"
        )
    return endpoint


def is_loopback(endpoint: str) -> bool:
    """True when the endpoint's host is a loopback address or ``localhost``."""
    host = check_endpoint(endpoint).split("/", 1)[1].rsplit(":", 1)[0].strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class BusConfig:
    """How a process joins the bus.

    ``endpoint`` is the local rendezvous (first process listens, the others connect). A
    non-empty ``connect`` list or a ``config_file`` replaces it: the session connects as a
    client to those routers, or takes the file's whole Zenoh configuration (``connect`` then
    overrides the file's connect endpoints).
    """

    endpoint: str = DEFAULT_ENDPOINT
    connect: tuple[str, ...] = ()
    config_file: str | None = None

    def __post_init__(self) -> None:
        check_endpoint(self.endpoint)
        for e in self.connect:
            check_endpoint(e)
        if self.config_file is not None and not Path(self.config_file).is_file():
            raise ValueError(f"Zenoh config file not found: {self.config_file}")

    @property
    def rendezvous(self) -> bool:
        """True when processes meet on ``endpoint`` (no explicit connect list or file)."""
        return not self.connect and self.config_file is None

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> BusConfig:
        """The config given by ``add_bus_arguments`` options; BusError on bad values."""
        try:
            return cls(
                endpoint=args.zenoh_endpoint,
                connect=tuple(args.zenoh_connect or ()),
                config_file=args.zenoh_config,
            )
        except ValueError as exc:
            raise BusError(str(exc)) from None


def add_bus_arguments(parser: argparse.ArgumentParser) -> None:
    """``--zenoh-connect``, ``--zenoh-config`` and ``--zenoh-endpoint`` for any command."""
    group = parser.add_argument_group("Zenoh bus")
    group.add_argument(
        "--zenoh-connect",
        metavar="ENDPOINT",
        action="append",
        help="connect as a client to this Zenoh router instead of the local rendezvous "
        "(repeatable), e.g. tcp/192.0.2.10:7447",
    )
    group.add_argument(
        "--zenoh-config",
        metavar="FILE",
        help="Zenoh configuration file (JSON5) to use instead of the local rendezvous",
    )
    group.add_argument(
        "--zenoh-endpoint",
        metavar="ENDPOINT",
        default=DEFAULT_ENDPOINT,
        help=f"local rendezvous: the first process listens here, the others connect "
        f"(default {DEFAULT_ENDPOINT})",
    )


def _config(mode: str, listen: Iterable[str] = (), connect: Iterable[str] = ()) -> zenoh.Config:
    cfg = zenoh.Config()
    cfg.insert_json5("mode", json.dumps(mode))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    cfg.insert_json5("scouting/gossip/enabled", "false")
    if mode != "client":
        cfg.insert_json5("listen/endpoints", json.dumps(list(listen)))
    cfg.insert_json5("connect/endpoints", json.dumps(list(connect)))
    return cfg


def _open_listener(endpoint: str) -> zenoh.Session | None:
    """A router session bound to ``endpoint``, or None if something else holds the port."""
    try:
        return zenoh.open(_config("router", listen=[endpoint]))
    except zenoh.ZError as exc:
        if "in use" in str(exc):
            return None
        raise BusError(f"cannot listen on {endpoint}: {exc}") from None


class Bus:
    """An open Zenoh session on the AUV bus. Close it explicitly, or use it as a context."""

    def __init__(self, config: BusConfig | None = None, open_timeout: float = OPEN_TIMEOUT_S):
        self.config = config or BusConfig()
        self._standby: zenoh.Session | None = None
        self._stop = threading.Event()
        self._watchdog: threading.Thread | None = None
        self._lock = threading.Lock()
        self.session, self.role = self._open(open_timeout)
        if self.role == "client" and self.config.rendezvous:
            self._watchdog = threading.Thread(target=self._watch, name="bus-takeover", daemon=True)
            self._watchdog.start()

    def _open(self, timeout: float) -> tuple[zenoh.Session, Role]:
        cfg = self.config
        if cfg.config_file is not None:
            try:
                zc = zenoh.Config.from_file(cfg.config_file)
                if cfg.connect:
                    zc.insert_json5("connect/endpoints", json.dumps(list(cfg.connect)))
                return zenoh.open(zc), "configured"
            except zenoh.ZError as exc:
                raise BusError(f"Zenoh config {cfg.config_file}: {exc}") from None
        if cfg.connect:
            return self._open_client(cfg.connect, timeout), "client"
        deadline = time.monotonic() + timeout
        while True:
            session = _open_listener(cfg.endpoint)
            if session is not None:
                return session, "listener"
            try:
                return zenoh.open(_config("client", connect=[cfg.endpoint])), "client"
            except zenoh.ZError:
                if time.monotonic() > deadline:
                    raise BusError(
                        f"{cfg.endpoint} is taken but nothing answers there as a Zenoh router"
                    ) from None
            time.sleep(0.05)

    @staticmethod
    def _open_client(endpoints: tuple[str, ...], timeout: float) -> zenoh.Session:
        deadline = time.monotonic() + timeout
        while True:
            try:
                return zenoh.open(_config("client", connect=endpoints))
            except zenoh.ZError as exc:
                if time.monotonic() > deadline:
                    where = ", ".join(endpoints)
                    raise BusError(f"no Zenoh router reachable at {where}: {exc}") from None
            time.sleep(0.1)

    def _watch(self) -> None:
        """Client role: when the router is gone for a while, listen on the endpoint ourselves."""
        lost_since: float | None = None
        while not self._stop.wait(0.1):
            try:
                connected = bool(self.session.info.routers_zid())
            except zenoh.ZError:
                return
            if connected:
                lost_since = None
                continue
            now = time.monotonic()
            lost_since = lost_since or now
            if now - lost_since < TAKEOVER_AFTER_S:
                continue
            try:
                standby = _open_listener(self.config.endpoint)
            except BusError:
                standby = None
            with self._lock:
                if standby is not None and not self._stop.is_set():
                    self._standby = standby
                    return
            if standby is not None:
                standby.close()
            lost_since = None

    @property
    def listening(self) -> bool:
        """True when this process holds the rendezvous endpoint (first up, or took it over)."""
        return self.role == "listener" or self._standby is not None

    def subscribe(self, key_expr: str, callback: Callable[[zenoh.Sample], Any]) -> zenoh.Subscriber:
        """Declare a subscriber whose callback gets each ``zenoh.Sample`` (keep it short)."""
        return self.session.declare_subscriber(key_expr, callback)

    def subscribe_queue(self, key_expr: str, capacity: int) -> zenoh.Subscriber:
        """Declare a subscriber whose samples wait in a bounded queue on Zenoh's side, read
        with ``try_recv``: no Python call per sample from Zenoh's threads. When the queue is
        full the sender waits (a blocking publisher then slows down): nothing is dropped."""
        return self.session.declare_subscriber(key_expr, zenoh.handlers.FifoChannel(capacity))

    def serve(self, key: str, reply: Callable[[], bytes]) -> zenoh.Queryable:
        """Answer every query on ``key`` with ``reply()`` (JSON, built when asked).

        How a process describes itself on the bus (vehicle file, scenario, parameters) for a
        recorder to store: a queryable, so late joiners get it without a latched topic.
        """

        def on_query(query: zenoh.Query) -> None:
            with contextlib.suppress(Exception):  # a bad query must never reach the process
                query.reply(key, reply(), encoding=zenoh.Encoding.APPLICATION_JSON)

        return self.session.declare_queryable(key, on_query)

    def query(self, selector: str, timeout: float = 2.0) -> list[tuple[str, bytes]]:
        """(key, payload) of every reply to ``selector`` within ``timeout`` seconds."""
        replies = []
        for reply in self.session.get(selector, timeout=timeout):
            if reply.ok is not None:
                replies.append((str(reply.ok.key_expr), reply.ok.payload.to_bytes()))
        return replies

    def declare_publisher(self, key: str, block: bool = False) -> zenoh.Publisher:
        """A JSON publisher on ``key``; ``block`` waits instead of dropping when congested.

        The key is declared to Zenoh first (``declare_keyexpr``), so that it travels as a
        number: with a recorder on the bus, lockstep ran 86x against 82-83x without."""
        return self.session.declare_publisher(
            self.session.declare_keyexpr(key),
            encoding=zenoh.Encoding.APPLICATION_JSON,
            congestion_control=(
                zenoh.CongestionControl.BLOCK if block else zenoh.CongestionControl.DROP
            ),
        )

    def close(self) -> None:
        """Undeclare everything and close the session(s); safe to call twice."""
        self._stop.set()
        if self._watchdog is not None and self._watchdog is not threading.current_thread():
            self._watchdog.join(timeout=2.0)
        with self._lock:
            sessions = [s for s in (self.session, self._standby) if s is not None]
            self._standby = None
        for s in sessions:
            if not s.is_closed():
                s.close()

    def __enter__(self) -> Bus:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_bus(config: BusConfig | None = None, open_timeout: float = OPEN_TIMEOUT_S) -> Bus:
    """Join the bus (see the module doc); raises BusError with one clear line."""
    return Bus(config, open_timeout)


BATCH_WINDOW_S = 0.05
"""Longest a record waits (wall clock) to go out with others when a publisher batches: what
lockstep does (real time flushes every tick). Measured with a recorder on the bus
(tools/bench_lockstep.py), the pair ran at 67x with 2 ms, 80x with 10 ms, 83-89x with
30-100 ms: every batch wakes Zenoh's threads in three processes."""


STARTUP_HOLD_S = 2.0
"""Longest the processes hold their first records for subscribers (a recorder started first
is heard of ~0.3 s after they join)."""
MATCH_CHECK_S = 0.01
"""Wall seconds between two looks of a publisher at which of its topics have subscribers
(while it holds its first records, and to encode and send only what someone receives): a
look costs about a microsecond per topic, a record encoded and put two to four."""
ALL_HEARD_CHECK_S = 1.0
"""Wall seconds between two such looks while every topic has a subscriber (a recorder): they
can only notice subscribers leaving then, and noticing late costs a few puts nobody gets."""


class BusPublisher:
    """One declared publisher per topic of vehicle ``sysid``; ``publish`` sends a record.

    With ``batch_window`` > 0 records are held until the oldest has waited that long (or
    ``flush``): puts made back to back leave in one Zenoh batch. Measured here, a put that
    trickles out alone costs ~13 us of CPU in the sender and ~17 us in each subscriber, one in
    a burst ~1-2 us: lockstep publishes six records every ~100 us, so batching is what lets a
    recorder keep up without starving the pair. Callers flush when a tick's records are all
    out in real time (no added latency) and call ``flush_due`` from their loop, so records
    never wait long for the next publish when the loop stalls.

    Zenoh drops the puts a publisher makes before it has heard of a subscriber, ~0.3 s after
    a process joins the bus: with ``hold_for_subscribers`` > 0 the first records wait until
    every topic has one, or for that many seconds at most, so that a recorder started first
    gets a run from its first record.

    After that, a record of a topic nobody subscribes to is counted and dropped unencoded
    (Zenoh would drop it too): which topics have subscribers is looked at every
    ``MATCH_CHECK_S``, so a new subscriber gets its first record at most that much later than
    Zenoh would deliver it. A lockstep pair with nobody listening encodes nothing.
    """

    def __init__(
        self,
        bus: Bus,
        sysid: int = 1,
        record_types: Iterable[type[Record]] = RECORD_TYPES,
        block: bool = False,
        batch_window: float = 0.0,
        hold_for_subscribers: float = 0.0,
    ) -> None:
        self.sysid = sysid
        self._bus = bus
        self.block = block
        self._publishers = {rt: bus.declare_publisher(rt.key(sysid), block) for rt in record_types}
        self.counts: Counter[str] = Counter()
        """Records published per topic: what a complete recording must hold."""
        self.batch_window = batch_window
        self._pending: list[tuple[type[Record], bytes]] = []
        self._oldest = 0.0
        self._hold_until = time.monotonic() + hold_for_subscribers if hold_for_subscribers else 0.0
        self._next_match_check = 0.0
        self._heard: dict[type[Record], bool] = dict.fromkeys(self._publishers, True)
        """Per topic, whether it had a subscriber at the last look (``MATCH_CHECK_S``)."""
        self._next_heard_check = 0.0

    def publish(self, record: Record) -> None:
        """Put one record on its topic (JSON, non-finite floats as null), or queue it."""
        try:
            publisher = self._publishers[record.__class__]
        except KeyError:
            raise TypeError(f"no publisher declared for {type(record).__name__}") from None
        self.counts[record.TOPIC] += 1
        now = time.monotonic()
        if self._hold_until == 0.0:
            if now >= self._next_heard_check:
                self._look_for_subscribers(now)
            if not self._heard[record.__class__]:
                return
            if self.batch_window <= 0.0 and not self._pending:
                publisher.put(record.to_bytes())
                return
        if not self._pending:
            self._oldest = now
        self._pending.append((record.__class__, record.to_bytes()))
        if now - self._oldest >= self.batch_window:
            self.flush()

    def heard(self) -> bool:
        """True when a record published now may be sent: while holding for subscribers, or
        when a topic had one at the last look. When not, callers may count their records
        (``count``) instead of building them."""
        if self._hold_until:
            return True
        now = time.monotonic()
        if now >= self._next_heard_check:
            self._look_for_subscribers(now)
        return any(self._heard.values())

    def count(self, record_types: Iterable[type[Record]]) -> None:
        """Count one record of each type as published without building it (nobody hears)."""
        counts = self.counts
        for record_type in record_types:
            counts[record_type.TOPIC] += 1

    def _look_for_subscribers(self, now: float) -> None:
        heard = self._heard
        for record_type, publisher in self._publishers.items():
            heard[record_type] = publisher.matching_status.matching
        everyone = all(heard.values())
        self._next_heard_check = now + (ALL_HEARD_CHECK_S if everyone else MATCH_CHECK_S)

    def set_blocking(self, block: bool) -> None:
        """Wait (``block``) or drop when Zenoh's send queue is full.

        Lockstep blocks: a subscriber that falls behind slows the run, and no record is lost.
        Real time drops: the control loop never waits for the bus.
        """
        if block == self.block:
            return
        self.flush()
        for publisher in self._publishers.values():
            publisher.undeclare()
        self._publishers = {
            rt: self._bus.declare_publisher(rt.key(self.sysid), block) for rt in self._publishers
        }
        self.block = block
        self._next_heard_check = 0.0

    def flush_due(self) -> None:
        """Send the queued records if the oldest has waited ``batch_window``."""
        if self._pending and time.monotonic() - self._oldest >= self.batch_window:
            self.flush()

    def flush(self) -> None:
        """Send every queued record now, in order (unless still holding for subscribers)."""
        if self._hold_until and self._holding():
            return
        pending, self._pending = self._pending, []
        publishers = self._publishers
        for record_type, payload in pending:
            publishers[record_type].put(payload)

    def _holding(self) -> bool:
        """True while the first records wait for subscribers (see the class doc)."""
        now = time.monotonic()
        if now < self._hold_until:
            if now < self._next_match_check:
                return True
            self._next_match_check = now + MATCH_CHECK_S
            if not self.matched():
                return True
        self._hold_until = 0.0
        return False

    def counts_line(self) -> str:
        return ", ".join(f"{topic} {n}" for topic, n in sorted(self.counts.items()))

    def matched(self, record_types: Iterable[type[Record]] | None = None) -> bool:
        """True when every publisher (or those of ``record_types``) has a subscriber (and
        from now on sends to those it has)."""
        types = self._publishers if record_types is None else record_types
        heard = self._heard
        for rt in types:
            heard[rt] = self._publishers[rt].matching_status.matching
        return all(heard[rt] for rt in types)

    def wait_matched(
        self, timeout: float, record_types: Iterable[type[Record]] | None = None
    ) -> bool:
        """Wait until ``matched``: puts made before a subscription arrives are lost."""
        types = list(self._publishers if record_types is None else record_types)
        deadline = time.monotonic() + timeout
        while not self.matched(types):
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    def close(self) -> None:
        """Send what is queued, undeclare the publishers (the session stays open)."""
        self._hold_until = 0.0
        self.flush()
        for p in self._publishers.values():
            p.undeclare()
        self._publishers.clear()
