"""The ensemble kernel flies each lane exactly as the scalar loop flies that draw."""

import numpy as np
import pytest

from autopilot.core.controller import make_controller
from autopilot.core.trajectory import PaperSpiral
from auvlink.vehicle import load_vehicle
from campaign.metrics import run_digest
from kernels.ensemble import Lane, UnbatchableError, fly_ensemble
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState
from sitl.events import (
    Displacement,
    OceanCurrent,
    ParameterScale,
    PositionNoise,
    ThrusterFault,
    paper_robustness,
)

COLUMNS = (
    "t", "truth", "truth_velocity", "reference", "reference_velocity", "fix", "estimate",
    "estimate_velocity", "disturbance", "force", "thrust", "saturated",
)  # fmt: skip


def _start(spiral: PaperSpiral) -> VehicleState:
    p = spiral.sample(0.0).pos
    return VehicleState(0.0, p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0, 0.0)


def test_every_lane_flies_the_scalar_runs_floats_bit_for_bit():
    """The robustness case compressed into 24 s, drawn differently per lane (a heading noise
    and a heading step too, which wrap), the bundled vehicle's limited thrusters saturating
    after the displacement."""
    vehicle = load_vehicle("auv")
    spiral = PaperSpiral()
    lanes = [
        Lane(tuple(paper_robustness(8.0, 16.0)), 1),
        Lane(
            (
                ParameterScale(0.0, (("m11", 0.85), ("m33", 1.15), ("d11", 1.1), ("d33", 0.9))),
                OceanCurrent(0.0, 0.12, -0.21, 0.0),
                Displacement(6.0, dz=18.0, dpsi=3.0),
                PositionNoise(12.0, x=0.03, psi=0.02),
            ),
            7,
        ),
        Lane((), 3, time_base="armed"),
    ]
    duration = 24.0
    batch = fly_ensemble(vehicle, spiral, duration, _start(spiral), lanes)
    assert batch is not None
    for i, lane in enumerate(lanes):
        scalar = run_closed_loop(
            vehicle, make_controller(vehicle), spiral, duration, _start(spiral), lane.events,
            seed=lane.seed,
        )  # fmt: skip
        assert scalar.thruster_failures == []
        flown = batch.run_log(i)
        for name in COLUMNS:
            assert np.array_equal(getattr(flown, name), getattr(scalar, name)), (i, name)
        assert run_digest(flown) == run_digest(scalar)
    assert batch.columns[:, 28, :].any(), "no lane saturated: the allocation's limits untested"


def test_a_draw_the_kernel_cannot_batch_is_refused_before_flying():
    vehicle = load_vehicle("auv")
    spiral = PaperSpiral()
    lanes = [Lane((), 1), Lane((ThrusterFault(5.0, "front-right"),), 2)]
    with pytest.raises(UnbatchableError, match="ThrusterFault"):
        fly_ensemble(vehicle, spiral, 10.0, _start(spiral), lanes)
