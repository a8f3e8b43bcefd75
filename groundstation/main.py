"""`groundstation SUBCOMMAND`: the headless, scriptable ground station."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

from auvlink.cli import Parser, raise_stop_on_signals, run_main
from groundstation.commands import COMMAND_MODULES


def build_parser() -> Parser:
    parser = Parser(prog="groundstation", description=__doc__)
    parser.add_argument("--connect", default="udpin:127.0.0.1:14550", help="MAVLink URL")
    parser.add_argument("--signing-key", metavar="KEYFILE", help="MAVLink 2 signing key file")
    sub = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"groundstation.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"groundstation.commands.{name}":
                raise
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    raise_stop_on_signals()
    return run_main(
        "groundstation",
        lambda: args.func(args),
        runs_until_stopped=getattr(args, "runs_until_stopped", False),
    )


if __name__ == "__main__":
    sys.exit(main())
