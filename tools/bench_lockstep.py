"""Benchmark: `sitl --lockstep` + `autopilot --udp` as real processes, against the raw-UDP floor.

Runs the pair for a few wall-clock seconds with the vehicle station-keeping, with and without
`groundstation record`, alternating, several times (this VM's speed drifts: the medians are
reported), reading how much simulation time passed from the bus. Measures in the same run the
floor of the same exchange: ODOMETRY-sized datagrams echoed with HIL_ACTUATOR_CONTROLS-sized
answers between two processes over raw UDP, no MAVLink and no physics, waiting as the pair
waits (polling up to LOCKSTEP_SPIN, then sleeping) and, for comparison, sleeping at once.
Each run is measured after a warm-up longer than the recorder's queue lasts, so a recorder that
falls behind shows in the figure; the recorder's CPU share is printed beside it. With
``--calibrate`` the pair also runs beside a plain CPU load of 10 % and 20 % of a core: on a
machine whose two cores the pair keeps busy, what any other work costs it.
With ``--nav both`` the pair runs alternately with the ideal pose (``sitl --nav ideal``) and
with the navigation sensors and the autopilot's estimator (``--nav sensors``), no recorder, and
the cost ratio of the medians is printed: wall time per simulated second, and each process's
CPU time per simulated second.
In the same run, the in-process closed loop (sitl/closed_loop.py) flies the same case, station
keeping at the same control and physics rates, in a fresh process after each pair of runs:
the pair's speed is printed against it (``pair / in-process``). With ``--baseline DIR`` the
same runs are made alternately with another tree's code (DIR first on the processes' import
path, this interpreter and its packages), so each figure is printed against that tree's
measured in the same session.
Targets: the pair at 0.6 of the in-process loop's speed; recorded at 0.8 of the plain pair;
sensors at most 1.30 x ideal's cost.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import multiprocessing as mp
import os
import re
import select
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import zenoh

from auvlink.mavlink.simlink import LOCKSTEP_SPIN
from tools.stack import Stack

FIX_BYTES, ANSWER_BYTES = 244, 93  # ODOMETRY and HIL_ACTUATOR_CONTROLS frames, MAVLink 2
TARGET_IN_PROCESS_RATIO = 0.6
TARGET_RECORDED_RATIO = 0.8
IN_PROCESS_SECONDS = 300.0
"""Simulated seconds of each in-process run (about a second of CPU on a quiet machine)."""
TREE_MODULES = ("sitl.main", "autopilot.process", "groundstation.recorder", "sitl.closed_loop")
"""What a tree's runs must import from that tree (checked before measuring)."""


@dataclass(frozen=True)
class Tree:
    """The code a run's processes import: this tree (``root`` None), or another checkout put
    first on their import path, with this interpreter and its installed packages."""

    name: str
    root: Path | None = None

    def env(self) -> dict[str, str]:
        """The environment of this tree's processes."""
        env = dict(os.environ)
        if self.root is not None:
            env["PYTHONPATH"] = os.pathsep.join(
                [str(self.root), *filter(None, [os.environ.get("PYTHONPATH")])]
            )
        return env

    @contextlib.contextmanager
    def imports(self) -> Iterator[None]:
        """Processes started meanwhile (the stack's) import this tree's code."""
        saved = os.environ.get("PYTHONPATH")
        os.environ["PYTHONPATH"] = self.env().get("PYTHONPATH", "")
        try:
            yield
        finally:
            if saved is None:
                del os.environ["PYTHONPATH"]
            else:
                os.environ["PYTHONPATH"] = saved

    def check(self) -> str:
        """Where this tree's runs import their modules from; ValueError if not from it."""
        code = (
            "import importlib, sys\n"
            "for m in sys.argv[1:]: print(importlib.import_module(m).__file__)"
        )
        done = subprocess.run(
            [sys.executable, "-P", "-c", code, *TREE_MODULES],
            env=self.env(), capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        if done.returncode != 0:
            raise ValueError(f"{self.name}: cannot import its modules: {done.stderr.strip()}")
        files = [Path(f).resolve() for f in done.stdout.split()]
        root = (self.root or Path(__file__).resolve().parents[1]).resolve()
        strays = [str(f) for f in files if not f.is_relative_to(root)]
        if strays:
            raise ValueError(f"{self.name}: imports {', '.join(strays)}, not from {root}")
        return str(root)


IN_PROCESS_CODE = """
import json, sys, time
from autopilot.core.controller import make_controller
from autopilot.core.trajectory import HoldPose
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import run_closed_loop
rate, duration = float(sys.argv[1]), float(sys.argv[2])
vehicle = load_vehicle("auv")
controller = make_controller(vehicle, "ladrc", rate)
w0, c0 = time.perf_counter(), time.process_time()
run_closed_loop(vehicle, controller, HoldPose((0.0, 0.0, 0.0, 0.0)), duration)
print(json.dumps([time.perf_counter() - w0, time.process_time() - c0]))
"""
"""The pair's case in process: station keeping where the vehicle starts, as the pair does in
POSHOLD, the thruster monitor on; the physics at the vehicle's rate."""


def in_process_speed(tree: Tree, rate: float, seconds: float = IN_PROCESS_SECONDS) -> float:
    """Simulated seconds per wall second of the in-process loop of ``tree``, in a fresh
    process (wall time: what the pair is measured in)."""
    done = subprocess.run(
        [sys.executable, "-P", "-c", IN_PROCESS_CODE, str(rate), str(seconds)],
        env=tree.env(), capture_output=True, text=True, timeout=600, check=True,
    )  # fmt: skip
    wall, _ = json.loads(done.stdout.strip().splitlines()[-1])
    return seconds / wall


def _receive(sock: socket.socket, spin: float) -> tuple[bytes, tuple] | None:
    """One datagram: polled for up to ``spin`` s, then waited for (0.2 s at most)."""
    end = time.perf_counter() + spin
    while True:
        try:
            return sock.recvfrom(2048, socket.MSG_DONTWAIT)
        except BlockingIOError:
            if time.perf_counter() >= end:
                break
            os.sched_yield()
    ready, _, _ = select.select([sock], [], [], 0.2)
    return sock.recvfrom(2048) if ready else None


def _echo(port: int, spin: float, stop) -> None:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", port))
    answer = b"a" * ANSWER_BYTES
    while not stop.is_set():
        got = _receive(sock, spin)
        if got is not None:
            sock.sendto(answer, got[1])


def raw_udp_floor(seconds: float, spin: float, port: int = 47561) -> float:
    """Round trips per second of the bare exchange between two processes."""
    stop = mp.Event()
    proc = mp.Process(target=_echo, args=(port, spin, stop), daemon=True)
    proc.start()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    time.sleep(0.3)
    payload = b"f" * FIX_BYTES
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        sock.sendto(payload, ("127.0.0.1", port))
        if _receive(sock, spin) is not None:
            n += 1
    rate = n / (time.perf_counter() - t0)
    stop.set()
    proc.join(2)
    return rate


class SimClock:
    """The simulation time on the bus (sim/truth), read by an outside Zenoh session that
    subscribes only while it reads: a standing subscriber would load the machine it measures."""

    def __init__(self, endpoint: str, sysid: int) -> None:
        cfg = zenoh.Config()
        cfg.insert_json5("mode", json.dumps("peer"))
        cfg.insert_json5("scouting/multicast/enabled", "false")
        cfg.insert_json5("connect/endpoints", json.dumps([endpoint]))
        cfg.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:0"]))
        self.key = f"auv/{sysid}/sim/truth"
        self.session = zenoh.open(cfg)

    def read(self, timeout: float = 5.0) -> float:
        """The time of the next truth record published."""
        sub = self.session.declare_subscriber(self.key, zenoh.handlers.FifoChannel(16))
        try:
            deadline = time.monotonic() + timeout
            while (sample := sub.handler.try_recv()) is None and time.monotonic() < deadline:
                time.sleep(0.001)
        finally:
            sub.undeclare()
        if sample is None:
            raise RuntimeError("no sim/truth on the bus")
        return json.loads(sample.payload.to_bytes())["t"]

    def close(self) -> None:
        self.session.close()


def cpu_seconds(pid: int) -> float:
    """CPU time (user + system) a process has used so far, all its threads."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _load(duty: float, stop) -> None:
    """A plain CPU load: busy ``duty`` of every 4 ms, asleep the rest."""
    while not stop.is_set():
        end = time.perf_counter() + 0.004 * duty
        while time.perf_counter() < end:
            pass
        time.sleep(0.004 * (1.0 - duty))


@dataclass
class PairRun:
    speed: float
    """Simulated seconds per wall second."""
    other_cpu: float
    """Share of one core used by the recorder (or the calibration load) meanwhile."""
    timing: str
    """The autopilot's control-loop timing line."""
    pair_cpu: tuple[float, float] = (0.0, 0.0)
    """CPU seconds of the simulator and of the autopilot per simulated second."""


TARGET_NAV_RATIO = 1.30


@dataclass
class Rounds:
    """One tree's runs: the plain pair, the recorded pair, the in-process loop."""

    plain: list[float] = field(default_factory=list)
    recorded: list[PairRun] = field(default_factory=list)
    in_process: list[float] = field(default_factory=list)
    timing: str = ""

    @property
    def speed(self) -> float:
        return statistics.median(self.plain)

    @property
    def with_record(self) -> float:
        return statistics.median(r.speed for r in self.recorded)

    @property
    def in_process_speed(self) -> float:
        return statistics.median(self.in_process)

    @property
    def in_process_ratio(self) -> float:
        """The pair's median speed over the in-process loop's."""
        return self.speed / self.in_process_speed

    @property
    def recorded_ratio(self) -> float:
        """The recorded pair's median speed over the plain pair's."""
        return self.with_record / self.speed

    def report(self, name: str, rate: float) -> None:
        n = len(self.plain)
        print(
            f"{name}: lockstep pair {self.speed:.0f}x real time (median of {n}; "
            f"{min(self.plain):.0f}-{max(self.plain):.0f}) at {rate:g} Hz control, physics "
            f"400 Hz (4 steps per tick); {self.speed * rate:.0f} exchanges/s"
        )
        print(
            f"{name}: in-process loop, the same case: {self.in_process_speed:.0f}x "
            f"({min(self.in_process):.0f}-{max(self.in_process):.0f}); pair / in-process = "
            f"{self.in_process_ratio:.2f} (target {TARGET_IN_PROCESS_RATIO:.1f}); pairs "
            + ", ".join(f"{p / i:.2f}" for p, i in zip(self.plain, self.in_process, strict=True))
        )
        speeds = [r.speed for r in self.recorded]
        cpu = statistics.median(r.other_cpu for r in self.recorded)
        print(
            f"{name}: with groundstation record {self.with_record:.0f}x ({min(speeds):.0f}-"
            f"{max(speeds):.0f}): recorded / plain = {self.recorded_ratio:.2f} (target "
            f"{TARGET_RECORDED_RATIO:.1f}); pairs "
            + ", ".join(
                f"{r.speed / p:.2f}" for p, r in zip(self.plain, self.recorded, strict=True)
            )
            + f"; the recorder used {100 * cpu:.0f} % of a core"
        )


def lockstep_pair(
    seconds: float, rate: float, record: bool, warmup: float, load: float = 0.0,
    nav: str = "ideal", tree: Tree = Tree("this tree"),
) -> PairRun:  # fmt: skip
    """The real pair for ``seconds`` after ``warmup``: long enough for a recorder that falls
    behind to have filled its queue (QUEUE_CAPACITY samples), so that its steady pace is
    what is measured. ``load``: a plain CPU load on the side instead, as that share of one
    core. ``nav``: the simulator's navigation. ``tree``: the code the processes run."""
    with tree.imports():
        return _lockstep_pair(seconds, rate, record, warmup, load, nav)


def _lockstep_pair(
    seconds: float, rate: float, record: bool, warmup: float, load: float, nav: str
) -> PairRun:
    tmp = Path(tempfile.mkdtemp(prefix="bench-lockstep-"))
    stack = Stack(tmp, nav=nav)
    clock = SimClock(stack.zenoh, stack.sysid)
    stop = mp.Event()
    other = None
    try:
        if record:
            other = stack.recorder(tmp / "bench.mcap").pid
        sim = stack.sitl("--lockstep")
        ap = stack.autopilot("--rate", str(rate))
        stack.wait_heartbeat(60.0)  # a loaded machine starts the processes slowly
        stack.set_mode(16)
        stack.arm()
        if load > 0.0:
            hog = mp.Process(target=_load, args=(load, stop), daemon=True)
            hog.start()
            other = hog.pid
        time.sleep(warmup)
        c0 = cpu_seconds(other) if other else 0.0
        pair0 = cpu_seconds(sim.pid), cpu_seconds(ap.pid)
        t_start, w0 = clock.read(), time.perf_counter()
        time.sleep(seconds)
        t_end, wall = clock.read(), time.perf_counter() - w0
        c1 = cpu_seconds(other) if other else 0.0
        pair1 = cpu_seconds(sim.pid), cpu_seconds(ap.pid)
    finally:
        stop.set()
        clock.close()
        stack.close()
    timing = next((ln for ln in ap.output().splitlines() if "period" in ln), "")
    shutil.rmtree(tmp, ignore_errors=True)
    simulated = t_end - t_start
    pair_cpu = ((pair1[0] - pair0[0]) / simulated, (pair1[1] - pair0[1]) / simulated)
    return PairRun(simulated / wall, (c1 - c0) / wall, timing, pair_cpu)


def compare_navigation(args: argparse.Namespace) -> None:
    """The pair with the ideal pose and with the sensors, alternately; the cost ratio."""
    runs: dict[str, list[PairRun]] = {"ideal": [], "sensors": []}
    for k in range(args.repeats):
        for nav in runs:
            runs[nav].append(lockstep_pair(args.seconds, args.rate, False, args.warmup, nav=nav))
        print(
            f"run {k + 1}/{args.repeats}: ideal {runs['ideal'][-1].speed:.0f}x, "
            f"sensors {runs['sensors'][-1].speed:.0f}x",
            flush=True,
        )
    speed = {nav: statistics.median(r.speed for r in rs) for nav, rs in runs.items()}
    for nav, rs in runs.items():
        sim = statistics.median(r.pair_cpu[0] for r in rs)
        autopilot = statistics.median(r.pair_cpu[1] for r in rs)
        print(
            f"lockstep pair, --nav {nav}: {speed[nav]:.0f}x real time (median of "
            f"{args.repeats}); CPU per simulated s: sitl {1e3 * sim:.1f} ms, autopilot "
            f"{1e3 * autopilot:.1f} ms"
        )
    cpu = {nav: statistics.median(sum(r.pair_cpu) for r in rs) for nav, rs in runs.items()}
    print(
        f"sensors / ideal, CPU of the pair per simulated s (the figure to trust on a shared "
        f"machine): {cpu['sensors'] / cpu['ideal']:.2f} of medians"
    )
    pairs = [i.speed / s.speed for i, s in zip(runs["ideal"], runs["sensors"], strict=True)]
    print(
        f"sensors / ideal, wall per simulated s: {speed['ideal'] / speed['sensors']:.2f} of "
        f"medians; pairs {min(pairs):.2f}-{max(pairs):.2f} (target at most {TARGET_NAV_RATIO:.2f})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="wall seconds measured per run")
    ap.add_argument(
        "--warmup",
        type=float,
        default=5.0,
        help="wall seconds before measuring (more than the recorder's queue holds)",
    )
    ap.add_argument("--repeats", type=int, default=3, help="runs with and without recording")
    ap.add_argument("--rate", type=float, default=100.0, help="control rate, Hz")
    ap.add_argument(
        "--calibrate",
        action="store_true",
        help="also run the pair beside a plain CPU load of 10 %% and 20 %% of a core",
    )
    ap.add_argument(
        "--nav",
        choices=("ideal", "sensors", "both"),
        default="ideal",
        help="the simulator's navigation; both: ideal and sensors alternately, their cost ratio",
    )
    ap.add_argument(
        "--baseline",
        type=Path,
        metavar="DIR",
        help="another checkout of the project (e.g. a worktree of main): its pair, recorder "
        "and in-process loop measured alternately with this tree's",
    )
    args = ap.parse_args()
    if args.nav == "both":
        compare_navigation(args)
        return
    trees = [Tree("this tree")]
    if args.baseline is not None:
        trees.insert(0, Tree(f"baseline {args.baseline}", args.baseline))
    for tree in trees:
        try:
            print(f"{tree.name}: code from {tree.check()}", flush=True)
        except ValueError as exc:
            raise SystemExit(f"bench_lockstep: {exc}") from None
    rounds = {tree.name: Rounds() for tree in trees}
    for k in range(args.repeats):
        for tree in trees:
            r = rounds[tree.name]
            run = lockstep_pair(
                args.seconds, args.rate, False, args.warmup, nav=args.nav, tree=tree
            )
            r.plain.append(run.speed)
            r.timing = run.timing
            r.recorded.append(
                lockstep_pair(args.seconds, args.rate, True, args.warmup, nav=args.nav, tree=tree)
            )
            r.in_process.append(in_process_speed(tree, args.rate))
            print(
                f"run {k + 1}/{args.repeats}, {tree.name}: {r.plain[-1]:.0f}x, recording "
                f"{r.recorded[-1].speed:.0f}x (recorder {100 * r.recorded[-1].other_cpu:.0f} % "
                f"of a core); in process {r.in_process[-1]:.0f}x",
                flush=True,
            )
    for tree in trees:
        rounds[tree.name].report(tree.name, args.rate)
    if args.baseline is not None:
        base, this = (rounds[t.name] for t in trees)
        print(
            f"this tree / baseline, medians: pair {this.speed / base.speed:.2f}, recorded "
            f"{this.with_record / base.with_record:.2f}, in process "
            f"{this.in_process_speed / base.in_process_speed:.2f}; pair / in-process "
            f"{this.in_process_ratio:.2f} against {base.in_process_ratio:.2f}, recorded / "
            f"plain {this.recorded_ratio:.2f} against {base.recorded_ratio:.2f}"
        )
    speed, timing = rounds[trees[-1].name].speed, rounds[trees[-1].name].timing
    floor = raw_udp_floor(min(args.seconds, 5.0), LOCKSTEP_SPIN)
    sleeping_floor = raw_udp_floor(min(args.seconds, 5.0), 0.0)
    if args.calibrate:
        for duty in (0.1, 0.2):
            run = lockstep_pair(args.seconds, args.rate, False, args.warmup, load=duty)
            print(
                f"beside a plain CPU load of {100 * run.other_cpu:.0f} % of a core: "
                f"{run.speed:.0f}x, {100 * (1 - run.speed / speed):.0f} % slower",
                flush=True,
            )
    print(
        f"raw UDP floor, waiting as the pair waits: {floor:.0f} exchanges/s "
        f"({floor / args.rate:.0f}x at {args.rate:g} Hz); pair / floor = "
        f"{speed * args.rate / floor:.2f}"
    )
    print(
        f"raw UDP floor, sleeping at once: {sleeping_floor:.0f} exchanges/s "
        f"({sleeping_floor / args.rate:.0f}x)"
    )
    print(f"autopilot: {re.sub(r'; fixes.*', '', timing.removeprefix('autopilot: '))}")


if __name__ == "__main__":
    main()
