"""Autopilot: four LADRC loops behind an ArduSub-class MAVLink vehicle."""
