"""Mission files: QGC WPL 110 text and QGroundControl .plan JSON, to and from RawMissionItem.

Files hold x/y as floats (degrees for global frames, metres for local ones); the items hold
them in MISSION_ITEM_INT's integer form (lat/lon * 1e7, metres * 1e4).

Home. A WPL file is the vehicle's mission row by row: written for ArduPilot (Mission Planner,
QGC, a download from an ArduPilot vehicle) it carries home in row 0, and it is sent as it is,
as MAVProxy's ``wp load`` sends it. A .plan holds no home item: home is its
``plannedHomePosition``, which QGroundControl sends as item 0 to an ArduPilot vehicle and not
at all to a generic one; its items carry ``doJumpId`` (1, 2, ...) and a DO_JUMP's param1 is
the target's doJumpId, which QGC's MissionController turns into the target's sequence number
when it loads a plan. ``MissionFile.for_vehicle`` does the same for either convention.

pymavlink's MAVWPLoader is not used: it cannot say which line is wrong, and it writes six
decimals, which loses the 1e-7 degree resolution of the integer form.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from auvlink.mavlink.mission_items import GLOBAL_FRAMES, home_item, xy_scale
from auvlink.records import RawMissionItem

JUMP = mavlink.MAV_CMD_DO_JUMP
Position = tuple[float, float, float]
"""Latitude, longitude (degrees) and altitude (m, negative below the surface)."""


@dataclass(frozen=True)
class MissionFile:
    """A mission file's items, and what the vehicle's convention needs to send them.

    ``jump_ids`` (one per item) is None for a file that is the vehicle's rows as they are (a
    WPL); otherwise the items start after home, which is ``home`` (a .plan's planned home) or
    the vehicle's own, and each DO_JUMP's param1 is a doJumpId of ``jump_ids``.
    """

    items: tuple[RawMissionItem, ...]
    home: Position | None = None
    jump_ids: tuple[int, ...] | None = None

    @classmethod
    def after_home(cls, items: Sequence[RawMissionItem]) -> MissionFile:
        """Items that start after home, without jumps (a generated mission: the spiral)."""
        return cls(tuple(items), None, tuple(range(1, len(items) + 1)))

    def for_vehicle(
        self, home_first: bool, vehicle_home: Callable[[], Position]
    ) -> list[RawMissionItem]:
        """The items to upload: as they are for a WPL; else numbered from 1 after a home item
        (``home_first``, ArduPilot's convention; the planned home, else ``vehicle_home()``) or
        from 0, with each DO_JUMP's doJumpId turned into its target's seq, as QGC does."""
        if self.jump_ids is None:
            return list(self.items)
        first = 1 if home_first else 0
        seq_of = {jump_id: first + i for i, jump_id in enumerate(self.jump_ids)}
        out = [home_item(*(self.home or vehicle_home()))] if home_first else []
        for i, item in enumerate(self.items):
            if item.command == JUMP:
                item = replace(item, param1=float(seq_of[int(item.param1)]))
            out.append(replace(item, seq=first + i))
        return out


WPL_HEADER = "QGC WPL 110"
WPL_FIELDS = "INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 X Y Z AUTOCONTINUE"
_INT32 = 2**31


def _to_int_xy(frame: int, x: float, y: float, where: str) -> tuple[int, int]:
    scale = xy_scale(frame)
    out = []
    for axis, value in (("x", x), ("y", y)):
        if scale == 1.0 and math.isnan(value):
            value = 0.0  # an unused param5/6 of a non-positional item: the int form has no NaN
        if not math.isfinite(value):
            raise UserError(f"{where}: {axis} must be a finite number, got {value}")
        scaled = round(value * scale)
        if not -_INT32 <= scaled < _INT32:
            raise UserError(f"{where}: {axis} = {value:g} is out of range for frame {frame}")
        out.append(scaled)
    return out[0], out[1]


def _float_xy(item: RawMissionItem) -> tuple[float, float]:
    if not item.is_int:
        return item.x, item.y
    scale = xy_scale(item.frame)
    return item.x / scale, item.y / scale


def _make_item(
    seq: int, frame: int, command: int, params: Sequence[float], autocontinue: int, where: str
) -> RawMissionItem:
    if not 0 <= frame <= 255:
        raise UserError(f"{where}: frame {frame} is not a MAV_FRAME number")
    if not 0 <= command <= 65535:
        raise UserError(f"{where}: command {command} is not a MAV_CMD number")
    x, y = _to_int_xy(frame, params[4], params[5], where)
    return RawMissionItem(
        seq=seq,
        frame=frame,
        command=command,
        param1=params[0],
        param2=params[1],
        param3=params[2],
        param4=params[3],
        x=x,
        y=y,
        z=params[6],
        autocontinue=1 if autocontinue else 0,
        is_int=True,
    )


# --- QGC WPL 110 ----------------------------------------------------------------------------


def parse_wpl(text: str, source: str = "<mission>") -> list[RawMissionItem]:
    """Items of a QGC WPL 110 file; UserError naming ``source:line`` for anything else."""
    lines = text.splitlines()
    first = next((n for n, line in enumerate(lines) if line.strip()), None)
    if first is None:
        raise UserError(f"{source}: empty file, not a {WPL_HEADER} mission")
    if lines[first].strip() != WPL_HEADER:
        raise UserError(
            f"{source}:{first + 1}: not a mission file: expected {WPL_HEADER!r}, "
            f"found {lines[first].strip()[:40]!r}"
        )
    items: list[RawMissionItem] = []
    for n, line in enumerate(lines[first + 1 :], start=first + 2):
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        where = f"{source}:{n}"
        if len(words) != 12:
            raise UserError(f"{where}: expected 12 fields ({WPL_FIELDS}), found {len(words)}")
        try:
            index, _current, frame, command = (int(w) for w in words[:4])
            params = [float(w) for w in words[4:11]]
            autocontinue = int(words[11])
        except ValueError:
            raise UserError(f"{where}: expected numbers ({WPL_FIELDS}): {line.strip()}") from None
        if index != len(items):
            raise UserError(f"{where}: item index {index}, expected {len(items)}")
        items.append(_make_item(index, frame, command, params, autocontinue, where))
    return items


def _num(value: float) -> str:
    if isinstance(value, int) or (math.isfinite(value) and value == int(value)):
        return str(int(value))
    return repr(float(value))


def format_wpl(items: Sequence[RawMissionItem]) -> str:
    """QGC WPL 110 text; shortest exact decimals, so the integer form survives a round trip."""
    out = [WPL_HEADER]
    for seq, item in enumerate(items):
        x, y = _float_xy(item)
        fields = [
            str(seq),
            "1" if seq == 0 else "0",
            str(item.frame),
            str(item.command),
            *(_num(v) for v in (item.param1, item.param2, item.param3, item.param4, x, y, item.z)),
            str(item.autocontinue),
        ]
        out.append("\t".join(fields))
    return "\n".join(out) + "\n"


# --- QGroundControl .plan -------------------------------------------------------------------


def _plan_number(value: object, where: str) -> float:
    if value is None:
        return math.nan  # QGC writes NaN as null
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise UserError(f"{where}: expected a number, found {value!r}")
    return float(value)


def parse_plan(text: str, source: str = "<mission>") -> MissionFile:
    """A QGroundControl .plan file (SimpleItems only): its items, planned home and doJumpIds."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{source}:{exc.lineno}: not a mission file: {exc.msg}") from None
    if not isinstance(doc, dict) or doc.get("fileType") != "Plan":
        raise UserError(f'{source}: not a QGroundControl plan (no "fileType": "Plan")')
    mission = doc.get("mission")
    raw_items = mission.get("items") if isinstance(mission, dict) else None
    if not isinstance(raw_items, list):
        raise UserError(f"{source}: the plan has no mission.items list")
    items: list[RawMissionItem] = []
    jump_ids: list[int] = []
    for i, raw in enumerate(raw_items):
        where = f"{source}: mission item {i}"
        if not isinstance(raw, dict):
            raise UserError(f"{where}: expected an object")
        kind = raw.get("type", "SimpleItem")
        if kind == "ComplexItem":
            name = raw.get("complexItemType", "complex item")
            raise UserError(
                f"{where} is a QGroundControl ComplexItem ({name}), which this ground station "
                "cannot expand: replace it with simple waypoints"
            )
        if kind != "SimpleItem":
            raise UserError(f"{where}: unknown item type {kind!r}")
        params = raw.get("params")
        if not isinstance(params, list) or len(params) != 7:
            raise UserError(f'{where}: "params" must be a list of 7 numbers')
        values = [_plan_number(v, where) for v in params]
        try:
            frame, command = int(raw["frame"]), int(raw["command"])
        except (KeyError, TypeError, ValueError):
            raise UserError(f'{where}: needs integer "frame" and "command"') from None
        jump_id = raw.get("doJumpId", i + 1)
        if isinstance(jump_id, bool) or not isinstance(jump_id, int) or jump_id < 1:
            raise UserError(f'{where}: "doJumpId" must be a whole number from 1, not {jump_id!r}')
        if jump_id in jump_ids:
            raise UserError(f"{where}: doJumpId {jump_id} is item {jump_ids.index(jump_id)}'s too")
        jump_ids.append(jump_id)
        autocontinue = raw.get("autoContinue", True)
        items.append(_make_item(len(items), frame, command, values, int(bool(autocontinue)), where))
    for i, item in enumerate(items):
        target = item.param1
        whole = math.isfinite(target) and target == int(target)
        if item.command == JUMP and not (whole and int(target) in jump_ids):
            raise UserError(
                f"{source}: mission item {i}: DO_JUMP to doJumpId {target:g}, which no item has"
            )
    home = _planned_home(mission.get("plannedHomePosition"), source)
    return MissionFile(tuple(items), home, tuple(jump_ids))


def _planned_home(value: object, source: str) -> Position | None:
    """QGC's plannedHomePosition, [latitude, longitude, altitude]; None if the plan has none."""
    if value is None:
        return None
    where = f"{source}: plannedHomePosition"
    if not isinstance(value, list) or len(value) != 3:
        raise UserError(f"{where} must be [latitude, longitude, altitude]")
    lat, lon, alt = (_plan_number(v, where) for v in value)
    if not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
        raise UserError(f"{where}: {lat}, {lon} is not a latitude and longitude")
    return lat, lon, 0.0 if math.isnan(alt) else alt


def _json_number(value: float) -> float | int | None:
    if not math.isfinite(value):
        return None
    return int(value) if value == int(value) else value


def format_plan(items: Sequence[RawMissionItem], home_first: bool = False) -> str:
    """A .plan that QGroundControl opens. With ``home_first`` (a download from an ArduPilot
    vehicle) item 0 is the planned home and the rest are the plan's items; otherwise home is
    the first global item (0, 0 without one). doJumpIds count the plan's items from 1, and a
    DO_JUMP's param1 becomes its target's doJumpId."""
    first = 1 if home_first and items else 0
    entries = []
    home = [0.0, 0.0, 0.0]
    if first:
        lat, lon = _float_xy(items[0])
        home = [lat, lon, items[0].z]
    for index, item in enumerate(items[first:]):
        x, y = _float_xy(item)
        if not first and item.frame in GLOBAL_FRAMES and home == [0.0, 0.0, 0.0]:
            home = [x, y, 0.0]
        p1 = item.param1 - first + 1 if item.command == JUMP else item.param1
        entries.append(
            {
                "type": "SimpleItem",
                "autoContinue": bool(item.autocontinue),
                "command": item.command,
                "doJumpId": index + 1,
                "frame": item.frame,
                "params": [
                    _json_number(v)
                    for v in (p1, item.param2, item.param3, item.param4, x, y, item.z)
                ],
            }
        )
    doc = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "auv-ladrc-sitl",
        "mission": {
            "version": 2,
            "firmwareType": mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
            "vehicleType": mavlink.MAV_TYPE_SUBMARINE,
            "cruiseSpeed": 1,
            "hoverSpeed": 1,
            "plannedHomePosition": home,
            "items": entries,
        },
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
    }
    return json.dumps(doc, indent=4) + "\n"


# --- files ----------------------------------------------------------------------------------


def _is_plan(path: Path, text: str) -> bool:
    return path.suffix.lower() == ".plan" or text.lstrip().startswith("{")


def read_mission(path: str | os.PathLike[str]) -> MissionFile:
    """A .plan (by suffix or a leading '{') or a QGC WPL 110 file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(f"mission file {p} not found") from None
    except UnicodeDecodeError:
        raise UserError(f"{p}: not a mission file (not text)") from None
    except OSError as exc:
        raise UserError(f"cannot read mission file {p}: {exc.strerror}") from None
    if _is_plan(p, text):
        return parse_plan(text, str(p))
    return MissionFile(tuple(parse_wpl(text, str(p))))


def write_mission(
    path: str | os.PathLike[str], items: Sequence[RawMissionItem], home_first: bool = False
) -> None:
    """Write items as .plan JSON if the name ends in .plan, else as QGC WPL 110 (the rows as
    they are); ``home_first``: item 0 is the vehicle's home (ArduPilot's convention)."""
    p = Path(path)
    text = format_plan(items, home_first) if p.suffix.lower() == ".plan" else format_wpl(items)
    try:
        p.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise UserError(f"cannot write mission file {p}: {exc.strerror}") from None
