"""The Zenoh bus on loopback, in process: rendezvous, outside sessions, batching and holding
publishers (takeover from a listener process: tests/process/test_bus_rendezvous.py)."""

from __future__ import annotations

import argparse
import json
import os
import time

import pytest

from auvlink.bus import (
    DEFAULT_ENDPOINT,
    BusConfig,
    BusError,
    BusPublisher,
    add_bus_arguments,
    is_loopback,
    open_bus,
)
from auvlink.instances import claimed
from auvlink.topics import RECORD_TYPES, SimTruth, VehicleStatus
from tests.support.bus import Inbox, free_endpoint, outside_session, wait_for
from tests.support.records import sample


def listening_sockets_of_this_process() -> list[tuple[str, int]]:
    """(address hex, port) of every TCP socket in LISTEN state that this process owns."""
    inodes = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as f:
            for line in f.readlines()[1:]:
                cols = line.split()
                if cols[3] == "0A" and cols[9] in inodes:
                    address, port = cols[1].split(":")
                    found.append((address, int(port, 16)))
    return found


def test_bus_config_refuses_bad_values(tmp_path):
    with pytest.raises(ValueError, match="not a Zenoh endpoint"):
        BusConfig(endpoint="127.0.0.1:7447")
    with pytest.raises(ValueError, match="not a Zenoh endpoint"):
        BusConfig(connect=("tcp/127.0.0.1:99999",))
    with pytest.raises(ValueError, match="not found"):
        BusConfig(config_file=str(tmp_path / "missing.json5"))
    assert is_loopback(DEFAULT_ENDPOINT) and not is_loopback("tcp/192.0.2.1:7447")


def test_argparse_options_build_the_config(tmp_path):
    parser = argparse.ArgumentParser()
    add_bus_arguments(parser)
    default = BusConfig.from_args(parser.parse_args([]))
    assert default == BusConfig() and default.endpoint == "tcp/127.0.0.1:7447"
    assert default.rendezvous
    cfg_file = tmp_path / "z.json5"
    cfg_file.write_text("{}")
    args = parser.parse_args(
        [
            "--zenoh-connect",
            "tcp/10.0.0.2:7447",
            "--zenoh-connect",
            "tcp/10.0.0.3:7447",
            "--zenoh-config",
            str(cfg_file),
        ]
    )
    cfg = BusConfig.from_args(args)
    assert cfg.connect == ("tcp/10.0.0.2:7447", "tcp/10.0.0.3:7447")
    assert cfg.config_file == str(cfg_file) and not cfg.rendezvous


def test_first_listens_others_connect_and_nothing_listens_beyond_loopback():
    endpoint = free_endpoint()
    port = int(endpoint.rsplit(":", 1)[1])
    with (
        open_bus(BusConfig(endpoint=endpoint)) as first,
        open_bus(BusConfig(endpoint=endpoint)) as second,
    ):
        assert (first.role, second.role) == ("listener", "client")
        assert first.listening and not second.listening
        listening = listening_sockets_of_this_process()
        assert ("0100007F", port) in listening
        assert all(address == "0100007F" for address, _ in listening), listening


@pytest.mark.parametrize("mode", ["peer", "client"])
def test_an_outside_session_sees_every_topic_both_ways(mode):
    endpoint = free_endpoint()
    inbox, back = Inbox(), Inbox()
    with (
        open_bus(BusConfig(endpoint=endpoint)) as listener,
        open_bus(BusConfig(endpoint=endpoint)) as client,
    ):
        outside = outside_session(endpoint, mode)
        try:
            sub = outside.declare_subscriber("auv/**", inbox)
            pub = BusPublisher(client, sysid=3)
            listener.subscribe("auv/**", back)
            assert pub.wait_matched(10.0)
            for record_type in RECORD_TYPES:
                pub.publish(sample(record_type))
            keys = {r.key(3) for r in RECORD_TYPES}
            assert wait_for(lambda: inbox.keys() >= keys, 10.0), inbox.keys()
            for key, payload in inbox.items:
                rt = next(r for r in RECORD_TYPES if r.key(3) == key)
                rt.from_json(payload)
            assert wait_for(lambda: back.keys() >= keys, 10.0)
            outside_pub = outside.declare_publisher("auv/3/from/outside")
            assert wait_for(lambda: outside_pub.matching_status.matching, 10.0)
            outside_pub.put(b'{"t":1.0}')
            assert wait_for(lambda: back.count("auv/3/from/outside") == 1, 10.0)
            sub.undeclare()
        finally:
            outside.close()


def test_default_endpoint_is_7447_on_loopback():
    """The documented default: an outside session on tcp/127.0.0.1:7447 sees the topics.
    7447 is instance 0's: claimed, so no other test run or vehicle uses it meanwhile (waited
    for while one does, for less than the layer's timeout so that the failure says why)."""
    inbox = Inbox()
    with claimed(0, timeout=40.0), open_bus() as bus:
        outside = outside_session("tcp/127.0.0.1:7447", "peer")
        try:
            outside.declare_subscriber("auv/251/**", inbox)
            pub = BusPublisher(bus, sysid=251, record_types=[VehicleStatus])
            assert pub.wait_matched(10.0)
            pub.publish(sample(VehicleStatus))
            assert wait_for(lambda: inbox.count("auv/251/status") == 1, 10.0)
        finally:
            outside.close()


def test_puts_before_a_subscriber_arrives_are_not_waited_for():
    with open_bus(BusConfig(endpoint=free_endpoint())) as bus:
        pub = BusPublisher(bus, 1, [SimTruth])
        assert not pub.matched()
        assert pub.wait_matched(0.3) is False
        bus.subscribe("auv/1/sim/**", lambda s: None)
        assert pub.wait_matched(5.0)
        with pytest.raises(TypeError, match="no publisher declared for VehicleStatus"):
            pub.publish(sample(VehicleStatus))


def test_explicit_connect_to_nothing_fails_with_one_line():
    with pytest.raises(BusError, match="no Zenoh router reachable at tcp/127.0.0.1:"):
        open_bus(BusConfig(connect=(free_endpoint(),)), open_timeout=0.3)


def test_config_file_is_used_as_given(tmp_path):
    endpoint = free_endpoint()
    cfg = tmp_path / "zenoh.json5"
    cfg.write_text(
        json.dumps(
            {
                "mode": "client",
                "connect": {"endpoints": [endpoint]},
                "scouting": {"multicast": {"enabled": False}},
            }
        )
    )
    inbox = Inbox()
    with (
        open_bus(BusConfig(endpoint=endpoint)) as listener,
        open_bus(BusConfig(config_file=str(cfg))) as configured,
    ):
        assert configured.role == "configured"
        listener.subscribe("auv/**", inbox)
        pub = BusPublisher(configured, 1, [SimTruth])
        assert pub.wait_matched(10.0)
        pub.publish(sample(SimTruth))
        assert wait_for(lambda: inbox.count(SimTruth.key(1)) == 1, 10.0)
    bad = tmp_path / "bad.json5"
    bad.write_text("{ mode: ")
    with pytest.raises(BusError, match="Zenoh config"):
        open_bus(BusConfig(config_file=str(bad)))


def test_a_batching_publisher_holds_records_until_due_and_loses_none():
    inbox = Inbox()
    endpoint = free_endpoint()
    with open_bus(BusConfig(endpoint=endpoint)) as bus:
        outside = outside_session(endpoint)
        try:
            outside.declare_subscriber("auv/7/**", inbox)
            pub = BusPublisher(bus, 7, [SimTruth, VehicleStatus], batch_window=3600.0)
            assert pub.wait_matched(10.0)
            records = [SimTruth(k, k, 0, 0, 0, 0, 0, 0, 0) for k in range(50)]
            for record in records:
                pub.publish(record)
            pub.flush_due()
            assert not wait_for(lambda: inbox.items, 0.3)  # nothing is due for an hour
            assert pub.counts[SimTruth.TOPIC] == 50  # counted when published
            pub.publish(sample(VehicleStatus))
            pub.batch_window = 0.0
            pub.flush_due()
            assert wait_for(lambda: len(inbox.items) == 51, 10.0)
            assert [json.loads(p)["t"] for _, p in inbox.items[:50]] == list(range(50))
            assert inbox.items[50][0] == "auv/7/status"
            pub.publish(records[0])
            assert wait_for(lambda: len(inbox.items) == 52, 10.0)  # window 0: at once
        finally:
            outside.close()


def test_records_nobody_subscribes_to_are_counted_and_not_kept_for_a_later_subscriber():
    """Past the start-up hold a publisher sends only topics that have a subscriber: what it
    publishes while nobody listens is dropped at once (Zenoh would drop it too), not queued
    in its batch for whoever subscribes next."""
    inbox = Inbox()
    endpoint = free_endpoint()
    with open_bus(BusConfig(endpoint=endpoint)) as bus:
        pub = BusPublisher(bus, 6, [SimTruth, VehicleStatus], batch_window=3600.0)
        for k in range(50):
            pub.publish(SimTruth(k, k, 0, 0, 0, 0, 0, 0, 0))
        outside = outside_session(endpoint)
        try:
            outside.declare_subscriber("auv/6/sim/truth", inbox)
            assert pub.wait_matched(10.0, [SimTruth])
            pub.publish(SimTruth(50, 50, 0, 0, 0, 0, 0, 0, 0))
            pub.publish(sample(VehicleStatus))  # still nobody's
            pub.flush()
            assert wait_for(lambda: inbox.items, 10.0)
            time.sleep(0.2)
            assert [json.loads(p)["t"] for _, p in inbox.items] == [50]
            assert pub.counts == {SimTruth.TOPIC: 51, VehicleStatus.TOPIC: 1}
        finally:
            outside.close()


def test_a_publisher_says_whether_anyone_hears_it_so_callers_need_not_build_records():
    endpoint = free_endpoint()
    with open_bus(BusConfig(endpoint=endpoint)) as bus:
        held = BusPublisher(bus, 8, [SimTruth], hold_for_subscribers=3600.0)
        assert held.heard()  # holding: its records wait for the first subscriber
        pub = BusPublisher(bus, 9, [SimTruth, VehicleStatus])
        assert not pub.heard()
        pub.count([SimTruth, VehicleStatus])
        pub.count([SimTruth])
        assert pub.counts == {SimTruth.TOPIC: 2, VehicleStatus.TOPIC: 1}
        outside = outside_session(endpoint)
        try:
            outside.declare_subscriber("auv/9/status", Inbox())
            assert wait_for(pub.heard, 10.0)
        finally:
            outside.close()
        assert wait_for(lambda: not pub.heard(), 10.0)  # gone again


@pytest.mark.parametrize("hold", [0.0, 10.0])
def test_a_holding_publisher_keeps_its_first_records_for_a_subscriber_that_comes_late(hold):
    """The hold is long enough to outlast opening the outside session on a loaded machine
    (3 s did not, once in CI); it ends as soon as the subscriber is matched."""
    inbox = Inbox()
    endpoint = free_endpoint()
    with open_bus(BusConfig(endpoint=endpoint)) as bus:
        pub = BusPublisher(bus, 5, [SimTruth], hold_for_subscribers=hold)
        for k in range(20):  # nobody listens yet
            pub.publish(SimTruth(k, k, 0, 0, 0, 0, 0, 0, 0))
            pub.flush()
        outside = outside_session(endpoint)
        try:
            outside.declare_subscriber("auv/5/**", inbox)
            assert pub.wait_matched(5.0)
            pub.publish(SimTruth(20, 20, 0, 0, 0, 0, 0, 0, 0))
            pub.flush()
            assert wait_for(lambda: len(inbox.items) >= (21 if hold else 1), 5.0)
            time.sleep(0.2)
            got = [json.loads(p)["t"] for _, p in inbox.items]
            assert got == (list(range(21)) if hold else [20])  # without a hold, lost
        finally:
            outside.close()
