"""Line numbers of TOML keys, for error messages that point into the user's file.

``tomllib`` gives values but no positions, so the text is searched for them: a key before the
first table, a key in a ``[table]``, or a key in the n-th ``[[array]]`` table. A scenario and
a vehicle file both name the offending line this way, so a typo is found by its line number.
"""

from __future__ import annotations

import re

_TABLE = re.compile(r"^[ \t]*\[")
_PATH = re.compile(r"^(?P<table>[A-Za-z_][\w-]*)(\[(?P<index>\d+)\])?(\.(?P<key>[\w-]+))?")


class TomlLines:
    """Where keys are in one TOML text (lines counted from 1; None when not found)."""

    def __init__(self, text: str) -> None:
        self.lines = text.splitlines()

    def top_level(self, key: str) -> int | None:
        """Line of ``key = ...`` before the first table, else of a ``[key]`` table header."""
        first_table = next((i for i, s in enumerate(self.lines) if _TABLE.match(s)), None)
        found = self._find(key, 0, len(self.lines) if first_table is None else first_table)
        if found is None:
            header = re.compile(rf"^[ \t]*\[\[?[ \t]*{re.escape(key)}[ \t]*\]")
            found = next((i + 1 for i, s in enumerate(self.lines) if header.match(s)), None)
        return found

    def in_table(self, table: str, key: str) -> int | None:
        """Line of ``key`` in the ``[table]`` section, else of its header."""
        header = self._header(rf"\[[ \t]*{re.escape(table)}[ \t]*\]")
        if not header:
            return None
        start = header[0]
        return self._find(key, start + 1, self._end_of(start, table), table) or start + 1

    def in_array(self, table: str, n: int, key: str) -> int | None:
        """Line of ``key`` in the n-th ``[[table]]`` (from 1), else of that table's header."""
        headers = self._header(rf"\[\[[ \t]*{re.escape(table)}[ \t]*\]\]")
        if not 0 < n <= len(headers):
            return None
        start = headers[n - 1]
        return self._find(key, start + 1, self._end_of(start, table), table) or start + 1

    def locate(self, path: str) -> int | None:
        """Line of a field path as error messages spell it: ``name``, ``battery.capacity``,
        ``thrusters[2].motor`` (array index from 0)."""
        m = _PATH.match(path)
        if m is None:
            return None
        table, index, key = m.group("table"), m.group("index"), m.group("key")
        if index is not None:
            return self.in_array(table, int(index) + 1, key or "")
        if key is not None:
            return self.in_table(table, key)
        return self.top_level(table)

    def _header(self, pattern: str) -> list[int]:
        compiled = re.compile(rf"^[ \t]*{pattern}")
        return [i for i, s in enumerate(self.lines) if compiled.match(s)]

    def _end_of(self, start: int, table: str) -> int:
        """Where the table that starts at line index ``start`` ends: the next header that is
        not one of its own sub-tables (``[event.period]`` belongs to its ``[[event]]``)."""
        own = re.compile(rf"^[ \t]*\[[ \t]*{re.escape(table)}\.")
        for i in range(start + 1, len(self.lines)):
            line = self.lines[i]
            if _TABLE.match(line) and not own.match(line):
                return i
        return len(self.lines)

    def _find(self, key: str, start: int, end: int, table: str = "") -> int | None:
        if not key:
            return None
        k = re.escape(key)
        sub = rf"|\[[ \t]*{re.escape(table)}\.{k}[ \t]*\]" if table else ""
        pattern = re.compile(rf'^[ \t]*(["\']?{k}["\']?[ \t]*[.=]{sub})')
        for i in range(start, end):
            if pattern.match(self.lines[i]):
                return i + 1
        return None
