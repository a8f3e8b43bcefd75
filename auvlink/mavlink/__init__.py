"""MAVLink knowledge shared by the vehicle, the simulator and the ground station.

One module per concept: the UDP endpoint and its hot-path codec, signing, the simulator-link
conventions, the mode table, mission items and their frames, STATUSTEXT chunks, and the
encoding of parameter and command values.
"""
