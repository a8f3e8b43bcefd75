"""A deterministic synthetic recording: the paper's spiral flown with known errors.

Written the way the recorder writes (same channels and schemas), so tests and benchmarks
exercise the real reading path on a log whose statistics are known in advance.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType

from auvlink.topics import (
    ControlCommand,
    ControlDisturbance,
    ControlSetpoint,
    NavEstimate,
    Record,
    SimTruth,
    VehicleStatus,
)
from groundstation.mcap_writer import ChunkWriter
from groundstation.recorder import TopicChannels, publish_time_ns

LOG_TIME_ORIGIN_NS = 1_800_000_000_000_000_000
ERROR_TAU_S = 2.0
INITIAL_ERROR = (1.0, -0.5, 0.8, 0.2)
PHASES = (("MANUAL", 19, False), ("POSHOLD", 16, True), ("AUTO", 3, True), ("SURFACE", 9, True))
PHASE_ENDS = (0.05, 0.10, 0.95, 1.0)
MISSION_ITEMS = 4


def spiral(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Paper eq. (36): position, velocity, acceleration of x, y, z, psi (shape (n, 4))."""
    w = 0.01
    pos = np.column_stack([10 * np.sin(w * t), 10 * np.cos(w * t), t, np.full_like(t, math.pi / 3)])
    vel = np.column_stack(
        [10 * w * np.cos(w * t), -10 * w * np.sin(w * t), np.ones_like(t), np.zeros_like(t)]
    )
    acc = np.column_stack(
        [
            -10 * w * w * np.sin(w * t),
            -10 * w * w * np.cos(w * t),
            np.zeros_like(t),
            np.zeros_like(t),
        ]
    )
    return pos, vel, acc


def phase_at(fraction: float) -> int:
    """Index into PHASES of the mode at this fraction of the run."""
    return next(i for i, end in enumerate(PHASE_ENDS) if fraction < end or end == 1.0)


def records_at(t: np.ndarray, seed: int = 0) -> list[list[Record]]:
    """The six topics' records at each time of ``t``: truth = reference - known error."""
    rng = np.random.default_rng(seed)
    n = t.size
    pos, vel, acc = spiral(t)
    error = np.outer(np.exp(-t / ERROR_TAU_S), INITIAL_ERROR)
    truth = pos - error
    truth_vel = vel + error / ERROR_TAU_S
    c, s = np.cos(truth[:, 3]), np.sin(truth[:, 3])
    u, v = truth_vel[:, 0] * c + truth_vel[:, 1] * s, -truth_vel[:, 0] * s + truth_vel[:, 1] * c
    est = truth + rng.normal(0, 0.005, (n, 4))
    est_vel = truth_vel + rng.normal(0, 0.01, (n, 4))
    dropout = (t > 0.5 * t[-1]) & (t < 0.5 * t[-1] + 1.0) if n else t > 0
    est[dropout, 0] = np.nan
    dist = np.column_stack([np.sin(0.1 * t), np.cos(0.1 * t), 0.5 * np.ones(n), 0.1 * np.sin(t)])
    force = np.column_stack(
        [200 * np.sin(0.05 * t), 200 * np.cos(0.05 * t), np.full(n, 60.0), 5 * np.sin(0.3 * t)]
    )
    thrust = np.tanh(np.outer(np.sin(0.2 * t), np.linspace(0.5, 2.0, 8)))
    saturated = np.abs(thrust).max(axis=1) > 0.95
    duration = float(t[-1]) if n else 0.0
    rows = []
    for i in range(n):
        ti = float(t[i])
        k = phase_at(ti / duration if duration else 0.0)
        mode, number, armed = PHASES[k]
        seq = -1
        if mode == "AUTO":
            span = (PHASE_ENDS[2] - PHASE_ENDS[1]) * duration
            seq = min(
                int((ti - PHASE_ENDS[1] * duration) / span * MISSION_ITEMS), MISSION_ITEMS - 1
            )
        rows.append(
            [
                SimTruth(
                    ti, *truth[i].tolist(), float(u[i]), float(v[i]), *truth_vel[i, 2:].tolist()
                ),
                NavEstimate(ti, *est[i].tolist(), *est_vel[i].tolist()),
                ControlSetpoint(ti, *pos[i].tolist(), *vel[i].tolist(), *acc[i].tolist()),
                ControlDisturbance(ti, *dist[i].tolist()),
                ControlCommand(
                    ti, *force[i].tolist(), tuple(thrust[i].tolist()), bool(saturated[i])
                ),
                VehicleStatus(ti, mode, number, armed, seq, "", 10.0, 10.4, 0),
            ]
        )
    return rows


def write_synthetic_log(
    path: str | Path,
    duration: float = 60.0,
    rate: float = 100.0,
    sysid: int = 1,
    seed: int = 0,
    extra_topic: bool = False,
) -> int:
    """Write ``duration`` s of six topics at ``rate`` Hz; returns the message count.

    ``extra_topic`` adds an ``auv/<sysid>/extra/unknown`` topic this version does not know.
    """
    t = np.arange(int(round(duration * rate))) / rate
    count = 0
    with open(path, "wb") as f:
        writer = ChunkWriter(f, compression=CompressionType.ZSTD)
        writer.start(library="auv-ladrc-sitl synthetic")
        writer.add_metadata("vehicle", {"name": "auv", "m11": "215"})
        writer.add_metadata("scenario", {"name": "synthetic", "seed": str(seed)})
        channels = TopicChannels(writer)
        for i, row in enumerate(records_at(t, seed)):
            log_time = LOG_TIME_ORIGIN_NS + int(t[i] * 1e9)
            items = [(r.key(sysid), r.to_json().encode()) for r in row]
            if extra_topic:
                items.append((f"auv/{sysid}/extra/unknown", b'{"t":%r,"note":"x"}' % float(t[i])))
            for key, data in items:
                writer.add_message(
                    channels.channel_id(key), log_time, data, publish_time_ns(data, log_time), i + 1
                )
                count += 1
        writer.finish()
    return count
