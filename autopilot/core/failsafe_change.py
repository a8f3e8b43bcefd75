"""What a failsafe tells the commander and the ground station when it trips or clears."""

from __future__ import annotations

from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink


@dataclass(frozen=True)
class FailsafeChange:
    """A failsafe tripped or cleared (or repeats its warning), for the commander to act on and
    the ground station to read: ``severity`` is the STATUSTEXT's, by default CRITICAL for a
    trip and INFO for a clear."""

    kind: str
    tripped: bool
    text: str
    severity: int | None = None

    def __post_init__(self) -> None:
        if self.severity is None:
            severity = mavlink.MAV_SEVERITY_CRITICAL if self.tripped else mavlink.MAV_SEVERITY_INFO
            object.__setattr__(self, "severity", severity)
