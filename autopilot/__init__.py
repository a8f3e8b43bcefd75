"""Autopilot: four LADRC loops, guidance, mission service and the MAVLink vehicle."""

__version__ = "0.1.0"
