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

    def socket(self):  # nothing to select() on: the bridge reads it every time
        return None

    def buffered(self):
        return bool(self.queue)

    def loss(self):
        return 0, 0

    def close(self):
        pass


# -- emulators and a bridge as subprocesses (the mission tests that start them by hand)

ORIGIN = (42.2936, -83.7166, 0.0)  # the scenario's (0, 0), as --origin 42.2936,-83.7166


def free_port(kind=None):
    import socket

    with socket.socket(socket.AF_INET, kind or socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def start_vehicles(tmp_path, scenario, connect, speedup):
    """One emulator per defender of `scenario` at its start, system ids 1, 2, ..., a 2 s
    warm-up, each recording what it took to tmp_path/vehicleK.jsonl; `connect(k)` gives the
    emulator's --listen and the bridge's connection string. (processes, the bridge's URLs)."""
    import os
    import subprocess
    import sys

    import numpy as np

    import stringnet as sn

    procs, urls = [], []
    for k, (x, y) in enumerate(np.asarray(sn.load_scenario(scenario).defender_positions)):
        listen, url = connect(k)
        lat, lon, _ = frames.enu_to_geodetic([x, y, 0.0], ORIGIN)
        procs.append(subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen", listen, "--sysid",
                                       str(k + 1), "--home", f"{lat:.9f},{lon:.9f},0", "--speedup", f"{speedup:g}",
                                       "--warmup", "2", "--record", str(tmp_path / f"vehicle{k}.jsonl"),
                                       "--parent", str(os.getpid())],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        urls.append(url)
    return procs, urls


def read_until(proc, prefix, out):
    """Lines of proc's stdout into `out` up to the first that starts with `prefix`."""
    for line in proc.stdout:
        out.append(line)
        if line.startswith(prefix):
            return


def finish(proc, vehicles=()):
    """Whatever the test left running: the process (its group SIGKILLed if still alive),
    then the vehicles (terminated)."""
    import os
    import signal

    if proc is not None and proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
    for v in vehicles:
        v.terminate()
    for v in vehicles:
        v.wait(10)


def taken(path):
    """The setpoints and commands an emulator recorded (--record), in order."""
    import json

    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
