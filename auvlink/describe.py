"""What a process tells the bus about itself, for the record of a run.

``sitl`` and ``autopilot`` each answer queries on ``auv/<sysid>/<component>/config`` with a
JSON object of named records (``vehicle``, ``scenario``, ``simulator``; ``autopilot``,
``parameters``), every record a flat table of strings: exactly what an MCAP Metadata record
holds, so a recorder stores them as they come. Short fields come first and the source file's
text last, so a summary that shows a record's first fields shows the useful ones.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from auvlink.topics import topic_key
from auvlink.vehicle import VehicleParams

COMPONENTS = ("sim", "autopilot")

Description = dict[str, dict[str, str]]


def config_key(sysid: int, component: str) -> str:
    """``auv/<sysid>/<component>/config``, where a process describes itself."""
    if component not in COMPONENTS:
        raise ValueError(f"unknown component {component!r}: one of {', '.join(COMPONENTS)}")
    return topic_key(sysid, f"{component}/config")


def strings(data: Mapping[str, Any]) -> dict[str, str]:
    """A table of strings: strings stay, anything else is written as JSON."""
    return {
        str(k): v if isinstance(v, str) else json.dumps(v, default=str) for k, v in data.items()
    }


def vehicle_record(vehicle: VehicleParams, sysid: int) -> dict[str, str]:
    """The vehicle a process runs with, its file's text included."""
    return strings(
        {
            "name": vehicle.name,
            "sysid": sysid,
            "source": vehicle.source,
            "thrusters": len(vehicle.thrusters),
            "physics_rate_hz": vehicle.physics_rate,
            "max_depth_m": vehicle.max_depth,
            "toml": vehicle.text,
        }
    )


def scenario_record(scenario: Any, sysid: int) -> dict[str, str]:
    """The simulator's scenario (``sitl.scenario.Scenario``), or that there is none."""
    if scenario is None:
        return strings({"name": "none", "sysid": sysid})
    return strings(
        {
            "name": scenario.name,
            "sysid": sysid,
            "description": scenario.description,
            "time_base": scenario.time_base,
            "events": len(scenario.events),
            "source": scenario.source,
            "toml": scenario.text,
        }
    )


def encode(description: Description) -> bytes:
    return json.dumps(description).encode()


def decode(payload: bytes) -> Description:
    """A reply as records of strings; ValueError when it is not that shape."""
    data = json.loads(payload)
    if not isinstance(data, dict) or not all(isinstance(v, dict) for v in data.values()):
        raise ValueError("a description is an object of objects")
    return {str(name): strings(record) for name, record in data.items()}
