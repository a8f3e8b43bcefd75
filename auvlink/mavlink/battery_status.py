"""BATTERY_STATUS: one battery reading as MAVLink carries it, both ways.

The simulator's smart battery sends it on the simulator link and the autopilot sends its own
to ground stations, so the encoding lives here once. Units as the message defines them: cell
voltages in mV (a pack whose cells are not measured reports its total in cell 0, and when
that does not fit 65534 in cell 0 and the rest in cell 1), current in cA, consumed charge in
mAh and energy in hJ; -1 and UINT16_MAX mean not known.
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

from auvlink.records import BatteryReading

UNKNOWN_CELL = 0xFFFF
CELL_MAX = 0xFFFE
"""A cell-0 voltage of this many mV means the rest is in cell 1."""
UNKNOWN_TEMPERATURE = 0x7FFF


def encode(reading: BatteryReading, charge_state: int, battery_id: int = 0):
    """The BATTERY_STATUS of ``reading``, judged ``charge_state`` by whoever sends it."""
    millivolts = _whole(reading.voltage * 1000.0, 0, 2 * CELL_MAX, UNKNOWN_CELL)
    cells = [UNKNOWN_CELL] * 10
    if millivolts > CELL_MAX and millivolts != UNKNOWN_CELL:
        cells[0], cells[1] = CELL_MAX, millivolts - CELL_MAX
    else:
        cells[0] = millivolts
    return mavlink.MAVLink_battery_status_message(
        battery_id,
        mavlink.MAV_BATTERY_FUNCTION_ALL,
        mavlink.MAV_BATTERY_TYPE_LION,
        UNKNOWN_TEMPERATURE,
        cells,
        _whole(reading.current * 100.0, -32767, 32767, -1),
        _whole(reading.consumed_mah, 0, 2**31 - 1, -1),
        _whole(reading.consumed_j / 100.0, 0, 2**31 - 1, -1),
        reading.remaining if 0 <= reading.remaining <= 100 else -1,
        0,
        charge_state,
        [0, 0, 0, 0],
        mavlink.MAV_BATTERY_MODE_UNKNOWN,
        reading.faults,
    )


def decode(msg: mavlink.MAVLink_battery_status_message, t: float) -> BatteryReading:
    """The reading a BATTERY_STATUS carries, taken at simulation time ``t``."""
    cells = msg.voltages
    if cells[0] == UNKNOWN_CELL:
        voltage = math.nan
    elif cells[0] == CELL_MAX and cells[1] != UNKNOWN_CELL:
        voltage = (cells[0] + cells[1]) / 1000.0
    else:
        voltage = cells[0] / 1000.0
    return BatteryReading(
        t,
        voltage,
        math.nan if msg.current_battery == -1 else msg.current_battery / 100.0,
        math.nan if msg.current_consumed == -1 else float(msg.current_consumed),
        math.nan if msg.energy_consumed == -1 else msg.energy_consumed * 100.0,
        msg.battery_remaining if 0 <= msg.battery_remaining <= 100 else -1,
        msg.charge_state,
        msg.fault_bitmask,
    )


def _whole(value: float, low: int, high: int, unknown: int) -> int:
    """``value`` rounded into [low, high], or ``unknown`` when it is not a number."""
    if not math.isfinite(value):
        return unknown
    return max(low, min(high, round(value)))
