"""``@PARAM/param.pck`` as packed from the real parameter table, read back by a decoder written
from the format's description (tools/qgc_connect.py) and by MAVProxy's own parser, the one its
``param ftp`` runs (MAVProxy/modules/lib/param_ftp.py)."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from MAVProxy.modules.lib.param_ftp import ftp_param_decode

from autopilot.mavlink import param_pack
from autopilot.mavlink.onboard import Onboard
from autopilot.mavlink.param_pack import FLOAT, INT32, PackedParam, from_service, pack
from auvlink.vehicle import load_vehicle
from tools.qgc_connect import decode_param_pck


def service():
    return Onboard.build(load_vehicle("auv")).params


def float32(values: dict[str, float]) -> dict[str, np.float32]:
    """Values as a float32 carries them (the file's and PARAM_VALUE's width)."""
    return {name: np.float32(v) for name, v in values.items()}


def test_every_parameter_round_trips_through_both_decoders():
    params = service()
    data = pack(from_service(params), 239)
    mine = decode_param_pck(data)
    assert (mine.magic, mine.count, mine.total) == (0x671B, len(params.specs), len(params.specs))
    assert [p.name for p in mine.params] == [spec.name for spec in params.specs]
    for spec, got in zip(params.specs, mine.params, strict=True):
        assert got.kind == (INT32 if spec.integer else FLOAT)
        assert np.float32(got.value) == np.float32(params.get(spec.name))
        assert got.default is None
    theirs = ftp_param_decode(data)
    assert theirs is not None and theirs.defaults is None
    assert float32({name.decode(): v for name, v, _ in theirs.params}) == float32(params.values())


def test_with_defaults_a_changed_value_carries_its_default():
    params = service()
    default = params.get("ADRC_Z_WC")
    params.set("ADRC_Z_WC", 1.5)
    data = pack(from_service(params), 239, with_defaults=True)
    mine = {p.name: p for p in decode_param_pck(data).params}
    assert decode_param_pck(data).magic == 0x671C
    assert (mine["ADRC_Z_WC"].value, mine["ADRC_Z_WC"].default) == (1.5, default)
    assert all(p.default is None for name, p in mine.items() if name != "ADRC_Z_WC")
    theirs = ftp_param_decode(data)
    assert dict((n.decode(), v) for n, v, _ in theirs.defaults)["ADRC_Z_WC"] == default
    assert dict((n.decode(), v) for n, v, _ in theirs.params)["ADRC_Z_WC"] == 1.5


def test_names_share_their_common_prefix_with_the_previous_entry():
    data = pack(
        [PackedParam("ADRC_X_WC", FLOAT, 1.0, 1.0), PackedParam("ADRC_X_WO", FLOAT, 2.0, 2.0)], 239
    )
    first = 6 + 2 + 9 + 4
    assert data[6:8] == bytes([FLOAT, 0 | 8 << 4]) and data[8:17] == b"ADRC_X_WC"
    assert data[first : first + 3] == bytes([FLOAT, 8 | 0 << 4]) + b"O"
    assert [p.name for p in decode_param_pck(data).params] == ["ADRC_X_WC", "ADRC_X_WO"]


def test_a_value_that_would_cross_a_block_boundary_is_padded_to_start_the_block():
    """6-byte header + a 7-byte entry would end 1 byte into the second 12-byte block: three
    zero bytes move it so that its value fills bytes 12..15, as AP_Filesystem_Param pads."""
    data = pack([PackedParam("A", INT32, -7, 0)], 12)
    assert data[6:9] == bytes(3)
    assert data[9:12] == bytes([INT32, 0]) + b"A"
    assert data[12:16] == struct.pack("<i", -7)
    assert decode_param_pck(data).params[0].value == -7
    assert ftp_param_decode(data).params[0][1] == -7


@pytest.mark.parametrize("block", [7, 11, 12, 16, 25, 80, 239])
def test_no_value_crosses_a_block_boundary_whatever_the_block(block):
    params = service()
    entries = from_service(params)
    data = pack(entries, block)
    decoded = {p.name: p.value for p in decode_param_pck(data).params}
    assert float32(decoded) == float32(params.values())
    at = 6
    for entry in entries:
        while data[at] == 0:
            at += 1
        end = at + 2 + (data[at + 1] >> 4) + 1 + 4
        assert (end - 4) // block == (end - 1) // block, entry.name
        at = end


def test_names_that_do_not_fit_and_blocks_that_are_not_sizes_are_refused():
    with pytest.raises(ValueError, match="does not fit"):
        pack([PackedParam("SEVENTEEN_LETTERS", FLOAT, 0.0, 0.0)], 239)
    with pytest.raises(ValueError, match="block size"):
        pack([], 0)
    assert param_pack.HEADER.unpack(pack([], 239)) == (0x671B, 0, 0)
