"""Each link flies the system id it expects: --sysids, checked when parsed, and a foreign
autopilot chattering on a vehicle's link before the vehicle answers is never adopted."""

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import stringnet as sn
from stringnet.bridge import frames  # noqa: F401  (MAVLink 2 before pymavlink loads)
from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink

COPTER = sn.bundled_scenario("copter")
FOREIGN = 77


@pytest.mark.parametrize("value, message", [
    ("1,x,3,4", "must be system ids in 1..255 separated by commas, got '1,x,3,4'"),
    ("1,2,,4", "must be system ids in 1..255 separated by commas, got '1,2,,4'"),
    ("0,1,2,3", "must be system ids in 1..255 separated by commas, got '0,1,2,3'"),
    ("1,2,3,256", "must be system ids in 1..255 separated by commas, got '1,2,3,256'"),
    ("1,2,3,2", "system id 2 given twice in '1,2,3,2'"),
])
def test_sysids_are_checked_when_parsed(value, message, capsys):
    from stringnet.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["bridge", "--sim", "--sysids", value])
    assert exit_.value.code == 2
    assert capsys.readouterr().err == f"stringnet bridge: error: argument --sysids: {message}\n"


def test_one_sysid_per_connection(capsys):
    from stringnet.cli import main

    urls = ",".join(f"udpout:127.0.0.1:{p}" for p in (9, 10, 11, 12))
    assert main(["bridge", str(COPTER), "--defenders", urls, "--sysids", "1,2,3"]) == 2
    assert capsys.readouterr().err == ("stringnet bridge: --sysids: 3 system id(s) for 4 connection(s) "
                                       "(4 defender(s), then 0 attacker(s))\n")


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def bound(port):
    """Whether some process has a UDP socket bound to this port (read, not probed: a probe
    bind could take the port from the bridge)."""
    with open("/proc/net/udp") as table:
        return any(line.split()[1].endswith(f":{port:04X}") for line in list(table)[1:])


def vehicle(sysid, port, record, home="42.2936,-83.7166,0"):
    return subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen", f"udpout:127.0.0.1:{port}",
                             "--sysid", str(sysid), "--home", home, "--speedup", "20", "--warmup", "2",
                             "--record", str(record), "--parent", str(os.getpid())],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


class Chatter(threading.Thread):
    """A foreign autopilot that only sends HEARTBEATs (20 a second) to a port, answering nothing."""

    def __init__(self, port):
        super().__init__(daemon=True)
        self.conn = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=FOREIGN, source_component=1,
                                               dialect="ardupilotmega")
        self.done = threading.Event()

    def run(self):
        while not self.done.wait(0.05):
            self.conn.mav.heartbeat_send(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 0, 0)

    def stop(self):
        self.done.set()
        self.join()
        self.conn.close()


def fly_with_a_foreign_system_first(tmp_path, *bridge_args, real_vehicles=True, foreign_answers=True):
    """A foreign emulator (system 77; with foreign_answers False, a HEARTBEAT sender that
    answers nothing) chatters on defender 0's link (udpin: the bridge listens) before the
    bridge opens it; the four real vehicles start only once the bridge is listening, so the
    first HEARTBEAT it hears on that link is the foreign one, and system 1 answers there
    before the other three, while the bridge still waits. The bridge is stopped (SIGTERM)
    once every vehicle has armed, and killed if it has not ended within 120 s."""
    ports = [free_udp_port() for _ in range(4)]
    procs = [] if not foreign_answers else [vehicle(FOREIGN, ports[0], tmp_path / "foreign.jsonl")]
    chatter = None if foreign_answers else Chatter(ports[0])
    bridge = None
    try:
        if chatter is not None:
            chatter.start()
        listener = mavutil.mavlink_connection(f"udpin:127.0.0.1:{ports[0]}", dialect="ardupilotmega")
        try:  # it chatters
            hb = listener.recv_match(type="HEARTBEAT", blocking=True, timeout=30)
            assert hb is not None and hb.get_srcSystem() == FOREIGN
        finally:
            listener.close()
        started = time.monotonic()
        bridge = subprocess.Popen([sys.executable, "-m", "stringnet", "bridge", str(COPTER), "--telemetry-timeout", "3",
                                   "--defenders", ",".join(f"udpin:127.0.0.1:{p}" for p in ports), *bridge_args],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        watchdog = threading.Timer(120, bridge.kill)
        watchdog.start()
        deadline = time.monotonic() + 30
        while not bound(ports[0]) and time.monotonic() < deadline and bridge.poll() is None:
            time.sleep(0.02)
        time.sleep(0.2)  # several of the foreign HEARTBEATs (20 a wall second) reach the bridge first
        if real_vehicles:
            origin = (42.2936, -83.7166, 0.0)
            for k, (x, y) in enumerate(np.asarray(sn.load_scenario(COPTER).defender_positions)):
                lat, lon, _ = frames.enu_to_geodetic([x, y, 0.0], origin)
                procs.append(vehicle(k + 1, ports[k], tmp_path / f"vehicle{k}.jsonl", f"{lat:.9f},{lon:.9f},0"))
                while k == 0 and not (tmp_path / "vehicle0.jsonl").exists() and time.monotonic() < deadline:
                    time.sleep(0.01)  # system 1 is up (its record opened) before the others: the bridge hears it
        out = []
        for line in bridge.stdout:
            out.append(line)
            if line.startswith("defender 3 ") and "armed" in line:
                bridge.send_signal(signal.SIGTERM)
        err = bridge.stderr.read()
        bridge.wait(30)
        watchdog.cancel()
        took = time.monotonic() - started
    finally:
        if chatter is not None:
            chatter.stop()
        if bridge is not None:
            if bridge.poll() is None:
                os.killpg(bridge.pid, signal.SIGKILL)
                bridge.wait()
            bridge.stdout.close()
            bridge.stderr.close()
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(10)
    foreign = tmp_path / "foreign.jsonl"
    taken = [json.loads(line) for line in foreign.read_text().splitlines()] if foreign.exists() else None
    return bridge.returncode, "".join(out), err, ports, taken, took


def test_with_sysids_a_foreign_system_first_on_the_link_is_dropped(tmp_path):
    code, out, err, ports, foreign_took, _ = fly_with_a_foreign_system_first(tmp_path, "--sysids", "1,2,3,4")
    assert code == 143, out + err  # stopped by the test after arming
    assert "defender 0 (system 1) armed and taking off" in out
    assert f"warning: defender 0 (udpin:127.0.0.1:{ports[0]}): ignoring system {FOREIGN} on this link" in out
    assert foreign_took == []  # never commanded: every command went to system 1


def test_without_sysids_a_second_system_on_a_link_is_refused_before_anything_arms(tmp_path):
    code, out, err, ports, foreign_took, _ = fly_with_a_foreign_system_first(tmp_path)
    assert code == 2, out + err
    assert err == (f"stringnet bridge: defender 0 (udpin:127.0.0.1:{ports[0]}): system {FOREIGN} answered first, but "
                   "system 1 also sends HEARTBEATs on this link; name the vehicles' ids with --sysids\n")
    assert "armed" not in out


def test_a_link_that_hears_only_another_system_names_it(tmp_path):
    code, out, err, ports, _, _ = fly_with_a_foreign_system_first(tmp_path, "--sysids", "1,2,3,4", "--heartbeat-timeout",
                                                                "1", real_vehicles=False)
    assert code == 2, out + err
    assert err == (f"stringnet bridge: udpin:127.0.0.1:{ports[0]}: no HEARTBEAT from system 1 within 1 s "
                   f"(heard system {FOREIGN})\n")


def test_without_sysids_a_foreign_autopilot_heard_first_that_answers_nothing_is_refused_at_once(tmp_path):
    # The bridge adopted system 77 and waited for its ACKs (about 15 minutes of retries)
    # while system 1's HEARTBEATs came in on the same link: now exit 2 as soon as it is heard.
    code, out, err, ports, _, took = fly_with_a_foreign_system_first(tmp_path, foreign_answers=False)
    assert code == 2, out + err
    assert err == (f"stringnet bridge: defender 0 (udpin:127.0.0.1:{ports[0]}): system {FOREIGN} answered first, but "
                   "system 1 also sends HEARTBEATs on this link; name the vehicles' ids with --sysids\n")
    assert "armed" not in out and took < 30, took
