"""`groundstation upload|download|clear|start`: the vehicle's mission.

``upload`` sends a .plan with home in item 0 to an ArduPilot vehicle and a WPL as it is
(``VehicleLink.upload_file``); ``download`` writes what the vehicle has, item 0 a .plan's
planned home when the vehicle keeps ArduPilot's convention.
"""

from __future__ import annotations

import argparse

from groundstation.link import add_link_arguments, open_link
from groundstation.missionfile import read_mission, write_mission


def _upload(args: argparse.Namespace) -> int:
    mission = read_mission(args.file)
    with open_link(args) as link:
        items = link.upload_file(mission)
    print(f"uploaded {len(items)} mission items from {args.file}")
    return 0


def _download(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        items = link.download_mission()
        home_first = link.home_first
    write_mission(args.file, items, home_first)
    print(f"downloaded {len(items)} mission items to {args.file}")
    return 0


def _clear(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        link.clear_mission()
    print("mission cleared")
    return 0


def _start(args: argparse.Namespace) -> int:
    with open_link(args) as link:
        link.start_mission()
    print("mission started")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the mission subcommands."""
    specs = [
        ("upload", _upload, "upload a mission file (QGC WPL 110 or .plan)", "mission file to send"),
        (
            "download",
            _download,
            "save the vehicle's mission",
            "file to write: .plan JSON by suffix, else QGC WPL 110",
        ),
        ("clear", _clear, "remove the vehicle's mission", None),
        ("start", _start, "start the mission from item 0 (MAV_CMD_MISSION_START)", None),
    ]
    for name, func, help_text, file_help in specs:
        parser = subparsers.add_parser(name, help=help_text, description=help_text)
        if file_help is not None:
            parser.add_argument("file", metavar="FILE", help=file_help)
        add_link_arguments(parser)
        parser.set_defaults(func=func)
