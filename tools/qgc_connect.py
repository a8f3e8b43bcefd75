"""QGroundControl's initial connect as its sources do it, over pymavlink, for tests and benchmarks.

QGroundControl has no headless mode to run here, so its connect sequence is replayed from its
sources (mavlink/qgroundcontrol, 5.x):

- src/Vehicle/InitialConnectStateMachine.cc: REQUEST_MESSAGE AUTOPILOT_VERSION first, then
  the standard modes (StandardModes.cc: REQUEST_MESSAGE AVAILABLE_MODES), the component
  information (ComponentInformationManager.cc: COMPONENT_METADATA, then COMPONENT_INFORMATION),
  then the parameters;
- src/Vehicle/Vehicle.cc: a command is sent up to ``COMMAND_TRIES`` (_mavCommandMaxRetryCount,
  3) times until its COMMAND_ACK comes;
- src/FactSystem/ParameterLoadStateMachine.cc / ParameterManager.cc: an ArduPilot vehicle's
  parameters are downloaded as ``@PARAM/param.pck`` over MAVLink FTP;
- src/Vehicle/FTPManager.cc / .h: the download is OpenFileRO (session 0), BurstReadFile of
  239-byte blocks from the expected offset (again at each burst-complete), ReadFile for each
  hole, ResetSessions; every request waits ``FTP_ACK_TIMEOUT_S`` (_ackOrNakTimeoutMsecs, 1000
  ms) for its answer and is sent again, with the same sequence number, up to ``FTP_MAX_RETRY``
  (_maxRetry, 3) times; a reply whose sequence number is not the one expected is disregarded.

``decode_param_pck`` reads the file from the format's description (ArduPilot's
AP_Filesystem_Param.cpp), independently of the vehicle's packer.
"""

from __future__ import annotations

import struct
import time
from dataclasses import dataclass, field

from pymavlink import mavutil

mav = mavutil.mavlink

COMMAND_TRIES = 3
COMMAND_ACK_TIMEOUT_S = 1.0
FTP_ACK_TIMEOUT_S = 1.0
FTP_MAX_RETRY = 3
FTP_DATA = 239
PARAM_FILE = "@PARAM/param.pck"

AVAILABLE_MODES, COMPONENT_METADATA, COMPONENT_INFORMATION = 435, 397, 395
ROUTINE_REQUESTS = (AVAILABLE_MODES, COMPONENT_METADATA, COMPONENT_INFORMATION)
"""What QGroundControl asks every vehicle for after AUTOPILOT_VERSION, in its order."""

_HEADER = struct.Struct("<HBBBBBxI")
OPEN_FILE_RO, READ_FILE, RESET_SESSIONS, BURST_READ_FILE = 4, 5, 2, 15
ACK, NAK = 128, 129
EOF = 6


@dataclass(frozen=True)
class PckParam:
    name: str
    kind: int
    """AP_Param type: 1 INT8, 2 INT16, 3 INT32, 4 FLOAT."""
    value: float
    default: float | None
    """The default the file carries (only with ``?withdefaults=1``, for changed values)."""


@dataclass(frozen=True)
class PckFile:
    magic: int
    count: int
    total: int
    params: list[PckParam]


_TYPES = {1: "<b", 2: "<h", 3: "<i", 4: "<f"}


def decode_param_pck(data: bytes) -> PckFile:
    """The header and entries of a param.pck; ValueError for a file that breaks the format."""
    if len(data) < 6:
        raise ValueError("param.pck shorter than its header")
    magic, count, total = struct.unpack_from("<HHH", data)
    if magic not in (0x671B, 0x671C):
        raise ValueError(f"param.pck magic {magic:#x}")
    at, name, params = 6, b"", []
    while True:
        while at < len(data) and data[at] == 0:  # padding
            at += 1
        if at >= len(data):
            break
        if at + 2 > len(data):
            raise ValueError("param.pck entry cut short")
        kind, flags = data[at] & 0x0F, data[at] >> 4
        common, suffix = data[at + 1] & 0x0F, (data[at + 1] >> 4) + 1
        if kind not in _TYPES or common > len(name) or common + suffix > 16:
            raise ValueError(f"param.pck entry at byte {at} is not one")
        at += 2
        name = name[:common] + data[at : at + suffix]
        at += suffix
        size = struct.calcsize(_TYPES[kind])
        values = [struct.unpack_from(_TYPES[kind], data, at)[0]]
        at += size
        if flags & 1:
            values.append(struct.unpack_from(_TYPES[kind], data, at)[0])
            at += size
        if at > len(data):
            raise ValueError("param.pck value cut short")
        default = values[1] if len(values) == 2 else None
        params.append(PckParam(name.decode("ascii"), kind, values[0], default))
    if len(params) != count:
        raise ValueError(f"param.pck has {len(params)} entries, its header says {count}")
    return PckFile(magic, count, total, params)


def request_message(
    link, sysid: int, msgid: int, wait_for: str | None = None
) -> tuple[object | None, object | None]:
    """MAV_CMD_REQUEST_MESSAGE as Vehicle::requestMessage sends it: (the ack, the message
    asked for if ``wait_for`` names it); the ack is None if none came after every try."""
    for attempt in range(COMMAND_TRIES):
        link.mav.command_long_send(sysid, 1, mav.MAV_CMD_REQUEST_MESSAGE, attempt, msgid, *[0] * 6)
        deadline = time.monotonic() + COMMAND_ACK_TIMEOUT_S
        ack = message = None
        while time.monotonic() < deadline and (ack is None or (wait_for and message is None)):
            got = link.recv_match(
                type=["COMMAND_ACK", wait_for or "COMMAND_ACK"], blocking=True, timeout=0.1
            )
            if got is None:
                continue
            if got.get_type() == "COMMAND_ACK" and got.command == mav.MAV_CMD_REQUEST_MESSAGE:
                ack = got
            elif wait_for and got.get_type() == wait_for:
                message = got
        if ack is not None:
            return ack, message
    return None, None


def param_request_list(link, sysid: int, timeout: float = 30.0) -> dict[str, tuple]:
    """Every PARAM_VALUE of one PARAM_REQUEST_LIST: name -> (value, type, index, count); a
    TimeoutError if the stream stops short."""
    link.mav.param_request_list_send(sysid, 1)
    values: dict[str, tuple] = {}
    while True:
        msg = link.recv_match(type="PARAM_VALUE", blocking=True, timeout=timeout)
        if msg is None:
            raise TimeoutError(f"PARAM_REQUEST_LIST stopped after {len(values)} values")
        values[msg.param_id] = (msg.param_value, msg.param_type, msg.param_index, msg.param_count)
        if len(values) == msg.param_count:
            return values


@dataclass
class FtpDownload:
    """What one download took: its bytes and how many requests of each kind it sent."""

    data: bytes = b""
    error: str = ""
    requests: dict[str, int] = field(default_factory=dict)
    retries: int = 0


class FtpClient:
    """FTPManager's download state machine (QGroundControl): one file, as it fetches it."""

    def __init__(self, link, sysid: int, compid: int = 1) -> None:
        self.link = link
        self.sysid = sysid
        self.compid = compid
        self.expected_seq = 0
        """FTPManager::_expectedIncomingSeqNumber: outgoing is 1 past the last incoming."""

    def _send(self, session: int, opcode: int, offset: int, size: int, data: bytes, same_seq: bool):
        if same_seq:
            self.expected_seq = (self.expected_seq - 2) & 0xFFFF
        seq = (self.expected_seq + 1) & 0xFFFF
        self.expected_seq = (self.expected_seq + 2) & 0xFFFF
        payload = _HEADER.pack(seq, session, opcode, size, 0, 0, offset) + data
        self.link.mav.file_transfer_protocol_send(
            0, self.sysid, self.compid, list(payload.ljust(251, b"\0"))
        )

    def _next(self, timeout: float) -> tuple | None:
        """The next FILE_TRANSFER_PROTOCOL reply from the vehicle within ``timeout``:
        (seq, session, opcode, req_opcode, burst_complete, offset, data), or None."""
        deadline = time.monotonic() + timeout
        while (left := deadline - time.monotonic()) > 0:
            got = self.link.recv_match(
                type="FILE_TRANSFER_PROTOCOL", blocking=True, timeout=min(left, 0.05)
            )
            if got is None or got.get_srcSystem() != self.sysid:
                continue
            payload = bytes(got.payload)
            seq, session, opcode, size, req, complete, offset = _HEADER.unpack_from(payload)
            if ((self.expected_seq - 1) - seq) & 0xFFFF < 0x7FFF:
                continue  # FTPManager::_mavlinkMessageReceived: an old or reordered packet
            return seq, session, opcode, req, complete, offset, payload[12 : 12 + size]
        return None

    def _exchange(
        self, result: FtpDownload, name: str, session: int, opcode: int, offset=0, size=0, data=b""
    ) -> tuple | None:
        """One request and its Ack or Nak, sent again with the same sequence number after
        each timeout (FTPManager's *Timeout handlers); None when every try timed out."""
        for attempt in range(FTP_MAX_RETRY + 1):
            result.requests[name] = result.requests.get(name, 0) + 1
            result.retries += attempt > 0
            self._send(session, opcode, offset, size, data, same_seq=attempt > 0)
            deadline = time.monotonic() + FTP_ACK_TIMEOUT_S
            while (left := deadline - time.monotonic()) > 0:
                reply = self._next(left)
                if reply is not None and reply[3] == opcode and reply[0] == self.expected_seq:
                    return reply
        return None

    def _burst(self, result: FtpDownload, session: int) -> tuple[bytearray, list] | None:
        """_burstReadFileAckOrNak: the file's bytes and its holes, or None on failure."""
        buffer, holes, offset, tries = bytearray(), [], 0, 0

        def request(first: bool) -> None:
            result.requests["BurstReadFile"] = result.requests.get("BurstReadFile", 0) + 1
            self._send(session, BURST_READ_FILE, offset, FTP_DATA, b"", same_seq=not first)

        request(first=True)
        while True:
            reply = self._next(FTP_ACK_TIMEOUT_S)
            if reply is None:
                tries += 1
                if tries > FTP_MAX_RETRY:
                    result.error = "burst timed out"
                    return None
                result.retries += 1
                request(first=False)
                continue
            seq, at_session, opcode, req, complete, at, data = reply
            if req != BURST_READ_FILE or at_session != session:
                continue
            if opcode == NAK:
                if data[:1] != bytes([EOF]):
                    result.error = f"burst NAK {data[:1].hex()}"
                    return None
                if seq == self.expected_seq:
                    return buffer, holes
                self.expected_seq, tries = seq, 0  # the EOF out of sequence: data is missing
                request(first=True)
                continue
            if seq < self.expected_seq or at < offset:
                continue
            if at > offset:
                holes.append((offset, at - offset))
            buffer[at : at + len(data)] = data
            offset = at + len(data)
            if complete:
                self.expected_seq, tries = seq, 0
                request(first=True)
            else:
                self.expected_seq = (seq + 1) & 0xFFFF

    def download(self, path: str = PARAM_FILE) -> FtpDownload:
        """OpenFileRO, the bursts, ReadFile for every hole, ResetSessions."""
        result = FtpDownload()
        name = path.encode()
        opened = self._exchange(result, "OpenFileRO", 0, OPEN_FILE_RO, size=len(name), data=name)
        if opened is None or opened[2] != ACK or len(opened[6]) != 4:
            result.error = "no answer" if opened is None else f"open NAK {opened[6][:1].hex()}"
            return result
        session = opened[1]
        burst = self._burst(result, session)
        if burst is None:
            return result
        buffer, holes = burst
        for start, length in holes:
            while length:
                chunk = min(length, FTP_DATA)
                reply = self._exchange(result, "ReadFile", session, READ_FILE, start, chunk)
                if reply is None or reply[2] != ACK or not reply[6]:
                    result.error = "a hole was not filled"
                    return result
                buffer[reply[5] : reply[5] + len(reply[6])] = reply[6]
                start, length = start + len(reply[6]), length - len(reply[6])
        self._exchange(result, "ResetSessions", 0, RESET_SESSIONS)
        result.data = bytes(buffer)
        return result
