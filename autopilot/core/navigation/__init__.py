"""Navigation: the vehicle's state estimated from its sensors (IMU, compass, depth, DVL, GPS, USBL).

Pure and in plain floats, as the observer is: ``Navigator`` (``estimator``) owns three
decoupled Kalman filters (``heading``, ``horizontal``, ``vertical``), the checks and gates of
every measurement (``gating``) and the short history that fuses a delayed acoustic fix at the
time it was measured (``history``). docs/navigation.md gives the design, its equations and its
justification against a full error-state filter. The readings it takes are in
``auvlink.nav_readings``.
"""

from autopilot.core.navigation.estimator import NavEstimate, NavHealth, Navigator
from autopilot.core.navigation.gating import SensorStats

__all__ = ["NavEstimate", "NavHealth", "Navigator", "SensorStats"]
