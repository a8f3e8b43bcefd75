"""The bus rendezvous across processes: any start order, a listener process that dies is taken
over, a later process connects as a client, and a process with a subscriber exits after close."""

from __future__ import annotations

import subprocess
import sys

from auvlink.bus import BusConfig, BusPublisher, open_bus
from auvlink.topics import SimTruth
from tests.support.bus import Inbox, free_endpoint, outside_session, wait_for
from tests.support.records import sample

BUS_PROCESS = """
import sys
from auvlink.bus import BusConfig, open_bus
bus = open_bus(BusConfig(endpoint=sys.argv[1]))
bus.subscribe("auv/**", lambda sample: None)
print(bus.role, flush=True)
sys.stdin.read()
bus.close()
"""


def bus_process(endpoint: str) -> tuple[subprocess.Popen, str]:
    """A process on the bus with a callback subscriber, until its stdin closes; its role."""
    proc = subprocess.Popen(
        [sys.executable, "-c", BUS_PROCESS, endpoint],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    return proc, proc.stdout.readline().strip()


def test_any_start_order_and_takeover_when_the_listener_dies():
    endpoint = free_endpoint()
    first, role = bus_process(endpoint)
    try:
        assert role == "listener"
        inbox = Inbox()
        with (
            open_bus(BusConfig(endpoint=endpoint)) as pub_bus,
            open_bus(BusConfig(endpoint=endpoint)) as sub_bus,
        ):
            assert (pub_bus.role, sub_bus.role) == ("client", "client")
            sub_bus.subscribe("auv/**", inbox)
            pub = BusPublisher(pub_bus, 1, [SimTruth])
            assert pub.wait_matched(10.0)
            pub.publish(sample(SimTruth))
            assert wait_for(lambda: inbox.count(SimTruth.key(1)) == 1, 10.0)

            first.kill()  # SIGKILL: the listener is gone without a word
            first.wait()
            assert wait_for(lambda: pub_bus.listening or sub_bus.listening, 10.0)
            assert wait_for(lambda: pub.matched(), 10.0)
            pub.publish(sample(SimTruth))
            assert wait_for(lambda: inbox.count(SimTruth.key(1)) == 2, 10.0)

            outside, seen = outside_session(endpoint, "client"), Inbox()
            try:
                outside.declare_subscriber("auv/**", seen)
                assert wait_for(lambda: _publish_until_seen(pub, seen), 10.0, period=0.1)
            finally:
                outside.close()

            later, later_role = bus_process(endpoint)
            try:
                assert later_role == "client"
            finally:
                later.stdin.close()
                assert later.wait(timeout=20) == 0
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()


def _publish_until_seen(pub: BusPublisher, inbox: Inbox) -> bool:
    pub.publish(sample(SimTruth))
    return inbox.count(SimTruth.key(1)) > 0


def test_a_process_with_a_callback_subscriber_exits_after_close():
    endpoint = free_endpoint()
    proc, role = bus_process(endpoint)
    assert role == "listener"
    proc.stdin.close()  # the script closes its bus and returns
    assert proc.wait(timeout=20) == 0
