"""The four axis loops together: earth-frame control, rotation into the body, allocation.

Each axis (x, y, z, psi) is a second-order loop in the earth frame; the x/y forces are rotated
into the body frame with R(psi)^T (as Fossen's DP controller does) and allocated to thrusters.
The force the thrusters really produce, rotated back to the earth frame, is what each observer
is told was applied: saturation and a dropped thruster then never wind the loops up. All the
couplings the earth-frame split ignores are part of each axis' total disturbance.

A thruster monitor (autopilot/core/thruster_monitor.py) reads the LADRC observers' disturbance
estimates every 0.1 s; when it convicts a thruster, the allocation drops it (``set_health``) and
the failure waits in ``pop_failures`` for the shell to report. ``clear_failures`` (a re-arm)
gives every thruster back.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Literal

from autopilot.core.allocation import ThrustAllocator, ThrusterGeometry
from autopilot.core.defaults import AXES, nominal_gains
from autopilot.core.ladrc import AxisGains, AxisLaw, LadrcAxis
from autopilot.core.parameters import ParamSpec, declare
from autopilot.core.pid import PidAxis
from autopilot.core.thruster_monitor import MonitorSettings, ThrusterFailure, ThrusterMonitor
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.records import NavFix

if TYPE_CHECKING:
    from auvlink.vehicle import VehicleParams  # the type only: loading a vehicle is I/O


class ControlOutput:
    """What one control step decided: forces, thrusts, and the observers' view.

    Made on every control tick: a slotted class, not a dataclass (as sitl's VehicleState)."""

    __slots__ = (
        "t", "force_request", "force_body", "thrust", "saturated",
        "position", "velocity", "disturbance",
    )  # fmt: skip

    def __init__(
        self, t: float, force_request: Axes, force_body: Axes, thrust: tuple[float, ...],
        saturated: bool, position: Axes, velocity: Axes, disturbance: Axes,
    ) -> None:  # fmt: skip
        self.t = t
        self.force_request = force_request
        self.force_body = force_body
        self.thrust = thrust
        self.saturated = saturated
        self.position = position
        self.velocity = velocity
        self.disturbance = disturbance


ControllerKind = Literal["ladrc", "pid"]

B0_UNITS = {"x": "1/kg", "y": "1/kg", "z": "1/kg", "psi": "1/(kg m^2)"}


def gain_parameters(gains: dict[str, AxisGains]) -> tuple[ParamSpec, ...]:
    """ADRC_<AXIS>_WC, _W0 and _B0 of each axis, defaulting to ``gains`` (the vehicle's).

    The PID baseline reads the same three: it is tuned to the same bandwidth (pid.py).
    """
    specs: list[ParamSpec] = []
    for axis in AXES:
        g, tag = gains[axis], axis.upper()
        specs += [
            declare(f"ADRC_{tag}_WC", g.wc, 0.05, 50.0, "rad/s", f"{axis}: closed-loop bandwidth",
                    field=f"tuning.{axis}.wc"),
            declare(f"ADRC_{tag}_W0", g.w0, 0.1, 500.0, "rad/s", f"{axis}: observer bandwidth",
                    field=f"tuning.{axis}.w0"),
            declare(f"ADRC_{tag}_B0", g.b0, 1e-6, 10.0, B0_UNITS[axis], f"{axis}: input gain, 1/m",
                    field=f"tuning.{axis}.b0"),
        ]  # fmt: skip
    return tuple(specs)


def _gain(name: str) -> property:
    """One of the loop's AxisGains as a field: setting it retunes the loop (bumplessly), and
    a gain the loop cannot fly raises ValueError with the loop unchanged."""

    def get(self: AxisTuning) -> float:
        return getattr(self.loop.gains, name)

    def set_(self: AxisTuning, value: float) -> None:
        self.loop.retune(replace(self.loop.gains, **{name: value}))

    return property(get, set_, doc=f"the loop's {name}")


class AxisTuning:
    """One axis loop's gains as the fields its ADRC_<AXIS>_* parameters set."""

    wc = _gain("wc")
    w0 = _gain("w0")
    b0 = _gain("b0")

    def __init__(self, loop: AxisLaw) -> None:
        self.loop = loop


class MotionController:
    """Four axis loops plus allocation: a NavFix and a reference in, thrust out."""

    def __init__(
        self,
        axes: dict[str, AxisLaw],
        allocator: ThrustAllocator,
        h: float,
        monitor: ThrusterMonitor | None = None,
    ) -> None:
        if set(axes) != set(AXES):
            raise ValueError(f"need one loop per axis {AXES}")
        self.axes = axes
        self._loops = (axes["x"], axes["y"], axes["z"], axes["psi"])
        self.allocator = allocator
        self.h = h
        self.monitor = monitor
        """Reads the observers' disturbance estimates (LADRC only: a PID has none)."""
        self.failures: list[ThrusterFailure] = []
        """Thrusters convicted since the last ``clear_failures``, in order."""
        self._unreported: list[ThrusterFailure] = []
        self._flying = False
        self._countdown = monitor.ticks_per_sample if monitor is not None else 0
        self.tuning = {a: AxisTuning(axes[a]) for a in AXES}
        """Each axis' gains as parameter fields (``gain_parameters``)."""
        self._parameters = gain_parameters({a: axes[a].gains for a in AXES})
        self.capacity = self._capacity()
        """The largest body-frame force and moment of each axis alone (a full stick)."""

    def parameters(self) -> tuple[ParamSpec, ...]:
        return self._parameters

    def _capacity(self) -> Axes:
        reach = 1e9  # more than any thruster set gives: the allocation scales it to the limit
        allocate = self.allocator.allocate
        return (
            abs(allocate((reach, 0.0, 0.0, 0.0)).force[0]),
            abs(allocate((0.0, reach, 0.0, 0.0)).force[1]),
            abs(allocate((0.0, 0.0, reach, 0.0)).force[2]),
            abs(allocate((0.0, 0.0, 0.0, reach)).force[3]),
        )

    def reset(self, fix: NavFix) -> None:
        """Start every observer at the measured pose, at rest."""
        for loop, y in zip(self._loops, (fix.x, fix.y, fix.z, fix.psi), strict=True):
            loop.reset(y)
        if self.monitor is not None:
            self.monitor.restart()

    @property
    def failed_thrusters(self) -> tuple[int, ...]:
        """Indices (actuator channels, from 0) of the thrusters the allocation flies without."""
        return tuple(f.index for f in self.failures)

    def pop_failures(self) -> list[ThrusterFailure]:
        """Convictions not yet taken: each is returned once, for the shell to report."""
        out, self._unreported = self._unreported, []
        return out

    def clear_failures(self) -> None:
        """Every thruster back in the allocation, the monitor's convictions forgotten: a
        re-arm clears them, as a restart of the vehicle would."""
        self.failures = []
        self._unreported = []
        self.allocator.set_health([True] * len(self.allocator.thrusters))
        if self.monitor is not None:
            self.monitor.clear()

    def update(self, fix: NavFix, ref: ReferenceSample, pilot: Axes | None = None) -> ControlOutput:
        """One step: the loops track ``ref``; with ``pilot``, the axes whose reference is NaN
        take the pilot's body-frame force instead (x and y together)."""
        if pilot is not None:
            return self._update_mixed(fix, ref, pilot)
        lx, ly, lz, lp = self._loops
        p, v, a = ref.pos, ref.vel, ref.acc
        fx = lx.compute(fix.x, p[0], v[0], a[0])
        fy = ly.compute(fix.y, p[1], v[1], a[1])
        fz = lz.compute(fix.z, p[2], v[2], a[2])
        fn = lp.compute(fix.psi, p[3], v[3], a[3])
        out = self._apply(fix, (fx, fy, fz, fn))
        monitor = self.monitor
        if monitor is not None:
            self._flying = True
            self._countdown -= 1
            if self._countdown <= 0:  # the monitor samples every few ticks (its due())
                self._countdown = monitor.ticks_per_sample
                self._watch(monitor, fix, ref, out)
        return out

    def _update_mixed(self, fix: NavFix, ref: ReferenceSample, pilot: Axes) -> ControlOutput:
        """Loops where the reference has a value, the pilot's forces elsewhere. Every observer
        still corrects on its measurement and is told the force really applied, so a loop
        taking over an axis from the pilot starts from a true estimate."""
        self._pause_monitor()
        lx, ly, lz, lp = self._loops
        p, v, a = ref.pos, ref.vel, ref.acc
        c, s = math.cos(fix.psi), math.sin(fix.psi)
        if math.isnan(p[0]):
            lx.compute(fix.x, fix.x, 0.0, 0.0)
            ly.compute(fix.y, fix.y, 0.0, 0.0)
            X, Y = pilot[0], pilot[1]
            fx, fy = c * X - s * Y, s * X + c * Y
        else:
            fx = lx.compute(fix.x, p[0], v[0], a[0])
            fy = ly.compute(fix.y, p[1], v[1], a[1])
        if math.isnan(p[2]):
            lz.compute(fix.z, fix.z, 0.0, 0.0)
            fz = pilot[2]
        else:
            fz = lz.compute(fix.z, p[2], v[2], a[2])
        if math.isnan(p[3]):
            lp.compute(fix.psi, fix.psi, 0.0, 0.0)
            fn = pilot[3]
        else:
            fn = lp.compute(fix.psi, p[3], v[3], a[3])
        return self._apply(fix, (fx, fy, fz, fn))

    def _pause_monitor(self) -> None:
        """The thruster monitor judges flight the loops plan; its windows must not span
        anything else (a pause, the pilot's forces)."""
        if self._flying and self.monitor is not None:  # only a monitor's loops fly
            self._flying = False
            self.monitor.restart()

    def observe(self, fix: NavFix) -> ControlOutput:
        """Disarmed: the observers keep tracking the vehicle while no force is applied."""
        self._pause_monitor()
        for loop, y in zip(self._loops, (fix.x, fix.y, fix.z, fix.psi), strict=True):
            loop.compute(y, y, 0.0, 0.0)
        zero = (0.0, 0.0, 0.0, 0.0)
        for loop in self._loops:
            loop.applied(0.0)
        return self._output(fix.t, zero, zero, (0.0,) * len(self.allocator.thrusters), False)

    def _apply(self, fix: NavFix, request: Axes) -> ControlOutput:
        fx, fy, fz, fn = request
        c, s = math.cos(fix.psi), math.sin(fix.psi)
        alloc = self.allocator.allocate((c * fx + s * fy, -s * fx + c * fy, fz, fn))
        X, Y, Z, N = alloc.force
        lx, ly, lz, lp = self._loops
        lx.applied(c * X - s * Y)
        ly.applied(s * X + c * Y)
        lz.applied(Z)
        lp.applied(N)
        return self._output(fix.t, request, alloc.force, alloc.thrust, alloc.saturated)

    def _watch(
        self, monitor: ThrusterMonitor, fix: NavFix, ref: ReferenceSample, out: ControlOutput
    ) -> None:
        """Give the monitor its sample: the thrust and the disturbance in body-frame force units.

        The observers see x and y in the earth frame with b0 = 1/m11 and 1/m22; their
        acceleration estimate (z3 + b0 u), rotated into the body frame and scaled by the same
        masses, less the force applied, is the body-frame disturbance, free of the mass
        mismatch the earth-frame split leaves in z3 when the heading is not 0.
        """
        zx, zy, zz, zn = out.disturbance
        X, Y, _, _ = out.force_body
        lx, ly, lz, lp = self._loops
        bx, by = lx.gains.b0, ly.gains.b0
        c, s = math.cos(fix.psi), math.sin(fix.psi)
        ax = zx + bx * (c * X - s * Y)
        ay = zy + by * (s * X + c * Y)
        d = (
            (c * ax + s * ay) / bx - X,
            (c * ay - s * ax) / by - Y,
            zz / lz.gains.b0,
            zn / lp.gains.b0,
        )
        failure = monitor.sample(fix.t, out.thrust, d, fix.psi, ref)
        if failure is not None:
            self.failures.append(failure)
            self._unreported.append(failure)
            healthy = list(self.allocator.healthy)
            healthy[failure.index] = False
            self.allocator.set_health(healthy)

    def _output(
        self, t: float, request: Axes, body: Axes, thrust: tuple[float, ...], saturated: bool
    ) -> ControlOutput:
        lx, ly, lz, lp = self._loops
        x1, x2, x3 = lx.estimate
        y1, y2, y3 = ly.estimate
        z1, z2, z3 = lz.estimate
        p1, p2, p3 = lp.estimate
        return ControlOutput(
            t, request, body, thrust, saturated,
            (x1, y1, z1, p1), (x2, y2, z2, p2), (x3, y3, z3, p3),
        )  # fmt: skip


def thruster_geometry(vehicle: VehicleParams) -> list[ThrusterGeometry]:
    return [
        ThrusterGeometry(t.generalised_force(), t.max_thrust, t.vertical) for t in vehicle.thrusters
    ]


AXIS_LAWS: dict[str, Callable[[AxisGains, float, bool], AxisLaw]] = {
    "ladrc": LadrcAxis,
    "pid": PidAxis,
}
"""Each controller kind's axis loop, made from (gains, h, angular)."""


def make_controller(
    vehicle: VehicleParams,
    kind: ControllerKind = "ladrc",
    rate_hz: float = 100.0,
    gains: dict[str, AxisGains] | None = None,
    detect_failures: bool = True,
) -> MotionController:
    """The controller for a vehicle: its thruster layout, nominal b0, default bandwidths.

    ``detect_failures`` adds the thruster monitor to a LADRC controller (a PID has no
    disturbance estimate to read); its response time is the vehicle's thruster lag plus the
    horizontal observers' ~3 / w0.
    """
    h = 1.0 / rate_hz
    gains = gains or nominal_gains(vehicle)
    law = AXIS_LAWS.get(kind)
    if law is None:
        raise ValueError(f"unknown controller '{kind}': choose ladrc or pid")
    axes = {a: law(gains[a], h, a == "psi") for a in AXES}
    geometry = thruster_geometry(vehicle)
    monitor = None
    if detect_failures and kind == "ladrc":
        w0 = sum(gains[a].w0 for a in ("x", "y", "psi")) / 3.0
        settings = MonitorSettings(response_time=vehicle.thruster_time_constant + 3.0 / w0)
        monitor = ThrusterMonitor(geometry, h, settings)
    return MotionController(axes, ThrustAllocator(geometry), h, monitor)
