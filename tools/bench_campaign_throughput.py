"""Benchmark: runs of the bundled campaign per CPU-second, pure, compiled and (optionally) the
code of another tree, in one invocation.

Each variant flies the first ``--draws`` draws of `paper-robustness-mc` (both controllers, so
2 N runs of 600 s) with ``campaign.runs.fly_case``, as a campaign worker flies them, in a
fresh process of its own (a module's form is chosen once per process):

- ``pure``: this tree with ``AUV_COMPILED=0``;
- ``compiled``: this tree with the build in ``--build`` (built first if missing);
- ``baseline``: the tree in ``--baseline DIR`` (a worktree of another commit), as it flies.

Each process first flies its reference run, as a worker does before the campaign (not
counted), then the runs; the CPU time of the runs alone is counted. Variants take turns in
each of ``--rounds`` rounds, the order rotated from round to round, so a neighbour's load
falls on all of them alike; the figures are the medians (ranges) over the rounds, and each
ratio is taken within a round. Every variant's digests and metrics must equal the pure one's.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from kernels import compiled

HERE = Path(__file__).resolve().parent.parent

FLIGHT = """
import json, sys, time
from campaign.execute import plan
from campaign.runs import fly_case, reference_digest
from campaign.spec import load_spec
from kernels import compiled
spec = load_spec("paper-robustness-mc")
_, cases = plan(spec, int(sys.argv[1]))
reference_digest()
c0 = time.process_time()
results = [fly_case(case) for case in cases]
cpu = time.process_time() - c0
print(json.dumps({
    "cpu_s": cpu,
    "runs": len(results),
    "statuses": sorted({r["status"] for r in results}),
    "digests": [r.get("digest") for r in results],
    "metrics": [r.get("metrics") for r in results],
    "forms": sorted(set(compiled.loaded().values())),
    "source": fly_case.__code__.co_filename,
}))
"""


def fly(tree: Path, choice: str, draws: int) -> dict:
    """Fly the first ``draws`` draws in a fresh process running ``tree``'s code."""
    env = {**os.environ, "PYTHONPATH": str(tree), compiled.ENV_VAR: choice}
    done = subprocess.run(
        [sys.executable, "-c", FLIGHT, str(draws)],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise SystemExit(f"the flight in {tree} failed:\n{done.stderr}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if not out["source"].startswith(str(tree)):
        raise SystemExit(f"{tree}: the flight ran {out['source']}, not this tree's code")
    return out


def largest_relative_difference(a: list[dict | None], b: list[dict | None]) -> float:
    """The largest relative difference between two runs' metrics (0.0: equal)."""
    worst = 0.0
    for ma, mb in zip(a, b, strict=True):
        if ma is None or mb is None:
            worst = worst if ma == mb else float("inf")
            continue
        for key, va in ma.items():
            vb = mb.get(key)
            if isinstance(va, float) and isinstance(vb, float):
                if va != vb:
                    worst = max(worst, abs(va - vb) / max(abs(va), abs(vb)))
            elif va != vb:
                worst = float("inf")
    return worst


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=4, help="first draws of the spec (default 4)")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of every variant (default 3)")
    ap.add_argument("--build", type=Path, default=compiled.DEFAULT_DIR, help="compiled build")
    ap.add_argument("--baseline", type=Path, help="a tree of another commit, measured too")
    args = ap.parse_args()
    if args.draws < 1 or args.rounds < 1:
        ap.error("--draws and --rounds must be 1 or more")
    if args.baseline is not None and not (args.baseline / "campaign" / "runs.py").is_file():
        ap.error(f"--baseline {args.baseline}: not a tree of this project (no campaign/runs.py)")
    if not compiled.loadable(args.build):
        print(f"building the compiled modules into {args.build} ...", flush=True)
        compiled.build(args.build)
    variants: dict[str, tuple[Path, str]] = {
        "pure": (HERE, "0"),
        "compiled": (HERE, str(args.build.resolve())),
    }
    if args.baseline is not None:
        variants["baseline"] = (args.baseline.resolve(), "0")
    names = list(variants)
    rate: dict[str, list[float]] = {v: [] for v in names}
    ratios: dict[tuple[str, str], list[float]] = {}
    print(
        f"paper-robustness-mc, first {args.draws} draws x 2 controllers, {args.rounds} rounds; "
        f"load {os.getloadavg()[0]:.2f}",
        flush=True,
    )
    for r in range(args.rounds):
        order = names[r % len(names) :] + names[: r % len(names)]
        got = {v: fly(*variants[v], args.draws) for v in order}
        pure = got["pure"]
        for v in order:
            res = got[v]
            rate[v].append(res["runs"] / res["cpu_s"])
            same = res["digests"] == pure["digests"]
            diff = largest_relative_difference(res["metrics"], pure["metrics"])
            print(
                f"round {r + 1} {v:9s}: {res['runs']} runs in {res['cpu_s']:.1f} s of CPU = "
                f"{rate[v][-1]:.3f} runs/CPU-s; modules {'+'.join(res['forms'])}; statuses "
                f"{'+'.join(res['statuses'])}; digests {'equal' if same else 'DIFFER'} and "
                f"metrics {'equal' if diff == 0.0 else f'{diff:.1e} relative'} to pure",
                flush=True,
            )
        for a in names:
            for b in names:
                if a != b:
                    ratios.setdefault((a, b), []).append(rate[a][-1] / rate[b][-1])
    print("\nruns per CPU-second, medians (ranges) over the rounds; ratios within a round")
    for v in names:
        values = rate[v]
        line = f"{v:9s} {statistics.median(values):.3f} ({min(values):.3f}-{max(values):.3f})"
        for b in names:
            if b != v and b != "compiled":
                rs = ratios[v, b]
                line += f"; / {b} {statistics.median(rs):.2f} ({min(rs):.2f}-{max(rs):.2f})"
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
