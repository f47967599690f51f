"""The bridge's links: what it says of them before it flies."""

from stringnet.bridge.link import unsigned_warning


def test_unsigned_links_off_loopback_are_warned_of_once():
    local = ["udpin:127.0.0.1:14550", "tcp:localhost:5760", "udpout:[::1]:14551"]
    assert unsigned_warning(local, signed=False) is None
    assert unsigned_warning([*local, "udpin:0.0.0.0:14552"], signed=True) is None
    warning = unsigned_warning([*local, "udpin:0.0.0.0:14552", "tcp:10.0.0.7:5760"], signed=False)
    assert warning == ("warning: unsigned MAVLink on udpin:0.0.0.0:14552, tcp:10.0.0.7:5760: any host that reaches "
                       "these ports can steer the vehicles; sign with --signing-key")
