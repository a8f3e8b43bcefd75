"""The simulated navigation sensors: IMU, compass, pressure depth, DVL, GPS and USBL, each at its
own rate in simulation time, scheduled by ``NavSensors`` (schedule.py). Pure: the state and the
body's specific force in, the readings due now out; ``sitl --nav sensors`` encodes them as the
MAVLink messages real drivers send (docs/navigation.md, "Simulated sensors")."""
