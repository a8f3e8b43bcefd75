"""pymavlink's own mission tools (mavwp: a waypoint file written, read back, uploaded item by
item as the vehicle asks) against the real `sitl` and `autopilot`, then the mission flown."""

from pymavlink import mavutil, mavwp

from auvlink.mavlink.modes import Mode

M = mavutil.mavlink


def test_pymavlink_mission_tools_round_trip_and_fly(stack, tmp_path):
    stack.wait_heartbeat()
    m = stack.gcs()
    loader = mavwp.MAVWPLoader(target_system=stack.sysid, target_component=1)
    for seq, (x, y, z) in enumerate([(3.0, 0.0, 1.0), (3.0, -3.0, 2.0)]):
        loader.add(
            M.MAVLink_mission_item_int_message(
                stack.sysid, 1, seq, M.MAV_FRAME_LOCAL_NED, M.MAV_CMD_NAV_WAYPOINT, 0, 1,
                0, 0.5, 0, float("nan"), int(x * 1e4), int(y * 1e4), z,
            )
        )  # fmt: skip
    written = tmp_path / "local.txt"
    loader.save(str(written))
    reread = mavwp.MAVWPLoader()
    assert reread.load(str(written)) == 2
    m.mav.mission_count_send(stack.sysid, 1, reread.count(), 0)
    while True:
        msg = m.recv_match(
            type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], blocking=True, timeout=5
        )
        assert msg is not None
        if msg.get_type() == "MISSION_ACK":
            assert msg.type == M.MAV_MISSION_ACCEPTED
            break
        w = reread.wp(msg.seq)
        m.mav.mission_item_int_send(
            stack.sysid, 1, w.seq, w.frame, w.command, 0, 1, w.param1, w.param2, w.param3,
            w.param4, int(w.x), int(w.y), w.z,
        )  # fmt: skip
    assert stack.set_mode(Mode.AUTO).result == M.MAV_RESULT_ACCEPTED
    assert stack.arm().result == M.MAV_RESULT_ACCEPTED
    reached = set()
    for _ in range(120):  # at most 120 s without an item reached
        msg = stack.recv("MISSION_ITEM_REACHED", 1.0)
        if msg is not None:
            reached.add(msg.seq)
        if reached == {0, 1}:
            break
    assert reached == {0, 1}
