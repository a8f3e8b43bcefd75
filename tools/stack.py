"""Real `sitl` and `autopilot` processes, and a pymavlink ground station to talk to them: the
classes live in auvlink/processes.py (the campaign command starts stacks too); the tests, the
benchmarks and the demo job import them from here as before.
"""

from auvlink.processes import BIN, Process, Stack, published_counts

__all__ = ["BIN", "Process", "Stack", "published_counts"]
