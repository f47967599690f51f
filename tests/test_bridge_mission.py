"""The MAVLink bridge end to end, against emulated vehicles on loopback."""

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import stringnet as sn
from stringnet.bridge import setpoints  # noqa: F401  (MAVLink 2 before pymavlink loads)
from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink

COPTER = str(sn.bundled_scenario("copter"))
PERIOD_MS = 100  # --rate 10 Hz of vehicle time


# At speedup 20 one vehicle second is 50 ms of wall time: a lone emulator starved that
# long on this 2-core host would look stale under the default 1 s limit (the bridge
# absorbs whole-host pauses itself), so these tests allow 3 s.
TIMEOUT = ["--telemetry-timeout", "3"]


def bridge_cmd(*extra):
    return [sys.executable, "-m", "stringnet", "bridge", COPTER, *TIMEOUT, *extra]


def run(cmd, timeout=120):
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.returncode, out, err


def setpoints_in(tlog):
    """(time_boot_ms, target, (vx, vy, vz)) of every SET_POSITION_TARGET_LOCAL_NED in a tlog."""
    log = mavutil.mavlink_connection(str(tlog), dialect="ardupilotmega")
    out = []
    try:
        while (msg := log.recv_match(type=["SET_POSITION_TARGET_LOCAL_NED", "COMMAND_LONG"])) is not None:
            if msg.get_type() == "SET_POSITION_TARGET_LOCAL_NED":
                assert msg.coordinate_frame == mavlink.MAV_FRAME_LOCAL_NED and msg.type_mask == 3527
                out.append((msg.time_boot_ms, msg.target_system, (msg.vx, msg.vy, msg.vz)))
            elif msg.command == mavlink.MAV_CMD_DO_SET_MODE:
                out.append((None, msg.target_system, ("mode", int(msg.param2))))
    finally:
        log.close()
    return out


def check_safe_stop(tlog, lost_sysid=None, final_mode=5):
    """After the last regular setpoint, every defender still ours got zero within one
    period and then the final action; the lost one got nothing more."""
    sent = setpoints_in(tlog)
    modes = [k for k, s in enumerate(sent) if s[0] is None and s[2][1] == final_mode]
    assert modes, "no final action"
    first_mode = modes[0]
    targets = {s[1] for s in sent if s[0] is not None}
    for target in targets:
        mine = [s for s in sent[:first_mode] if s[1] == target and s[0] is not None]
        if target == lost_sysid:
            assert all(s[1] != target for s in sent[first_mode:])
            continue
        last = mine[-1]
        assert last[2] == (0.0, 0.0, 0.0), (target, last)
        # The zero came within one period (of vehicle time) of the setpoint before it, with
        # the host's scheduling jitter at speedup 20 allowed for.
        assert last[0] - mine[-2][0] <= 2 * PERIOD_MS, (target, last[0], mine[-2][0])
        assert any(s[1] == target for s in sent[first_mode:])


def test_sim_mission_is_herded_over_mavlink_with_a_tlog(tmp_path):
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--out", str(tmp_path / "o"),
                                    "--tlog", str(tmp_path / "t.tlog")))
    assert code == 0, out + err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "herded" and "reason" in summary
    assert max(summary["max_ratios"].values()) < 1
    for name in ("trajectory.npz", "paths.png", "metrics.png"):
        assert (tmp_path / "o" / name).exists()
    assert "phase gathering" in out and "phase herding" in out
    sent = [s for s in setpoints_in(tmp_path / "t.tlog") if s[0] is not None]
    assert len(sent) > 1000 and {s[1] for s in sent} == {1, 2, 3, 4}
    assert max(abs(s[2][0]) for s in sent) > 1.0  # they flew
    dump = subprocess.run(["mavlogdump.py", "--types", "SET_POSITION_TARGET_LOCAL_NED", str(tmp_path / "t.tlog")],
                          capture_output=True, text=True)
    assert dump.returncode == 0 and dump.stdout.count("SET_POSITION_TARGET_LOCAL_NED") == len(sent)


def test_defenders_within_r_hat_of_each_other_are_a_collision_and_a_safe_stop(tmp_path):
    # Two vehicles 1 m apart (R_hat 2 m): the first measured state ends the run as a collision,
    # never a traceback, and every vehicle gets the safe stop.
    text = Path(COPTER).read_text()
    starts = "positions = [[10.0, -25.0], [20.0, -10.0], [20.0, 10.0], [10.0, 25.0]]"
    assert starts in text
    scenario = tmp_path / "touching.toml"
    scenario.write_text(text.replace(starts, starts.replace("[20.0, -10.0]", "[10.0, -24.0]")))
    code, out, err = run([sys.executable, "-m", "stringnet", "bridge", str(scenario), *TIMEOUT, "--sim", "--speedup", "20",
                          "--out", str(tmp_path / "o")])
    assert code == 0 and "Traceback" not in err, out + err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "collision" and summary["reason"] == "defenders 0 and 1 at the start"
    assert "safe stop: zero velocity sent" in out


def test_twenty_percent_packet_loss_on_every_link(tmp_path):
    # At speedup 10 and with the default 1 s staleness limit: no failsafe may fire.
    faults = sum((["--sim-fault", "--loss 0.2"] for _ in range(4)), [])
    code, out, err = run([sys.executable, "-m", "stringnet", "bridge", COPTER, "--sim", "--speedup", "10",
                          "--out", str(tmp_path / "o"), *faults])
    assert code == 0, out + err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "herded" and "abort" not in out
    ages = summary["telemetry_max_age"]
    assert sorted(ages) == [f"defender {k}" for k in range(4)] and all(0 < a < 10 for a in ages.values())


def test_stale_telemetry_aborts_with_a_safe_stop(tmp_path):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--tlog", str(tlog), "--out", str(tmp_path / "o"),
                                    "--sim-fault", "", "--sim-fault", "", "--sim-fault", "--silent-at 80"))
    assert code == 3, out + err
    assert "defender 2" in out and "telemetry" in out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "aborted" and "telemetry" in summary["reason"]
    check_safe_stop(tlog, lost_sysid=3)


def test_a_pilot_taking_over_aborts_with_a_safe_stop(tmp_path):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--tlog", str(tlog), "--final-action", "brake",
                                    "--sim-fault", "--mode-at 80:LOITER"))
    assert code == 3, out + err
    assert "left GUIDED for LOITER" in out
    check_safe_stop(tlog, lost_sysid=1, final_mode=17)


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_and_sigterm_stop_safely(tmp_path, sig, status):
    tlog = tmp_path / "t.tlog"
    proc = subprocess.Popen(bridge_cmd("--sim", "--speedup", "20", "--tlog", str(tlog)), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        for line in proc.stdout:
            if line.startswith("t =") and "gathering" in line:
                break
        time.sleep(0.5)
        proc.send_signal(sig)
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == status
    check_safe_stop(tlog)


def test_an_exception_in_the_loop_stops_safely_then_shows_the_traceback(tmp_path, monkeypatch, capsys):
    from stringnet.bridge import runner

    calls = {"n": 0}
    real = runner.setpoints.lead_setpoint

    def failing(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 400:
            raise RuntimeError("injected failure")
        return real(*args, **kwargs)

    monkeypatch.setattr(runner.setpoints, "lead_setpoint", failing)
    tlog = tmp_path / "t.tlog"
    cfg = runner.BridgeConfig(scenario=Path(COPTER), defenders=[], sim=True, speedup=20.0, tlog=tlog, telemetry_timeout=3.0)
    assert runner.run_bridge(cfg) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and "injected failure" in err
    check_safe_stop(tlog)


def key_file(tmp_path, text="correct horse battery staple"):
    path = tmp_path / "key"
    path.write_text(text)
    return path


def test_signing_both_ways_and_an_unsigned_third_party_is_ignored(tmp_path):
    key = key_file(tmp_path)
    # Signing is HMAC-SHA-256 in pure Python on every packet: at speedup 10 the host keeps up.
    code, out, err = run(bridge_cmd("--sim", "--speedup", "10", "--signing-key", str(key), "--out", str(tmp_path / "o")))
    assert code == 0, out + err
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["outcome"] == "herded"

    from stringnet.bridge.link import Link, read_signing_key

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    vehicle = subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen", f"udpin:127.0.0.1:{port}",
                                "--sysid", "7", "--home", "42.0,-83.0,0", "--speedup", "20", "--signing-key", str(key)],
                               start_new_session=True)
    signed = Link(f"udpout:127.0.0.1:{port}", signing_key=read_signing_key(key), sysid=7)
    try:
        def ack(link, cmd, *params):
            for _ in range(200):
                link.send(link.mav.command_long_encode(7, 1, cmd, 0, *params, *([0.0] * (7 - len(params)))))
                deadline = time.monotonic() + 0.05
                while time.monotonic() < deadline:
                    msg = link.recv()
                    if msg is not None and msg.get_type() == "COMMAND_ACK" and msg.command == cmd:
                        if msg.result == mavlink.MAV_RESULT_ACCEPTED:
                            return True
                    time.sleep(0.002)
            return False

        def position(link):
            pos = None
            deadline = time.monotonic() + 1.0
            while time.monotonic() < deadline:
                msg = link.recv()
                if msg is not None and msg.get_type() == "GLOBAL_POSITION_INT":
                    pos = msg
            return pos

        assert ack(signed, mavlink.MAV_CMD_DO_SET_MODE, 1, 4)
        assert ack(signed, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        assert ack(signed, mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 5.0)
        time.sleep(0.8)
        before = position(signed)
        assert before is not None and before.relative_alt > 4000
        # An unsigned third party on the same port: its setpoints must not move the vehicle.
        intruder = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=254, dialect="ardupilotmega")
        for _ in range(60):
            intruder.mav.send(setpoints.set_position_target(intruder.mav, 0, 7, np.array([5.0, 0.0, 0.0])))
            signed.send(signed.mav.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0))
            time.sleep(0.01)
        after = position(signed)
        assert abs(after.lat - before.lat) < 5 and abs(after.vx) < 5  # < 0.5 m and 5 cm/s
        intruder.close()
    finally:
        signed.close()
        vehicle.terminate()
        vehicle.wait(10)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--defenders", "udpout:127.0.0.1:9,udpout:127.0.0.1:10,udpout:127.0.0.1:11,udpout:127.0.0.1:12",
          "--heartbeat-timeout", "1"], "udpout:127.0.0.1:9: no HEARTBEAT within 1 s"),
        (["--defenders", "udpout:127.0.0.1:9"], "--defenders: 1 connection string(s) for the scenario's 4 defenders"),
        (["--defenders", "udpout:127.0.0.1:9,serial:/dev/tty0,udpout:127.0.0.1:11,udpout:127.0.0.1:12"],
         "'serial:/dev/tty0': not a connection string"),
        (["--defenders", "udpout:127.0.0.1:9,udpout:127.0.0.1:10,udpout:127.0.0.1:11,udpout:127.0.0.1:12",
          "--signing-key", "/nonexistent/key"], "--signing-key /nonexistent/key: no such file"),
        (["--defenders", "udpout:127.0.0.1:9,udpout:127.0.0.1:10,udpout:127.0.0.1:11,udpout:127.0.0.1:12",
          "--altitude", "0"], "argument --altitude: must be a positive finite number, got 0"),
        (["--defenders", "udpout:127.0.0.1:9,udpout:127.0.0.1:10,udpout:127.0.0.1:11,udpout:127.0.0.1:12",
          "--velocity-lag", "-0.2"], "argument --velocity-lag: must be a finite number >= 0, got -0.2"),
    ],
)
def test_bad_input_exits_2_before_anything_arms(args, message):
    code, out, err = run(bridge_cmd(*args), timeout=60)
    assert code == 2, out + err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert "armed" not in out


def test_attackers_can_be_vehicles_too(tmp_path):
    """--attackers URL,...: three more emulated copters flown by the flocking controller,
    past the scenario's obstacle (the setpoints lead by the emulators' response).

    The reference attackers' obstacle term (mu = 0.089 at this scale) holds a simulated
    attacker 0.3 m beyond R_hat; a vehicle that answers its setpoints a few tenths of a
    second late overshoots that (a collision at 55.9 s, measured), so these attacker
    vehicles fear the obstacle about ten times more (mu = 1)."""
    from stringnet.bridge import frames

    text = Path(COPTER).read_text()
    reference = "potential = { R_hat = 2.14, R_tilde = 13.6, mu = 0.089, zeta = 0.667 }"
    assert reference in text
    scenario = str(tmp_path / "copter_vehicles.toml")
    Path(scenario).write_text(text.replace(reference, reference.replace("mu = 0.089", "mu = 1.0")))
    procs, urls = [], []
    try:
        for k, (x, y) in enumerate(sn.load_scenario(scenario).attacker_positions):
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
                probe.bind(("127.0.0.1", 0))
                port = probe.getsockname()[1]
            lat, lon, _ = frames.enu_to_geodetic([x, y, 0.0], (42.2936, -83.7166, 0.0))
            procs.append(subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen",
                                           f"udpin:127.0.0.1:{port}", "--sysid", str(11 + k), "--home",
                                           f"{lat:.9f},{lon:.9f},0", "--speedup", "10"], start_new_session=True))
            urls.append(f"udpout:127.0.0.1:{port}")
        code, out, err = run([sys.executable, "-m", "stringnet", "bridge", scenario, *TIMEOUT, "--sim", "--speedup", "10",
                              "--attackers", ",".join(urls), "--out", str(tmp_path / "o")], timeout=180)
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(10)
    assert code == 0, out + err
    assert "attacker 2 (system 13) armed" in out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "herded" and summary["max_ratios"]["ao"] > 0  # they met the obstacle


def test_an_arm_deadline_that_passes_stops_safely_with_status_4(tmp_path):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--arm-deadline", "5", "--tlog", str(tlog),
                                    "--final-action", "land"))
    assert code == 4, out + err
    assert "not airborne after 5 s of arming attempts" in out and "final action LAND" in out
    modes = [s for s in setpoints_in(tlog) if s[0] is None and s[2][1] == 9]
    assert {s[1] for s in modes} == {1, 2, 3, 4}


def test_two_vehicles_with_one_system_id_are_refused(tmp_path):
    procs, urls = [], []
    try:
        for sysid in (1, 1, 2, 3):
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
                probe.bind(("127.0.0.1", 0))
                port = probe.getsockname()[1]
            procs.append(subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen",
                                           f"udpin:127.0.0.1:{port}", "--sysid", str(sysid), "--home", "42.0,-83.0,0"],
                                          start_new_session=True))
            urls.append(f"udpout:127.0.0.1:{port}")
        code, out, err = run(bridge_cmd("--defenders", ",".join(urls)), timeout=60)
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(10)
    assert code == 2 and "system id 1 answers on more than one connection" in err
    assert "armed" not in out


def test_a_vehicle_that_reboots_aborts_the_mission(tmp_path):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--tlog", str(tlog),
                                    "--sim-fault", "", "--sim-fault", "--reboot-at 90"))
    assert code == 3, out + err
    assert "defender 1" in out and "clock went backwards (a reboot)" in out
    check_safe_stop(tlog, lost_sysid=2)


@pytest.mark.parametrize("value, rule", [("nan", "WPNAV_ACCEL = nan: must be a finite number"),
                                         ("0", "WPNAV_ACCEL = 0: must be in [50, 500] cm/s^2")])
def test_an_invalid_wpnav_accel_at_preflight_exits_2_before_anything_arms(value, rule):
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--sim-fault", f"--param WPNAV_ACCEL={value}"), timeout=60)
    assert code == 2, out + err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "defender 0 (udpout:127.0.0.1:" in err and rule in err
    assert "armed" not in out


def test_a_vehicle_that_gives_less_than_the_scenario_needs_exits_2_before_anything_arms():
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--sim-fault", "", "--sim-fault",
                                    "--param WPNAV_ACCEL=200"), timeout=60)
    assert code == 2, out + err
    assert err.count("\n") == 1 and "defender 1 (udpout:127.0.0.1:" in err
    assert "WPNAV_ACCEL gives 2 m/s^2, below the scenario's defenders.max_accel = 2.5 m/s^2" in err
    assert "armed" not in out


def test_a_thin_margin_is_a_warning():
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--arm-deadline", "1"), timeout=60)
    assert "WPNAV_ACCEL gives 2.5 m/s^2, within 10% of the scenario's defenders.max_accel" in out


@pytest.mark.parametrize("value", ["nan", "0"])
def test_an_invalid_wpnav_accel_mid_flight_is_a_failsafe(tmp_path, value):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--tlog", str(tlog), "--sim-fault", "",
                                    "--sim-fault", f"--param-at 58:WPNAV_ACCEL={value}"))
    assert code == 3, out + err
    assert f"abort: defender 1 (udpout:127.0.0.1:" in out and f"PARAM_VALUE WPNAV_ACCEL = {value}" in out
    assert "mission: origin" in out and out.index("mission: origin") < out.index("abort:")  # it was flying
    check_safe_stop(tlog)


def test_southern_coordinates_are_accepted_by_bridge_and_vehicle(tmp_path):
    # --origin with a minus sign: the emulators start around ArduPilot's default SITL home.
    code, out, err = run(bridge_cmd("--sim", "--speedup", "20", "--origin", "-35.363261,149.165230",
                                    "--arm-deadline", "1"), timeout=60)
    assert "expected one argument" not in err and code == 4, out + err  # past parsing, to the arming deadline
    assert "origin -35.3632610, 149.1652300" not in out  # (the mission never started)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    vehicle = subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen", f"udpin:127.0.0.1:{port}",
                                "--sysid", "9", "--home", "-35.36,149.16,584", "--speedup", "20"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, dialect="ardupilotmega")
    try:
        pos = None
        deadline = time.monotonic() + 20
        while pos is None and time.monotonic() < deadline:  # until the vehicle has started listening
            gcs.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            pos = gcs.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=0.3)
        assert pos is not None, vehicle.poll()
        assert abs(pos.lat * 1e-7 + 35.36) < 1e-6 and abs(pos.lon * 1e-7 - 149.16) < 1e-6 and abs(pos.alt - 584000) < 10
    finally:
        gcs.close()
        vehicle.terminate()
        vehicle.wait(10)
