"""The synthetic recording the log-review tests read (groundstation/logreview/synthetic.py):
a run whose statistics are known in advance."""

from __future__ import annotations

import json
from pathlib import Path

from mcap.writer import Writer

from auvlink.topics import ControlSetpoint, SimTruth, VehicleStatus
from groundstation.logreview.reader import read_log
from groundstation.logreview.synthetic import write_synthetic_log
from groundstation.recorder import TopicChannels
from tests.support.bus import wait_for

DURATION, RATE = 60.0, 100.0
N = int(DURATION * RATE)
"""Messages per topic."""
TOPICS = 7
"""Topics in the log: the six of a vehicle and one the recorder does not know."""


def write_synthetic(path: Path) -> Path:
    write_synthetic_log(path, DURATION, RATE, extra_topic=True)
    return path


def cut_copy(source: Path, target: Path, fraction: float) -> Path:
    """The first ``fraction`` of ``source`` written to ``target``: a recording killed early."""
    data = source.read_bytes()
    target.write_bytes(data[: int(len(data) * fraction)])
    return target


def write_odd_types(path: Path) -> Path:
    """Another writer's (or a hand-edited) file: 50 records on three known topics, the
    setpoint's x written as a string and the status's mode and armed of the wrong types."""
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        channels = TopicChannels(w)
        truth, setpoint, status = (
            channels.channel_id(k)
            for k in (SimTruth.key(1), ControlSetpoint.key(1), VehicleStatus.key(1))
        )
        for k in range(50):
            t = 0.01 * k
            ns = round(t * 1e9)
            w.add_message(truth, ns, SimTruth(t, 0.1, 0, 0, 0, 0, 0, 0, 0).to_json().encode(), ns)
            odd = {"t": t, "x": "0.0", "y": 0.0, "z": 0.0, "psi": 0.0}
            w.add_message(setpoint, ns, json.dumps(odd).encode(), ns)
            w.add_message(status, ns, json.dumps({"t": t, "mode": 3, "armed": "yes"}).encode(), ns)
        w.finish()
    return path


def messages_on_disk(path) -> int:
    """Messages of a recording in progress that are on disk already (closed chunks), read as
    a killed file is read: as far as it goes."""
    try:
        return sum(len(s) for s in read_log(path, topics=()).series.values())
    except Exception:  # nothing written yet, or a header half-way
        return 0


def wait_until_recorded(path, total: int, timeout: float = 60.0) -> None:
    """Wait until a recording in progress holds ``total`` messages on disk (the processes
    have stopped; what they published is still on its way), at most ``timeout`` s. It does
    not assert: the comparison of the finished file, topic by topic, says what is missing."""
    wait_for(lambda: messages_on_disk(path) >= total, timeout, period=0.2)
