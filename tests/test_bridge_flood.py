"""One vehicle's link flooded mid-mission (issue 22, finding 2): 100,000 HEARTBEATs a second
for 3 s on defender 0's port, about what the red team sent. The bridge reads each link
within its bounds (Link.read), so the other vehicles keep their setpoint period, as the
emulators themselves measure it (the wall time each setpoint was read); the flooded
vehicle's own link may fail over (its fixes drown), the others' may not. Before the bound
all four went 2.0-2.3 s without a setpoint and a healthy vehicle's telemetry went stale."""

import json
import signal
import subprocess
import sys
import time

import numpy as np

from bridge_helpers import finish, free_port, read_until, start_vehicles, taken

import stringnet as sn

COPTER = sn.bundled_scenario("copter")
SPEEDUP, RATE = 5.0, 10.0
PERIOD_WALL = 1.0 / (RATE * SPEEDUP)  # 20 ms
FLOOD_SECONDS, FLOOD_RATE = 3.0, 100_000  # packets a second
FLOOD = f"""
import socket, sys, time
from pymavlink.dialects.v20 import ardupilotmega as mavlink
mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
packet = mav.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 209, 4, 4).pack(mav)
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
port, end, sent = int(sys.argv[1]), time.monotonic() + {FLOOD_SECONDS}, 0
while (now := time.monotonic()) < end:
    for _ in range(1000):
        s.sendto(packet, ("127.0.0.1", port))
    sent += 1000
    time.sleep(max(0.0, sent / {FLOOD_RATE} - ({FLOOD_SECONDS} - (end - time.monotonic()))))
print(sent)
"""


def test_a_flooded_link_never_starves_the_others(tmp_path):
    ports = [free_port() for _ in range(4)]
    vehicles, urls = start_vehicles(tmp_path, COPTER, lambda k: (f"udpout:127.0.0.1:{ports[k]}",
                                                                  f"udpin:127.0.0.1:{ports[k]}"), SPEEDUP)
    bridge = subprocess.Popen([sys.executable, "-m", "stringnet", "bridge", str(COPTER), "--sysids", "1,2,3,4",
                               "--defenders", ",".join(urls), "--origin", "42.2936,-83.7166", "--telemetry-timeout",
                               "3", "--out", str(tmp_path / "o")],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out = []
        read_until(bridge, "mission: origin", out)
        time.sleep(1.0)
        started = time.monotonic()
        flood = subprocess.run([sys.executable, "-c", FLOOD, str(ports[0])], capture_output=True, text=True,
                               timeout=60)
        ended = time.monotonic()
        time.sleep(0.5)
        if bridge.poll() is None:
            bridge.send_signal(signal.SIGTERM)
        rest, err = bridge.communicate(timeout=60)
    finally:
        finish(bridge, vehicles)
    out = "".join(out) + rest
    assert int(flood.stdout) >= FLOOD_SECONDS * FLOOD_RATE / 3, flood.stdout + flood.stderr  # (a loaded host sends less)
    assert bridge.returncode in (3, 143) and "Traceback" not in err, out + err
    if bridge.returncode == 3:  # only the flooded vehicle's own link may have failed over
        assert f"abort: defender 0 (udpin:127.0.0.1:{ports[0]})" in out, out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["links"]["defender 0"]["reads_cut_short"] > 0  # the bound was what held the flood
    for k in (1, 2, 3):
        walls = np.array([r["wall"] for r in taken(tmp_path / f"vehicle{k}.jsonl")
                          if r["type"] == "SET_POSITION_TARGET_LOCAL_NED"])
        during = walls[(walls >= started) & (walls <= ended)]
        gaps = np.diff(np.concatenate([walls[walls < started][-1:], during]))
        print(f"vehicle {k}: {len(during)} setpoints in the flood, largest gap {1000 * gaps.max():.0f} ms")
        assert len(during) > 0.5 * (ended - started) / PERIOD_WALL or bridge.returncode == 3
        assert gaps.max() <= 2 * PERIOD_WALL, (k, gaps.max())
