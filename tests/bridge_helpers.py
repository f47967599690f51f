"""A scripted stand-in for stringnet.bridge.link.Link, for tests of the bridge's own logic
without a network: it delivers the messages queued on it (encoded by an in-memory MAVLink
object, as a vehicle would send them) and keeps what the bridge sends."""

from stringnet.bridge import frames  # noqa: F401  (MAVLink 2 before pymavlink loads)
from pymavlink.dialects.v20 import ardupilotmega as mavlink


def vehicle_mav(sysid=1, component=1):
    """An encoder for messages from system `sysid`, component `component`."""
    return mavlink.MAVLink(None, srcSystem=sysid, srcComponent=component)


class ScriptedLink:
    """Delivers `messages` in order (read: all of them at once, as a link within its
    bounds would); `lost` as a dead Link has it; the types of what is sent in `sent`."""

    def __init__(self, url, messages=(), lost=None):
        self.url, self.lost, self.queue, self.sent = url, lost, list(messages), []
        self.mav = mavlink.MAVLink(None)
        self.sysid = self.component = None
        self.others, self.components = set(), {}
        self.dropped, self.cut_short = {}, 0

    def send(self, msg):
        self.sent.append(msg.get_type())

    def read(self):
        out, self.queue = self.queue, []
        return out

    def loss(self):
        return 0, 0

    def close(self):
        pass
