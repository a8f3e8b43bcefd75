"""MAVLink 2 framing of one message type without pymavlink's generic path.

The lockstep exchange sends ODOMETRY one way and HIL_ACTUATOR_CONTROLS the other ten thousand
times a second; pymavlink's generic pack and decode cost ~4 and ~10 us per message here, a
fifth of the pair's whole turn. ``FrameCodec`` does the same work for one message class with
its field layout, CRC extra and ``struct`` taken from pymavlink's generated class, so the wire
format cannot drift from the dialect. Its ``pack`` and ``unpack`` are compiled for the class
when the codec is made (straight-line code naming each field, as pymavlink's generated ``pack``
does), and a decoded message gets its attributes in one dictionary instead of through its
constructor: about half the cost of a loop over the fields. Only unsigned frames: a link with
signing on keeps pymavlink's path, which checks signatures.
"""

from __future__ import annotations

import struct
from collections.abc import Callable

from fastcrc import crc16
from pymavlink.dialects.v20 import common as mavlink

_HEAD = struct.Struct("<BBBBBB")
"""Payload length, incompat and compat flags, sequence, system, component (after the magic
byte, before the three bytes of the message id)."""
_CRC = struct.Struct("<H")
HEADER_LEN = 10
"""Bytes of a MAVLink 2 header, magic byte included."""

_PACK = """
def pack(msg, mav):
    payload = wire_pack({values}).rstrip(b"\\x00") or b"\\x00"
    seq = mav.seq
    mav.seq = (seq + 1) % 256
    mav.total_packets_sent += 1
    body = head_pack(len(payload), 0, 0, seq, mav.srcSystem, mav.srcComponent) + id_bytes + payload
    return b"\\xfd" + body + crc_pack(crc(body + crc_extra))
"""

_UNPACK = """
def unpack(frame):
    n = len(frame) - {header_len} - 2
    if n < 1 or frame[0] != 0xFD or frame[1] != n or frame[2] != 0:
        return None
    if frame[7:10] != id_bytes:
        return None
    if crc(frame[1 : {header_len} + n] + crc_extra) != crc_unpack_from(frame, {header_len} + n)[0]:
        return None
    if n < {size}:
        w = wire_unpack(frame[{header_len} : {header_len} + n] + bytes({size} - n))
    else:
        w = wire_unpack(frame[{header_len} : {header_len} + {size}])
    header = new(header_class)
    header.__dict__ = {{
        "mlen": n, "seq": frame[4], "srcSystem": frame[5], "srcComponent": frame[6],
        "msgId": {msgid}, "incompat_flags": 0, "compat_flags": frame[3],
    }}
    msg = new(msg_class)
    msg.__dict__ = {{
        "_header": header, "_msgbuf": bytearray(), {constants}, {fields}
    }}
    return msg
"""


class FrameCodec:
    """Pack and unpack unsigned MAVLink 2 frames of ``msg_class``.

    ``unpack`` returns an instance of ``msg_class`` carrying the sender's header and the
    attributes pymavlink's constructor gives it, so handlers cannot tell it from one pymavlink
    decoded; ``None`` when the frame is not a valid one of this type (wrong id, length or
    CRC), for the caller to count.
    """

    pack: Callable[[mavlink.MAVLink_message, mavlink.MAVLink], bytes]
    """The frame of a message from ``mav``'s system and component; advances ``mav.seq``."""
    unpack: Callable[[bytes], mavlink.MAVLink_message | None]
    """The message in one unsigned MAVLink 2 frame of this type, else None."""

    def __init__(self, msg_class: type[mavlink.MAVLink_message]) -> None:
        if "s" in msg_class.unpacker.format:
            raise ValueError(f"{msg_class.msgname}: text fields are not supported")
        self.msg_class = msg_class
        self.msgid: int = msg_class.id
        wire = msg_class.unpacker
        id_bytes = struct.pack("<HB", self.msgid & 0xFFFF, self.msgid >> 16)
        layout: dict[str, tuple[int, int]] = {}
        """Each field's first item in the wire tuple and its array length (0: a scalar)."""
        values, start = [], 0
        for i, name in enumerate(msg_class.ordered_fieldnames):
            count = msg_class.array_lengths[i]
            layout[name] = (start, count)
            values += [f"msg.{name}[{k}]" for k in range(count)] if count else [f"msg.{name}"]
            start += max(count, 1)
        slices = {
            name: f"[*w[{first}:{first + count}]]" if count else f"w[{first}]"
            for name, (first, count) in layout.items()
        }
        fields = ", ".join(f'"{name}": {slices[name]}' for name in msg_class.fieldnames)
        template = _template(msg_class, layout)
        constants = {
            key: value
            for key, value in template.items()
            if key not in ("_header", "_msgbuf") and key not in msg_class.fieldnames
        }
        scope: dict[str, object] = {f"constant{i}": v for i, v in enumerate(constants.values())}
        scope |= {
            "wire_pack": wire.pack,
            "wire_unpack": wire.unpack,
            "head_pack": _HEAD.pack,
            "crc": crc16.mcrf4xx,
            "crc_pack": _CRC.pack,
            "crc_unpack_from": _CRC.unpack_from,
            "crc_extra": bytes([msg_class.crc_extra]),
            "id_bytes": id_bytes,
            "new": object.__new__,
            "header_class": mavlink.MAVLink_header,
            "msg_class": msg_class,
        }
        source = _PACK.format(values=", ".join(values)) + _UNPACK.format(
            header_len=HEADER_LEN,
            size=wire.size,
            msgid=self.msgid,
            constants=", ".join(f'"{key}": constant{i}' for i, key in enumerate(constants)),
            fields=fields,
        )
        exec(compile(source, f"<frame codec {msg_class.msgname}>", "exec"), scope)
        self.pack = scope["pack"]  # type: ignore[assignment]
        self.unpack = scope["unpack"]  # type: ignore[assignment]


def _template(
    msg_class: type[mavlink.MAVLink_message], layout: dict[str, tuple[int, int]]
) -> dict[str, object]:
    """The attributes pymavlink's constructor gives a message of ``msg_class`` (its fields
    zero): the constants a decoded one must carry besides its fields and header."""
    wire = msg_class.unpacker.unpack(bytes(msg_class.unpacker.size))
    args = [
        list(wire[first : first + count]) if count else wire[first]
        for first, count in (layout[name] for name in msg_class.fieldnames)
    ]
    return dict(msg_class(*args).__dict__)
