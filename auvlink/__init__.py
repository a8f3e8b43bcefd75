"""What crosses module and process boundaries: records, the bus, MAVLink knowledge, CLI rules."""

__version__ = "0.1.0"
