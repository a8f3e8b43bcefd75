"""The autopilot's pure core: control, guidance, missions, modes and failsafes.

No sockets, clocks or files: every function takes the time and the measurements it needs, so
the same code flies in one process (tests, campaigns) and behind the MAVLink shell.
"""
