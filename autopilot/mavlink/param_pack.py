"""``@PARAM/param.pck``: every parameter in one file, in ArduPilot's packed format.

QGroundControl and MAVProxy (``param ftp``) download this file over MAVLink FTP before they
fall back to PARAM_REQUEST_LIST. The format is ArduPilot's (libraries/AP_Filesystem/
AP_Filesystem_Param.cpp):

- a header of three little-endian uint16: magic 0x671B (0x671C when defaults are included),
  the number of parameters in the file, the vehicle's total;
- then per parameter one byte ``type | flags << 4`` (AP_Param types: INT8 1, INT16 2, INT32 3,
  FLOAT 4; flag 1: a default follows the value), one byte ``common | (suffix_len - 1) << 4``
  (how many leading characters the name shares with the previous one, 0..15, and the length
  of the rest, 1..16), the rest of the name, the value (little-endian) and, with flag 1,
  the default;
- zero bytes before an entry are padding: an entry whose end would fall less than a value's
  size past a boundary of the reader's block size is moved up to end exactly that far, so its
  (last) value starts a block. ArduPilot does so because it packs the file while it is read;
  this vehicle packs a snapshot at OpenFileRO and pads the same way for byte-equal files.

Integer parameters go as INT32 and real ones as FLOAT, the types PARAM_VALUE gives them.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from autopilot.mavlink.param_service import ParamService, coerce

MAGIC = 0x671B
MAGIC_WITH_DEFAULTS = 0x671C
HEADER = struct.Struct("<HHH")
INT32, FLOAT = 3, 4
"""AP_Param's ``ap_var_type`` numbers of the two types this vehicle has."""
VALUE_FORMAT = {INT32: "<i", FLOAT: "<f"}
WITH_DEFAULT = 1
"""Entry flag: the default follows the value."""
NAME_MAX = 16
COMMON_MAX = 15
"""The common-prefix length has four bits."""


@dataclass(frozen=True)
class PackedParam:
    """One parameter as the file carries it."""

    name: str
    kind: int
    """INT32 or FLOAT."""
    value: float
    default: float


def from_service(params: ParamService) -> list[PackedParam]:
    """Every parameter of the service as it is now, in its index order, with its default."""
    values = params.values()
    return [
        PackedParam(
            spec.name,
            INT32 if spec.integer else FLOAT,
            values[spec.name],
            coerce(spec, spec.default),
        )
        for spec in params.specs
    ]


def _common_prefix(a: str, b: str) -> int:
    n = 0
    for x, y in zip(a, b, strict=False):
        if x != y:
            break
        n += 1
    return n


def _entry(param: PackedParam, previous: str, with_default: bool) -> tuple[bytes, int]:
    """One entry's bytes and the size of its value."""
    name = param.name.encode("ascii")
    if not 0 < len(name) <= NAME_MAX:
        raise ValueError(f"parameter name {param.name!r} does not fit param.pck")
    common = min(_common_prefix(param.name, previous), COMMON_MAX, len(name) - 1)
    suffix = name[common:]
    fmt = VALUE_FORMAT[param.kind]
    value = struct.pack(fmt, int(param.value) if param.kind == INT32 else param.value)
    flags = 0
    if with_default and param.value != param.default:
        flags = WITH_DEFAULT
        value += struct.pack(fmt, int(param.default) if param.kind == INT32 else param.default)
    head = bytes([param.kind | flags << 4, common | (len(suffix) - 1) << 4])
    return head + suffix + value, struct.calcsize(fmt)


def pack(
    params: list[PackedParam],
    block: int,
    *,
    with_defaults: bool = False,
    total: int | None = None,
) -> bytes:
    """The file of ``params`` for a reader of ``block``-byte reads. ``total`` is the vehicle's
    count when ``params`` are a slice of them (``?start=&count=``); with ``with_defaults``
    each entry whose value is not its default carries the default too."""
    if block < 1:
        raise ValueError(f"block size {block} is not positive")
    out = bytearray(
        HEADER.pack(
            MAGIC_WITH_DEFAULTS if with_defaults else MAGIC,
            len(params),
            len(params) if total is None else total,
        )
    )
    previous = ""
    for param in params:
        entry, value_size = _entry(param, previous, with_defaults)
        into_block = (len(out) + len(entry)) % block
        if value_size > 1 and 0 < into_block < value_size:
            out += bytes(value_size - into_block)
        out += entry
        previous = param.name
    return bytes(out)
