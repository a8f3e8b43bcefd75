"""The autopilot's topics on the Zenoh bus: estimate, setpoint, disturbance, command, status,
a pose for Foxglove's 3D panel, the battery (power) and the navigation filter's innovations;
and its answer to a recorder's configuration query.

Every topic but power and innovations flows from the first tick, armed or not, all stamped
with the tick's simulation time; power comes with each battery reading (once a second of
simulation time), innovations with each navigation sensor reading. The estimate is the
observers' with the ideal pose and the navigation filter's, with its variances, with the
sensors (what the controller flies on then).
Publishing happens after the answer has gone to the simulator: in lockstep the simulator
integrates meanwhile, so the bus costs the pair nothing on its critical path.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from autopilot.core.controller import ControlOutput
from autopilot.core.failsafe import BatteryLevel
from autopilot.core.navigation import Navigator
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
    NavInnovation,
    PoseInFrame,
    PowerStatus,
    VehicleStatus,
)

POSE_PERIOD_S = 0.1
"""The Foxglove pose at 10 Hz of simulation time: enough for a 3D view, a tenth of the load."""
TICK_RECORDS = (NavEstimate, ControlDisturbance, ControlCommand, ControlSetpoint, VehicleStatus)
"""What every tick publishes (and the pose when it is due)."""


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
        """The tick's records; counted but not built while nobody subscribes to any topic
        (the bus's share of a lockstep tick is then a few lookups)."""
        pose_due = t >= self._next_pose_t
        if pose_due:
            self._next_pose_t = t + POSE_PERIOD_S
        if not self.publisher.heard():
            self.publisher.count((*TICK_RECORDS, PoseInFrame) if pose_due else TICK_RECORDS)
            return
        pub = self.publisher.publish
        x, y, z, psi = out.position
        if v.navigator is None:
            pub(NavEstimate(t, x, y, z, psi, *out.velocity))
        else:
            pub(filter_estimate(t, v.navigator))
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
        if pose_due:
            pub(PoseInFrame.from_ned(t, x, y, z, psi))
        if not self.lockstep:
            self.publisher.flush()  # real time: the tick's records leave together, now

    def publish_innovations(self, verdicts: Iterable[NavInnovation]) -> None:
        """What became of each navigation sensor reading since the last call."""
        pub = self.publisher.publish
        for verdict in verdicts:
            pub(verdict)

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


def filter_estimate(t: float, nav: Navigator) -> NavEstimate:
    """The navigation filter's estimate at the tick's time, with its biases and variances."""
    e = nav.estimate()
    return NavEstimate(
        t, e.x, e.y, e.z, e.psi, e.vn, e.ve, e.w, e.r, "filter",
        e.gyro_bias, e.compass_offset, e.accel_bias,
        e.var_x, e.var_y, e.var_z, e.var_psi, e.var_vn, e.var_ve, e.var_w,
        e.var_gyro_bias, e.var_compass_offset, e.var_accel_bias,
    )  # fmt: skip
