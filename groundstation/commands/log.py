"""``groundstation log summary|plot|export|compare|recover``: review MCAP recordings.

Damage in a file (cut short by a kill, a corrupt chunk) is reported as one warning line each on
stderr, and whatever could be read is still summarised, plotted or exported.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Iterator
from pathlib import Path

from auvlink.cli import StatusLine, UserError
from auvlink.extras import require
from groundstation.logreview.reader import LogData, LogError, read_log
from groundstation.logreview.recover import default_output, recover

PROG = "groundstation"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``log`` and its subcommands."""
    p = subparsers.add_parser("log", help="review MCAP recordings", description=__doc__)
    sub = p.add_subparsers(dest="log_command", required=True, metavar="LOGCOMMAND")

    s = sub.add_parser("summary", help="counts, rates, gaps, tracking errors, effort, events")
    s.add_argument("file", metavar="FILE.mcap")
    s.add_argument("--json", action="store_true", help="print the summary as JSON")
    s.add_argument(
        "--sysid",
        type=int,
        metavar="N",
        help="only vehicle N of a fleet's log (default: each vehicle in turn)",
    )
    s.set_defaults(func=run_summary)

    s = sub.add_parser("plot", help="PNG figures of a run")
    s.add_argument("file", metavar="FILE.mcap")
    s.add_argument("-o", "--output", required=True, metavar="DIR", help="directory for the PNGs")
    s.set_defaults(func=run_plot)

    s = sub.add_parser("export", help="one CSV file per topic")
    s.add_argument("file", metavar="FILE.mcap")
    s.add_argument("-o", "--output", metavar="DIR", help="directory (default: FILE_csv/)")
    s.set_defaults(func=run_export)

    s = sub.add_parser("compare", help="two runs side by side, plots overlaid")
    s.add_argument("a", metavar="A.mcap")
    s.add_argument("b", metavar="B.mcap")
    s.add_argument("-o", "--output", metavar="DIR", help="directory for overlaid PNGs")
    s.set_defaults(func=run_compare)

    s = sub.add_parser("recover", help="rebuild a finished file from a killed recording")
    s.add_argument("file", metavar="FILE.mcap")
    s.add_argument("-o", "--output", metavar="OUT.mcap", help="default: FILE.recovered.mcap")
    s.add_argument("--force", action="store_true", help="overwrite OUT if it exists")
    s.set_defaults(func=run_recover)


def _warn(message: str) -> None:
    print(f"{PROG}: warning: {message}", file=sys.stderr)


def load(path: str, topics: tuple[str, ...] | None = None) -> LogData:
    """Read a log for a command: LogError becomes a UserError, damage becomes warnings."""
    try:
        with StatusLine(f"reading {path}"):
            log = read_log(path, topics)
    except LogError as exc:
        raise UserError(str(exc)) from None
    for problem in log.problems:
        _warn(f"{path}: {problem}")
    if not log.series:
        _warn(f"{path}: no messages could be read")
    return log


def run_summary(args: argparse.Namespace) -> int:
    """Print the summary (text or JSON) of one file."""
    from groundstation.logreview.summary import SUMMARY_TOPICS, format_summary, summarize_log

    log = load(args.file, SUMMARY_TOPICS)
    sysids = log.sysids()
    if args.sysid is not None:
        if args.sysid not in sysids:
            found = ", ".join(map(str, sysids)) or "none"
            raise UserError(f"{args.file}: no vehicle with sysid {args.sysid} (found: {found})")
        sysids = [args.sysid]
    if len(sysids) <= 1 and args.sysid is None:
        summaries = [summarize_log(log)]
    else:  # a fleet: each vehicle's topics, errors and metadata on their own
        summaries = [summarize_log(log.only(n)) for n in sysids]
    if args.json:
        docs = [s.to_dict() for s in summaries]
        for doc, n in zip(docs, sysids, strict=False):
            doc["sysid"] = n
        print(json.dumps(docs[0] if len(docs) == 1 else docs, indent=1))
    else:
        for n, summary in zip(sysids or [None], summaries, strict=True):
            if len(summaries) > 1 or args.sysid is not None:
                print(f"== vehicle sysid {n}")
            print(format_summary(summary))
    return 0


def _directory(path: str) -> Path:
    d = Path(path)
    if d.exists() and not d.is_dir():
        raise UserError(f"{d} exists and is not a directory")
    return d


@contextlib.contextmanager
def _writing_into(directory: Path) -> Iterator[None]:
    """An output that cannot be written (no such place, no permission, disk full) is one
    line, not a traceback."""
    try:
        yield
    except OSError as exc:
        where = exc.filename or directory
        raise UserError(f"cannot write {where}: {exc.strerror or exc}") from None


def run_plot(args: argparse.Namespace) -> int:
    """Write the figures and list them."""
    require("groundstation log plot", "matplotlib")
    from groundstation.logreview.plot import plot_log

    out = _directory(args.output)
    log = load(args.file)
    with _writing_into(out), StatusLine(f"plotting into {out}"):
        files = plot_log(log, out)
    for path in files:
        print(path)
    return 0


def run_export(args: argparse.Namespace) -> int:
    """One CSV per topic; lists the files."""
    from groundstation.logreview.export import export_log

    src = Path(args.file)
    out = _directory(args.output or str(src.with_name(src.stem + "_csv")))
    log = load(args.file)
    with _writing_into(out), StatusLine(f"writing CSV files into {out}"):
        files = export_log(log, out)
    for key, path in files.items():
        print(f"{path}  ({len(log.series[key])} rows)")
    return 0


def run_compare(args: argparse.Namespace) -> int:
    """Print the side-by-side table; overlaid plots into -o DIR."""
    require("groundstation log compare", "matplotlib")
    from groundstation.logreview.compare import compare_logs

    out = _directory(args.output) if args.output else None
    a, b = load(args.a), load(args.b)
    with _writing_into(out or Path(".")), StatusLine("comparing"):
        text, files = compare_logs(a, b, out)
    print(text)
    for path in files:
        print(path)
    return 0


def run_recover(args: argparse.Namespace) -> int:
    """Rebuild the file; says what was saved and where the input was cut."""
    src = Path(args.file)
    dst = Path(args.output) if args.output else default_output(src)
    if dst.exists() and not args.force:
        raise UserError(f"{dst} exists (use --force to overwrite)")
    try:
        with StatusLine(f"recovering {src}"):
            result = recover(src, dst)
    except LogError as exc:
        raise UserError(str(exc)) from None
    for problem in result.problems:
        _warn(f"{src}: {problem}")
    state = "the input was already finished" if result.was_finished else result.stopped
    print(
        f"wrote {result.output}: {result.messages} messages on {result.channels} channels, "
        f"{result.metadata} metadata records ({state})"
    )
    if result.orphan_messages:
        _warn(f"{result.orphan_messages} messages had no channel record and were dropped")
    return 0
