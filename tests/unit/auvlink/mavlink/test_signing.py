"""Signing keys: the file checks, and signed MAVLink 2 over a real UDP link."""

from __future__ import annotations

import os

import pytest
from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from auvlink.mavlink.signing import load_signing_key, setup_signing, write_signing_key
from groundstation.link import Timing, VehicleLink
from tests.support.vehicle_end import VehicleHarness, free_udp_port

KEY = bytes(range(32))


def _key_file(tmp_path, text: str, mode: int = 0o600):
    path = tmp_path / "key"
    path.write_text(text)
    os.chmod(path, mode)
    return path


def test_a_good_key_file_loads(tmp_path):
    assert load_signing_key(_key_file(tmp_path, KEY.hex() + "\n")) == KEY
    assert load_signing_key(_key_file(tmp_path, "  " + KEY.hex().upper() + "  ")) == KEY


def test_write_then_load_round_trips_with_owner_only_mode(tmp_path):
    path = tmp_path / "new.key"
    write_signing_key(path, KEY)
    assert os.stat(path).st_mode & 0o777 == 0o600
    assert load_signing_key(path) == KEY


@pytest.mark.parametrize(
    ("text", "mode", "message"),
    [
        (KEY.hex(), 0o644, "readable by others"),
        (KEY.hex(), 0o640, "chmod 600"),
        (KEY.hex()[:-2], 0o600, "62 characters, expected 64"),
        ("g" * 64, 0o600, "not hexadecimal"),
        (KEY.hex() + "\n" + KEY.hex(), 0o600, "one line"),
        ("", 0o600, "one line"),
    ],
)
def test_bad_key_files_are_refused_in_one_line(tmp_path, text, mode, message):
    with pytest.raises(UserError) as err:
        load_signing_key(_key_file(tmp_path, text, mode))
    assert message in str(err.value)
    assert "\n" not in str(err.value)
    assert str(tmp_path / "key") in str(err.value)


def test_a_missing_key_file_is_named(tmp_path):
    with pytest.raises(UserError, match="not found"):
        load_signing_key(tmp_path / "absent")


def test_signed_bytes_are_checked_by_the_parser():
    heartbeat = mavlink.MAVLink_heartbeat_message(12, 3, 0, 19, 4, 3)
    tx = mavlink.MAVLink(None, 1, 1)
    setup_signing(tx, KEY)
    signed = heartbeat.pack(tx)
    unsigned = heartbeat.pack(mavlink.MAVLink(None, 1, 1))

    def parse(data: bytes, key: bytes) -> str:
        rx = mavlink.MAVLink(None, 255, 190)
        rx.robust_parsing = True
        setup_signing(rx, key)
        return rx.parse_buffer(data)[0].get_type()

    assert parse(signed, KEY) == "HEARTBEAT"
    assert parse(signed, bytes(32)) == "BAD_DATA"
    assert parse(unsigned, KEY) == "BAD_DATA"


def test_a_signed_link_works_with_the_key_and_explains_without_it():
    port = free_udp_port()
    url = f"udpin:127.0.0.1:{port}"
    with VehicleHarness(port, key=KEY) as vehicle:
        with VehicleLink(url, KEY, wait=3) as link:
            link.arm()
        assert vehicle.armed
        with pytest.raises(UserError, match="bad or missing signature"):
            VehicleLink(url, bytes(32), wait=0.5)
        fast = Timing(answer_timeout=0.1, attempts=2)
        with (
            VehicleLink(url, wait=3, timing=fast) as unsigned,
            pytest.raises(UserError, match="the vehicle signs its messages"),
        ):
            unsigned.disarm()
        assert vehicle.armed
