"""Campaign engine benchmark: overhead against the runs' own CPU time, scaling from one local
worker to two, and the bundled campaign's wall time on 1 and 2 workers.

Every figure is a ratio against a baseline measured in the same invocation (absolute speed
swings 3-4x between sessions on a shared machine):

- overhead: a campaign of ``--runs`` short runs (``--seconds`` of simulation each) on a local
  cluster of ``--workers`` processes. Engine overhead = CPU spent by this process and every
  process of the cluster (scheduler, workers, their threads) while the campaign ran, journaling
  and tables included, less the runs' own CPU (the thread that flew each), divided by the runs'
  own CPU. Cluster start-up and the workers' reference runs are measured apart and not counted.
- scaling: the same runs on a local cluster of 1 worker, then of 2, alternated ``--repeat``
  times: the best runs per second of each, and their ratio.
- bundled: the first ``--bundled-draws`` paired draws of `paper-robustness-mc` on 1 and 2
  workers; wall time, and the whole campaign's (1000 draws) extrapolated from it.

The workers fly the compiled core when there is a build (``kernels.compiled``); each line says
which form they flew. tools/bench_campaign_throughput.py compares the forms' CPU per run.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

import psutil

from campaign.engine import DaskEngine
from campaign.execute import run_campaign
from campaign.outputs import CampaignDir
from campaign.spec import load_spec, parse_spec

SHORT = """\
name = "bench-short"
seed = 1
draws = {draws}
sampling = "random"
controllers = ["ladrc"]
duration = {seconds}

[[event]]
at = 1.0
type = "current"
speed = {{ uniform = [0.0, 0.3] }}
towards_deg = {{ uniform = [0.0, 360.0] }}

[[event]]
at = 2.0
type = "nav-noise"
x = {{ uniform = [0.0, 0.02] }}
"""


def tree_cpu() -> float:
    """CPU seconds (user + system) of this process and every process below it, alive now."""
    me = psutil.Process()
    total = 0.0
    for p in [me, *me.children(recursive=True)]:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.NoSuchProcess:
            pass
    return total


class MeasuredEngine(DaskEngine):
    """A DaskEngine that measures the campaign's window: from the first submission to the
    last result journaled (the caller journals between results)."""

    def __enter__(self) -> MeasuredEngine:
        t0 = time.perf_counter()
        super().__enter__()
        self.startup_s = time.perf_counter() - t0
        return self

    def run(self, cases):
        cpu0, wall0 = tree_cpu(), time.perf_counter()
        yield from super().run(cases)
        self.window_cpu = tree_cpu() - cpu0
        self.window_wall = time.perf_counter() - wall0


def measure(spec, workers: int, root: Path, limit: int | None = None) -> dict:
    folder = CampaignDir(root / f"{spec.name}-{workers}")
    shutil.rmtree(folder.path, ignore_errors=True)
    engine = MeasuredEngine(workers=workers)
    outcome = run_campaign(spec, folder, engine, limit=limit, progress=False)
    own = outcome.cpu_s
    return {
        "workers": workers,
        "runs": outcome.flown,
        "failed": outcome.flown - outcome.statuses.get("ok", 0),
        "startup_s": engine.startup_s,
        "wall_s": engine.window_wall,
        "cpu_s": engine.window_cpu,
        "own_cpu_s": own,
        "overhead": (engine.window_cpu - own) / own if own else float("nan"),
        "runs_per_s": outcome.flown / engine.window_wall,
        "forms": sorted({info.get("form", "pure") for info in outcome.workers.values()}),
    }


def _line(m: dict) -> str:
    return (
        f"{m['workers']} worker(s): {m['runs']} runs ({m['failed']} not ok) in {m['wall_s']:.1f} s "
        f"wall = {m['runs_per_s']:.2f} runs/s; CPU {m['cpu_s']:.1f} s, of it the runs' own "
        f"{m['own_cpu_s']:.1f} s: overhead {m['overhead']:.1%}; start-up {m['startup_s']:.1f} s; "
        f"workers {'+'.join(m['forms'])}"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000, help="short runs (default 1000)")
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated s each (default 10)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="for the overhead")
    ap.add_argument("--scaling-runs", type=int, default=300, help="runs of the 1-vs-2 test")
    ap.add_argument("--repeat", type=int, default=2, help="alternations of 1 and 2 workers")
    ap.add_argument("--bundled-draws", type=int, default=10, help="0: skip the bundled campaign")
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp(prefix="bench-campaign-"))
    print(f"machine: {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}; outputs in {root}")
    try:
        short = parse_spec(SHORT.format(draws=args.runs, seconds=args.seconds), "bench")
        m = measure(short, args.workers, root)
        print(f"overhead, {args.runs} runs of {args.seconds:g} s: {_line(m)}")
        print(f"  engine overhead {m['overhead']:.1%} of the runs' own CPU (target at most 5 %)")

        scaling = parse_spec(SHORT.format(draws=args.scaling_runs, seconds=args.seconds), "bench")
        best: dict[int, dict] = {}
        for _ in range(args.repeat):  # alternated: a neighbour's load falls on both alike
            for w in (1, 2):
                m = measure(scaling, w, root)
                print(f"scaling: {_line(m)}")
                if w not in best or m["runs_per_s"] > best[w]["runs_per_s"]:
                    best[w] = m
        ratio = best[2]["runs_per_s"] / best[1]["runs_per_s"]
        print(
            f"  two workers {ratio:.2f}x one worker, best of {args.repeat} each "
            "(target at least 1.8x)"
        )

        if args.bundled_draws:
            spec = load_spec("paper-robustness-mc")
            n = min(args.bundled_draws, spec.draws)
            for w in (1, 2):
                b = measure(spec, w, root, limit=n)
                whole = b["wall_s"] / n * spec.draws
                print(
                    f"paper-robustness-mc, first {n} of {spec.draws} paired draws: {_line(b)}; "
                    f"the whole campaign at this rate: {whole / 60:.0f} min ({whole:.0f} s)"
                )
    finally:
        shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
