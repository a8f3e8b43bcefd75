"""What crosses process boundaries: typed records, MAVLink helpers, the Zenoh bus."""
