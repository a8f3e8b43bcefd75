"""``groundstation record -o FILE.mcap``: record every ``auv/**`` bus message to MCAP."""

from __future__ import annotations

import argparse
import contextlib
import json
import signal
import sys
import time
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from auvlink.bus import Bus, BusConfig, BusError, add_bus_arguments, open_bus
from auvlink.cli import Stop, UserError
from auvlink.files import read_user_text
from groundstation.recorder import Recorder, RecorderStats


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``record`` subcommand."""
    p = subparsers.add_parser(
        "record",
        help="record the Zenoh bus to an MCAP file",
        description="Record every auv/** message to MCAP until --duration elapses or "
        "SIGINT/SIGTERM; a killed recording is repaired by `groundstation log recover`.",
    )
    p.add_argument("-o", "--output", required=True, metavar="FILE.mcap", help="output file")
    p.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument(
        "--meta",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="add KEY=VALUE to the 'recording' metadata record (repeatable)",
    )
    p.add_argument(
        "--meta-file",
        action="append",
        default=[],
        metavar="NAME=FILE",
        help="store a TOML or JSON file (e.g. vehicle=auv.toml, scenario=run.toml) as the "
        "metadata record NAME (repeatable)",
    )
    add_bus_arguments(p)
    p.set_defaults(func=run, runs_until_stopped=True)  # SIGINT/SIGTERM is how it ends


def _pair(text: str, what: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise UserError(f"{what} must be NAME=VALUE, not {text!r}")
    return name.strip(), value


def _read_table(path: str) -> dict[str, Any]:
    """A TOML or JSON file as a flat name -> value table (nested values stay JSON)."""
    p = Path(path)
    try:
        text = read_user_text(p)
    except ValueError as exc:
        raise UserError(f"metadata file {exc}") from None
    try:
        data = json.loads(text) if p.suffix == ".json" else tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        kind = "JSON" if p.suffix == ".json" else "TOML"
        raise UserError(f"metadata file {path} is not valid {kind}: {exc}") from None
    if not isinstance(data, dict):
        raise UserError(f"metadata file {path} must hold a table/object")
    return data | {"source_file": str(p.resolve())}


def build_metadata(args: argparse.Namespace, config: BusConfig) -> dict[str, dict[str, Any]]:
    """Metadata records for the file: 'recording' plus one per --meta-file."""
    recording: dict[str, Any] = {
        "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "command": " ".join(sys.argv),
        "bus": ", ".join(config.connect) or config.config_file or config.endpoint,
    }
    recording.update(_pair(m, "--meta") for m in args.meta)
    meta = {"recording": recording}
    for item in args.meta_file:
        name, path = _pair(item, "--meta-file")
        meta[name] = _read_table(path)
    return meta


def _status(path: Path, s: RecorderStats) -> str:
    return (
        f"recording {path}: {s.written} messages on {len(s.topics)} topics, "
        f"{s.bytes_written / 1e6:.1f} MB"
    )


def run(args: argparse.Namespace) -> int:
    """Record until the duration elapses or a signal (Stop) arrives; always finish the file."""
    out = Path(args.output)
    try:
        bus, recorder, config = _start(args, out)
    except Stop as stop:  # before any file: a script must not take this for a recording
        status = 128 + signal.Signals[str(stop)].value
        raise UserError(
            f"stopped by {stop} before the recording started: {out} not written", status
        ) from None
    tty = sys.stderr.isatty()
    try:
        _record(recorder, args.duration, tty)
    finally:
        with _signals_held():
            try:
                stats = recorder.close()
            finally:
                bus.close()
        if tty:
            print(file=sys.stderr)
        print(
            f"wrote {out}: {stats.written} messages on {len(stats.topics)} topics",
            file=sys.stderr,
        )
        if not stats.written and recorder.error is None:
            where = ", ".join(config.connect) or config.config_file or config.endpoint
            print(
                f"groundstation: warning: nothing was heard on the bus ({where}): "
                "are sitl and autopilot running, on the same Zenoh endpoint?",
                file=sys.stderr,
            )
    if recorder.error is not None:
        raise UserError(f"recording stopped early: {recorder.error}")
    return 0


def _start(args: argparse.Namespace, out: Path) -> tuple[Bus, Recorder, BusConfig]:
    """The checks, the bus and the open file; UserError for what the user can fix."""
    if args.duration is not None and not args.duration > 0:
        raise UserError("--duration must be a positive number of seconds")
    if out.exists() and not args.force:
        raise UserError(f"{out} exists (use --force to overwrite)")
    if not out.parent.is_dir():
        raise UserError(f"directory {out.parent} does not exist")
    try:
        config = BusConfig.from_args(args)
    except BusError as exc:
        raise UserError(str(exc)) from None
    metadata = build_metadata(args, config)
    try:
        bus = open_bus(config)
    except BusError as exc:
        raise UserError(str(exc)) from None
    try:
        return bus, Recorder(bus, out, metadata), config
    except OSError as exc:
        bus.close()
        raise UserError(f"cannot write {out}: {exc.strerror}") from None
    except Stop:
        bus.close()
        raise


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Ignore SIGINT/SIGTERM while the file is finished: a second Ctrl-C must not cut it."""
    held = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in held.items():
            signal.signal(sig, handler)


def _record(recorder: Recorder, duration: float | None, tty: bool) -> None:
    start = time.monotonic()
    last_line = start
    while duration is None or time.monotonic() - start < duration:
        time.sleep(0.05)
        if recorder.error is not None:
            return
        now = time.monotonic()
        if tty and now - last_line >= 1.0:
            print("\r" + _status(recorder.path, recorder.stats()), end="", file=sys.stderr)
            last_line = now
        elif not tty and now - last_line >= 10.0:
            print(_status(recorder.path, recorder.stats()), file=sys.stderr, flush=True)
            last_line = now
