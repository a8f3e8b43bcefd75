"""STATUSTEXT: texts longer than one message, split by the sender and joined by the receiver.

MAVLink 2 splits a text into 50-character chunks that share an ``id`` and count up in
``chunk_seq``; a chunk shorter than 50 characters ends the text. ``id`` 0 is a whole text.
"""

from __future__ import annotations

import itertools

from pymavlink.dialects.v20 import common as mavlink

CHUNK = 50
NAV_FAILSAFE_TEXT = "Failsafe: navigation fix lost"
"""The vehicle's words when its navigation failsafe holds it at zero thrust: of the failsafes
it is the one that stops a mission without a mode change, so a ground station that follows a
mission looks for it (the others announce themselves and fly on, or change the mode)."""
_text_ids = itertools.count(1)


def statustext(
    text: str, severity: int = mavlink.MAV_SEVERITY_WARNING
) -> list[mavlink.MAVLink_statustext_message]:
    """STATUSTEXT messages for a text, split into chunks when over 50 characters."""
    if len(text) <= CHUNK:
        return [mavlink.MAVLink_statustext_message(severity, text.encode(), 0, 0)]
    text_id = next(_text_ids) % 65535 + 1
    raw = text.encode()
    parts = [raw[i : i + CHUNK] for i in range(0, len(raw), CHUNK)]
    if len(parts[-1]) == CHUNK:
        parts.append(b"")  # the receiver ends a text at the first chunk shorter than 50
    return [
        mavlink.MAVLink_statustext_message(severity, part, text_id, n)
        for n, part in enumerate(parts[:256])
    ]


class TextAssembler:
    """Joins received STATUSTEXT chunks into whole texts; keeps at most ``pending`` unfinished."""

    def __init__(self, pending: int = 8) -> None:
        self.pending = pending
        self._chunks: dict[int, dict[int, str]] = {}

    def add(self, msg: mavlink.MAVLink_message) -> str | None:
        """The whole text once ``msg`` completes one, else None."""
        if msg.id == 0:
            return msg.text
        parts = self._chunks.setdefault(msg.id, {})
        parts[msg.chunk_seq] = msg.text
        text = None
        if len(msg.text) < CHUNK:
            text = "".join(parts[k] for k in sorted(parts))
            del self._chunks[msg.id]
        while len(self._chunks) > self.pending:
            del self._chunks[next(iter(self._chunks))]
        return text
