"""Mission files: QGC WPL 110 text and QGroundControl .plan JSON, to and from RawMissionItem.

Files hold x/y as floats (degrees for global frames, metres for local ones); the items hold
them in MISSION_ITEM_INT's integer form (lat/lon * 1e7, metres * 1e4). Item 0 of a file is the
vehicle's item 0: this vehicle has no home item.

pymavlink's MAVWPLoader is not used: it cannot say which line is wrong, and it writes six
decimals, which loses the 1e-7 degree resolution of the integer form.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from auvlink.mavlink.mission_items import GLOBAL_FRAMES, xy_scale
from auvlink.records import RawMissionItem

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


def parse_plan(text: str, source: str = "<mission>") -> list[RawMissionItem]:
    """Items of a QGroundControl .plan file (SimpleItems only)."""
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
        autocontinue = raw.get("autoContinue", True)
        items.append(_make_item(len(items), frame, command, values, int(bool(autocontinue)), where))
    return items


def _json_number(value: float) -> float | int | None:
    if not math.isfinite(value):
        return None
    return int(value) if value == int(value) else value


def format_plan(items: Sequence[RawMissionItem]) -> str:
    """A .plan that QGroundControl opens; home is the first global item (0, 0 without one)."""
    entries = []
    home = [0.0, 0.0, 0.0]
    for seq, item in enumerate(items):
        x, y = _float_xy(item)
        if item.frame in GLOBAL_FRAMES and home == [0.0, 0.0, 0.0]:
            home = [x, y, 0.0]
        entries.append(
            {
                "type": "SimpleItem",
                "autoContinue": bool(item.autocontinue),
                "command": item.command,
                "doJumpId": seq + 1,
                "frame": item.frame,
                "params": [
                    _json_number(v)
                    for v in (item.param1, item.param2, item.param3, item.param4, x, y, item.z)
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


def read_mission(path: str | os.PathLike[str]) -> list[RawMissionItem]:
    """Items of a .plan (by suffix or a leading '{') or a QGC WPL 110 file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(f"mission file {p} not found") from None
    except UnicodeDecodeError:
        raise UserError(f"{p}: not a mission file (not text)") from None
    except OSError as exc:
        raise UserError(f"cannot read mission file {p}: {exc.strerror}") from None
    return parse_plan(text, str(p)) if _is_plan(p, text) else parse_wpl(text, str(p))


def write_mission(path: str | os.PathLike[str], items: Sequence[RawMissionItem]) -> None:
    """Write items as .plan JSON if the name ends in .plan, else as QGC WPL 110."""
    p = Path(path)
    text = format_plan(items) if p.suffix.lower() == ".plan" else format_wpl(items)
    try:
        p.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise UserError(f"cannot write mission file {p}: {exc.strerror}") from None
