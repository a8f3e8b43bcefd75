"""`autopilot --udp`: the autopilot process, a MAVLink vehicle to any ground station.

This module is the command line: it checks the flags, opens the bus and runs the process
(``autopilot/process.py``) until SIGINT or SIGTERM, then closes everything and exits 0.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path

from autopilot.core.defaults import CONTROL_RATE_HZ
from autopilot.process import AutopilotProcess, Settings
from autopilot.state_dir import StateDirError, default_state_dir
from auvlink.bus import BusConfig, BusError, add_bus_arguments, open_bus
from auvlink.cli import (
    Parser,
    StopSignal,
    UserError,
    freeze_startup_objects,
    raise_stop_on_signals,
    run_main,
)
from auvlink.geo import DEFAULT_LAT, DEFAULT_LON, parse_origin
from auvlink.mavlink.endpoint import LinkError, parse_host_port, parse_url
from auvlink.mavlink.identity import IDENTITIES
from auvlink.mavlink.signing import load_signing_key
from auvlink.vehicle import VehicleFileError, load_vehicle

DEFAULT_SIM = "127.0.0.1:4560"


def build_parser() -> Parser:
    p = Parser(prog="autopilot", description="The AUV autopilot: LADRC loops, a MAVLink vehicle.")
    p.add_argument(
        "--udp",
        nargs="?",
        const=DEFAULT_SIM,
        default=DEFAULT_SIM,
        metavar="HOST:PORT",
        help=f"the simulator link (default {DEFAULT_SIM}, + 10 per instance)",
    )
    p.add_argument(
        "--gcs",
        default=None,
        metavar="URL",
        help="ground-station link (default udpout:127.0.0.1:14550, + 10 per instance)",
    )
    p.add_argument("--rate", type=float, default=CONTROL_RATE_HZ, help="control rate, Hz")
    p.add_argument("--controller", choices=("ladrc", "pid"), default="ladrc")
    p.add_argument(
        "--identity",
        choices=tuple(IDENTITIES),
        default="generic",
        help="ardupilot: an ArduSub-class vehicle (QGroundControl's sub plugin, ArduPilot's "
        "mission convention, item 0 home); generic: for PX4-minded clients (default generic)",
    )
    p.add_argument("--vehicle", default="auv", help="vehicle file (thruster layout, b0)")
    p.add_argument(
        "--origin",
        default=f"{DEFAULT_LAT},{DEFAULT_LON}",
        metavar="LAT,LON",
        help=f"geodetic origin of the local frame (default {DEFAULT_LAT},"
        f"{DEFAULT_LON}, Monterey Bay)",
    )
    p.add_argument("--signing-key", metavar="KEYFILE", help="MAVLink 2 signing key file")
    p.add_argument("--instance", type=int, default=0, help="offset ports by 10*N, sysid by N")
    p.add_argument("--state-dir", help="where parameters and the mission are kept")
    add_bus_arguments(p)
    return p


def settings_from(args) -> Settings:
    """The checked settings of a command line; UserError with one line for a bad flag."""
    if args.instance < 0:
        raise UserError("--instance must be 0 or more")
    if not (math.isfinite(args.rate) and 1.0 <= args.rate <= 2000.0):
        raise UserError(f"--rate must be between 1 and 2000 Hz, got {args.rate:g}")
    try:
        host, port = parse_host_port(args.udp)
        if args.udp == DEFAULT_SIM:
            port += 10 * args.instance
        gcs = parse_url(args.gcs or f"udpout:127.0.0.1:{14550 + 10 * args.instance}")
        origin = parse_origin(args.origin)
    except (LinkError, ValueError) as exc:
        raise UserError(str(exc)) from None
    try:
        vehicle = load_vehicle(args.vehicle)
    except VehicleFileError as exc:
        raise UserError(str(exc)) from None
    return Settings(
        sysid=1 + args.instance,
        identity=args.identity,
        vehicle=vehicle,
        controller=args.controller,
        rate_hz=args.rate,
        origin=origin,
        sim=(host, port),
        gcs=gcs,
        signing_key=load_signing_key(args.signing_key) if args.signing_key else None,
        state_dir=Path(args.state_dir) if args.state_dir else default_state_dir(args.instance),
    )


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def body() -> int:
        settings = settings_from(args)
        try:
            bus = open_bus(BusConfig.from_args(args))
        except BusError as exc:
            raise UserError(str(exc)) from None
        try:
            try:
                autopilot = AutopilotProcess(settings, bus)
            except (LinkError, StateDirError) as exc:
                raise UserError(str(exc)) from None
            raise_stop_on_signals()
            host, port = settings.sim
            print(
                f"autopilot: system {settings.sysid}, simulator {host}:{port}, gcs "
                f"{settings.gcs}, {settings.controller} at {settings.rate_hz:g} Hz, "
                f"{settings.identity} identity",
                file=sys.stderr,
                flush=True,
            )
            try:
                freeze_startup_objects()
                autopilot.scheduler.run(StopSignal().install())
            finally:
                autopilot.close()
        finally:
            bus.close()
        return 0

    return run_main("autopilot", body)


if __name__ == "__main__":
    sys.exit(main())
