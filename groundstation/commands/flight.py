"""`groundstation spiral` and `groundstation run FILE`: fly a mission from start to end.

``run`` uploads, arms, starts and follows the mission with a progress bar, and exits 0 only
when the vehicle reports it complete, or when it reaches a NAV_LOITER_UNLIM, which it holds
until told otherwise (ArduSub never completes one); a failsafe, a mode change or a disarm on
the way is a non-zero exit naming what happened. ``spiral`` uploads the paper's spiral (eq. 36)
and, with ``--run``, flies it the same way. Both add home as item 0 for an ArduPilot vehicle
(``VehicleLink.upload_file``); progress is in the vehicle's seqs.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink
from tqdm import tqdm

from auvlink.bus import BusConfig, BusError, add_bus_arguments, open_bus
from auvlink.cli import UserError
from auvlink.mavlink.spiral import paper_spiral_mission
from auvlink.records import RawMissionItem
from groundstation.link import VehicleLink, add_link_arguments, open_link
from groundstation.missionfile import MissionFile, read_mission
from groundstation.recorder import Recorder

AUTO = 3
LOITER_UNLIM = mavlink.MAV_CMD_NAV_LOITER_UNLIM


def arm_when_ready(link: VehicleLink, timeout: float) -> None:
    """Arm, waiting while the vehicle refuses for want of its first navigation fix."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            link.arm()
            return
        except UserError as exc:
            if "no navigation fix" not in str(exc) or time.monotonic() > deadline:
                raise
            time.sleep(0.5)


def fly(link: VehicleLink, mission: MissionFile, idle_timeout: float) -> None:
    """Upload, arm, start and follow to the end; UserError if the mission does not complete."""
    items = link.upload_file(mission)
    follow(link, items, idle_timeout)


def follow(link: VehicleLink, items: Sequence[RawMissionItem], idle_timeout: float) -> None:
    """Arm, start and follow the vehicle's mission ``items`` (as uploaded) to the end."""
    link.set_mode("POSHOLD")
    arm_when_ready(link, idle_timeout)
    link.start_mission()
    total = len(items)
    bar = tqdm(total=total, unit="item", desc="mission", dynamic_ncols=True)
    started = False
    try:
        for event in link.follow_mission(total, idle_timeout):
            if event.kind == "reached":
                bar.update(max(event.seq + 1 - bar.n, 0))  # a DO_JUMP goes back: kept
            elif event.kind == "current":
                bar.set_postfix_str(f"item {event.seq}")
                if 0 <= event.seq < total and items[event.seq].command == LOITER_UNLIM:
                    tqdm.write(
                        f"vehicle: at item {event.seq}, NAV_LOITER_UNLIM: it keeps station "
                        "there until told otherwise"
                    )
                    return
            elif event.kind == "text":
                tqdm.write(f"vehicle: {event.text}")
            elif event.kind == "mode":
                if event.text == "AUTO, armed":
                    started = True
                elif started:
                    raise UserError(f"mission interrupted: vehicle now {event.text}")
            elif event.kind == "failsafe" and started:
                if event.holds:
                    raise UserError(f"mission interrupted: {event.text}")
                tqdm.write(f"{event.text}: the mission goes on")
        bar.update(total - bar.n)
    finally:
        bar.close()


@contextlib.contextmanager
def recording(args: argparse.Namespace, mission: str) -> Iterator[None]:
    """With ``--record FILE``: the bus recorded to MCAP while the mission flies."""
    if not args.record:
        yield
        return
    path = Path(args.record)
    if path.exists() and not args.force:
        raise UserError(f"{path} exists (use --force to overwrite)")
    try:
        bus = open_bus(BusConfig.from_args(args))
    except BusError as exc:
        raise UserError(str(exc)) from None
    try:
        recorder = Recorder(bus, path, {"mission": {"source": mission}})
        try:
            yield
        except UserError:  # the mission was interrupted: record what the vehicle does about it
            time.sleep(LINGER_AFTER_INTERRUPTION_S)
            raise
        finally:
            stats = recorder.close()
            tqdm.write(f"recorded {stats.written} messages to {path}")
    finally:
        bus.close()


LINGER_AFTER_INTERRUPTION_S = 1.0
"""Wall seconds the recording goes on after a mission is interrupted (a failsafe, a mode
change): the bus records of that moment, batched up to 50 ms in lockstep, and the vehicle's
reaction are then in the log, which would otherwise end just before them."""


def _run(args: argparse.Namespace) -> int:
    mission = read_mission(args.file)
    if not mission.items:
        raise UserError(f"{args.file}: the mission is empty")
    with open_link(args) as link, recording(args, str(args.file)):
        fly(link, mission, args.idle_timeout)
    print(f"mission {args.file} complete")
    return 0


def _spiral(args: argparse.Namespace) -> int:
    if not (args.radius > 0 and args.speed > 0 and args.depth_rate > 0):
        raise UserError("--radius, --speed and --depth-rate must be positive")
    omega = args.speed / args.radius
    depth = args.depth
    if args.turns is not None:
        if not args.turns > 0:
            raise UserError("--turns must be positive")
        depth = args.turns * 2.0 * math.pi / omega * args.depth_rate
    if not (math.isfinite(depth) and depth > 0):
        raise UserError("--depth must be a positive number of metres")
    mission = MissionFile.after_home(
        paper_spiral_mission(
            depth=depth,
            radius=args.radius,
            omega=omega,
            descent_rate=args.depth_rate,
            heading_deg=args.heading,
        )
    )
    with open_link(args) as link, recording(args, f"spiral to {depth:g} m"):
        if args.run:
            fly(link, mission, args.idle_timeout)
            print(f"spiral to {depth:g} m complete")
        else:
            link.upload_file(mission)
            print(
                f"uploaded the spiral: radius {args.radius:g} m, {args.speed:g} m/s around, "
                f"{args.depth_rate:g} m/s down to {depth:g} m, heading {args.heading:g} deg"
            )
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    run = subparsers.add_parser(
        "run",
        help="upload, arm, start and follow a mission to its end",
        description="Upload FILE, arm, start, and follow the mission; exit 0 when complete.",
    )
    run.add_argument("file", metavar="FILE", help="mission file (QGC WPL 110 or .plan)")
    spiral = subparsers.add_parser(
        "spiral",
        help="upload the paper's spiral (eq. 36)",
        description="Upload the spiral of eq. (36): x = R sin(wt), y = R cos(wt), z = c t.",
    )
    spiral.add_argument("--radius", type=float, default=10.0, help="m (default 10)")
    spiral.add_argument(
        "--speed",
        type=float,
        default=0.1,
        help="horizontal speed around the circle, m/s (default 0.1)",
    )
    spiral.add_argument("--depth-rate", type=float, default=1.0, help="m/s down (default 1)")
    spiral.add_argument("--depth", type=float, default=1000.0, help="final depth, m")
    spiral.add_argument("--turns", type=float, help="turns instead of --depth")
    spiral.add_argument("--heading", type=float, default=60.0, help="deg (default 60, pi/3)")
    spiral.add_argument("--run", action="store_true", help="also arm, start and follow it")
    for parser, func in ((run, _run), (spiral, _spiral)):
        parser.add_argument(
            "--idle-timeout",
            type=float,
            default=30.0,
            metavar="S",
            help="give up when the vehicle is silent this long",
        )
        parser.add_argument(
            "--record", metavar="FILE.mcap", help="record the bus to this MCAP file while flying"
        )
        parser.add_argument("--force", action="store_true", help="overwrite the --record file")
        add_link_arguments(parser)
        add_bus_arguments(parser)
        parser.set_defaults(func=func)
