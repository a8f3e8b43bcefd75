"""Where runs are flown: a Dask cluster (local or existing), or this process.

Dask distributed does the scheduling, the retries and the recovery from lost workers. Runs go
out in batches of consecutive cases, about ``TASK_CPU_S`` of CPU each: a task costs a few
milliseconds of the scheduler's, the client's and the worker's time, as much as a 10 s run
costs to fly, and a batch keeps that within a percent of the runs' own time; batches stay
small enough that every worker gets several (the last ones finish together). A run that
raises is tried again in its worker (``RETRIES``), then journaled as failed; a task that fails
outside the runs is retried by Dask; a worker that dies takes only its batches in flight with
it, and the scheduler gives them to another worker. Results reach the caller as their batch
lands: the caller journals each at once.

Before the campaign every worker flies the reference run (``campaign.runs.reference_case``)
and must give the digest this process gives: a worker with another NumPy, SciPy or libm would
fly other numbers, and a compiled worker must fly the pure modules' floats. A local cluster's
workers fly the compiled build when this interpreter can load one (``AUV_COMPILED``, else
``build/compiled``: ``kernels.compiled.choice_for_workers``); each says which form it runs.
Each result carries its worker's reference digest and form too, so a worker that joins later
(a restarted one, a new machine) is checked by its first result.
"""

from __future__ import annotations

import logging
import math
import os
import traceback
from collections.abc import Iterable, Iterator
from contextlib import suppress

from campaign.runs import Case, core_form, environment, fly_case, reference_digest, worker_check
from kernels import compiled

RETRIES = 2
"""Times a run (in its worker) or a task (by Dask) that raised is tried again."""
TASK_CPU_S = 1.0
"""CPU seconds of runs a task aims at."""
CPU_PER_SIM_S = 0.006
"""CPU seconds a simulated second costs in process (measured: 10 s in 0.064 s, 400 s in
2.35 s, on this project's 2-core machine); a batch's size is guessed from it."""
TASKS_PER_WORKER = 4
"""At least this many tasks per worker, so that none is left with a long last batch."""
CONNECT_TIMEOUT_S = 10.0
WORKERS_TIMEOUT_S = 60.0
"""How long a campaign on an existing scheduler waits for its first worker."""
LOCAL_CONFIG = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.worker.profile.enabled": False,
}
"""A local cluster's housekeeping, slowed: the defaults (a 20 ms event-loop tick to diagnose
blocked loops, 0.5 s system and 0.1 s memory polls) cost an idle cluster of two workers 7 % of
a core, these 4 %; and each worker's sampling profiler (a stack walk every 10 ms) cost 3 % of
the runs' CPU. Measured by tools/bench_campaign.py: engine overhead 5.6-7.6 % before, 2-3 %
after. An existing cluster is configured by whoever runs it."""


def batch_size(cases: list[Case], workers: int) -> int:
    """Runs per task: about TASK_CPU_S of CPU, at least TASKS_PER_WORKER tasks per worker."""
    if not cases:
        return 1
    per_run = max(c.duration for c in cases) * CPU_PER_SIM_S + 0.005
    by_cost = max(1, math.floor(TASK_CPU_S / per_run))
    by_balance = max(1, math.ceil(len(cases) / (TASKS_PER_WORKER * max(1, workers))))
    return min(by_cost, by_balance)


def fly_batch(cases: list[Case]) -> list[dict]:
    """Fly consecutive cases in a worker: each is tried up to 1 + RETRIES times."""
    results = []
    for case in cases:
        for attempt in range(RETRIES + 1):
            try:
                results.append(fly_case(case))
                break
            except Exception as exc:
                if attempt == RETRIES:
                    where = traceback.extract_tb(exc.__traceback__)[-1]
                    reason = f"{type(exc).__name__}: {exc} ({where.filename}:{where.lineno})"
                    results.append(failed(case, reason))
    return results


class EngineError(RuntimeError):
    """The cluster cannot fly this campaign: unreachable, no workers, a worker that differs."""


class SerialEngine:
    """Every run in this process, in order: for debugging, and as the reference of digests."""

    name = "serial"
    workers = 1

    def __enter__(self) -> SerialEngine:
        return self

    def __exit__(self, *exc: object) -> None:
        pass

    def check_workers(self) -> dict[str, dict]:
        return {"this process": worker_check()}

    def run(self, cases: Iterable[Case]) -> Iterator[dict]:
        for case in cases:
            yield from fly_batch([case])


class DaskEngine:
    """A Dask client on a LocalCluster of ``workers`` processes (default one per core), or on
    the scheduler at ``scheduler`` (``tcp://HOST:PORT``). A context manager: the client, and a
    cluster it started, are closed on the way out, whatever ends the campaign."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None) -> None:
        self.scheduler = scheduler
        self.workers = workers or os.cpu_count() or 1
        self.client = None
        self.cluster = None
        self._futures: list = []
        self._config = None

    @property
    def name(self) -> str:
        if self.scheduler:
            return f"scheduler {self.scheduler}"
        return f"local cluster of {self.workers} worker process{'es' if self.workers > 1 else ''}"

    def __enter__(self) -> DaskEngine:
        import dask
        from distributed import Client, LocalCluster

        try:
            if self.scheduler is None:
                self._config = dask.config.set(LOCAL_CONFIG)  # workers inherit it
                self.cluster = LocalCluster(
                    n_workers=self.workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    scheduler_port=0,
                    dashboard_address="127.0.0.1:0",  # its HTTP server listens anyway
                    worker_dashboard_address=None,
                    silence_logs=logging.ERROR,
                    env={compiled.ENV_VAR: compiled.choice_for_workers()},
                )
                self.client = Client(self.cluster)
            else:
                self.client = Client(self.scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except OSError as exc:
            self.__exit__()
            where = self.scheduler or "a local cluster"
            raise EngineError(f"cannot reach {where}: {exc}") from None
        return self

    def __exit__(self, *exc: object) -> None:
        # A closing cluster's heartbeats and transfers race the closing sockets, and distributed
        # logs each with a traceback: nothing is lost by then (the runs are journaled), so
        # nothing is shown.
        for name in ("distributed", "tornado", "asyncio"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
        if self.client is not None:
            with suppress(Exception):
                if self._futures:
                    self.client.cancel(self._futures)
            with suppress(Exception):
                self.client.close()
        if self.cluster is not None:
            with suppress(Exception):
                self.cluster.close()
        if self._config is not None:
            self._config.__exit__(None, None, None)
        self.client = self.cluster = self._config = None

    def check_workers(self) -> dict[str, dict]:
        """Every worker's reference digest and environment; EngineError if one differs."""
        if self.scheduler is not None:
            try:
                self.client.wait_for_workers(1, timeout=WORKERS_TIMEOUT_S)
            except TimeoutError:
                raise EngineError(
                    f"no worker joined {self.scheduler} within {WORKERS_TIMEOUT_S:g} s"
                ) from None
        answers = self.client.run(worker_check)
        expected = reference_digest()
        for address, info in answers.items():
            if info["digest"] != expected:
                raise EngineError(mismatch(address, info))
        return answers

    def run(self, cases: Iterable[Case]) -> Iterator[dict]:
        from distributed import as_completed

        cases = list(cases)
        if not cases:
            return
        workers = len(self.client.scheduler_info().get("workers", {})) or self.workers
        k = batch_size(cases, workers)
        batches = [cases[i : i + k] for i in range(0, len(cases), k)]
        prefix = f"campaign-{os.getpid()}-{id(self):x}"
        keys = [f"{prefix}-{b[0].run}-{len(b)}" for b in batches]
        by_key = dict(zip(keys, batches, strict=True))
        self._futures = self.client.map(fly_batch, batches, key=keys, retries=RETRIES, pure=False)
        for future in as_completed(self._futures):
            batch = by_key[future.key]
            if future.status == "error":
                exc = future.exception()
                yield from (failed(c, f"{type(exc).__name__}: {exc}") for c in batch)
            elif future.status == "cancelled":
                yield from (failed(c, "cancelled") for c in batch)
            else:
                yield from future.result()
            future.release()
        self._futures = []


def mismatch(worker: str, info: dict) -> str:
    """The message for a worker whose reference digest differs from this process's."""
    here = {**environment(), "form": core_form()}
    keys = ("python", "numpy", "scipy", "machine", "form")
    theirs = ", ".join(f"{k} {info.get(k)}" for k in keys)
    ours = ", ".join(f"{k} {here[k]}" for k in keys)
    return (
        f"worker {worker} flies the reference run to digest {info.get('digest')}, this "
        f"process to {reference_digest()}: its numbers differ ({theirs}; here {ours})"
    )


def failed(case: Case, reason: str) -> dict:
    """The journal line of a run whose task failed on every try."""
    return {
        "run": case.run,
        "draw": case.draw,
        "point": case.point,
        "controller": case.controller,
        "seed": case.seed,
        "status": "failed",
        "reason": reason,
    }


def make_engine(
    serial: bool, scheduler: str | None, workers: int | None
) -> SerialEngine | DaskEngine:
    return SerialEngine() if serial else DaskEngine(scheduler, workers)
