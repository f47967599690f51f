"""A vehicle killed mid-mission, over TCP and over UDP: a failsafe naming it, and the others
never starved of setpoints (measured by the emulators themselves, in the wall time at which
each setpoint was read)."""

import json
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from bridge_helpers import ScriptedLink, finish, free_port, read_until, start_vehicles, taken

import stringnet as sn
from stringnet.bridge import frames  # noqa: F401  (MAVLink 2 before pymavlink loads)
from stringnet.bridge.runner import STALE_HARD_WALL, Abort, Bridge, BridgeConfig, Vehicle
from stringnet.bridge.vehicle import LOITER

COPTER = sn.bundled_scenario("copter")
# Speedup 5 keeps a control period (20 ms of wall time) above the few tens of milliseconds
# a loaded 2-core host stalls a process now and then; the short warm-up keeps the test short.
SPEEDUP = 5.0
RATE = 10.0                          # the bridge's control rate [Hz of vehicle time]
PERIOD_WALL = 1.0 / (RATE * SPEEDUP)  # one control period in wall seconds
# Measured: 20-28 ms typically, about 50 ms when the whole host stalls; before the bridge
# stopped reconnecting, 2013 ms on TCP. Four periods and the emulator's 5 ms read loop twice:
GAP_BOUND = 4 * PERIOD_WALL + 0.01
TIMEOUT = 2.0                        # --telemetry-timeout [vehicle s]: how UDP notices a dead vehicle
KILL_AFTER = 0.5                     # wall seconds into the mission
KILLED = 2


def connections(transport):
    """The emulators' --listen and the bridge's URL for vehicle k: the bridge connects."""
    def connect(k):
        if transport == "tcp":
            port = free_port(socket.SOCK_STREAM)
            return f"tcpin:127.0.0.1:{port}", f"tcp:127.0.0.1:{port}"
        port = free_port(socket.SOCK_DGRAM)
        return f"udpin:127.0.0.1:{port}", f"udpout:127.0.0.1:{port}"
    return connect


def fly_and_kill(tmp_path, transport):
    """The bridge flies four emulators; KILL_AFTER wall seconds into the mission the third is
    SIGKILLed. The bridge's exit status, stdout, stderr, and the kill's wall time."""
    procs, urls = start_vehicles(tmp_path, COPTER, connections(transport), SPEEDUP)
    bridge = subprocess.Popen([sys.executable, "-m", "stringnet", "bridge", str(COPTER), "--defenders", ",".join(urls),
                               "--origin", "42.2936,-83.7166", "--rate", f"{RATE:g}", "--telemetry-timeout", f"{TIMEOUT:g}",
                               "--out", str(tmp_path / "o")],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out = []
        read_until(bridge, "mission: origin", out)
        time.sleep(KILL_AFTER)
        killed_at = time.monotonic()
        procs[KILLED].kill()
        rest, err = bridge.communicate(timeout=60)
    finally:
        finish(bridge, procs)
    return bridge.returncode, "".join(out) + rest, err, killed_at, urls


@pytest.mark.parametrize("transport", ["tcp", "udp"])
def test_a_vehicle_killed_mid_mission_is_a_failsafe_that_never_starves_the_others(tmp_path, transport):
    code, out, err, killed_at, urls = fly_and_kill(tmp_path, transport)
    assert code == 3, out + err
    assert "Traceback" not in err and err == "", err  # and close() raised nothing
    name = f"defender {KILLED} ({urls[KILLED]})"
    what = "link lost" if transport == "tcp" else "telemetry"
    assert f"abort: {name}: {what}" in out, out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "aborted" and summary["reason"].startswith(f"{name}: {what}")
    # TCP sees the end of the stream at once; UDP only the silence, after the staleness limit.
    noticed = GAP_BOUND if transport == "tcp" else TIMEOUT / SPEEDUP + STALE_HARD_WALL
    for k in (0, 1, 3):
        records = taken(tmp_path / f"vehicle{k}.jsonl")
        setpoints = [r for r in records if r["type"] == "SET_POSITION_TARGET_LOCAL_NED"]
        walls = np.array([r["wall"] for r in setpoints])
        gaps = np.diff(walls)
        around_kill = gaps[walls[1:] > killed_at]
        print(f"{transport} vehicle {k}: {len(setpoints)} setpoints, largest gap {1000 * gaps.max():.1f} ms "
              f"(after the kill {1000 * around_kill.max():.1f} ms), period {1000 * PERIOD_WALL:.0f} ms")
        assert len(setpoints) >= 0.8 * KILL_AFTER / PERIOD_WALL and gaps.max() <= GAP_BOUND, (k, gaps.max())
        # The safe stop: zero velocity, then LOITER, and nothing after.
        assert setpoints[-1]["v"] == [0.0, 0.0, 0.0] and 0 < setpoints[-1]["wall"] - killed_at <= noticed
        modes = [r for r in records if r["type"] == "COMMAND_LONG" and r["command"] == 176]
        assert modes[-1]["params"][1] == LOITER and modes[-1]["wall"] >= setpoints[-1]["wall"]


def test_a_lost_link_is_an_abort_naming_the_vehicle_and_the_safe_stop_skips_it():
    urls = [f"tcp:127.0.0.1:{5760 + 10 * k}" for k in range(4)]
    bridge = Bridge(BridgeConfig(scenario=COPTER, defenders=urls))
    bridge.vehicles = [Vehicle(k, ScriptedLink(url, lost="connection reset" if k == KILLED else None), sysid=k + 1)
                       for k, url in enumerate(urls)]
    with pytest.raises(Abort) as exc:
        bridge.pump()
    assert exc.value.reason == f"defender {KILLED} ({urls[KILLED]}): link lost: connection reset"
    assert exc.value.status == 3 and exc.value.lost is bridge.vehicles[KILLED]
    bridge.safe_stop(exc.value.lost)
    for k, v in enumerate(bridge.vehicles):
        if k == KILLED:
            assert v.link.sent == ["HEARTBEAT"]  # the pump's; nothing of the safe stop
        else:
            assert v.link.sent[-2:] == ["SET_POSITION_TARGET_LOCAL_NED", "COMMAND_LONG"]
    assert bridge.log[-1].endswith(f"; nothing sent to defender {KILLED} ({urls[KILLED]}) (link lost)")
    bridge.close()
    bridge.close()
