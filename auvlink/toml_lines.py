"""Line numbers of TOML keys, for error messages that point into the user's file.

``tomllib`` gives values but no positions, so the text is read once for every key's line and
each is recorded under its full path: table headers, the n-th ``[[array]]`` table counted from
1, a sub-table of the last one (``[event.period]``), dotted keys (``scale.m11 = 1``). A field
inside an inline table has its key's line. Scenario, vehicle and campaign spec files all name
the offending line this way, so a typo is found by its line number.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

_HEADER = re.compile(r"^[ \t]*(\[\[?)[ \t]*([^\]]+?)[ \t]*\]\]?")
_KEY = re.compile(r"^[ \t]*((?:[A-Za-z0-9_\-]+|\"[^\"]*\"|'[^']*')(?:[ \t]*\.[ \t]*"
                  r"(?:[A-Za-z0-9_\-]+|\"[^\"]*\"|'[^']*'))*)[ \t]*=")  # fmt: skip
_PART = re.compile(r"\"[^\"]*\"|'[^']*'|[^.\s]+")
_FIELD = re.compile(r"(?P<key>[^.\[\]]+)(?:\[(?P<index>\d+)\])?")


class TomlLines:
    """Where keys are in one TOML text (lines counted from 1; None when not found)."""

    def __init__(self, text: str) -> None:
        self.where: dict[tuple, int] = {}
        counts: dict[tuple, int] = {}
        table: tuple = ()
        for i, line in enumerate(text.splitlines(), start=1):
            m = _HEADER.match(line)
            if m:
                keys = list(_split_key(m.group(2)))
                prefix: list = []
                for k in keys[:-1]:  # [event.scale]: a table of the last [[event]]
                    prefix.append(k)
                    if tuple(prefix) in counts:
                        prefix.append(counts[tuple(prefix)])
                whole = (*prefix, keys[-1])
                if m.group(1) == "[[":
                    counts[whole] = counts.get(whole, 0) + 1
                    self.where.setdefault(whole, i)
                    table = (*whole, counts[whole])
                else:
                    table = whole
                self.where.setdefault(table, i)
                continue
            m = _KEY.match(line)
            if m:
                keys = tuple(_split_key(m.group(1)))
                for n in range(1, len(keys) + 1):  # scale.m11 = ...: scale is here too
                    self.where.setdefault((*table, *keys[:n]), i)

    def find(self, path: tuple) -> int | None:
        """The line of ``path`` (keys, and array tables' numbers from 1), else of its nearest
        enclosing key or table; None when an array table it names is not there."""
        for n in range(len(path), 0, -1):
            line = self.where.get(tuple(path[:n]))
            if line is not None:
                return line
            if isinstance(path[n - 1], int):
                return None
        return None

    def top_level(self, key: str) -> int | None:
        """Line of ``key = ...`` before the first table, else of a ``[key]`` table header."""
        return self.where.get((key,))

    def in_table(self, table: str, key: str) -> int | None:
        """Line of ``key`` in the ``[table]`` section, else of its header."""
        if (table,) not in self.where:
            return None
        return self.find((table, key) if key else (table,))

    def in_array(self, table: str, n: int, key: str) -> int | None:
        """Line of ``key`` in the n-th ``[[table]]`` (from 1), else of that table's header."""
        return self.find((table, n, key) if key else (table, n))

    def locate(self, path: str) -> int | None:
        """Line of a field path as error messages spell it: ``name``, ``battery.capacity``,
        ``thrusters[2].motor`` (array index from 0)."""
        parts: list = []
        for piece in path.split("."):
            m = _FIELD.fullmatch(piece)
            if m is None:
                return None
            parts.append(m.group("key"))
            if m.group("index") is not None:
                parts.append(int(m.group("index")) + 1)
        if not parts or (parts[0],) not in self.where:
            return None
        return self.find(tuple(parts))


def _split_key(key: str) -> Iterator[str]:
    for part in _PART.findall(key):
        yield part.strip("\"'")
