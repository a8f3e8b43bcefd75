"""The stored mission on disk, so that it survives an autopilot restart."""

from __future__ import annotations

import json
from dataclasses import asdict, fields
from pathlib import Path

from auvlink.files import atomic_write_json
from auvlink.records import RawMissionItem

FILE_VERSION = 1
_FIELDS = {f.name for f in fields(RawMissionItem)}


class MissionFileError(ValueError):
    """A stored mission file that cannot be read back; the message says why."""


def save_mission(path: Path, items: tuple[RawMissionItem, ...]) -> None:
    atomic_write_json(path, {"version": FILE_VERSION, "items": [asdict(i) for i in items]})


def load_mission(path: Path) -> list[RawMissionItem]:
    """The items saved at ``path`` (none if there is no file); MissionFileError if corrupt."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return []
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MissionFileError(f"mission file {path} is corrupt: {exc}") from None
    if not isinstance(doc, dict) or doc.get("version") != FILE_VERSION:
        raise MissionFileError(f"mission file {path} is not a version {FILE_VERSION} mission")
    items = doc.get("items")
    if not isinstance(items, list) or not all(
        isinstance(i, dict) and set(i) == _FIELDS for i in items
    ):
        raise MissionFileError(f"mission file {path}: items are malformed")
    return [RawMissionItem(**i) for i in items]
