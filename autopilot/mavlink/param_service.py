"""The parameter service: the table of values and the MAVLink parameter protocol.

The declarations come from their owners in the core (``autopilot.core.parameters``): the
service keeps the values, hands each new value to its owner (which may refuse it) and answers
the protocol. Pure like the mission service: ``handle(msg, now)`` answers PARAM_REQUEST_LIST,
PARAM_REQUEST_READ and PARAM_SET, ``tick(now)`` paces the PARAM_VALUE stream of a list request
(a few per call, so a 100 Hz loop is not flooded), and both return the messages to send. A
PARAM_SET is always answered by PARAM_VALUE, with the old value when it is refused.

Integer parameters travel C-cast in the float field, as ArduPilot (and pymavlink, MAVProxy)
do. Persistence is the caller's: ``on_stored_change`` gets the values that differ from their
defaults after every change, and ``load`` takes such values back at start.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from functools import partial

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.parameters import ParamOwner, ParamSpec, apply_parameter
from auvlink.mavlink.statustext import statustext
from auvlink.mavlink.values import float_bits_as_int, int_bits_as_float, looks_bytewise

REAL32 = mavlink.MAV_PARAM_TYPE_REAL32
INT32 = mavlink.MAV_PARAM_TYPE_INT32
STREAM_PER_TICK = 5
"""PARAM_VALUEs of a list request sent per ``tick``."""
STREAM_INTERVAL_S = 0.02
"""Least time between two batches of the list stream: at most 250 PARAM_VALUE/s."""

FLOAT32_MAX = float(np.finfo(np.float32).max)

ParamCallback = Callable[[str, float], None]


class ParamRefused(ValueError):  # noqa: N818 - reads as what happened to the value
    """A value the table does not take; the message says why."""


def mav_type(spec: ParamSpec) -> int:
    """The MAV_PARAM_TYPE a parameter travels as."""
    return INT32 if spec.integer else REAL32


def coerce(spec: ParamSpec, value: float) -> float:
    """The value as stored (float32-exact, or int), or ParamRefused saying why not.

    A real value is judged as PARAM_SET carries it, in float32, against bounds rounded to
    float32 too: the wire's 1.1 is 1.10000002, above the declared 1.1, yet it is the bound
    (QGroundControl and MAVProxy send the bound so). A bound's float32 is stored as the bound.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParamRefused(f"{spec.name}: {value!r} is not a number")
    if not math.isfinite(value):
        raise ParamRefused(f"{spec.name}: {value} is not a finite number")
    if spec.integer:
        if value != int(value):
            raise ParamRefused(f"{spec.name}: {value:g} is not an integer")
        stored = int(value)
        in_range = spec.min <= stored <= spec.max
    elif abs(value) > FLOAT32_MAX:
        stored, in_range = value, False
    else:
        wire = np.float32(value)
        in_range = np.float32(spec.min) <= wire <= np.float32(spec.max)
        # what PARAM_VALUE can carry, in its shortest form, and never past a bound
        stored = min(max(float(str(wire)), spec.min), spec.max)
    if not in_range:
        raise ParamRefused(f"{spec.name}: {value:g} is out of range [{spec.min:g}, {spec.max:g}]")
    return stored


class ParamService:
    """The table of values and its protocol.

    ``on_change(name, callback)`` lets code react to a parameter: the callback gets
    ``(name, new_value)`` after a change and may raise ValueError to refuse the value.
    ``for_owners`` builds the table of owners' declarations, each value applied to the field
    its declaration binds (``autopilot.core.parameters.apply_parameter``).
    """

    def __init__(
        self,
        specs: Iterable[ParamSpec],
        *,
        system_id: int = 1,
        component_id: int = 1,
        per_tick: int = STREAM_PER_TICK,
        interval: float = STREAM_INTERVAL_S,
        on_stored_change: Callable[[dict[str, float]], None] | None = None,
    ) -> None:
        self._specs = list(specs)
        self._index = {spec.name: i for i, spec in enumerate(self._specs)}
        if len(self._index) != len(self._specs):
            raise ValueError("duplicate parameter names")
        self._defaults: list[float] = [coerce(spec, spec.default) for spec in self._specs]
        """Each default as stored (what ``stored_values`` compares with, on every change)."""
        self._values = list(self._defaults)
        self._callbacks: dict[str, list[ParamCallback]] = {}
        self.system_id = system_id
        self.component_id = component_id
        self.per_tick = per_tick
        self.interval = interval
        self.on_stored_change = on_stored_change
        self.owners: dict[str, ParamOwner] = {}
        """The object that reads each parameter (for ``for_owners`` tables)."""
        self._stream: list[int] = []
        self._stream_at = -math.inf
        self._handlers = {
            "PARAM_REQUEST_LIST": self._on_request_list,
            "PARAM_REQUEST_READ": self._on_request_read,
            "PARAM_SET": self._on_set,
        }

    @classmethod
    def for_owners(cls, owners: Iterable[ParamOwner], **kwargs) -> ParamService:
        """The parameters of every owner, each value set on the field its declaration names."""
        owners = list(owners)
        service = cls([spec for owner in owners for spec in owner.parameters()], **kwargs)
        for owner in owners:
            for spec in owner.parameters():
                service.on_change(spec.name, partial(apply_parameter, owner))
                service.owners[spec.name] = owner
        return service

    # --- the table --------------------------------------------------------------------------

    @property
    def messages(self) -> frozenset[str]:
        """The message types this service answers."""
        return frozenset(self._handlers)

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

    def stored_values(self) -> dict[str, float]:
        """The values that differ from their defaults: what is worth keeping on disk."""
        return {
            spec.name: v
            for spec, v, default in zip(self._specs, self._values, self._defaults, strict=True)
            if v != default
        }

    def on_change(self, name: str, callback: ParamCallback) -> None:
        """Call ``callback(name, value)`` after each change of ``name``."""
        if name not in self._index:
            raise KeyError(name)
        self._callbacks.setdefault(name, []).append(callback)

    def set(self, name: str, value: float) -> float:
        """Validate, store and notify; ParamRefused (old value kept) if it does not fit."""
        self._change(name, value)
        if self.on_stored_change is not None:
            self.on_stored_change(self.stored_values())
        return self.get(name)

    def load(self, stored: Mapping[str, object]) -> list[str]:
        """Take values kept from an earlier run (e.g. a file); each one that is unknown or
        refused keeps its default and is named in the warnings returned."""
        warnings = []
        for name, value in stored.items():
            if name not in self._index:
                warnings.append(f"ignoring unknown parameter {name}")
                continue
            try:
                self._change(name, value)  # type: ignore[arg-type]
            except ParamRefused as exc:
                warnings.append(f"{exc}; using the default")
        return warnings

    def _change(self, name: str, value: float) -> None:
        try:
            i = self._index[name]
        except KeyError:
            raise ParamRefused(f"unknown parameter {name}") from None
        new = coerce(self._specs[i], value)
        old = self._values[i]
        if new == old:
            return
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
        if bytewise and spec.integer:
            value = int_bits_as_float(int(value))
        return mavlink.MAVLink_param_value_message(
            spec.name.encode("ascii"), value, mav_type(spec), len(self._specs), index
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
        return [self.value_message(i, bytewise)]


def sent_value(spec: ParamSpec, value: float) -> tuple[float, bool]:
    """A PARAM_SET's value as its sender meant it, and whether it came bytewise.

    This vehicle declares C-cast encoding (ArduPilot's: pymavlink, MAVProxy, QGroundControl),
    but MAVSDK takes any autopilot that is not ArduPilot for PX4 and puts an integer's bits
    into the float: 3 arrives as 4.2e-45, a denormal that no parameter here can mean. For an
    integer parameter such a value is read back as its bits."""
    if spec.integer and looks_bytewise(value):
        return float(float_bits_as_int(value)), True
    return value, False
