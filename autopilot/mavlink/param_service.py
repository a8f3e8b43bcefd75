"""The parameter service: a typed table, the MAVLink parameter protocol, and a file that keeps it.

Pure like the mission service: ``handle(msg, now)`` answers PARAM_REQUEST_LIST,
PARAM_REQUEST_READ and PARAM_SET, ``tick(now)`` paces the PARAM_VALUE stream of a list
request (a few per call, so a 100 Hz loop is not flooded), and both return the messages to
send. A PARAM_SET is always answered by PARAM_VALUE, with the old value when it is refused.

Integer parameters travel C-cast in the float field, as ArduPilot (and pymavlink, MAVProxy)
do. Values that differ from their default are saved, atomically, to a JSON file.
"""

from __future__ import annotations

import json
import logging
import math
import os
import struct
import tempfile
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.defaults import nominal_gains
from autopilot.core.ladrc import AxisGains
from auvlink.mavlink.statustext import statustext
from auvlink.vehicle import load_vehicle

log = logging.getLogger(__name__)

REAL32 = mavlink.MAV_PARAM_TYPE_REAL32
INT32 = mavlink.MAV_PARAM_TYPE_INT32
NAME_MAX = 16
STREAM_PER_TICK = 5
"""PARAM_VALUEs of a list request sent per ``tick``."""
STREAM_INTERVAL_S = 0.02
"""Least time between two batches of the list stream: at most 250 PARAM_VALUE/s."""
FILE_VERSION = 1

ParamCallback = Callable[[str, float], None]


class ParamRefused(ValueError):  # noqa: N818 - reads as what happened to the value
    """A value the table does not take; the message says why."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: MAVLink name (<= 16 chars), MAV_PARAM_TYPE, default and bounds."""

    name: str
    default: float
    min: float
    max: float
    description: str
    type: int = REAL32

    def coerce(self, value: float) -> float:
        """The value as stored (float32-exact, or int), or ParamRefused saying why not."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParamRefused(f"{self.name}: {value!r} is not a number")
        if not math.isfinite(value):
            raise ParamRefused(f"{self.name}: {value} is not a finite number")
        if self.type == INT32:
            if value != int(value):
                raise ParamRefused(f"{self.name}: {value:g} is not an integer")
            value = int(value)
        elif self.min <= value <= self.max:
            value = float(str(np.float32(value)))  # what PARAM_VALUE can carry, shortest form
        if not self.min <= value <= self.max:
            raise ParamRefused(
                f"{self.name}: {value:g} is out of range [{self.min:g}, {self.max:g}]"
            )
        return value


def declare(
    name: str,
    default: float,
    min: float,
    max: float,
    description: str,
    *,
    type: int = REAL32,
) -> ParamSpec:
    """A checked ParamSpec: a bad declaration is a programming error, caught at start."""
    if not 0 < len(name) <= NAME_MAX or not name.isascii() or not name.isprintable() or " " in name:
        raise ValueError(f"parameter name {name!r}: 1..{NAME_MAX} printable ASCII, no spaces")
    if type not in (REAL32, INT32):
        raise ValueError(f"parameter {name}: type must be MAV_PARAM_TYPE_REAL32 or INT32")
    if not (math.isfinite(min) and math.isfinite(max) and min <= max):
        raise ValueError(f"parameter {name}: bounds [{min}, {max}] are not finite and ordered")
    spec = ParamSpec(name, default, min, max, description, type)
    try:
        spec.coerce(default)
    except ParamRefused as exc:
        raise ValueError(f"parameter {name}: default {exc}") from None
    return spec


def standard_parameters(gains: Mapping[str, AxisGains] | None = None) -> list[ParamSpec]:
    """The autopilot's parameters: LADRC bandwidths and b0 per axis, failsafes.

    ``gains`` gives the defaults per axis; the bundled vehicle's nominal gains when omitted.
    """
    if gains is None:
        gains = nominal_gains(load_vehicle("auv"))
    specs = []
    for axis, g in gains.items():
        tag = axis.upper()
        specs += [
            declare(f"ADRC_{tag}_WC", g.wc, 0.05, 50.0, f"{axis}: closed-loop bandwidth, rad/s"),
            declare(f"ADRC_{tag}_W0", g.w0, 0.1, 500.0, f"{axis}: observer bandwidth, rad/s"),
            declare(f"ADRC_{tag}_B0", g.b0, 1e-6, 10.0, f"{axis}: input gain b0 = 1/m"),
        ]
    specs += [
        declare("FS_NAV_TIMEOUT", 1.0, 0.1, 60.0, "navigation fix lost after this, s"),
        declare("FS_GCS_TIMEOUT", 5.0, 0.5, 120.0, "ground station lost after this, s"),
        declare(
            "FS_GCS_ENABLE",
            1,
            0,
            4,
            "on GCS loss: 0 off, 1 warn, 2 disarm, 3 hold depth, 4 surface",
            type=INT32,
        ),
        declare(
            "MIS_END_ACTION",
            0,
            0,
            1,
            "end of an AUTO mission: 0 hold position, 1 surface",
            type=INT32,
        ),
    ]
    return specs


class ParamService:
    """The table of values, its protocol and its file.

    ``on_change(name, callback)`` lets the control loop retune: the callback gets
    ``(name, new_value)`` after a change and may raise ValueError to refuse the value.
    """

    def __init__(
        self,
        specs: Iterable[ParamSpec],
        path: str | os.PathLike[str] | None = None,
        *,
        system_id: int = 1,
        component_id: int = 1,
        per_tick: int = STREAM_PER_TICK,
        interval: float = STREAM_INTERVAL_S,
    ) -> None:
        self._specs = list(specs)
        self._index = {spec.name: i for i, spec in enumerate(self._specs)}
        if len(self._index) != len(self._specs):
            raise ValueError("duplicate parameter names")
        self._values: list[float] = [spec.default for spec in self._specs]
        self._callbacks: dict[str, list[ParamCallback]] = {}
        self.path = Path(path) if path is not None else None
        self.system_id = system_id
        self.component_id = component_id
        self.per_tick = per_tick
        self.interval = interval
        self.warnings: list[str] = []
        self._stream: list[int] = []
        self._stream_at = -math.inf
        self._handlers = {
            "PARAM_REQUEST_LIST": self._on_request_list,
            "PARAM_REQUEST_READ": self._on_request_read,
            "PARAM_SET": self._on_set,
        }
        if self.path is not None:
            self._load(self.path)

    # --- the table --------------------------------------------------------------------------

    @property
    def specs(self) -> tuple[ParamSpec, ...]:
        """The declared parameters, in index order."""
        return tuple(self._specs)

    def get(self, name: str) -> float:
        """The current value (KeyError for an unknown name)."""
        return self._values[self._index[name]]

    def values(self) -> dict[str, float]:
        """A snapshot of every value by name."""
        return {spec.name: v for spec, v in zip(self._specs, self._values, strict=True)}

    def on_change(self, name: str, callback: ParamCallback) -> None:
        """Call ``callback(name, value)`` after each change of ``name``."""
        if name not in self._index:
            raise KeyError(name)
        self._callbacks.setdefault(name, []).append(callback)

    def set(self, name: str, value: float) -> float:
        """Validate, store, notify and save; ParamRefused (old value kept) if it does not fit."""
        try:
            i = self._index[name]
        except KeyError:
            raise ParamRefused(f"unknown parameter {name}") from None
        new = self._specs[i].coerce(value)
        old = self._values[i]
        if new == old:
            return new
        self._values[i] = new
        done: list[ParamCallback] = []
        try:
            for callback in self._callbacks.get(name, ()):
                callback(name, new)
                done.append(callback)
        except ValueError as exc:
            self._values[i] = old
            for callback in done:
                callback(name, old)
            raise ParamRefused(f"{name}: {exc}") from None
        if self.path is not None:
            self.save()  # OSError: the value is in force, unsaved (the protocol says so)
        return new

    # --- persistence ------------------------------------------------------------------------

    def save(self) -> None:
        """Write the non-default values: temp file in the same folder, then rename.

        Atomic against a crash of the process. Not fsynced: that took up to 150 ms here, a
        stall of the control loop, and the file only has to survive the process, not the OS.
        """
        assert self.path is not None
        changed = {
            spec.name: v
            for spec, v in zip(self._specs, self._values, strict=True)
            if v != spec.default
        }
        doc = {"version": FILE_VERSION, "params": changed}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", dir=self.path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(doc, f, indent=1, sort_keys=True)
                f.write("\n")
            os.replace(tmp, self.path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def _warn(self, text: str) -> None:
        log.warning("%s", text)
        self.warnings.append(text)

    def _load(self, path: Path) -> None:
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return
        except OSError as exc:
            self._warn(f"cannot read parameter file {path} ({exc.strerror}); using defaults")
            return
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            self._warn(f"parameter file {path} is corrupt ({exc}); using defaults")
            return
        params = doc.get("params") if isinstance(doc, dict) else None
        if not isinstance(params, dict) or doc.get("version") != FILE_VERSION:
            self._warn(
                f"parameter file {path} is corrupt (not a version {FILE_VERSION} parameter "
                "file); using defaults"
            )
            return
        for name, value in params.items():
            i = self._index.get(name)
            if i is None:
                self._warn(f"parameter file {path}: ignoring unknown parameter {name}")
                continue
            try:
                self._values[i] = self._specs[i].coerce(value)
            except ParamRefused as exc:
                self._warn(f"parameter file {path}: {exc}; using the default")

    # --- the protocol -----------------------------------------------------------------------

    def handle(self, msg: mavlink.MAVLink_message, now: float) -> list[mavlink.MAVLink_message]:
        """Answer one received message; messages for another system/component are ignored."""
        handler = self._handlers.get(msg.get_type())
        if handler is None:
            return []
        if msg.target_system not in (0, self.system_id) or msg.target_component not in (
            0,
            self.component_id,
        ):
            return []
        return handler(msg)

    def tick(self, now: float) -> list[mavlink.MAVLink_message]:
        """The next few PARAM_VALUEs of a list request, at most one batch per ``interval``."""
        if not self._stream or now - self._stream_at < self.interval - 1e-9:
            return []
        self._stream_at = now
        batch, self._stream = self._stream[: self.per_tick], self._stream[self.per_tick :]
        return [self.value_message(i) for i in batch]

    @property
    def streaming(self) -> bool:
        """True while a list request is still being answered."""
        return bool(self._stream)

    def value_message(
        self, index: int, bytewise: bool = False
    ) -> mavlink.MAVLink_param_value_message:
        """PARAM_VALUE of the parameter at ``index``: C-cast, as this vehicle declares, or
        ``bytewise`` (an integer's bits in the float) to answer a sender that set it so."""
        spec = self._specs[index]
        value = float(self._values[index])
        if bytewise and spec.type == INT32:
            value = struct.unpack("<f", struct.pack("<i", int(value)))[0]
        return mavlink.MAVLink_param_value_message(
            spec.name.encode("ascii"), value, spec.type, len(self._specs), index
        )

    def _on_request_list(self, msg: mavlink.MAVLink_message) -> list:
        self._stream = list(range(len(self._specs)))
        return []

    def _on_request_read(self, msg: mavlink.MAVLink_message) -> list:
        if msg.param_index >= 0:
            if msg.param_index < len(self._specs):
                return [self.value_message(msg.param_index)]
            return statustext(f"No parameter with index {msg.param_index}")
        i = self._index.get(msg.param_id)
        if i is None:
            return statustext(f"Unknown parameter {msg.param_id}")
        return [self.value_message(i)]

    def _on_set(self, msg: mavlink.MAVLink_message) -> list:
        name = msg.param_id
        i = self._index.get(name)
        if i is None:
            return statustext(f"Unknown parameter {name}")
        value, bytewise = sent_value(self._specs[i], msg.param_value)
        try:
            self.set(name, value)
        except ParamRefused as exc:
            return [*statustext(f"Refused {exc}"), self.value_message(i, bytewise)]
        except OSError as exc:
            self._warn(f"could not save parameters to {self.path}: {exc}")
            return [
                *statustext(f"{name} set but not saved: {exc.strerror}"),
                self.value_message(i, bytewise),
            ]
        return [self.value_message(i, bytewise)]


def sent_value(spec: ParamSpec, value: float) -> tuple[float, bool]:
    """A PARAM_SET's value as its sender meant it, and whether it came bytewise.

    This vehicle declares C-cast encoding (ArduPilot's: pymavlink, MAVProxy, QGroundControl),
    but MAVSDK takes any autopilot that is not ArduPilot for PX4 and puts an integer's bits
    into the float: 3 arrives as 4.2e-45, a denormal that no parameter here can mean. For an
    integer parameter such a value is read back as its bits."""
    if spec.type == INT32 and value != 0.0 and abs(value) < 1e-30:
        return float(struct.unpack("<i", struct.pack("<f", value))[0]), True
    return value, False
