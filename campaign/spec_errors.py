"""The errors of a campaign spec, and how a message names the place of one."""

from __future__ import annotations


class SpecError(ValueError):
    """A campaign spec that cannot be run; the message names the line and the field."""


class SpecFieldError(Exception):
    """A field of the spec document that is wrong: its path there, and what is wrong."""

    def __init__(self, path: tuple, problem: str) -> None:
        super().__init__(problem)
        self.path = path
        self.problem = problem


def name_path(path: tuple, doc: dict) -> str:
    """How a message names a place: ``field seed``, ``event 2 (current), field speed``."""
    if path and path[0] == "event" and len(path) > 1 and isinstance(path[1], int):
        n = path[1]
        events = doc.get("event")
        kind = None
        if isinstance(events, list) and 0 < n <= len(events) and isinstance(events[n - 1], dict):
            kind = events[n - 1].get("type")
        what = f"event {n}" + (f" ({kind})" if isinstance(kind, str) else "")
        rest = ".".join(str(p) for p in path[2:])
        return f"{what}, field {rest}" if rest else what
    return "field " + ".".join(str(p) for p in path)
