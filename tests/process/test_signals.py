"""SIGINT (Ctrl-C) ends the life of the processes that run until stopped: `sitl`, `autopilot`
and `groundstation record` exit 0 with their exit lines, their files whole."""

from __future__ import annotations

import json
import signal

from mcap.reader import make_reader

from tests.support.gcs import param_set, start_recorder
from tests.support.logs import wait_until_recorded
from tests.support.missions import topic_counts
from tests.support.processes import wait_until_it_catches
from tests.support.text import number
from tools.stack import published_counts


def test_sitl_autopilot_and_record_exit_0_on_sigint_and_close_their_files(stack, tmp_path):
    path = tmp_path / "run.mcap"
    recorder = start_recorder(stack, path)
    sim = stack.sitl("--lockstep")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    assert param_set(stack, "ADRC_Z_WC", 3.0).param_value == 3.0  # a state file to write
    assert stack.recv("LOCAL_POSITION_NED", 30.0, lambda m: m.time_boot_ms >= 5000)
    for p in (recorder, sim, ap):
        wait_until_it_catches(p.pid, signal.SIGTERM)  # its handlers are in: start-up is over

    assert ap.stop(signal.SIGINT) == 0
    assert sim.stop(signal.SIGINT) == 0
    published = published_counts(sim.output()) | published_counts(ap.output())
    assert published["nav/estimate"] > 100
    total = sum(published.values())
    wait_until_recorded(path, total)
    assert recorder.stop(signal.SIGINT) == 0

    assert topic_counts(path) == published  # everything published, topic by topic
    assert number(ap.output(), "fixes") > 0  # the exit lines: the way out ran to its end
    assert number(sim.output(), "stopped at t") > 0
    assert number(recorder.output(), f"wrote {path}:") == total
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()  # finished: summary and indexes written
    assert summary is not None and summary.statistics.message_count == total
    stored = json.loads((stack.state_dir / "params.json").read_text())  # whole JSON
    assert stored["params"]["ADRC_Z_WC"] == 3.0
