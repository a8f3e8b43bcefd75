"""Headless ground station: missions, commands, parameters, recording and log review."""
