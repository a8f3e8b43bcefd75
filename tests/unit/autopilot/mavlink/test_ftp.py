"""MAVLink FTP through the ground-station service in real MAVLink bytes: the parameter file as
QGroundControl and MAVProxy read it, and the NAKs that send a client elsewhere at once."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink import ftp
from autopilot.mavlink.ground_station import GroundStationService
from autopilot.mavlink.onboard import Onboard
from auvlink.vehicle import load_vehicle
from tools.qgc_connect import decode_param_pck

HEADER = struct.Struct("<HBBBBBxI")


class Link:
    """A ground station (system 255) talking to the vehicle's service through packed bytes."""

    def __init__(self) -> None:
        self.v = Onboard.build(load_vehicle("auv"))
        self.gs = GroundStationService(self.v)
        self.gcs = mavlink.MAVLink(None, 255, 190)
        self.vehicle = mavlink.MAVLink(None, 1, 1)
        self.seq = 0

    def send(self, opcode, data=b"", *, session=0, offset=0, size=None, component=1, now=0.0):
        self.seq += 1
        size = len(data) if size is None else size
        payload = HEADER.pack(self.seq, session, opcode, size, 0, 0, offset) + data
        msg = mavlink.MAVLink_file_transfer_protocol_message(
            0, 1, component, list(payload.ljust(251, b"\0"))
        )
        received = self.vehicle.parse_buffer(msg.pack(self.gcs))[0]
        replies = []
        for out in self.gs.handle(received, now):
            back = self.gcs.parse_buffer(out.pack(self.vehicle))[0]
            raw = bytes(back.payload)
            seq, sess, op, n, req, complete, at = HEADER.unpack_from(raw)
            replies.append((seq, sess, op, req, complete, at, raw[12 : 12 + n], back))
        return replies

    def open(self, path=ftp.PARAM_FILE, **kw):
        return self.send(ftp.OPEN_FILE_RO, path.encode(), **kw)


def nak_code(replies) -> int:
    (reply,) = replies
    assert reply[2] == ftp.NAK
    return reply[6][0]


def test_the_parameter_file_comes_in_one_burst_and_reads_back_as_the_table():
    link = Link()
    (opened,) = link.open()
    assert opened[2] == ftp.ACK and opened[3] == ftp.OPEN_FILE_RO and opened[0] == link.seq + 1
    size = struct.unpack("<I", opened[6])[0]
    burst = link.send(ftp.BURST_READ_FILE, size=239)
    assert [r[0] for r in burst] == [link.seq + 1 + i for i in range(len(burst))]
    assert [r[4] for r in burst] == [0] * (len(burst) - 1) + [1]
    assert all(r[7].target_system == 255 and r[7].target_component == 190 for r in burst)
    data = b"".join(r[6] for r in burst)
    assert len(data) == size and [r[5] for r in burst] == list(range(0, size, 239))
    params = link.v.params
    decoded = decode_param_pck(data)
    assert decoded.count == decoded.total == len(params.specs)
    assert {p.name: np.float32(p.value) for p in decoded.params} == {
        n: np.float32(v) for n, v in params.values().items()
    }
    assert nak_code(link.send(ftp.BURST_READ_FILE, offset=size, size=239)) == ftp.EOF
    (read,) = link.send(ftp.READ_FILE, offset=100, size=50)
    assert (read[2], read[5], read[6]) == (ftp.ACK, 100, data[100:150])
    assert nak_code(link.send(ftp.READ_FILE, offset=size, size=50)) == ftp.EOF


def test_the_file_is_the_table_at_open_and_a_new_open_sees_a_change():
    link = Link()
    link.open()
    link.v.params.set("ADRC_Z_WC", 1.5)
    before = decode_param_pck(b"".join(r[6] for r in link.send(ftp.BURST_READ_FILE, size=239)))
    assert {p.name: p.value for p in before.params}["ADRC_Z_WC"] != 1.5
    link.open()
    after = decode_param_pck(b"".join(r[6] for r in link.send(ftp.BURST_READ_FILE, size=239)))
    assert {p.name: p.value for p in after.params}["ADRC_Z_WC"] == 1.5


def test_withdefaults_and_a_slice_as_ap_filesystem_param_takes_them():
    link = Link()
    link.v.params.set("ADRC_Z_WC", 1.5)
    link.open(ftp.PARAM_FILE + "?withdefaults=1")
    data = b"".join(r[6] for r in link.send(ftp.BURST_READ_FILE, size=239))
    decoded = decode_param_pck(data)
    assert decoded.magic == 0x671C
    assert [p.name for p in decoded.params if p.default is not None] == ["ADRC_Z_WC"]
    link.open(ftp.PARAM_FILE + "?start=2&count=3")
    data = b"".join(r[6] for r in link.send(ftp.BURST_READ_FILE, size=239))
    sliced = decode_param_pck(data)
    names = [spec.name for spec in link.v.params.specs]
    assert (sliced.count, sliced.total) == (3, len(names))
    assert [p.name for p in sliced.params] == names[2:5]


@pytest.mark.parametrize(
    "path", ["@PARAM/other.pck", "/APM/LOGS/1.BIN", "@PARAM/param.pck?withdefaults=2", "@SYS/x"]
)
def test_any_other_path_is_file_not_found(path):
    link = Link()
    assert nak_code(link.open(path)) == ftp.FILE_NOT_FOUND
    assert nak_code(link.send(ftp.LIST_DIRECTORY, path.encode())) == ftp.FILE_NOT_FOUND


def test_writes_reads_without_a_file_and_unknown_opcodes_are_refused_by_name():
    link = Link()
    assert nak_code(link.send(ftp.CREATE_FILE, ftp.PARAM_FILE.encode())) == ftp.FILE_PROTECTED
    assert nak_code(link.send(ftp.REMOVE_FILE, b"/APM/x")) == ftp.FILE_NOT_FOUND
    assert nak_code(link.send(ftp.READ_FILE, size=10)) == ftp.FILE_NOT_FOUND
    assert nak_code(link.send(ftp.BURST_READ_FILE, size=239)) == ftp.FILE_NOT_FOUND
    assert nak_code(link.send(99)) == ftp.UNKNOWN_COMMAND
    assert nak_code(link.send(ftp.OPEN_FILE_RO, b"", size=0)) == ftp.INVALID_DATA_SIZE
    assert link.send(ftp.OPEN_FILE_RO, ftp.PARAM_FILE.encode(), component=190) == []


def test_terminate_and_reset_close_the_sender_s_sessions():
    link = Link()
    link.open(session=1)
    link.open(session=2)
    (ack,) = link.send(ftp.TERMINATE_SESSION, session=1)
    assert (ack[2], ack[1]) == (ftp.ACK, 1)
    assert nak_code(link.send(ftp.READ_FILE, session=1, size=10)) == ftp.FILE_NOT_FOUND
    assert link.send(ftp.READ_FILE, session=2, size=10)[0][2] == ftp.ACK
    (ack,) = link.send(ftp.RESET_SESSIONS)
    assert ack[2] == ftp.ACK
    assert nak_code(link.send(ftp.READ_FILE, session=2, size=10)) == ftp.FILE_NOT_FOUND


def test_sessions_are_bounded_and_an_idle_one_is_taken_over():
    link = Link()
    for session in range(ftp.SESSIONS_MAX):
        assert link.open(session=session, now=0.0)[0][2] == ftp.ACK
    assert nak_code(link.open(session=99, now=1.0)) == ftp.NO_SESSIONS_AVAILABLE
    assert link.open(session=99, now=ftp.SESSION_IDLE_S + 0.5)[0][2] == ftp.ACK
