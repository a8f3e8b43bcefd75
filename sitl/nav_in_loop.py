"""The navigation sensors and the autopilot's estimator in one process (``run_closed_loop`` with
``nav="sensors"``).

At each sensor sample the simulator's sensor models (sitl/nav_sensors/) read the true state,
and their readings reach ``NavSource`` (autopilot/core/navigation/source.py) as the autopilot's
simulator link hands them over (autopilot/sim_link.py): the aiding readings held, the depth
sensor's pressure turned into depth by the autopilot's ``DepthSensor``, the IMU frame last as
the sample whose fix the controller flies on. The MAVLink fields in between (float32 values,
latitude and longitude in degE7, microsecond stamps) round nothing here: their quantisation is
below the sensors' noise by orders of magnitude (1 cm of degE7 against the GPS's 2 m).

Through an impaired link (a scenario's LinkFault, to the autopilot) every reading travels on
its own, as every datagram does, and an IMU frame not newer than the last one sampled is
dropped, as the link drops an older stamp.

Before the estimator's first position fix (a GPS or USBL fix) there is no fix: the loop flies
nothing (``fix`` is None). The vehicle is calibrated as an operator calibrates it on deck: the
compass offsets are the vehicle file's hard-iron bias negated (COMPASS_OFS = -bias), unless a
caller gives its own ``NavSource``.

Besides the fixes, every reading's verdict is kept (``innovations``) and the full estimate
with its variances every ``ESTIMATE_EVERY`` samples (``estimates``): the full estimate costs
a covariance sync, about a third of the estimator's own work per sample, so not every one.
"""

from __future__ import annotations

from autopilot.core.depth_sensor import DepthSensor
from autopilot.core.navigation.calibration import SensorCalibration
from autopilot.core.navigation.estimator import NavEstimate
from autopilot.core.navigation.source import NavSource
from auvlink.nav_readings import DepthReading, ImuFrame
from auvlink.records import NavFix
from auvlink.topics import NavInnovation
from auvlink.vehicle import VehicleParams
from sitl.dynamics import VehicleModel, VehicleState
from sitl.link_impairment import LinkImpairment
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.readings import PressureReading
from sitl.nav_sensors.schedule import NavSensors

ESTIMATE_EVERY = 10
"""Samples between two full estimates kept (10 Hz at the default 100 Hz samples)."""


def calibrated_source(vehicle: VehicleParams) -> NavSource:
    """A NavSource with the calibration the vehicle's autopilot stores (its parameters'
    defaults in the autopilot process too): the default vehicle's cancels its hard iron and
    the IMU's turn-on biases."""
    return NavSource(calibration=SensorCalibration(vehicle.sensors.calibration))


class SensorNavigation:
    """The sensor suite sampled, its readings through ``source``, the fix out (module doc)."""

    def __init__(
        self,
        vehicle: VehicleParams,
        period: float,
        seed: int,
        faults: NavFaults,
        seafloor_depth: float | None = None,
        source: NavSource | None = None,
        link: LinkImpairment | None = None,
    ) -> None:
        self.sensors = NavSensors(vehicle.sensors, period, seed, faults, seafloor_depth)
        self.source = source if source is not None else calibrated_source(vehicle)
        self.link = link
        """The impaired link to the autopilot, None when the run has no link events."""
        self.innovations: list[NavInnovation] = []
        """Every reading's verdict so far, in order (drained from the source's)."""
        self.estimates: list[NavEstimate] = []
        """The estimate with its variances every ESTIMATE_EVERY samples, once started."""
        self.stale_frames = 0
        """IMU frames the link delivered after a newer one, dropped."""
        self._countdown = 0
        self._depth_m = DepthSensor().depth_m
        self._last_frame_t = -float("inf")

    def measure(self, state: VehicleState, model: VehicleModel) -> NavFix | None:
        """Sample the sensors at ``state`` (the model's now); the estimator's fix after that
        sample (None while it has not started, or when no frame arrived through the link)."""
        readings = self.sensors.sample(state, model.specific_force())
        link = self.link
        if link is None:
            fix = self._deliver(readings)
        else:
            fix = self._deliver(link.pass_through(list(readings), state.t))
        source = self.source
        verdicts = source.verdicts
        if verdicts:
            self.innovations.extend(verdicts)
            verdicts.clear()
        if fix is not None:
            self._countdown -= 1
            if self._countdown <= 0:
                self._countdown = ESTIMATE_EVERY
                self.estimates.append(source.navigator.estimate())
        return fix

    def _deliver(self, readings: list) -> NavFix | None:
        """Each aiding reading held as the link decodes it, each IMU frame sampled."""
        fix = None
        source = self.source
        for reading in readings:
            kind = type(reading)
            if kind is ImuFrame:
                if reading.t <= self._last_frame_t:
                    self.stale_frames += 1
                    continue
                self._last_frame_t = reading.t
                fix = source.sample(reading)
            elif kind is PressureReading:
                source.take(DepthReading(reading.t, self._depth_m(reading.pressure_hpa)))
            else:  # DvlPing, GpsReading, UsblReading: the shared record they carry
                source.take(reading.reading)
        return fix
