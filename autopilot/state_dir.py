"""The state directory: the parameters and the mission that survive a restart of the autopilot.

One folder per instance (``~/.local/state/auv-ladrc/instance-N``, ``--state-dir``), checked
writable at start so that a folder that cannot hold the mission is said then, not at the first
upload. Files are replaced atomically and durably (temp file, fsync, rename:
``auvlink.files.atomic_write_json``) by a writer thread, so that a slow disk never stalls the
control loop (an fsync took up to 150 ms here); what could not be written comes back from
``problems()`` for the vehicle to announce, and ``close`` writes what is still queued.

The files are strict JSON (RFC 8259 has no NaN): a mission item's number that is not finite
(NaN: not set, as a waypoint's yaw) is written null and read back as NaN; files written with
a bare NaN, as earlier versions did, still load.
"""

from __future__ import annotations

import json
import math
import os
import queue
import tempfile
import threading
from dataclasses import asdict, fields
from pathlib import Path

from auvlink.files import atomic_write_json
from auvlink.records import RawMissionItem

FILE_VERSION = 1
PARAMS_FILE = "params.json"
MISSION_FILE = "mission.json"
_ITEM_FIELDS = {f.name for f in fields(RawMissionItem)}
_NUMBER_FIELDS = frozenset(f.name for f in fields(RawMissionItem) if f.type in (float, "float"))
"""The float fields of an item: null in the file is NaN."""


class StateFileError(ValueError):
    """A stored file that cannot be read back; the message says why."""


class StateDirError(OSError):
    """The state directory cannot be used; the message says why."""


def default_state_dir(instance: int) -> Path:
    """Where an instance keeps its state: under $XDG_STATE_HOME, or ~/.local/state."""
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(
        os.path.expanduser("~"), ".local", "state"
    )
    return Path(base) / "auv-ladrc" / f"instance-{instance}"


class StateDir:
    """The folder and its writer thread."""

    def __init__(self, path: Path, home_item: bool = False) -> None:
        try:
            path.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryFile(dir=path):
                pass
        except OSError as exc:
            raise StateDirError(f"state directory {path}: {exc.strerror}") from None
        self.path = path
        self.home_item = home_item
        """The mission convention written and expected: item 0 home (ArduPilot's) or not. A
        mission kept under the other convention would have its first row misread."""
        self._queue: queue.Queue[tuple[Path, object] | None] = queue.Queue()
        self._problems: list[str] = []
        self._lock = threading.Lock()
        self._writer = threading.Thread(target=self._write_queued, name="state-dir", daemon=True)
        self._writer.start()

    # --- reading, at start -----------------------------------------------------------------

    def load_params(self) -> tuple[dict[str, object], list[str]]:
        """The stored parameter values, and warnings for a file that cannot be used."""
        path = self.path / PARAMS_FILE
        try:
            doc = self._read(path)
        except StateFileError as exc:
            return {}, [f"{exc}; using defaults"]
        if doc is None:
            return {}, []
        params = doc.get("params") if isinstance(doc, dict) else None
        if not isinstance(params, dict) or doc.get("version") != FILE_VERSION:
            return {}, [
                f"parameter file {path} is corrupt (not a version {FILE_VERSION} parameter "
                "file); using defaults"
            ]
        return params, []

    def load_mission(self) -> list[RawMissionItem]:
        """The stored mission (none without a file); StateFileError if it cannot be read."""
        path = self.path / MISSION_FILE
        doc = self._read(path)
        if doc is None:
            return []
        if not isinstance(doc, dict) or doc.get("version") != FILE_VERSION:
            raise StateFileError(f"mission file {path} is not a version {FILE_VERSION} mission")
        items = doc.get("items")
        if not isinstance(items, list) or not all(
            isinstance(i, dict) and set(i) == _ITEM_FIELDS for i in items
        ):
            raise StateFileError(f"mission file {path}: items are malformed")
        if doc.get("home_item", False) != self.home_item:  # files without it: item 0 flown
            kept = "with item 0 home" if not self.home_item else "with item 0 a real item"
            raise StateFileError(f"mission file {path} was kept {kept}, under the other identity")
        return [RawMissionItem(**_item_from_json(i)) for i in items]

    @staticmethod
    def _read(path: Path) -> object | None:
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except OSError as exc:
            raise StateFileError(f"cannot read {path} ({exc.strerror})") from None
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise StateFileError(f"{path} is corrupt ({exc})") from None

    # --- writing, while flying --------------------------------------------------------------

    def save_params(self, values: dict[str, float]) -> None:
        """Keep the parameter values that differ from their defaults."""
        self._queue.put((self.path / PARAMS_FILE, {"version": FILE_VERSION, "params": values}))

    def save_mission(self, items: tuple[RawMissionItem, ...]) -> None:
        """Keep the accepted mission."""
        doc = {
            "version": FILE_VERSION,
            "home_item": self.home_item,
            "items": [_item_to_json(i) for i in items],
        }
        self._queue.put((self.path / MISSION_FILE, doc))

    def problems(self) -> list[str]:
        """What could not be written since the last call, one line each."""
        with self._lock:
            out, self._problems = self._problems, []
        return out

    def close(self) -> None:
        """Write what is queued, then stop the writer."""
        self._queue.put(None)
        self._writer.join()

    def _write_queued(self) -> None:
        while (job := self._queue.get()) is not None:
            path, doc = job
            try:
                atomic_write_json(path, doc)
            except OSError as exc:
                what = "Mission" if path.name == MISSION_FILE else "Parameters"
                with self._lock:
                    self._problems.append(
                        f"{what} not saved, lost on restart: cannot write {path} ({exc.strerror})"
                    )


def _item_to_json(item: RawMissionItem) -> dict[str, object]:
    """An item's fields, a number that is not finite as null (strict JSON has no NaN)."""
    return {
        name: None if isinstance(value, float) and not math.isfinite(value) else value
        for name, value in asdict(item).items()
    }


def _item_from_json(row: dict[str, object]) -> dict[str, object]:
    """The fields read back: null in a float field is NaN."""
    return {
        name: math.nan if value is None and name in _NUMBER_FIELDS else value
        for name, value in row.items()
    }
