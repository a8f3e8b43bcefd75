"""The four axis loops together: earth-frame control, rotation into the body, allocation.

Each axis (x, y, z, psi) is a second-order loop in the earth frame; the x/y forces are rotated
into the body frame with R(psi)^T (as Fossen's DP controller does) and allocated to thrusters.
The force the thrusters really produce, rotated back to the earth frame, is what each observer
is told was applied: saturation and a dropped thruster then never wind the loops up. All the
couplings the earth-frame split ignores are part of each axis' total disturbance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Protocol

from autopilot.allocation import ThrustAllocator, ThrusterGeometry
from autopilot.defaults import AXES, nominal_gains
from autopilot.ladrc import AxisGains, LadrcAxis
from autopilot.pid import PidAxis
from autopilot.trajectory import Axes, ReferenceSample
from auvlink.records import NavFix
from auvlink.vehicle import VehicleParams


class AxisLaw(Protocol):
    """What the controller needs of one axis loop (LadrcAxis and PidAxis both are one)."""

    gains: AxisGains

    def compute(self, y: float, r: float, rd: float, rdd: float) -> float: ...
    def applied(self, u: float) -> None: ...
    def reset(self, y: float) -> None: ...
    def retune(self, gains: AxisGains) -> None: ...

    @property
    def estimate(self) -> tuple[float, float, float]: ...


@dataclass(slots=True)
class ControlOutput:
    """What one control step decided: forces, thrusts, and the observers' view."""

    t: float
    force_request: Axes
    force_body: Axes
    thrust: tuple[float, ...]
    saturated: bool
    position: Axes
    velocity: Axes
    disturbance: Axes


ControllerKind = Literal["ladrc", "pid"]


class MotionController:
    """Four axis loops plus allocation: a NavFix and a reference in, thrust out."""

    def __init__(self, axes: dict[str, AxisLaw], allocator: ThrustAllocator, h: float) -> None:
        if set(axes) != set(AXES):
            raise ValueError(f"need one loop per axis {AXES}")
        self.axes = axes
        self._loops = [axes[a] for a in AXES]
        self.allocator = allocator
        self.h = h

    def reset(self, fix: NavFix) -> None:
        """Start every observer at the measured pose, at rest."""
        for loop, y in zip(self._loops, (fix.x, fix.y, fix.z, fix.psi), strict=True):
            loop.reset(y)

    def update(self, fix: NavFix, ref: ReferenceSample) -> ControlOutput:
        lx, ly, lz, lp = self._loops
        p, v, a = ref.pos, ref.vel, ref.acc
        fx = lx.compute(fix.x, p[0], v[0], a[0])
        fy = ly.compute(fix.y, p[1], v[1], a[1])
        fz = lz.compute(fix.z, p[2], v[2], a[2])
        fn = lp.compute(fix.psi, p[3], v[3], a[3])
        return self._apply(fix, (fx, fy, fz, fn))

    def observe(self, fix: NavFix) -> ControlOutput:
        """Disarmed: the observers keep tracking the vehicle while no force is applied."""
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

    def _output(self, t, request, body, thrust, saturated) -> ControlOutput:
        ex, ey, ez, ep = (loop.estimate for loop in self._loops)
        return ControlOutput(
            t,
            request,
            body,
            thrust,
            saturated,
            (ex[0], ey[0], ez[0], ep[0]),
            (ex[1], ey[1], ez[1], ep[1]),
            (ex[2], ey[2], ez[2], ep[2]),
        )


def thruster_geometry(vehicle: VehicleParams) -> list[ThrusterGeometry]:
    return [
        ThrusterGeometry(t.generalised_force(), t.max_thrust, t.vertical) for t in vehicle.thrusters
    ]


def make_controller(
    vehicle: VehicleParams,
    kind: ControllerKind = "ladrc",
    rate_hz: float = 100.0,
    gains: dict[str, AxisGains] | None = None,
) -> MotionController:
    """The controller for a vehicle: its thruster layout, nominal b0, default bandwidths."""
    h = 1.0 / rate_hz
    gains = gains or nominal_gains(vehicle)
    law = {"ladrc": LadrcAxis, "pid": PidAxis}.get(kind)
    if law is None:
        raise ValueError(f"unknown controller '{kind}': choose ladrc or pid")
    axes = {a: law(gains[a], h, angular=(a == "psi")) for a in AXES}
    return MotionController(axes, ThrustAllocator(thruster_geometry(vehicle)), h)
