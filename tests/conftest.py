"""Test-session setup that must come before any test module imports pymavlink."""

import os

# mavutil chooses its dialect when first imported: MAVLink 2, as every part here speaks.
os.environ["MAVLINK20"] = "1"
