"""The bridge's links: what it says of them before it flies, and how they fail: at once,
never blocking, never raising, whatever state the connection is in."""

import socket
import struct
import threading
import time

import pytest

from stringnet.bridge.link import Link, LinkLost, unsigned_warning
from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink


def test_unsigned_links_off_loopback_are_warned_of_once():
    local = ["udpin:127.0.0.1:14550", "tcp:localhost:5760", "udpout:[::1]:14551"]
    assert unsigned_warning(local, signed=False) is None
    assert unsigned_warning([*local, "udpin:0.0.0.0:14552"], signed=True) is None
    warning = unsigned_warning([*local, "udpin:0.0.0.0:14552", "tcp:10.0.0.7:5760"], signed=False)
    assert warning == ("warning: unsigned MAVLink on udpin:0.0.0.0:14552, tcp:10.0.0.7:5760: any host that reaches "
                       "these ports can steer the vehicles; sign with --signing-key")


def tcp_vehicle():
    """A listening socket on loopback: the vehicle's end of a tcp: link."""
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    return server, f"tcp:127.0.0.1:{server.getsockname()[1]}"


def heartbeat(link):
    return link.mav.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)


def test_a_tcp_link_closed_by_the_vehicle_is_lost_at_once_and_never_raises():
    server, url = tcp_vehicle()
    with server:
        link = Link(url)
        peer, _ = server.accept()
        peer.close()  # the vehicle's process died: end of stream
        start = time.monotonic()
        while link.recv() is None and link.lost is None and time.monotonic() - start < 1.0:
            time.sleep(0.001)
        assert link.lost == "connection closed by the vehicle"
        for _ in range(3):
            link.send(heartbeat(link))  # dropped, no exception
        assert link.recv() is None and time.monotonic() - start < 0.5  # no reconnect, no wait
        link.close()
        link.close()


def test_a_reset_tcp_link_is_lost_and_sends_on_it_never_raise():
    server, url = tcp_vehicle()
    with server:
        link = Link(url)
        peer, _ = server.accept()
        peer.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        peer.close()  # an RST, as when the vehicle dies with unread input
        start = time.monotonic()
        while link.lost is None and time.monotonic() - start < 1.0:
            link.send(heartbeat(link))
            link.recv()
        assert link.lost == "connection reset" and time.monotonic() - start < 0.5
        link.close()


def test_a_half_open_tcp_link_closes_without_raising():
    server, url = tcp_vehicle()
    with server:
        link = Link(url)  # connected; the vehicle never accepts nor answers
        link.send(heartbeat(link))
        assert link.recv() is None and link.lost is None
        link.close()
        link.close()  # already closed
        link.send(heartbeat(link))
        assert link.recv() is None


def test_a_refused_tcp_link_is_tried_until_the_timeout_then_lost():
    server, url = tcp_vehicle()
    server.close()  # nobody listens there any more
    start = time.monotonic()
    with pytest.raises(LinkLost, match=r"^connection refused \(for 0.3 s\)$"):
        Link(url, connect_timeout=0.3)
    assert 0.3 <= time.monotonic() - start < 1.0


def test_a_tcp_connection_that_is_never_answered_gives_up_at_the_timeout():
    server, url = tcp_vehicle()
    with server:
        server.listen(0)
        queued = []  # the accept queue full: the kernel drops the next SYNs, so a connect hangs
        for _ in range(3):
            c = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            c.setblocking(False)
            c.connect_ex(server.getsockname())
            queued.append(c)
        time.sleep(0.05)
        start = time.monotonic()
        try:
            with pytest.raises(LinkLost, match=r"^timed out \(for 0.3 s\)$"):
                Link(url, connect_timeout=0.3)
        finally:
            for c in queued:
                c.close()
        assert time.monotonic() - start < 1.0


def test_a_tcp_link_waits_for_a_vehicle_that_starts_listening_late():
    server, url = tcp_vehicle()
    port = server.getsockname()[1]
    server.close()
    late = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    late.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    timer = threading.Timer(0.3, lambda: (late.bind(("127.0.0.1", port)), late.listen(1)))
    timer.start()
    try:
        link = Link(url, connect_timeout=5.0)
        assert link.lost is None
        link.close()
    finally:
        timer.join()
        late.close()


def test_an_unbound_link_passes_only_heartbeats_and_a_bound_one_only_its_system():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    link = Link(f"udpin:127.0.0.1:{port}")
    other = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=77, source_component=1,
                                       dialect="ardupilotmega")
    try:
        def from_77():
            other.mav.global_position_int_send(1000, 0, 0, 0, 0, 0, 0, 0, 0)
            other.mav.heartbeat_send(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 4, 0)
            time.sleep(0.05)
            got = []
            while (msg := link.recv()) is not None:
                got.append(msg.get_type())
            return got

        assert from_77() == ["HEARTBEAT"]  # unbound: whose HEARTBEAT it is decides the system
        link.sysid = 1
        assert from_77() == [] and link.others == {77}
    finally:
        other.close()
        link.close()


def test_a_udp_link_closes_twice_and_sends_after_without_raising():
    link = Link("udpout:127.0.0.1:9")
    link.send(heartbeat(link))
    link.close()
    link.close()
    link.send(heartbeat(link))
    assert link.recv() is None


@pytest.mark.parametrize("lost, received, attempts", [(0, 0, 6), (0, 5000, 6), (1000, 4000, 14), (10, 40, 15),
                                                      (900, 100, 30)])
def test_a_command_is_sent_as_often_as_the_measured_loss_asks(lost, received, attempts):
    # Taken to be the same both ways, the loss lets a command and its ACK through with
    # (1 - p)^2: enough attempts that all fail with a chance under 1e-6, 6 to 30.
    from stringnet.bridge.runner import COMMAND_MISS, command_attempts

    assert command_attempts(lost, received) == attempts
    p = (lost + 1) / (lost + received + 1)
    if 6 < attempts < 30:
        miss = 1.0 - (1.0 - p) ** 2
        assert miss ** attempts <= COMMAND_MISS < miss ** (attempts - 1)
