"""The ground station's side of the link: find the vehicle, then missions, commands, parameters.

``VehicleLink`` is the link core (groundstation/link/core.py: discovery, GCS heartbeat, the
resend-on-silence exchange) with every feature module over it: missions.py, commands.py,
parameters.py, status.py. The pieces a ``run`` command needs are here: ``upload_mission``,
``arm``, ``start_mission`` and ``follow_mission``, which yields the progress the vehicle
reports until the last item.
"""

from __future__ import annotations

import argparse

from auvlink.mavlink.signing import load_signing_key
from groundstation.link.commands import Commands
from groundstation.link.core import DEFAULT_URL, HEARTBEAT_WAIT_S, Timing
from groundstation.link.missions import FlightUpdate, Missions
from groundstation.link.parameters import Parameters, ParamValue
from groundstation.link.status import Status, StatusReport

__all__ = [
    "DEFAULT_URL",
    "HEARTBEAT_WAIT_S",
    "FlightUpdate",
    "ParamValue",
    "StatusReport",
    "Timing",
    "VehicleLink",
    "add_link_arguments",
    "open_link",
]


class VehicleLink(Missions, Commands, Parameters, Status):
    """A connection to one vehicle, opened once its HEARTBEAT is heard, with every feature."""


def add_link_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of every subcommand that talks to the vehicle."""
    parser.add_argument(
        "--wait",
        type=float,
        default=HEARTBEAT_WAIT_S,
        metavar="S",
        help=f"seconds to wait for the vehicle's HEARTBEAT (default {HEARTBEAT_WAIT_S:g})",
    )


def open_link(args: argparse.Namespace) -> VehicleLink:
    """The link the top-level --connect and --signing-key ask for."""
    key = load_signing_key(args.signing_key) if getattr(args, "signing_key", None) else None
    return VehicleLink(
        getattr(args, "connect", DEFAULT_URL), key, wait=getattr(args, "wait", HEARTBEAT_WAIT_S)
    )
