"""Parameters over the link: read, set (checked against what the vehicle kept), list."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from auvlink.mavlink.values import float32
from groundstation.link.core import LinkCore


@dataclass(frozen=True)
class ParamValue:
    """One parameter as the vehicle reported it."""

    name: str
    value: float
    type: int
    index: int
    count: int


class Parameters(LinkCore):
    """The parameter protocol (PARAM_REQUEST_READ/LIST, PARAM_SET, PARAM_VALUE)."""

    def param_get(self, name: str) -> ParamValue:
        """One parameter by name."""
        _check_param_name(name)
        ts, tc = self.target
        unknown = f"Unknown parameter {name}"

        def value_of(msg: mavlink.MAVLink_message) -> ParamValue | None:
            if msg.get_type() == "PARAM_VALUE" and msg.param_id == name:
                return _param_value(msg)
            if msg.get_type() == "STATUSTEXT" and self._texts and self._texts[-1] == unknown:
                raise UserError(f"the vehicle has no parameter {name}")
            return None

        return self._exchange(
            lambda _: mavlink.MAVLink_param_request_read_message(ts, tc, name.encode(), -1),
            value_of,
            f"parameter {name}",
        )

    def param_set(self, name: str, value: float) -> ParamValue:
        """Set a parameter (its type read first); UserError with the reason if refused."""
        old = self.param_get(name)
        ts, tc = self.target
        mark = len(self._texts)

        def value_of(msg: mavlink.MAVLink_message) -> ParamValue | None:
            if msg.get_type() == "PARAM_VALUE" and msg.param_id == name:
                return _param_value(msg)
            return None

        new = self._exchange(
            lambda _: mavlink.MAVLink_param_set_message(
                ts, tc, name.encode(), float(value), old.type
            ),
            value_of,
            f"setting {name}",
        )
        if new.value != float32(float(value)):  # NaN is never equal: refused
            reasons = self._texts_since(mark, name)
            why = f": {reasons[-1]}" if reasons else ""
            raise UserError(f"vehicle refused {name} = {value:g} and kept {new.value:g}{why}")
        return new

    def param_list(self) -> list[ParamValue]:
        """Every parameter: PARAM_REQUEST_LIST, then missing ones re-read by index."""
        ts, tc = self.target
        got: dict[int, ParamValue] = {}
        total: int | None = None
        tries = 1
        self._send(mavlink.MAVLink_param_request_list_message(ts, tc))
        deadline = time.monotonic() + self.timing.param_list_idle
        while total is None or len(got) < total:
            msg, tries = self._recv_or_retry(
                deadline,
                tries,
                lambda t, total=total: (
                    f"parameter list: got {len(got)} of {total or '?'} after {t} tries"
                ),
            )
            if msg is None:
                if total is None:
                    self._send(mavlink.MAVLink_param_request_list_message(ts, tc))
                else:
                    for index in sorted(set(range(total)) - got.keys()):
                        self._send(mavlink.MAVLink_param_request_read_message(ts, tc, b"", index))
                deadline = time.monotonic() + self.timing.param_list_idle
                continue
            if msg.get_type() == "PARAM_VALUE" and msg.param_index < msg.param_count:
                total = msg.param_count
                if msg.param_index not in got:
                    got[msg.param_index] = _param_value(msg)
                    tries = 1
                    deadline = time.monotonic() + self.timing.param_list_idle
        return [got[i] for i in range(total)]


def _check_param_name(name: str) -> None:
    if not 0 < len(name) <= 16 or not name.isascii():
        raise UserError(f"parameter name {name!r}: 1 to 16 ASCII characters")


def _param_value(msg: mavlink.MAVLink_message) -> ParamValue:
    value = msg.param_value
    if msg.param_type != mavlink.MAV_PARAM_TYPE_REAL32 and math.isfinite(value):
        value = int(value)
    return ParamValue(msg.param_id, value, msg.param_type, msg.param_index, msg.param_count)
