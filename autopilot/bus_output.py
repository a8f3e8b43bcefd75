"""The autopilot's topics on the Zenoh bus: estimate, setpoint, disturbance, command, status,
a pose for Foxglove's 3D panel, and the battery (power); and its answer to a recorder's
configuration query.

Every topic but power flows from the first tick, armed or not, all stamped with the tick's
simulation time; power comes with each battery reading (once a second of simulation time).
Publishing happens after the answer has gone to the simulator: in lockstep the simulator
integrates meanwhile, so the bus costs the pair nothing on its critical path.
"""

from __future__ import annotations

from collections.abc import Callable

from autopilot.core.controller import ControlOutput
from autopilot.core.failsafe import BatteryLevel
from autopilot.core.trajectory import ReferenceSample
from autopilot.mavlink.onboard import Onboard
from autopilot.timing import TimingStats
from auvlink.bus import BATCH_WINDOW_S, STARTUP_HOLD_S, Bus, BusPublisher
from auvlink.describe import config_key
from auvlink.records import BatteryReading
from auvlink.topics import (
    ControlCommand,
    ControlDisturbance,
    ControlSetpoint,
    NavEstimate,
    PoseInFrame,
    PowerStatus,
    VehicleStatus,
)

POSE_PERIOD_S = 0.1
"""The Foxglove pose at 10 Hz of simulation time: enough for a 3D view, a tenth of the load."""


class BusOutput:
    """A publisher of the autopilot's records, batched in lockstep, per tick in real time."""

    def __init__(self, bus: Bus, sysid: int, describe: Callable[[], bytes]) -> None:
        self.publisher = BusPublisher(
            bus, sysid, batch_window=BATCH_WINDOW_S, hold_for_subscribers=STARTUP_HOLD_S
        )
        self.lockstep = False
        self._next_pose_t = 0.0
        bus.serve(config_key(sysid, "autopilot"), describe)

    def set_lockstep(self, lockstep: bool) -> None:
        """Lockstep: batch, and block rather than drop when a subscriber falls behind."""
        self.lockstep = lockstep
        self.publisher.set_blocking(lockstep)

    def publish_tick(
        self,
        t: float,
        ref: ReferenceSample | None,
        out: ControlOutput,
        controls: list[float],
        v: Onboard,
        stats: TimingStats,
    ) -> None:
        pub = self.publisher.publish
        x, y, z, psi = out.position
        vx, vy, vz, r = out.velocity
        pub(NavEstimate(t, x, y, z, psi, vx, vy, vz, r))
        pub(ControlDisturbance(t, *out.disturbance))
        X, Y, Z, N = out.force_body
        pub(ControlCommand(t, X, Y, Z, N, tuple(controls), out.saturated))
        if ref is None:
            pub(ControlSetpoint.untracked(t))
        else:
            pub(ControlSetpoint(t, *ref.pos, *ref.vel, *ref.acc))
        c = v.commander
        pub(
            VehicleStatus(
                t,
                c.mode.name,
                int(c.mode),
                c.armed,
                c.mission_seq if len(c.mission) else -1,
                v.failsafes.state,
                stats.period_p50,
                stats.period_p99,
                stats.overruns,
                v.failed_thrusters,
            )
        )
        if t >= self._next_pose_t:
            pub(PoseInFrame.from_ned(t, x, y, z, psi))
            self._next_pose_t = t + POSE_PERIOD_S
        if not self.lockstep:
            self.publisher.flush()  # real time: the tick's records leave together, now

    def publish_power(self, r: BatteryReading, level: BatteryLevel) -> None:
        """One battery reading and the failsafe's level."""
        self.publisher.publish(
            PowerStatus(r.t, r.voltage, r.current, r.consumed_mah, r.remaining, level.name.lower())
        )
        if not self.lockstep:
            self.publisher.flush()

    def flush_due(self) -> None:
        self.publisher.flush_due()

    def close(self) -> None:
        """Send what is held."""
        self.publisher.flush()

    def counts_line(self) -> str:
        return self.publisher.counts_line()
