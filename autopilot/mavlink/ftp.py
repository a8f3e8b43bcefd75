"""MAVLink FTP: the vehicle's one file, ``@PARAM/param.pck``, read as ArduPilot serves it.

QGroundControl (ParameterManager / FTPManager) and MAVProxy (``param ftp``) download the
parameters as that file before anything else, and fall back to PARAM_REQUEST_LIST only when
FTP fails: on "File Not Found" at once, on any other error after a timeout (10 s in
QGroundControl). Served here as ArduPilot's GCS_FTP.cpp serves it:

- OpenFileRO of ``@PARAM/param.pck`` (query ``?withdefaults=1``, ``start=N``, ``count=C`` as
  AP_Filesystem_Param takes them) packs the parameters as they are then
  (``autopilot.mavlink.param_pack``) and ACKs with the file's size;
- ReadFile and BurstReadFile read that snapshot: a burst sends every block from the offset to
  the end at once, the last one marked burst-complete; at the end of the file the answer is
  a NAK EOF;
- TerminateSession closes the session, ResetSessions every session of the sender;
- every other path is File Not Found (10), writes to the file are File Protected (9), an
  opcode this vehicle does not know is Unknown Command (7).

Each reply carries the request's sequence number + 1 (a burst's next ones count on from
there), its session and its opcode; sessions are the client's numbers, per sender.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink import param_pack
from autopilot.mavlink.param_service import ParamService

HEADER = struct.Struct("<HBBBBBxI")
"""seq, session, opcode, size, req_opcode, burst_complete, (padding), offset."""
DATA_MAX = 251 - HEADER.size
"""239 bytes of data per message."""

# Opcodes (MAVLink FTP; QGroundControl's MAVLinkFTP.h names them so).
NONE, TERMINATE_SESSION, RESET_SESSIONS, LIST_DIRECTORY, OPEN_FILE_RO, READ_FILE = 0, 1, 2, 3, 4, 5
CREATE_FILE, WRITE_FILE, REMOVE_FILE, CREATE_DIRECTORY, REMOVE_DIRECTORY = 6, 7, 8, 9, 10
OPEN_FILE_WO, TRUNCATE_FILE, RENAME, CALC_FILE_CRC32, BURST_READ_FILE = 11, 12, 13, 14, 15
ACK, NAK = 128, 129
WRITES = (CREATE_FILE, REMOVE_FILE, OPEN_FILE_WO, TRUNCATE_FILE, RENAME)
"""Commands that name a path to change: the parameter file is read-only."""
PATH_COMMANDS = (LIST_DIRECTORY, CREATE_DIRECTORY, REMOVE_DIRECTORY, CALC_FILE_CRC32)
"""Commands that name a path this vehicle has not."""

# NAK error codes.
FAIL, INVALID_DATA_SIZE, NO_SESSIONS_AVAILABLE, EOF = 1, 3, 5, 6
UNKNOWN_COMMAND, FILE_PROTECTED, FILE_NOT_FOUND = 7, 9, 10

PARAM_FILE = "@PARAM/param.pck"
SESSIONS_MAX = 8
"""Open sessions kept, all senders together; past that the least recently used one, if idle,
is closed for a new one."""
SESSION_IDLE_S = 3.0
"""A session silent this long may be taken over (ArduPilot's FTP_SESSION_TIMEOUT)."""
BLOCK = DATA_MAX
"""The block size the file is padded for: the one QGroundControl's bursts read."""


@dataclass(frozen=True)
class Request:
    """A FILE_TRANSFER_PROTOCOL payload taken apart."""

    seq: int
    session: int
    opcode: int
    size: int
    offset: int
    data: bytes

    @classmethod
    def of(cls, msg: mavlink.MAVLink_message) -> Request:
        payload = bytes(msg.payload)
        seq, session, opcode, size, _, _, offset = HEADER.unpack_from(payload)
        return cls(seq, session, opcode, size, offset, payload[HEADER.size :])

    def path(self) -> str | None:
        """The (first) path a request names, or None when its size holds none."""
        if not 0 < self.size <= DATA_MAX:
            return None
        text = self.data[: self.size].split(b"\0")[0]
        return text.decode("latin-1") if text else None


@dataclass
class _OpenFile:
    data: bytes
    """The file as packed at OpenFileRO."""
    last_used: float
    """Wall-clock time of the session's last request."""


def _param_query(path: str) -> dict[str, int] | None:
    """The query of a param.pck path (``withdefaults``, ``start``, ``count``), or None if the
    path is not the parameter file or its query is not one AP_Filesystem_Param takes."""
    name, _, query = path.removeprefix("/").partition("?")
    if name != PARAM_FILE:
        return None
    options = {"withdefaults": 0, "start": 0, "count": 0}
    for item in filter(None, query.split("&")):
        key, _, value = item.partition("=")
        if key not in options or not value.isdigit():
            return None
        options[key] = int(value)
    if options["withdefaults"] > 1 or options["start"] >= 0xFFFF or options["count"] >= 0xFFFF:
        return None
    return options


class FtpServer:
    """The FTP sessions of every ground station, and the parameter file they read."""

    def __init__(self, params: ParamService, component_id: int = 1) -> None:
        self.params = params
        self.component_id = component_id
        self._files: dict[tuple[int, int, int], _OpenFile] = {}

    def handle(
        self, msg: mavlink.MAVLink_message, now: float
    ) -> list[mavlink.MAVLink_file_transfer_protocol_message]:
        """The replies to one FILE_TRANSFER_PROTOCOL message (none if it is for another
        component)."""
        if msg.target_component not in (0, self.component_id):
            return []
        request = Request.of(msg)
        sender = (msg.get_srcSystem(), msg.get_srcComponent())
        key = (*sender, request.session)
        if request.opcode == BURST_READ_FILE:
            burst = self._burst(key, request, now)
            return [self._reply(msg, request, *reply, seq=i) for i, reply in enumerate(burst)]
        return [self._reply(msg, request, *self._answer(key, request, now))]

    def _answer(self, key: tuple[int, int, int], request: Request, now: float) -> tuple:
        """(opcode, data, offset) of the one reply to ``request``."""
        op = request.opcode
        if op == NONE:
            return ACK, b"", 0
        if op == TERMINATE_SESSION:
            self._files.pop(key, None)
            return ACK, b"", 0
        if op == RESET_SESSIONS:
            for other in [k for k in self._files if k[:2] == key[:2]]:
                del self._files[other]
            return ACK, b"", 0
        if op == OPEN_FILE_RO:
            return self._open(key, request, now)
        if op == READ_FILE:
            opened = self._files.get(key)
            if opened is None:
                return NAK, bytes([FILE_NOT_FOUND]), 0
            opened.last_used = now
            chunk = opened.data[request.offset : request.offset + min(request.size, DATA_MAX)]
            if not chunk:
                return NAK, bytes([EOF]), request.offset
            return ACK, chunk, request.offset
        if op in WRITES or op in PATH_COMMANDS:
            path = request.path()
            if path is None:
                return NAK, bytes([INVALID_DATA_SIZE]), 0
            protected = op in WRITES and _param_query(path) is not None
            return NAK, bytes([FILE_PROTECTED if protected else FILE_NOT_FOUND]), 0
        if op == WRITE_FILE:
            return NAK, bytes([FILE_NOT_FOUND]), 0  # no session has a file open for writing
        return NAK, bytes([UNKNOWN_COMMAND]), 0

    def _open(self, key: tuple[int, int, int], request: Request, now: float) -> tuple:
        path = request.path()
        if path is None:
            return NAK, bytes([INVALID_DATA_SIZE]), 0
        query = _param_query(path)
        if query is None:
            return NAK, bytes([FILE_NOT_FOUND]), 0
        if key not in self._files and len(self._files) >= SESSIONS_MAX:
            oldest = min(self._files, key=lambda k: self._files[k].last_used)
            if now - self._files[oldest].last_used < SESSION_IDLE_S:
                return NAK, bytes([NO_SESSIONS_AVAILABLE]), 0
            del self._files[oldest]
        every = param_pack.from_service(self.params)
        start, count = query["start"], query["count"]
        if start >= len(every) and every:
            return NAK, bytes([FAIL]), 0
        chosen = every[start : start + count] if count else every[start:]
        data = param_pack.pack(
            chosen, BLOCK, with_defaults=bool(query["withdefaults"]), total=len(every)
        )
        self._files[key] = _OpenFile(data, now)
        return ACK, struct.pack("<I", len(data)), 0

    def _burst(self, key: tuple[int, int, int], request: Request, now: float) -> list[tuple]:
        """Every block from the request's offset to the end of the file, or the one NAK."""
        opened = self._files.get(key)
        if opened is None:
            return [(NAK, bytes([FILE_NOT_FOUND]), 0, False)]
        opened.last_used = now
        block = min(request.size, DATA_MAX) or DATA_MAX
        offsets = range(request.offset, len(opened.data), block)
        if not offsets:
            return [(NAK, bytes([EOF]), request.offset, False)]
        return [
            (ACK, opened.data[at : at + block], at, at + block >= len(opened.data))
            for at in offsets
        ]

    def _reply(
        self,
        msg: mavlink.MAVLink_message,
        request: Request,
        opcode: int,
        data: bytes,
        offset: int,
        burst_complete: bool = False,
        seq: int = 0,
    ) -> mavlink.MAVLink_file_transfer_protocol_message:
        header = HEADER.pack(
            (request.seq + 1 + seq) & 0xFFFF,
            request.session,
            opcode,
            len(data),
            request.opcode,
            int(burst_complete),
            offset,
        )
        payload = header + data
        return mavlink.MAVLink_file_transfer_protocol_message(
            0,
            msg.get_srcSystem(),
            msg.get_srcComponent(),
            list(payload + bytes(HEADER.size + DATA_MAX - len(payload))),
        )
