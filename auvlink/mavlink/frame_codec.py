"""MAVLink 2 framing of one message type without pymavlink's generic path.

The lockstep exchange sends ODOMETRY one way and HIL_ACTUATOR_CONTROLS the other ten thousand
times a second; pymavlink's generic pack and decode cost ~4 and ~10 us per message here, a
fifth of the pair's whole turn. ``FrameCodec`` does the same work for one
message class with its field layout, CRC extra and ``struct`` taken from pymavlink's generated
class, so the wire format cannot drift from the dialect. Only unsigned frames: a link with
signing on keeps pymavlink's path, which checks signatures.
"""

from __future__ import annotations

import struct

from fastcrc import crc16
from pymavlink.dialects.v20 import common as mavlink

_HEADER = struct.Struct("<BBBBBBBHB")
_CRC = struct.Struct("<H")
HEADER_LEN = 10
"""Bytes of a MAVLink 2 header, magic byte included."""


class FrameCodec:
    """Pack and unpack unsigned MAVLink 2 frames of ``msg_class``.

    ``unpack`` returns an instance of ``msg_class`` carrying the sender's header, so handlers
    cannot tell it from one pymavlink decoded; ``None`` when the frame is not a valid one of
    this type (wrong id, length or CRC), for the caller to count.
    """

    def __init__(self, msg_class: type[mavlink.MAVLink_message]) -> None:
        if "s" in msg_class.unpacker.format:
            raise ValueError(f"{msg_class.msgname}: text fields are not supported")
        self.msg_class = msg_class
        self.msgid: int = msg_class.id
        self._struct: struct.Struct = msg_class.unpacker
        self._crc_extra = bytes([msg_class.crc_extra])
        self._id_bytes = struct.pack("<HB", self.msgid & 0xFFFF, self.msgid >> 16)
        self._wire_fields: list[tuple[str, int]] = [
            (name, msg_class.array_lengths[i])
            for i, name in enumerate(msg_class.ordered_fieldnames)
        ]
        slices, start = {}, 0
        for name, count in self._wire_fields:
            slices[name] = (start, count)
            start += max(count, 1)
        self._fields = [(name, *slices[name]) for name in msg_class.fieldnames]

    def pack(self, msg: mavlink.MAVLink_message, mav: mavlink.MAVLink) -> bytes:
        """The frame of ``msg`` from ``mav``'s system and component; advances ``mav.seq``."""
        values: list = []
        for name, count in self._wire_fields:
            if count:
                values.extend(getattr(msg, name))
            else:
                values.append(getattr(msg, name))
        payload = self._struct.pack(*values).rstrip(b"\x00") or b"\x00"
        header = _HEADER.pack(
            0xFD,
            len(payload),
            0,
            0,
            mav.seq,
            mav.srcSystem,
            mav.srcComponent,
            self.msgid & 0xFFFF,
            self.msgid >> 16,
        )
        mav.seq = (mav.seq + 1) % 256
        mav.total_packets_sent += 1
        body = header[1:] + payload
        return b"\xfd" + body + _CRC.pack(crc16.mcrf4xx(body + self._crc_extra))

    def unpack(self, frame: bytes) -> mavlink.MAVLink_message | None:
        """The message in one unsigned MAVLink 2 frame of this type, else None."""
        n = len(frame) - HEADER_LEN - 2
        if n < 1 or frame[0] != 0xFD or frame[1] != n or frame[2] != 0:
            return None
        if frame[7:10] != self._id_bytes:
            return None
        body = frame[1 : HEADER_LEN + n]
        if crc16.mcrf4xx(body + self._crc_extra) != _CRC.unpack_from(frame, HEADER_LEN + n)[0]:
            return None
        size = self._struct.size
        payload = frame[HEADER_LEN : HEADER_LEN + n]
        if n < size:
            payload += bytes(size - n)
        elif n > size:
            payload = payload[:size]
        wire = self._struct.unpack(payload)
        msg = self.msg_class(
            *[wire[start] if not count else list(wire[start : start + count])
              for _, start, count in self._fields]
        )  # fmt: skip
        msg._header = mavlink.MAVLink_header(
            self.msgid, 0, frame[3], n, frame[4], frame[5], frame[6]
        )
        return msg
