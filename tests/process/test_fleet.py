"""Fleets: several vehicles flying missions at once on one bus, and across Zenoh routers.

Every vehicle is a real sitl and autopilot pair on its own claimed instance (its ports and
system id), flying `groundstation spiral --run` in lockstep; one `groundstation record` takes
the whole bus into one MCAP, read back with the mcap reader. Nothing lost means: for every
vehicle and topic, the log holds exactly the messages its processes say they published.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

from mcap.reader import make_reader

from tests.support.bus import wait_for
from tests.support.processes import claimed_tcp_port, tcp_listening
from tools.stack import BIN, Process, Stack, published_counts

DEPTH_M = 2.0
"""A short spiral: the transit to its start and 2 m of descent, ~40 s of simulation each."""


def _logged(path: Path) -> Counter:
    """Messages per channel topic in an MCAP file, read back with the mcap reader."""
    counts: Counter = Counter()
    with open(path, "rb") as f:
        for _, channel, _ in make_reader(f).iter_messages():
            counts[channel.topic] += 1
    return counts


def _fly_fleet(stacks: list[Stack], bus_args: list[str], log: Path, recorder: Process) -> None:
    """Start every vehicle, fly its spiral (all at once), stop them, then the recorder."""
    try:
        for s in stacks:
            s.sitl("--lockstep", *bus_args)
            s.autopilot(*bus_args)
        for s in stacks:
            s.wait_heartbeat(30.0)
            s.close_gcs()
        flights = [
            subprocess.Popen(
                [
                    str(BIN / "groundstation"),
                    "--connect",
                    f"udpin:127.0.0.1:{s.gcs_port}",
                    "spiral",
                    "--run",
                    "--depth",
                    f"{DEPTH_M:g}",
                ],
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
                text=True,
            )  # fmt: skip
            for s in stacks
        ]
        said = [f.communicate(timeout=180)[0] for f in flights]
        for s, out, f in zip(stacks, said, flights, strict=True):
            assert f.returncode == 0, f"vehicle {s.sysid}: {out}"
            assert f"spiral to {DEPTH_M:g} m complete" in out
    finally:
        for s in stacks:
            for p in reversed(s.processes):
                if p is not recorder:
                    p.stop()
        time.sleep(1.0)  # what is on its way reaches the recorder
        recorder.stop()


def _check_nothing_lost(stacks: list[Stack], log: Path) -> None:
    logged = _logged(log)
    for s in stacks:
        sim, autopilot = (p for p in s.processes if p.name in ("sitl", "autopilot"))
        published = published_counts(sim.output()) | published_counts(autopilot.output())
        assert published.get("sim/truth", 0) > 1000  # it flew
        mine = {k.split("/", 2)[2]: n for k, n in logged.items() if k.startswith(f"auv/{s.sysid}/")}
        assert {t: mine.get(t, 0) for t in published} == published, f"vehicle {s.sysid}"


def test_three_vehicles_on_one_bus_recorded_into_one_mcap(tmp_path):
    stacks = [Stack(tmp_path) for _ in range(3)]
    try:
        shared = stacks[0].zenoh
        for s in stacks:
            s.zenoh = shared  # one bus: every process meets on the first stack's rendezvous
        log = tmp_path / "fleet.mcap"
        recorder = stacks[0].recorder(log)
        stacks[0].wait_bus()
        time.sleep(0.5)  # the recorder subscribes just after its session opens
        _fly_fleet(stacks, [], log, recorder)
        _check_nothing_lost(stacks, log)
        topics = {k for k in _logged(log)}
        for s in stacks:
            assert f"auv/{s.sysid}/sim/truth" in topics
            assert f"auv/{s.sysid}/control/setpoint" in topics

        said = subprocess.run(
            [str(BIN / "groundstation"), "log", "summary", str(log), "--json"],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        docs = json.loads(said.stdout)
        assert [d["sysid"] for d in docs] == sorted(s.sysid for s in stacks)
        for doc in docs:
            keys = {t["key"] for t in doc["topics"]}
            assert keys and all(k.startswith(f"auv/{doc['sysid']}/") for k in keys)
            assert doc["metadata"]["vehicle"]["sysid"] == str(doc["sysid"])
            tracking = doc["errors"][0]["axes"]
            assert tracking[0]["samples"] > 100  # each vehicle's own armed flight
        one = subprocess.run(
            [str(BIN / "groundstation"), "log", "summary", str(log), "--sysid",
             str(stacks[1].sysid)],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        assert f"== vehicle sysid {stacks[1].sysid}" in one.stdout
        assert f"auv/{stacks[0].sysid}/" not in one.stdout
    finally:
        for s in stacks:
            s.close()


def _router(tmp_path: Path, name: str, listen: int, connect: int | None) -> subprocess.Popen:
    """A router "host": its config file as the docs show it, run by tests/zenoh_router.py."""
    config = tmp_path / f"{name}.json5"
    connects = json.dumps([f"tcp/127.0.0.1:{connect}"] if connect else [])
    config.write_text(
        "{\n"
        '  mode: "router",\n'
        f'  listen: {{ endpoints: ["tcp/127.0.0.1:{listen}"] }},\n'
        f"  connect: {{ endpoints: {connects} }},\n"
        "  scouting: { multicast: { enabled: false }, gossip: { enabled: false } },\n"
        "}\n"
    )
    return subprocess.Popen(
        [sys.executable, "-m", "tests.zenoh_router", str(config)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        cwd=Path(__file__).parents[2],
    )  # fmt: skip


def test_vehicles_behind_one_router_and_the_recorder_behind_another(tmp_path):
    with claimed_tcp_port() as vehicles_port, claimed_tcp_port() as ground_port:
        _fly_behind_routers(tmp_path, vehicles_port, ground_port)


def _fly_behind_routers(tmp_path: Path, vehicles_port: int, ground_port: int) -> None:
    routers = [_router(tmp_path, "vehicles", vehicles_port, None)]
    assert wait_for(lambda: tcp_listening(vehicles_port), 15.0)
    routers.append(_router(tmp_path, "ground", ground_port, vehicles_port))
    assert wait_for(lambda: tcp_listening(ground_port), 15.0)
    stacks = [Stack(tmp_path) for _ in range(2)]
    try:
        log = tmp_path / "routed.mcap"
        recorder = Process(
            "groundstation",
            ["record", "-o", str(log), "--zenoh-connect", f"tcp/127.0.0.1:{ground_port}"],
            tmp_path,
        )
        stacks[0].processes.append(recorder)
        time.sleep(2.0)  # the recorder's subscription travels through both routers
        _fly_fleet(stacks, ["--zenoh-connect", f"tcp/127.0.0.1:{vehicles_port}"], log, recorder)
        _check_nothing_lost(stacks, log)
    finally:
        for s in stacks:
            s.close()
        for r in routers:
            r.terminate()
            assert r.wait(10) == 0
