"""Points in local NED metres, as every part of the core that plans motion names them."""

from __future__ import annotations

Vec3 = tuple[float, float, float]
"""North, east, down (m)."""
ORIGIN3: Vec3 = (0.0, 0.0, 0.0)
