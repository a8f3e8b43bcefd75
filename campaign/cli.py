"""``campaign run SPEC|NAME``, ``campaign report NAME|DIR``, ``campaign check SPEC|NAME``,
``campaign list``: Monte Carlo campaigns of in-process runs on Dask, and their reports.

``run`` flies every run of the spec not yet in ``out/campaigns/NAME/journal.jsonl`` (rerunning
resumes), on a local Dask cluster of one worker process per core, or on an existing cluster
(``--scheduler tcp://HOST:PORT``); ``--stack N`` then re-flies the N worst runs through the real
sitl, autopilot and groundstation processes in lockstep, with an MCAP recording each.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path

from auvlink.cli import Parser, UserError, raise_stop_on_signals, run_main
from auvlink.extras import require
from campaign.metrics import METRIC_NAMES
from campaign.outputs import DEFAULT_ROOT, CampaignDir, OutputError
from campaign.spec import CampaignSpec, SpecError, bundled_specs, load_spec

PROG = "campaign"
_SCHEDULER = re.compile(r"^(tcp|tls)://[^\s/:]+:\d{1,5}$")
RANK_METRICS = tuple(m for m in METRIC_NAMES if m.startswith(("path_", "rms_", "max_", "iae_")))


def build_parser() -> Parser:
    p = Parser(prog=PROG, description="Monte Carlo campaigns of the AUV autopilot, on Dask.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    r = sub.add_parser("run", help="fly a campaign (resumes a started one)", description=__doc__)
    r.add_argument("spec", metavar="SPEC|NAME", help=f"spec file or bundled name ({_bundled()})")
    r.add_argument("--out", type=Path, default=DEFAULT_ROOT, help=f"root (default {DEFAULT_ROOT})")
    r.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler")
    r.add_argument("--workers", type=int, help="local cluster's worker processes (default: cores)")
    r.add_argument("--serial", action="store_true", help="fly in this process, without Dask")
    r.add_argument("--force", action="store_true", help="discard results of a changed spec")
    r.add_argument("--limit", type=int, metavar="N", help="only the first N draws")
    r.add_argument("--stack", type=int, default=0, metavar="N", help="re-fly the N worst runs")
    r.add_argument(
        "--stack-by",
        default="path_rms",
        choices=RANK_METRICS,
        metavar="METRIC",
        help="what makes a run worst (default path_rms)",
    )
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=_run)

    rep = sub.add_parser("report", help="figures and a markdown summary of a campaign")
    rep.add_argument("campaign", metavar="NAME|DIR", help="campaign name (under --out) or folder")
    rep.add_argument(
        "--out", type=Path, default=DEFAULT_ROOT, help=f"root (default {DEFAULT_ROOT})"
    )
    rep.add_argument(
        "--metric",
        default="path_rms",
        choices=RANK_METRICS,
        metavar="METRIC",
        help="the metric of the sensitivity, heat map and convergence charts (default path_rms)",
    )
    rep.set_defaults(func=_report)

    c = sub.add_parser("check", help="check a spec and say what it would fly")
    c.add_argument("spec", metavar="SPEC|NAME")
    c.set_defaults(func=_check)

    ls = sub.add_parser("list", help="the bundled specs")
    ls.set_defaults(func=_list)
    return p


def _bundled() -> str:
    return ", ".join(bundled_specs())


def _spec(name: str) -> CampaignSpec:
    try:
        return load_spec(name)
    except SpecError as exc:
        raise UserError(str(exc)) from None


def _run(args: argparse.Namespace) -> int:
    require("campaign run", *(() if args.serial else ("dask", "distributed")), "scipy", "tomli_w")
    from campaign.engine import EngineError, make_engine
    from campaign.execute import run_campaign

    if args.scheduler is not None and not _SCHEDULER.match(args.scheduler):
        raise UserError(f"--scheduler must look like tcp://HOST:PORT, got {args.scheduler!r}")
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers must be 1 or more, got {args.workers}")
    if args.serial and (args.scheduler or args.workers):
        raise UserError("--serial flies in this process: no --scheduler or --workers with it")
    if args.scheduler and args.workers:
        raise UserError("--workers sizes a local cluster: not with --scheduler")
    if args.limit is not None and args.limit < 1:
        raise UserError(f"--limit must be 1 or more draws, got {args.limit}")
    if args.stack < 0:
        raise UserError(f"--stack must be 0 or more runs, got {args.stack}")
    spec = _spec(args.spec)
    folder = CampaignDir(args.out / spec.name)
    engine = make_engine(args.serial, args.scheduler, args.workers)
    raise_stop_on_signals()
    draws = spec.draws if args.limit is None else min(args.limit, spec.draws)
    print(
        f"{PROG}: {spec.name}: {draws} of {_count(spec.draws, 'draw')} x "
        f"{_count(len(spec.gain_points), 'gain point')} x "
        f"{_count(len(spec.controllers), 'controller')}, on a {engine.name}",
        file=sys.stderr,
        flush=True,
    )
    try:
        outcome = run_campaign(
            spec, folder, engine, args.force, args.limit, progress=not args.no_progress
        )
    except (OutputError, EngineError) as exc:
        raise UserError(str(exc)) from None
    statuses = ", ".join(f"{k} {v}" for k, v in sorted(outcome.statuses.items())) or "none"
    print(
        f"{PROG}: {_count(outcome.flown, 'run')} flown ({statuses}), {outcome.skipped} already "
        f"done, of {outcome.total}; {outcome.wall_s:.1f} s wall, {outcome.cpu_s:.1f} s CPU in "
        f"runs; {_count(len(outcome.workers), 'worker')} checked ({_forms(outcome.workers)}); "
        f"table {outcome.tables.written[0]}"
    )
    for line in outcome.tables.skipped:
        print(f"{PROG}: {line}", file=sys.stderr, flush=True)
    if args.stack:
        from campaign.stack import refly_worst

        for line in refly_worst(spec, folder, args.stack, args.stack_by):
            print(f"{PROG}: {line}", flush=True)
    return 0


def _forms(workers: dict[str, dict]) -> str:
    """How many workers fly each form of the core: "2 compiled", "1 compiled, 1 pure"."""
    forms = [info.get("form", "pure") for info in workers.values()]
    return ", ".join(f"{forms.count(f)} {f}" for f in sorted(set(forms))) or "none"


def _count(n: int, thing: str) -> str:
    return f"{n} {thing}{'' if n == 1 else 's'}"


def _report(args: argparse.Namespace) -> int:
    require("campaign report", "matplotlib", "scipy")
    from campaign.report import ReportError, make_report

    path = Path(args.campaign)
    folder = CampaignDir(path if path.is_dir() else args.out / args.campaign)
    if not folder.journal.is_file():
        raise UserError(f"no campaign at {folder.path} (no journal.jsonl)")
    try:
        files = make_report(folder, args.metric)
    except ReportError as exc:
        raise UserError(str(exc)) from None
    for f in files:
        print(f)
    return 0


def _check(args: argparse.Namespace) -> int:
    spec = _spec(args.spec)
    print(f"{spec.name}: {spec.description}")
    print(
        f"  {_count(spec.runs, 'run')}: {_count(spec.draws, 'draw')} ({spec.sampling}, seed "
        f"{spec.seed}) x {_count(len(spec.gain_points), 'gain point')} x "
        f"{', '.join(spec.controllers)}"
    )
    print(f"  {spec.duration:g} s each, mission {spec.mission}, vehicle {spec.vehicle_name}")
    if spec.base is not None:
        print(f"  base scenario {spec.base.name}: {len(spec.base.events)} events")
    for inp in spec.inputs:
        what = inp.distribution.describe() if inp.distribution else f"p = {inp.probability:g}"
        print(f"  input {inp.name}: {what}")
    for axis, key in spec.swept_axes:
        values = sorted(
            {v for p in spec.gain_points for a, k, v in p.values if (a, k) == (axis, key)}
        )
        print(f"  swept gains.{axis}.{key}: {', '.join(f'{v:g}' for v in values)}")
    print(f"  spec sha256 {spec.digest}")
    return 0


def _list(args: argparse.Namespace) -> int:
    for name in bundled_specs():
        spec = load_spec(name)
        print(f"{name}: {spec.description} ({_count(spec.runs, 'run')})")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return run_main(PROG, lambda: args.func(args), runs_until_stopped=False)


if __name__ == "__main__":
    sys.exit(main())
