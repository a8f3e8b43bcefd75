"""A campaign from start (or resumption) to its table: which runs are due, the journal as
results land, the progress, the tables at the end whatever ended it.

Nothing is written before the spec, the folder and the workers have been checked: a refused
campaign leaves its folder as it was.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from campaign.engine import DaskEngine, EngineError, SerialEngine, mismatch
from campaign.outputs import CampaignDir, Tables
from campaign.runs import FINISHED, Case, build_cases, reference_digest, scenario_name
from campaign.sampling import Draw, draws
from campaign.spec import CampaignSpec


@dataclass
class Outcome:
    """What one ``campaign run`` did."""

    folder: Path
    total: int
    """Runs of the campaign (of its first ``limit`` draws)."""
    skipped: int
    """Runs already in the journal (finished): not flown again."""
    flown: int = 0
    statuses: dict[str, int] = field(default_factory=dict)
    wall_s: float = 0.0
    cpu_s: float = 0.0
    """The flown runs' own CPU time, summed over the workers."""
    tables: Tables = field(default_factory=lambda: Tables([]))
    workers: dict[str, dict] = field(default_factory=dict)


def plan(spec: CampaignSpec, limit: int | None = None) -> tuple[list[Draw], list[Case]]:
    """The draws and runs of the campaign (its first ``limit`` draws)."""
    all_draws = draws(spec)[:limit]
    return all_draws, build_cases(spec, all_draws)


def run_campaign(
    spec: CampaignSpec,
    folder: CampaignDir,
    engine: SerialEngine | DaskEngine,
    force: bool = False,
    limit: int | None = None,
    progress: bool = True,
) -> Outcome:
    """Fly every run of the campaign not yet in its journal; journal each as it lands."""
    folder.check(spec.digest, force)
    all_draws, cases = plan(spec, limit)
    by_draw = {d.index: d for d in all_draws}
    # another spec's results (refused above unless forced) are not this campaign's
    fresh = not folder.digest.is_file() or folder.digest.read_text().strip() != spec.digest
    results = {} if fresh else folder.results()
    done = {run for run, r in results.items() if r.get("status") in FINISHED}
    pending = [c for c in cases if c.run not in done]
    if not pending:  # nothing to fly: no cluster to start, nothing to write but the table
        outcome = Outcome(folder.path, len(cases), len(cases))
        outcome.tables = folder.write_tables(results.values())
        return outcome
    expected = reference_digest()
    with engine:
        workers = engine.check_workers()
        folder.prepare(spec.text, spec.digest)
        outcome = Outcome(folder.path, len(cases), len(cases) - len(pending), workers=workers)
        points = {p.index: p for p in spec.gain_points}
        scenarios = {c.draw: c.scenario for c in cases}
        started = time.perf_counter()
        bar = tqdm(
            total=len(cases),
            initial=outcome.skipped,
            unit="run",
            desc=spec.name,
            file=sys.stderr,
            disable=not progress,
            dynamic_ncols=True,
            smoothing=0.05,
        )
        failures = 0
        try:
            with folder.open_journal() as journal:
                for result in engine.run(pending):
                    theirs = result.get("reference")
                    if theirs is not None and theirs != expected:
                        raise EngineError(mismatch(result.get("worker", "?"), {"digest": theirs}))
                    draw = by_draw[result["draw"]]
                    name = scenario_name(spec.name, draw.index)
                    scenario = folder.write_scenario(name, scenarios[draw.index])
                    result["scenario"] = str(scenario.relative_to(folder.path))
                    result["inputs"] = draw.inputs
                    result["gains"] = [list(v) for v in points[result["point"]].values]
                    journal.append(result)
                    status = result["status"]
                    outcome.statuses[status] = outcome.statuses.get(status, 0) + 1
                    outcome.flown += 1
                    outcome.cpu_s += result.get("cpu_s") or 0.0
                    if status != "ok":
                        failures += 1
                        bar.set_postfix_str(f"not ok {failures}", refresh=False)
                    bar.update()
        finally:
            bar.close()
            outcome.wall_s = time.perf_counter() - started
            outcome.tables = folder.write_tables(folder.results().values())
    return outcome
