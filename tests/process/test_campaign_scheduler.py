"""Campaigns on an existing Dask cluster: a real `dask scheduler` and `dask worker` processes
on loopback, started and stopped by PID; a worker killed mid-campaign; a worker whose numbers
differ refused before anything is written."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from auvlink.instances import claim
from campaign.execute import plan
from campaign.runs import fly_case
from campaign.spec import load_spec
from kernels import compiled
from tests.support.bus import wait_for
from tests.support.processes import instance_tcp_port, listening_addresses, tcp_listening

BIN = Path(sys.executable).parent
HERE = Path(__file__).parent

SPEC = """\
name = "remote"
seed = 8
draws = 20
duration = 30.0

[[event]]
at = 3.0
type = "current"
north = { uniform = [-0.3, 0.3] }
"""


LOOPBACK_HTTP = ("--no-dashboard", "--dashboard-address", "127.0.0.1:0")
"""The dashboard off, and the HTTP server that serves the rest (metrics, health) on loopback:
with --no-dashboard alone it listens on 0.0.0.0 (the scheduler on :8787)."""


class Cluster:
    """`dask scheduler` and its workers on 127.0.0.1, each a child process known by PID."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        self._claim = claim()  # its port is the scheduler's
        self.port = instance_tcp_port(self._claim.instance)
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.processes: list[subprocess.Popen] = []
        self._start("scheduler", "--host", "127.0.0.1", "--port", str(self.port), *LOOPBACK_HTTP)
        assert wait_for(lambda: tcp_listening(self.port), 30), "the scheduler did not listen"

    def _start(self, kind: str, *args: str, env: dict | None = None) -> subprocess.Popen:
        log = open(self.tmp / f"dask-{kind}-{len(self.processes)}.log", "w")  # noqa: SIM115
        p = subprocess.Popen(
            [str(BIN / "dask"), kind, *args], stdout=log, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, cwd=HERE.parents[1], env={**os.environ, **(env or {})},
        )  # fmt: skip
        log.close()
        self.processes.append(p)
        return p

    def worker(self, *extra: str, env: dict | None = None) -> subprocess.Popen:
        """A worker without a nanny: killed, it stays dead (a nanny would restart it)."""
        return self._start(
            "worker", self.address, "--host", "127.0.0.1", "--nthreads", "1", "--no-nanny",
            *LOOPBACK_HTTP, *extra, env=env,
        )  # fmt: skip

    def close(self) -> None:
        for p in reversed(self.processes):
            if p.poll() is None:
                os.kill(p.pid, signal.SIGTERM)
        for p in self.processes:
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(5)
        self._claim.release()


def _journal(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_campaign_on_two_dask_workers_survives_one_killed(tmp_path):
    cluster = Cluster(tmp_path)
    try:
        doomed, survivor = cluster.worker(), cluster.worker()
        spec_file = tmp_path / "remote.toml"
        spec_file.write_text(SPEC)
        run = subprocess.Popen(
            [str(BIN / "campaign"), "run", str(spec_file), "--scheduler", cluster.address,
             "--no-progress"],
            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        journal = tmp_path / "out" / "campaigns" / "remote" / "journal.jsonl"

        def both_flew() -> bool:
            pids = {r["worker"].rsplit(":", 1)[1] for r in _journal(journal)}
            return {str(doomed.pid), str(survivor.pid)} <= pids

        assert wait_for(both_flew, 120), "both workers should fly before one is killed"
        cluster_pids = {p.pid for p in cluster.processes}
        assert listening_addresses(cluster_pids) == {"127.0.0.1"}  # nothing beyond loopback
        os.kill(doomed.pid, signal.SIGKILL)
        before_kill = _journal(journal)
        out, err = run.communicate(timeout=200)
        assert run.returncode == 0, err
        assert "2 workers checked" in out
        results = _journal(journal)
        assert len(before_kill) < 40, "the campaign ended before the kill"
        assert len(results) == len({r["run"] for r in results}) == 40
        assert {r["status"] for r in results} == {"ok"}  # the killed worker's runs flown again

        def by(worker: subprocess.Popen, rs: list[dict]) -> int:
            return sum(r["worker"].endswith(f":{worker.pid}") for r in rs)

        # after the kill the survivor flies everything, but for at most the one batch the
        # killed worker had finished and sent (5 runs of 30 s: engine.batch_size)
        assert by(doomed, results) - by(doomed, before_kill) <= 5
        assert by(survivor, results) >= 40 - len(before_kill) - 5

        _, cases = plan(load_spec(spec_file))
        by_run = {r["run"]: r for r in results}
        for case in cases[::9]:  # the same digests serially, in this process
            assert fly_case(case)["digest"] == by_run[case.run]["digest"]
    finally:
        cluster.close()
    assert all(p.returncode is not None for p in cluster.processes)


def test_a_worker_with_other_numbers_is_refused_before_anything_is_written(tmp_path):
    cluster = Cluster(tmp_path)
    try:
        cluster.worker("--preload", str(HERE / "dask_worker_other_numbers.py"))
        spec_file = tmp_path / "remote.toml"
        spec_file.write_text(SPEC)
        done = subprocess.run(
            [str(BIN / "campaign"), "run", str(spec_file), "--scheduler", cluster.address,
             "--no-progress"],
            cwd=tmp_path, capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert done.returncode == 2
        last = done.stderr.strip().splitlines()[-1]
        assert last.startswith("campaign: error: worker tcp://127.0.0.1:")
        assert "flies the reference run to digest 0123456789abcdef" in last
        assert not (tmp_path / "out").exists()
    finally:
        cluster.close()


@pytest.mark.optional(reason="the compiled modules exist only after `make compiled`")
def test_a_compiled_worker_and_a_pure_one_fly_the_same_digests(tmp_path):
    if not compiled.loadable(compiled.DEFAULT_DIR):
        pytest.skip("no compiled build (make compiled)")
    cluster = Cluster(tmp_path)
    try:
        pure = cluster.worker(env={compiled.ENV_VAR: "0"})
        native = cluster.worker(env={compiled.ENV_VAR: str(compiled.DEFAULT_DIR)})
        spec_file = tmp_path / "remote.toml"
        spec_file.write_text(SPEC.replace("draws = 20", "draws = 6"))
        done = subprocess.run(
            [str(BIN / "campaign"), "run", str(spec_file), "--scheduler", cluster.address,
             "--no-progress"],
            cwd=tmp_path, capture_output=True, text=True, timeout=200,
            env={**os.environ, compiled.ENV_VAR: "0"},
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        assert "2 workers checked (1 compiled, 1 pure)" in done.stdout
        results = _journal(tmp_path / "out" / "campaigns" / "remote" / "journal.jsonl")
        form = {str(pure.pid): "pure", str(native.pid): "compiled"}
        assert {r["form"] for r in results} == {"pure", "compiled"}
        assert all(r["form"] == form[r["worker"].rsplit(":", 1)[1]] for r in results)
        _, cases = plan(load_spec(spec_file))
        by_run = {r["run"]: r for r in results}
        for case in cases:  # the same digests serially, in this process
            assert fly_case(case)["digest"] == by_run[case.run]["digest"]
    finally:
        cluster.close()
