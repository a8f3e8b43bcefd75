"""The engine's pieces that need no cluster: batch sizes, retries inside a worker, serial runs."""

from __future__ import annotations

import dataclasses

import pytest

import campaign.engine as engine
from campaign.engine import SerialEngine, batch_size, fly_batch
from campaign.runs import reference_case, reference_digest


def _cases(n: int, duration: float):
    case = reference_case()
    return [dataclasses.replace(case, run=f"r{i}", duration=duration) for i in range(n)]


def test_batches_hold_about_a_second_of_cpu_and_every_worker_gets_several():
    assert batch_size(_cases(1000, 10.0), 2) == 15  # 10 s runs: ~65 ms each
    assert batch_size(_cases(2000, 600.0), 2) == 1  # 600 s runs: one per task
    assert batch_size(_cases(40, 10.0), 2) == 5  # 8 tasks for 2 workers
    assert batch_size([], 2) == 1


def test_a_run_that_raises_is_tried_again_then_journaled_as_failed(monkeypatch):
    calls = {"n": 0}

    def flaky(case):
        calls["n"] += 1
        if calls["n"] < 3:
            raise MemoryError("no room")
        return {"run": case.run, "status": "ok"}

    monkeypatch.setattr(engine, "fly_case", flaky)
    assert fly_batch(_cases(1, 1.0)) == [{"run": "r0", "status": "ok"}]
    assert calls["n"] == 3

    def broken(case):
        raise ValueError("always")

    monkeypatch.setattr(engine, "fly_case", broken)
    [result] = fly_batch(_cases(1, 1.0))
    assert result["status"] == "failed" and result["reason"].startswith("ValueError: always (")


@pytest.mark.timeout(60)
def test_the_serial_engine_flies_in_this_process():
    with SerialEngine() as e:
        assert e.check_workers()["this process"]["digest"] == reference_digest()
        [result] = list(e.run(_cases(1, 2.0)))
    assert result["status"] == "ok" and result["run"] == "r0"
