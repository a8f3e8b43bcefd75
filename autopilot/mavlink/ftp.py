"""MAVLink FTP: the vehicle has no files, so every request gets a NAK (unknown command).

MAVProxy tries FTP for the parameters at every connect and, unanswered, fell back to
PARAM_REQUEST_LIST only after ~11 s; a NAK sends it there at once.
"""

from __future__ import annotations

import struct

from pymavlink.dialects.v20 import common as mavlink

NAK, UNKNOWN_COMMAND = 129, 7
PAYLOAD = 251


def refusal(request: mavlink.MAVLink_message) -> mavlink.MAVLink_file_transfer_protocol_message:
    """The NAK answering ``request``: its sequence number + 1, its session and opcode."""
    seq, session, opcode = struct.unpack_from("<HBB", bytes(request.payload[:4]))
    header = struct.pack("<HBBBBBBI", (seq + 1) & 0xFFFF, session, NAK, 1, opcode, 0, 0, 0)
    payload = header + bytes([UNKNOWN_COMMAND])
    return mavlink.MAVLink_file_transfer_protocol_message(
        0,
        request.get_srcSystem(),
        request.get_srcComponent(),
        list(payload + bytes(PAYLOAD - len(payload))),
    )
