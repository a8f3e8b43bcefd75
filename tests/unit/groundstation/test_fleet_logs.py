"""A fleet's log read per vehicle: each one's topics and metadata records, none of another's."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from groundstation.logreview.reader import LogData, Series, _metadata_name


def _series(key: str) -> Series:
    t = np.arange(3.0)
    return Series(key, t, t, {"x": t})


def test_each_vehicles_metadata_is_kept_and_given_back_by_only():
    known: dict = {}
    for record in ({"name": "auv", "sysid": "21"}, {"name": "auv", "sysid": "22"}):
        known[_metadata_name(known, "vehicle", record)] = record
    known[_metadata_name(known, "recording", {"bus": "tcp/127.0.0.1:1"})] = {"bus": "x"}
    assert set(known) == {"vehicle", "vehicle@22", "recording"}
    same = {"name": "auv", "sysid": "21"}
    assert _metadata_name(known, "vehicle", same) == "vehicle"  # the same record again

    log = LogData(
        Path("fleet.mcap"),
        {k: _series(k) for k in ("auv/21/sim/truth", "auv/22/sim/truth", "auv/22/status")},
        known,
    )
    assert log.sysids() == [21, 22]
    second = log.only(22)
    assert set(second.series) == {"auv/22/sim/truth", "auv/22/status"}
    assert second.metadata["vehicle"]["sysid"] == "22"
    assert "recording" in second.metadata
    assert log.only(21).metadata["vehicle"]["sysid"] == "21"
    assert second.topic("sim/truth").key == "auv/22/sim/truth"
