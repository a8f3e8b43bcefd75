"""MAVLink 2 signing keys: one loader for the autopilot and the ground station.

A key file holds the 32-byte secret as 64 hexadecimal characters on one line. A secret that
others can read is no secret, so such a file is refused rather than silently used.
"""

from __future__ import annotations

import os
import stat
import time
from pathlib import Path
from typing import TYPE_CHECKING

from auvlink.cli import UserError

if TYPE_CHECKING:
    from pymavlink.dialects.v20.common import MAVLink

KEY_BYTES = 32
_SIGNING_EPOCH = 1420070400  # 2015-01-01T00:00:00Z, the MAVLink signing timestamp origin


def load_signing_key(path: str | os.PathLike[str]) -> bytes:
    """Read and check a key file; every failure is a one-line UserError naming the file."""
    p = Path(path)
    try:
        mode = p.stat().st_mode
        text = p.read_text(encoding="ascii")
    except FileNotFoundError:
        raise UserError(f"signing key file {p} not found") from None
    except UnicodeDecodeError:
        raise UserError(f"signing key file {p} is not text: expected 64 hex characters") from None
    except OSError as exc:
        raise UserError(f"cannot read signing key file {p}: {exc.strerror}") from None
    if not stat.S_ISREG(mode):
        raise UserError(f"signing key file {p} is not a regular file")
    if mode & (stat.S_IRGRP | stat.S_IROTH):
        raise UserError(
            f"signing key file {p} is readable by others (mode {stat.S_IMODE(mode):03o}); "
            f"run: chmod 600 {p}"
        )
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if len(lines) != 1:
        raise UserError(f"signing key file {p} must hold one line of 64 hex characters")
    word = lines[0]
    if len(word) != 2 * KEY_BYTES:
        raise UserError(
            f"signing key file {p} holds {len(word)} characters, expected {2 * KEY_BYTES} hex"
        )
    try:
        return bytes.fromhex(word)
    except ValueError:
        raise UserError(f"signing key file {p} is not hexadecimal") from None


def write_signing_key(path: str | os.PathLike[str], key: bytes) -> None:
    """Write a key file readable by its owner only (created with mode 600, never widened)."""
    if len(key) != KEY_BYTES:
        raise ValueError(f"a signing key is {KEY_BYTES} bytes, got {len(key)}")
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w", encoding="ascii") as f:
        f.write(key.hex() + "\n")
    os.chmod(path, 0o600)


def signing_timestamp(now: float | None = None) -> int:
    """The MAVLink signing timestamp (10 us units since 2015) for wall-clock time ``now``."""
    t = time.time() if now is None else now
    return int(max(t - _SIGNING_EPOCH, 0.0) * 100_000)


def _refuse_unsigned(mav: MAVLink, msg_id: int) -> bool:
    """pymavlink counts a message this refuses in ``signing.reject_count``."""
    return False


def setup_signing(mav: MAVLink, key: bytes, link_id: int = 0) -> None:
    """Sign outgoing and require signed incoming messages on a bare pymavlink MAVLink object.

    Unsigned or wrongly signed messages are then rejected by the parser (a BAD_DATA message
    when ``mav.robust_parsing`` is set, MAVError otherwise).
    """
    mav.signing.secret_key = key
    mav.signing.sign_outgoing = True
    mav.signing.allow_unsigned_callback = _refuse_unsigned  # refused, and counted as such
    mav.signing.link_id = link_id
    mav.signing.timestamp = signing_timestamp()
