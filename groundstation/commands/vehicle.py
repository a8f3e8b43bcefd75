"""`groundstation arm|disarm|mode NAME|status`: commands and state of the vehicle."""

from __future__ import annotations

import argparse

from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.modes import Mode, UnknownMode, mode_number
from groundstation.link import StatusReport, add_link_arguments, open_link


def _arm(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        link.arm(force=args.force)
    print("armed")
    return 0


def _disarm(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        link.disarm(force=args.force)
    print("disarmed")
    return 0


def _mode(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        number = link.set_mode(args.name)
    print(f"mode {args.name.upper()} ({number})")
    return 0


def _checked_mode(name: str) -> str:
    """The name as given once it names a mode: a typo is said before any vehicle is sought."""
    try:
        mode_number(name)
    except UnknownMode as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return name


def format_status(s: StatusReport) -> str:
    """The status report, one fact a line."""
    lines = [f"mode: {s.mode} ({s.custom_mode})", f"armed: {'yes' if s.armed else 'no'}"]
    if s.mission_seq is None:
        lines.append("mission: (no MISSION_CURRENT heard)")
    else:
        entry = mavlink.enums["MISSION_STATE"].get(s.mission_state)
        state = entry.name.removeprefix("MISSION_STATE_").lower() if entry else "?"
        lines.append(f"mission: item {s.mission_seq} of {s.mission_total} ({state})")
    if s.position is None:
        lines.append("position: (no LOCAL_POSITION_NED heard)")
    else:
        x, y, z = s.position
        lines.append(f"position: x {x:.2f} m north, y {y:.2f} m east, depth {z:.2f} m")
    if s.yaw_deg is not None:
        lines.append(f"heading: {s.yaw_deg % 360:.1f} deg")
    if s.latlon is not None:
        lat, lon, alt = s.latlon
        lines.append(f"global: {lat:.7f}, {lon:.7f}, altitude {alt:.2f} m")
    return "\n".join(lines)


def _status(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        print(format_status(link.status()))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the vehicle subcommands."""
    for name, func, help_text in (
        ("arm", _arm, "arm the thrusters"),
        ("disarm", _disarm, "disarm the thrusters"),
    ):
        parser = subparsers.add_parser(name, help=help_text, description=help_text)
        parser.add_argument("--force", action="store_true", help="skip the vehicle's checks")
        add_link_arguments(parser)
        parser.set_defaults(func=func)
    parser = subparsers.add_parser("mode", help="switch flight mode", description="switch mode")
    parser.add_argument(
        "name",
        metavar="NAME",
        type=_checked_mode,
        help=f"an ArduSub mode; this vehicle flies {', '.join(m.name for m in Mode)}",
    )
    add_link_arguments(parser)
    parser.set_defaults(func=_mode)
    parser = subparsers.add_parser(
        "status", help="print mode, armed, mission item, position", description="vehicle status"
    )
    add_link_arguments(parser)
    parser.set_defaults(func=_status)
