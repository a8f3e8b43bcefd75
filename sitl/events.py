"""Timed events that change the simulated world: currents, parameter changes, displacements, noise.

Events are plain data; ``apply`` acts on the model and the sensor at the event's time. The same
events drive the in-process runner and the ``sitl`` process (scenarios load into them).
"""

from __future__ import annotations

from dataclasses import dataclass

from sitl.dynamics import VehicleModel
from sitl.sensors import NavSensor


@dataclass(frozen=True)
class OceanCurrent:
    """Set a constant earth-frame current (m/s, NED)."""

    t: float
    north: float = 0.0
    east: float = 0.0
    down: float = 0.0

    def apply(self, model: VehicleModel, sensor: NavSensor) -> None:
        model.current = (self.north, self.east, self.down)


@dataclass(frozen=True)
class ParameterScale:
    """Scale masses or damping of the plant, e.g. the paper's +20 % (eqs. 37-38)."""

    t: float
    factors: tuple[tuple[str, float], ...]

    def apply(self, model: VehicleModel, sensor: NavSensor) -> None:
        model.set_params(model.params.scaled(**dict(self.factors)))


@dataclass(frozen=True)
class Displacement:
    """Move the vehicle instantly (the paper's 15 m heave step at 300 s)."""

    t: float
    dx: float = 0.0
    dy: float = 0.0
    dz: float = 0.0
    dpsi: float = 0.0

    def apply(self, model: VehicleModel, sensor: NavSensor) -> None:
        model.displace(self.dx, self.dy, self.dz, self.dpsi)


@dataclass(frozen=True)
class PositionNoise:
    """White Gaussian noise (standard deviation, m or rad) on the measured pose from t on."""

    t: float
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    psi: float = 0.0

    def apply(self, model: VehicleModel, sensor: NavSensor) -> None:
        sensor.noise = (self.x, self.y, self.z, self.psi)


Event = OceanCurrent | ParameterScale | Displacement | PositionNoise


def paper_robustness(step_time: float = 300.0, noise_time: float = 500.0) -> list[Event]:
    """Table 3 with eqs. 37-38: +20 % on m11, m33, d11, d33 from the start, a 15 m heave
    displacement at 300 s, 0.02 m white noise on the surge position from 500 s."""
    return [
        ParameterScale(0.0, (("m11", 1.2), ("m33", 1.2), ("d11", 1.2), ("d33", 1.2))),
        Displacement(step_time, dz=15.0),
        PositionNoise(noise_time, x=0.02),
    ]
