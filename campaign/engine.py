"""Where runs are flown: a Dask cluster (local or existing), or this process.

Dask distributed does the scheduling, the retries and the recovery from lost workers: each
case is one task (a run costs 0.1-5 s of CPU against ~2 ms of scheduling), submitted at once in
campaign order; results are taken as they complete. A task that raises is retried
(``RETRIES``); a worker that dies takes only its tasks in flight with it, and the scheduler
gives them to another worker. Results reach the caller in the order they land, never later than
that: the caller journals each at once.

Before the campaign every worker flies the reference run (``campaign.runs.reference_case``)
and must give the digest this process gives: a worker with another NumPy, SciPy or libm would
fly other numbers. Each result carries its worker's reference digest too, so a worker that
joins later (a restarted one, a new machine) is checked by its first result.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterable, Iterator
from contextlib import suppress

from campaign.runs import Case, environment, fly_case, reference_digest, worker_check

RETRIES = 2
"""Times a task that raised is tried again before its run is journaled as failed."""
CONNECT_TIMEOUT_S = 15.0
WORKERS_TIMEOUT_S = 60.0
"""How long a campaign on an existing scheduler waits for its first worker."""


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
            yield fly_case(case)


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

    @property
    def name(self) -> str:
        if self.scheduler:
            return f"scheduler {self.scheduler}"
        return f"local cluster of {self.workers} worker process{'es' if self.workers > 1 else ''}"

    def __enter__(self) -> DaskEngine:
        from distributed import Client, LocalCluster

        try:
            if self.scheduler is None:
                self.cluster = LocalCluster(
                    n_workers=self.workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    scheduler_port=0,
                    dashboard_address=None,
                    worker_dashboard_address=None,
                    silence_logs=logging.ERROR,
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
        if self.client is not None:
            with suppress(Exception):
                if self._futures:
                    self.client.cancel(self._futures)
            with suppress(Exception):
                self.client.close()
        if self.cluster is not None:
            with suppress(Exception):
                self.cluster.close()
        self.client = self.cluster = None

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
        prefix = f"campaign-{os.getpid()}-{id(self):x}"
        by_key = {f"{prefix}-{c.run}": c for c in cases}
        self._futures = self.client.map(
            fly_case, cases, key=list(by_key), retries=RETRIES, pure=False
        )
        for future in as_completed(self._futures):
            case = by_key[future.key]
            if future.status == "error":
                exc = future.exception()
                yield failed(case, f"{type(exc).__name__}: {exc}")
            elif future.status == "cancelled":
                yield failed(case, "cancelled")
            else:
                yield future.result()
            future.release()
        self._futures = []


def mismatch(worker: str, info: dict) -> str:
    """The message for a worker whose reference digest differs from this process's."""
    here = environment()
    theirs = ", ".join(f"{k} {info.get(k)}" for k in ("python", "numpy", "scipy", "machine"))
    ours = ", ".join(f"{k} {here[k]}" for k in ("python", "numpy", "scipy", "machine"))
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
