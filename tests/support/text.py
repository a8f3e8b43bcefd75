"""Numbers read out of what the programs print: parsed and compared, never matched as
substrings ("dropped 400" is in "dropped 4000")."""

from __future__ import annotations

import re


def number(text: str, label: str) -> float:
    """The number after ``label`` in ``text`` (its last occurrence, as in an exit line that
    follows start-up lines): ``number("dropped 4000, x", "dropped") == 4000``, where a
    substring check for "dropped 400" would have passed too."""
    found = re.findall(rf"(?<![\w-]){re.escape(label)}[ =]*(-?\d+(?:\.\d+)?)(?!\.?\d)", text)
    if not found:
        raise AssertionError(f"no number after {label!r} in: {text[-500:]}")
    return float(found[-1])
