"""Tuning defaults in one place: control rate, bandwidths per axis, the nominal input gains.

Bandwidths follow Gao's rule of thumb (observer 5x the loop). wc = 2 rad/s settles a step in
about 3 s (critically damped) and keeps forces within the bundled vehicle's thrusters on the
paper's spiral; w0 = 10 rad/s tracks the total disturbance with a 0.1 s lag and passes little
of a 2 cm position noise. b0 = 1/m from the paper's Table 2.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from autopilot.core.ladrc import AxisGains

if TYPE_CHECKING:
    from auvlink.vehicle import VehicleParams  # the type only: loading a vehicle is I/O

AXES = ("x", "y", "z", "psi")
CONTROL_RATE_HZ = 100.0
WC = {"x": 2.0, "y": 2.0, "z": 2.0, "psi": 2.0}
W0 = {"x": 10.0, "y": 10.0, "z": 10.0, "psi": 10.0}


def nominal_gains(vehicle: VehicleParams) -> dict[str, AxisGains]:
    """Default gains per axis, b0 = 1/m of the vehicle's nominal masses (earth-frame x, y)."""
    masses = {"x": vehicle.m11, "y": vehicle.m22, "z": vehicle.m33, "psi": vehicle.m44}
    return {a: AxisGains(wc=WC[a], w0=W0[a], b0=1.0 / masses[a]) for a in AXES}


# Thruster failure detection (autopilot/core/thruster_monitor.py): a thruster i that loses a
# fraction k of its thrust moves the disturbance estimate by -k B_i u_i; these decide when a fit
# of k is believed. The measured margins are in docs/thruster-monitor.md.
FAULT_PERIOD = 0.1
"""s: the monitor samples and fits every 0.1 s (the estimates it reads are already smooth)."""
FAULT_WINDOW = 1.5
"""s: the sliding window of the least-squares fit."""
FAULT_BASELINE_TIME = 20.0
"""s: time constant of the disturbance baseline: slow against a fault (convicted in 2-3 s),
fast against a current or a drag that changes over minutes."""
FAULT_RESPONSE_TIME = 0.35
"""s: first-order stand-in for how a lost thrust reaches the estimate (the thruster's 0.05 s
lag plus the observer's triple pole, ~3 / w0); the commands are filtered by it."""
FAULT_SMOOTHING = 0.5
"""s: a first-order low-pass applied alike to the disturbance and to the commands (the
relation between them survives a filter applied to both sides); it takes position noise out."""
FAULT_K_MIN = 0.65
"""Lost fraction to convict. A dead thruster fits k = 0.9-1.1 while the vehicle keeps its
speed, 0.65-0.85 when it saturates and the vehicle slows (less drag hides part of the loss);
a weakened (0.5) one fits about 0.5 and is left to the observer, which compensates it."""
FAULT_K_MAX = 1.5
"""A thruster cannot lose more than all of its thrust: a larger fit is something else."""
FAULT_EXPLAINED = 0.85
"""Share of the residual the signature must explain: dead thrusters explain 0.88-0.99, the
no-fault cases (currents, gusts, the robustness set, missions) at most 0.74."""
FAULT_MIN_THRUST = 5.0
"""N: RMS (filtered) command of the thruster over the window; below it a loss cannot show."""
FAULT_HOLD = 1.0
"""s: how long the same thruster must stay the best convincing candidate."""
FAULT_WARMUP = 5.0
"""s: no verdict this soon after the loops start flying (the baseline is being learnt)."""
FAULT_SETTLE = 20.0
"""s: no verdict until this long after a planned turn or speed change. Through a cross-current
the new speed shifts drag and the Munk moment (m22 - m11) u_r v_r together, a force-and-moment
pair that resembles a thruster's signature, and the 20 s baseline needs about this long to
follow it (with only the 1.5 s window, 0.2-0.3 m/s across the spiral's first leg convicts a
healthy thruster). The price: a thruster that fails this soon after a manoeuvre is taken into
the baseline and not found."""
FAULT_TURN_RATE = 0.02
"""rad/s: a reference turning faster is a planned turn; no verdict until the window is clear
of it (the spiral and station keeping never turn)."""
FAULT_ACCELERATION = 0.02
"""m/s^2: a reference speeding up or slowing down horizontally faster is a planned manoeuvre,
treated as a turn (the spiral's centripetal 0.001 m/s^2 is not one)."""
