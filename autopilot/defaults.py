"""Tuning defaults in one place: control rate, bandwidths per axis, the nominal input gains.

Bandwidths follow Gao's rule of thumb (observer 5x the loop). wc = 2 rad/s settles a step in
about 3 s (critically damped) and keeps forces within the bundled vehicle's thrusters on the
paper's spiral; w0 = 10 rad/s tracks the total disturbance with a 0.1 s lag and passes little
of a 2 cm position noise. b0 = 1/m from the paper's Table 2.
"""

from __future__ import annotations

from autopilot.ladrc import AxisGains
from auvlink.vehicle import VehicleParams

AXES = ("x", "y", "z", "psi")
CONTROL_RATE_HZ = 100.0
WC = {"x": 2.0, "y": 2.0, "z": 2.0, "psi": 2.0}
W0 = {"x": 10.0, "y": 10.0, "z": 10.0, "psi": 10.0}


def nominal_gains(vehicle: VehicleParams) -> dict[str, AxisGains]:
    """Default gains per axis, b0 = 1/m of the vehicle's nominal masses (earth-frame x, y)."""
    masses = {"x": vehicle.m11, "y": vehicle.m22, "z": vehicle.m33, "psi": vehicle.m44}
    return {a: AxisGains(wc=WC[a], w0=W0[a], b0=1.0 / masses[a]) for a in AXES}
