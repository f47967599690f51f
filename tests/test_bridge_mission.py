"""The MAVLink bridge end to end, against emulated vehicles on loopback."""

import json
import math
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

# The emulated missions run at speedup 5: a control period is 20 ms of wall time. The
# bridge's work per wall second grows with the speedup (per vehicle a lead setpoint every
# 0.1 s and two fixes to decode every 0.1 s of vehicle time; about 1.2 % of a core per unit
# of speedup, and each emulator 0.5 %), and a loaded host stalls it for 30-60 ms now and
# then. With two busy loops besides this 2-core host's usual load (load 6-10), at 20 (a
# 5 ms period) the loop skipped 60 % of its periods, the core's time ran 517 s behind the
# vehicles' and the mission ended in a collision; at 10, 5-53 % skipped, a collision and
# two telemetry failsafes in four missions; at 5, 1-9 % skipped, herded three times in four
# (the fourth, at load 10, lost telemetry). Measured 2026-12-17; the summary's `control`
# says how late the loop was.
SPEEDUP = "5"
# Arming is refused for this long after boot (SITL: about 43 s, the emulator's default):
# the tests that are not about the warm-up keep it short.
WARMUP = 2.0
MISSION_START = 12.6  # vehicle time the mission loop starts at after that warm-up (measured 12.55 s)
# At speedup 5 one vehicle second is 200 ms of wall time: an emulator starved that long on
# this 2-core host would look stale under the default 1 s limit (the bridge absorbs
# whole-host pauses itself), so these tests allow 3 s.
TIMEOUT = ["--telemetry-timeout", "3"]


def bridge_cmd(*extra):
    return [sys.executable, "-m", "stringnet", "bridge", COPTER, *TIMEOUT, *extra]


def emulators(*faults, warmup=WARMUP):
    """--sim --speedup SPEEDUP and one --sim-fault per defender's emulator: the warm-up, and
    the k-th of `faults` (emulator options) for the k-th."""
    args = ["--sim", "--speedup", SPEEDUP]
    for k in range(4):
        extra = faults[k] if k < len(faults) else ""
        args += ["--sim-fault", f"--warmup {warmup:g} {extra}".strip()]
    return args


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
        # The zero came within one period of the setpoint before it, on top of the lateness
        # the loop had anyway on this host: the stamps are vehicle time, so a host stall
        # delays a step by the stall times the speedup (the largest period between two
        # regular setpoints, PERIOD_MS on a quiet host, says by how much it did).
        regular = np.diff([s[0] for s in mine[:-1]])
        slowest = max(PERIOD_MS, int(regular.max()))
        assert last[0] - mine[-2][0] <= PERIOD_MS + slowest, (target, last[0], mine[-2][0], slowest)
        assert any(s[1] == target for s in sent[first_mode:])


HERDED = "the net is closed and every attacker and defender is inside the safe area"
THIN = "WPNAV_ACCEL gives 2.4 m/s^2, within 10% of the scenario's defenders.max_accel = 2.25 m/s^2: a thin margin"
FELL_BEHIND = "the loop fell behind: "


def run_summary_keys():
    """The keys of `stringnet run`'s summary.json: stringnet.sim.simulate's summary and the scenario."""
    from stringnet.sim import simulate

    return set(simulate(sn.load_scenario(COPTER), record=False).summary) | {"scenario"}


def check_summary(summary, out):
    """Every key `stringnet run` writes, with the values of the loop that was flown."""
    assert run_summary_keys() <= set(summary), run_summary_keys() - set(summary)
    steps, control, links = summary["steps"], summary["control"], summary["links"]
    assert steps > 1000 and summary["t_final"] == pytest.approx(steps / 10.0)
    assert summary["recording"] == {"every": 1, "steps": steps, "decimations": 0}
    assert len(np.load(out / "trajectory.npz")["time"]) == steps
    assert sum(phase["steps"] for phase in summary["saturation"].values()) == steps
    assert all(link["setpoints"] == steps - 1 for link in links.values())  # none at the final step
    # The wall time is the loop's: its vehicle time at the emulators' speedup.
    assert control["vehicle_seconds_per_wall_second"] == pytest.approx(float(SPEEDUP), rel=0.02)
    assert summary["wall_seconds"] == pytest.approx(control["vehicle_seconds"] / float(SPEEDUP), rel=0.05)
    assert control["vehicle_seconds"] >= summary["t_final"] - 0.1 and control["started_at"] > 0
    # The loop's work: every step counted, no period's more than the largest, and all of it
    # within the wall time the loop took (the rest it slept).
    assert control["steps"] == steps
    assert 0 < control["busy_ms_per_period"] <= control["max_busy_ms"]
    assert control["busy_ms_per_period"] * steps / 1000.0 < summary["wall_seconds"]
    # Its thread's CPU time in that work: some, never more than the wall time it spanned
    # (one thread; the clocks' own resolutions aside).
    assert 0 < control["cpu_ms_per_period"] <= 1.05 * control["busy_ms_per_period"] + 0.05
    times = summary["phase_times"]
    assert 0 < times["detected"] < times["gathered"] < times["net_closed"] < times["herded"] == summary["t_final"]
    # The defence's plan: a gathering center at the distance from P it was chosen for, the
    # swarm's expected path ending at P, a route per defender.
    center = summary["gathering_center"]
    assert math.hypot(*center) == pytest.approx(summary["gathering"]["distance_from_p"])
    assert summary["gathering"]["found"] and math.hypot(*center) > 100.0
    assert len(summary["expected_path"]) >= 2 and summary["expected_path"][-1] == [0.0, 0.0]
    assert len(summary["defender_routes"]) == 4 and sorted(summary["roles"]) == [0, 1, 2, 3]
    scenario = sn.load_scenario(COPTER)
    derived = sn.derive(scenario)
    assert summary["derived"] == pytest.approx(derived.as_dict()) and summary["derived"]["n_d_min"] == 4
    # The bundled scenario keeps the 10 % margin below the emulators' WPNAV_ACCEL: no warning of it.
    assumptions = list(sn.broken_assumptions(scenario, derived))
    assert summary["warnings"][:len(assumptions)] == assumptions
    assert all(w.startswith(FELL_BEHIND) for w in summary["warnings"][len(assumptions):])
    assert summary["scenario"] == COPTER
    assert sorted(summary["telemetry_max_age"]) == sorted(links) == [f"defender {k}" for k in range(4)]


def decode(tlog):
    """Everything in a tlog: per (type, source system) the decoded messages, in order."""
    log = mavutil.mavlink_connection(str(tlog), dialect="ardupilotmega")
    found = {}
    try:
        while (msg := log.recv_match()) is not None:
            found.setdefault((msg.get_type(), msg.get_srcSystem()), []).append(msg)
    finally:
        log.close()
    return found


def collapsed(items):
    """Consecutive repeats as one (a command resent, or refused and asked again)."""
    return [x for k, x in enumerate(items) if k == 0 or x != items[k - 1]]


def check_traffic(found, summary):
    """The tlog decodes to the messages of one mission, in the counts the summary implies."""
    assert {src for _, src in found} == {1, 2, 3, 4, 255}
    assert {kind for kind, src in found if src == 255} == {"HEARTBEAT", "COMMAND_LONG", "PARAM_REQUEST_READ",
                                                             "SET_POSITION_TARGET_LOCAL_NED"}
    control, steps = summary["control"], summary["steps"]
    for sysid in (1, 2, 3, 4):
        kinds = {kind for kind, src in found if src == sysid}
        assert {"HEARTBEAT", "GLOBAL_POSITION_INT", "COMMAND_ACK", "PARAM_VALUE"} <= kinds <= \
            {"HEARTBEAT", "GLOBAL_POSITION_INT", "COMMAND_ACK", "PARAM_VALUE", "STATUSTEXT"}  # (arming refused)
        sent = [m for m in found[("SET_POSITION_TARGET_LOCAL_NED", 255)] if m.target_system == sysid]
        assert len(sent) == steps and (sent[-1].vx, sent[-1].vy, sent[-1].vz) == (0.0, 0.0, 0.0)  # and the safe stop's
        commands = [(m.command, m.param1 if m.command != mavlink.MAV_CMD_DO_SET_MODE else m.param2)
                    for m in found[("COMMAND_LONG", 255)] if m.target_system == sysid]
        assert collapsed(commands) == [(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 33), (mavlink.MAV_CMD_DO_SET_MODE, 4),
                                       (mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1), (mavlink.MAV_CMD_NAV_TAKEOFF, 0),
                                       (mavlink.MAV_CMD_DO_SET_MODE, 5)]  # GUIDED, ..., LOITER
        acks = collapsed([(m.command, m.result) for m in found[("COMMAND_ACK", sysid)]])
        assert [a for a in acks if a[1] == 0] == [(511, 0), (176, 0), (400, 0), (22, 0)]
        params = {m.param_id: m.param_value for m in found[("PARAM_VALUE", sysid)]}
        assert params == {"WPNAV_SPEED": 1000.0, "WPNAV_ACCEL": 250.0, "PSC_JERK_XY": 5.0}
        # GLOBAL_POSITION_INT at the 20 Hz asked, over the mission (in the vehicle's own time).
        stamps = np.array([m.time_boot_ms for m in found[("GLOBAL_POSITION_INT", sysid)]]) / 1000.0
        assert len(stamps) >= summary["links"][f"defender {sysid - 1}"]["fixes"]
        window = stamps[stamps >= stamps[-1] - control["vehicle_seconds"]]
        assert len(window) >= 0.95 * 20.0 * control["vehicle_seconds"]
        heartbeats = found[("HEARTBEAT", sysid)]
        assert len(heartbeats) >= 0.95 * (control["started_at"] + control["vehicle_seconds"])  # 1 Hz
        assert heartbeats[-1].custom_mode == 4 and heartbeats[-1].base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED


def check_tracks(found, records):
    """Each vehicle took the setpoints the tlog says were sent to it, and flew them: its
    reported velocity follows the one it was given half a second of its time before (the
    GUIDED response's delay and rise) within 0.2 m/s RMS and 1 m/s at every fix (measured:
    0.08-0.10 and 0.61-0.62 m/s); and it ended in the safe area."""
    from stringnet.bridge import frames

    s_area = sn.load_scenario(COPTER).safe_area
    for k, record in enumerate(records):
        taken = [r for r in map(json.loads, record.read_text().splitlines()) if r["type"] == "SET_POSITION_TARGET_LOCAL_NED"]
        sent = [m for m in found[("SET_POSITION_TARGET_LOCAL_NED", 255)] if m.target_system == k + 1]
        assert [r["v"] for r in taken] == [[m.vx, m.vy, m.vz] for m in sent]
        t_set = np.array([r["t"] for r in taken])
        v_set = np.array([r["v"][:2] for r in taken])
        fixes = found[("GLOBAL_POSITION_INT", k + 1)]
        t_fix = np.array([m.time_boot_ms for m in fixes]) / 1000.0
        v_fix = np.array([(m.vx, m.vy) for m in fixes]) / 100.0
        flying = (t_fix >= t_set[0] + 0.5) & (t_fix <= t_set[-1])
        given = v_set[np.searchsorted(t_set, t_fix[flying] - 0.5, side="right") - 1]
        error = np.linalg.norm(v_fix[flying] - given, axis=1)
        assert flying.sum() > 1000 and np.sqrt(np.mean(error ** 2)) < 0.2 and error.max() < 1.0, (k, error.max())
        assert np.linalg.norm(v_set, axis=1).max() > 3.0  # they flew (the defenders' top speed is 5 m/s)
        last = fixes[-1]
        east, north, _ = frames.geodetic_to_enu(last.lat * 1e-7, last.lon * 1e-7, 0.0, (42.2936, -83.7166, 0.0))
        assert math.hypot(east - s_area.center[0], north - s_area.center[1]) < s_area.radius


def test_sim_mission_is_herded_over_mavlink_with_a_tlog(tmp_path):
    records = [tmp_path / f"vehicle{k}.jsonl" for k in range(4)]
    out_dir, tlog = tmp_path / "o", tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd(*emulators(*(f"--record {r}" for r in records)), "--out", str(out_dir),
                                    "--tlog", str(tlog)), timeout=400)
    assert code == 0, out + err
    summary = json.loads((out_dir / "summary.json").read_text())
    assert (summary["outcome"], summary["reason"]) == ("herded", HERDED)
    assert max(summary["max_ratios"].values()) < 1
    check_summary(summary, out_dir)
    for name in ("trajectory.npz", "paths.png", "metrics.png"):
        assert (out_dir / name).stat().st_size > 0
    assert out.splitlines()[-1] == (f"wrote summary.json, trajectory.npz, paths.png, metrics.png to {out_dir}; "
                                    f"all MAVLink traffic to {tlog}")
    assert "phase gathering" in out and "phase herding" in out
    found = decode(tlog)
    check_traffic(found, summary)
    check_tracks(found, records)
    # pymavlink's own tool, run by this interpreter: the README's test command never puts
    # .venv/bin (where pip puts mavlogdump.py) on PATH.
    dump = subprocess.run([sys.executable, "-m", "pymavlink.tools.mavlogdump", "--types",
                           "SET_POSITION_TARGET_LOCAL_NED", str(tlog)], capture_output=True, text=True)
    assert dump.returncode == 0 and dump.stdout.count("SET_POSITION_TARGET_LOCAL_NED") == 4 * summary["steps"]


def test_defenders_within_r_hat_of_each_other_are_a_collision_and_a_safe_stop(tmp_path):
    # Two vehicles 1 m apart (R_hat 2 m): the first measured state ends the run as a collision,
    # never a traceback, and every vehicle gets the safe stop.
    text = Path(COPTER).read_text()
    starts = "positions = [[10.0, -25.0], [20.0, -10.0], [20.0, 10.0], [10.0, 25.0]]"
    assert starts in text
    scenario = tmp_path / "touching.toml"
    scenario.write_text(text.replace(starts, starts.replace("[20.0, -10.0]", "[10.0, -24.0]")))
    code, out, err = run([sys.executable, "-m", "stringnet", "bridge", str(scenario), *TIMEOUT, *emulators(),
                          "--out", str(tmp_path / "o")])
    assert code == 0 and "Traceback" not in err, out + err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "collision" and summary["reason"] == "defenders 0 and 1 at the start"
    assert summary["steps"] == 1 and run_summary_keys() <= set(summary)
    assert "safe stop: zero velocity sent" in out


def test_twenty_percent_packet_loss_on_every_link(tmp_path):
    """20 % of the packets lost each way on every link, through SITL's 43 s warm-up (about 30
    refused arming attempts per vehicle) and the mission: no failsafe fires and the defence
    herds. The emulators drop packets from seeded streams, one each way (their system ids:
    the same packets of each direction every run), and the bridge sends each command as
    often as the loss it counts on the vehicle's sequence numbers asks: 14 times at 20 %, so
    that all fail with a chance under 1e-6 (it gave up after 6 before: 1 command in 450,
    about one run in four). The loss alone keeps the telemetry far inside the default 1 s
    staleness limit: in each vehicle's own time its fixes never went missing for 0.5 s (10
    in a row lost: 1e-7 a fix). The limit is TIMEOUT's, as in the other mission tests: one
    emulator starved for 260 ms of wall time once made a vehicle 1.3 s stale at the default."""
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd("--out", str(tmp_path / "o"), "--tlog", str(tlog),
                                    *emulators(*["--loss 0.2"] * 4, warmup=43)), timeout=400)
    assert code == 0, out + err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert (summary["outcome"], summary["reason"]) == ("herded", HERDED) and "abort" not in out
    ages = summary["telemetry_max_age"]
    assert sorted(ages) == [f"defender {k}" for k in range(4)] and all(0 < a < 3 for a in ages.values())
    for name, link in summary["links"].items():  # the loss the bridge measured is the one asked for
        assert link["received"] > 5000 and link["lost"] / (link["lost"] + link["received"]) == \
            pytest.approx(0.2, abs=0.02), (name, link)
    found = decode(tlog)
    span = summary["control"]["vehicle_seconds"]
    for sysid in (1, 2, 3, 4):
        stamps = np.array([m.time_boot_ms for m in found[("GLOBAL_POSITION_INT", sysid)]]) / 1000.0
        flown = stamps[stamps >= stamps[-1] - span]  # the mission, in the vehicle's time
        assert len(flown) / (20.0 * span) == pytest.approx(0.8, abs=0.03)  # 20 Hz asked, a fifth lost
        assert np.diff(flown).max() < 0.5, (sysid, np.diff(flown).max())


def test_stale_telemetry_aborts_with_a_safe_stop(tmp_path):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd(*emulators("", "", f"--silent-at {MISSION_START + 26:g}"), "--tlog", str(tlog),
                                    "--out", str(tmp_path / "o")))
    assert code == 3, out + err
    assert "defender 2" in out and "telemetry" in out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "aborted" and summary["reason"].startswith("defender 2 (udpout:127.0.0.1:")
    assert "): telemetry " in summary["reason"] and summary["reason"].endswith(" s old")
    # The summary of the loop flown until then, as `stringnet run` writes it.
    assert run_summary_keys() <= set(summary) and summary["steps"] > 200
    assert summary["t_final"] == pytest.approx(summary["steps"] / 10.0) and summary["phase_times"]["detected"] == pytest.approx(10.5, abs=0.25)
    check_safe_stop(tlog, lost_sysid=3)


def test_a_pilot_taking_over_aborts_with_a_safe_stop(tmp_path):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd(*emulators(f"--mode-at {MISSION_START + 26:g}:LOITER"), "--tlog", str(tlog),
                                    "--final-action", "brake"))
    assert code == 3, out + err
    assert "left GUIDED for LOITER" in out
    check_safe_stop(tlog, lost_sysid=1, final_mode=17)


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_and_sigterm_stop_safely(tmp_path, sig, status):
    tlog = tmp_path / "t.tlog"
    # A test run started in the background ignores SIGINT, and so would the bridge: restore it.
    proc = subprocess.Popen(bridge_cmd(*emulators(), "--tlog", str(tlog)), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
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


def fail_the_400th_setpoint(monkeypatch, runner) -> None:
    """An exception inside the control loop, 400 setpoints in (the vehicles armed and flying)."""
    calls = {"n": 0}
    real = runner.setpoints.lead_setpoint

    def failing(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 400:
            raise RuntimeError("injected failure")
        return real(*args, **kwargs)

    monkeypatch.setattr(runner.setpoints, "lead_setpoint", failing)


def test_an_exception_in_the_loop_stops_safely_then_shows_the_traceback(tmp_path, monkeypatch, capsys):
    from stringnet.bridge import runner

    fail_the_400th_setpoint(monkeypatch, runner)
    tlog = tmp_path / "t.tlog"
    cfg = runner.BridgeConfig(scenario=Path(COPTER), defenders=[], sim=True, speedup=float(SPEEDUP), tlog=tlog,
                              telemetry_timeout=3.0, sim_faults=[f"--warmup {WARMUP:g}"] * 4)
    assert runner.run_bridge(cfg) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and "injected failure" in err
    check_safe_stop(tlog)


def test_signals_during_the_safe_stop_do_not_cut_it_short(tmp_path, monkeypatch, capsys):
    """A SIGTERM as the stop begins and a Ctrl-C while the outputs are written (a supervisor
    repeating its request, an impatient operator): both said, the stop, the outputs and the
    first cause's exit status go on, and the handlers are given back."""
    from stringnet.bridge import runner

    fail_the_400th_setpoint(monkeypatch, runner)

    def signalled(method, signum):
        def wrapped(self, *args):
            os.kill(os.getpid(), signum)
            return method(self, *args)
        return wrapped

    monkeypatch.setattr(runner.Bridge, "safe_stop", signalled(runner.Bridge.safe_stop, signal.SIGTERM))
    monkeypatch.setattr(runner.Bridge, "write_outputs", signalled(runner.Bridge.write_outputs, signal.SIGINT))
    handlers = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    tlog, out = tmp_path / "t.tlog", tmp_path / "o"
    cfg = runner.BridgeConfig(scenario=Path(COPTER), defenders=[], sim=True, speedup=float(SPEEDUP), tlog=tlog, out=out,
                              telemetry_timeout=3.0, sim_faults=[f"--warmup {WARMUP:g}"] * 4)
    assert runner.run_bridge(cfg) == 1
    said = capsys.readouterr().out
    assert "SIGTERM during the safe stop: the stop goes on" in said and "SIGINT during the safe stop" in said, said
    assert json.loads((out / "summary.json").read_text())["reason"] == "exception: RuntimeError: injected failure"
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == handlers
    check_safe_stop(tlog)


def key_file(tmp_path, text="correct horse battery staple"):
    path = tmp_path / "key"
    path.write_text(text)
    return path


def test_signing_both_ways_and_an_unsigned_third_party_is_ignored(tmp_path):
    key = key_file(tmp_path)
    code, out, err = run(bridge_cmd(*emulators(), "--signing-key", str(key), "--out", str(tmp_path / "o")), timeout=400)
    assert code == 0, out + err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert (summary["outcome"], summary["reason"]) == ("herded", HERDED)

    from stringnet.bridge.link import Link, read_signing_key

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    vehicle = subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen", f"udpin:127.0.0.1:{port}",
                                "--sysid", "7", "--home", "42.0,-83.0,0", "--speedup", "20", "--signing-key", str(key),
                                "--parent", str(os.getpid())],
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
                                           f"{lat:.9f},{lon:.9f},0", "--speedup", SPEEDUP, "--warmup", f"{WARMUP:g}",
                                           "--parent", str(os.getpid())],
                                          stdout=subprocess.DEVNULL, start_new_session=True))
            urls.append(f"udpout:127.0.0.1:{port}")
        code, out, err = run([sys.executable, "-m", "stringnet", "bridge", scenario, *TIMEOUT, *emulators(),
                              "--attackers", ",".join(urls), "--out", str(tmp_path / "o")], timeout=400)
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(10)
    assert code == 0, out + err
    assert "attacker 2 (system 13) armed" in out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert (summary["outcome"], summary["reason"]) == ("herded", HERDED)
    assert summary["max_ratios"]["ao"] > 0  # they met the obstacle


def test_an_arm_deadline_that_passes_stops_safely_with_status_4(tmp_path):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd(*emulators(warmup=43), "--arm-deadline", "5", "--tlog", str(tlog),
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
                                           f"udpin:127.0.0.1:{port}", "--sysid", str(sysid), "--home", "42.0,-83.0,0",
                                           "--parent", str(os.getpid())],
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
    code, out, err = run(bridge_cmd(*emulators("", f"--reboot-at {MISSION_START + 36:g}"), "--tlog", str(tlog)))
    assert code == 3, out + err
    assert "defender 1" in out and "clock went backwards (a reboot)" in out
    check_safe_stop(tlog, lost_sysid=2)


@pytest.mark.parametrize("value, rule", [("nan", "WPNAV_ACCEL = nan: must be a finite number"),
                                         ("0", "WPNAV_ACCEL = 0: must be in [50, 500] cm/s^2")])
def test_an_invalid_wpnav_accel_at_preflight_exits_2_before_anything_arms(value, rule):
    code, out, err = run(bridge_cmd(*emulators(f"--param WPNAV_ACCEL={value}")), timeout=60)
    assert code == 2, out + err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "defender 0 (udpout:127.0.0.1:" in err and rule in err
    assert "armed" not in out


def test_a_vehicle_that_gives_less_than_the_scenario_needs_exits_2_before_anything_arms():
    code, out, err = run(bridge_cmd(*emulators("", "--param WPNAV_ACCEL=200")), timeout=60)
    assert code == 2, out + err
    assert err.count("\n") == 1 and "defender 1 (udpout:127.0.0.1:" in err
    assert "WPNAV_ACCEL gives 2 m/s^2, below the scenario's defenders.max_accel = 2.25 m/s^2" in err
    assert "armed" not in out


def test_a_thin_margin_is_a_warning():
    code, out, err = run(bridge_cmd(*emulators("--param WPNAV_ACCEL=240", warmup=43), "--arm-deadline", "1"), timeout=60)
    lines = [line for line in out.splitlines() if "a thin margin" in line]
    assert len(lines) == 1 and lines[0].startswith("warning: defender 0 (") and lines[0].endswith(THIN)


@pytest.mark.parametrize("value", ["nan", "0"])
def test_an_invalid_wpnav_accel_mid_flight_is_a_failsafe(tmp_path, value):
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd(*emulators("", f"--param-at {MISSION_START + 8:g}:WPNAV_ACCEL={value}"),
                                    "--tlog", str(tlog)))
    assert code == 3, out + err
    assert f"abort: defender 1 (udpout:127.0.0.1:" in out and f"PARAM_VALUE WPNAV_ACCEL = {value}" in out
    assert "mission: origin" in out and out.index("mission: origin") < out.index("abort:")  # it was flying
    check_safe_stop(tlog)


@pytest.mark.parametrize("param, short", [
    ("WPNAV_ACCEL=200", "WPNAV_ACCEL gives 2 m/s^2, below the scenario's defenders.max_accel = 2.25 m/s^2"),
    ("WPNAV_SPEED=20", "WPNAV_SPEED gives 0.2 m/s, below the scenario's defenders.max_accel / environment.drag "
                       "(the top speed) = 4.5 m/s"),
])
def test_a_parameter_in_flight_below_what_the_scenario_needs_is_a_failsafe(tmp_path, param, short):
    # In ArduPilot's documented range, so it was taken, and the mission flew on (exit 0).
    tlog = tmp_path / "t.tlog"
    code, out, err = run(bridge_cmd(*emulators("", "", f"--param-at {MISSION_START + 8:g}:{param}"), "--tlog", str(tlog)))
    assert code == 3, out + err
    assert f"abort: defender 2 (udpout:127.0.0.1:" in out and f"): {short} (PARAM_VALUE in flight)" in out
    assert out.index("mission: origin") < out.index("abort:")
    check_safe_stop(tlog)


def test_southern_coordinates_are_accepted_by_bridge_and_vehicle(tmp_path):
    # --origin with a minus sign: the emulators start around ArduPilot's default SITL home.
    code, out, err = run(bridge_cmd(*emulators(warmup=43), "--origin", "-35.363261,149.165230",
                                    "--arm-deadline", "1"), timeout=60)
    assert "expected one argument" not in err and code == 4, out + err  # past parsing, to the arming deadline
    assert "origin -35.3632610, 149.1652300" not in out  # (the mission never started)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    vehicle = subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen", f"udpin:127.0.0.1:{port}",
                                "--sysid", "9", "--home", "-35.36,149.16,584", "--speedup", "20", "--parent", str(os.getpid())],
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


def test_the_preflight_ends_within_its_wall_clock_bound():
    # Arming refused for 43 s of vehicle time (9 s of wall time at speedup 5): the 3 s
    # --preflight-timeout ends it first, naming the wait, exit 4, and every vehicle gets
    # the final action.
    code, out, err = run(bridge_cmd(*emulators(warmup=43), "--preflight-timeout", "3"), timeout=60)
    assert code == 4, out + err
    # The wait it names: the pause between arming attempts, or the arming command's ACK.
    (line,) = [x for x in out.splitlines() if x.startswith("abort: ")]
    assert line.startswith("abort: the pre-flight took more than --preflight-timeout 3 s of wall time: ")
    assert line.endswith(": arming") or line.endswith("no COMMAND_ACK for command 400 (arming)"), line
    # Only the timeout ends the pre-flight with exit 4: waited out, arming succeeds at about
    # 9 s of wall time and the mission flies. (A bound on the whole process's wall time
    # also counted Python's and the emulators' start-up, seconds on a loaded host.)
    assert "final action LOITER" in out


def test_a_vehicle_outside_the_scenarios_world_at_the_start_is_a_failsafe():
    # Defender 1's home 111 km north of its place (a later --home wins): far outside the
    # copter scenario's world, its farthest point plus 1 km. No step is flown.
    code, out, err = run(bridge_cmd(*emulators("", "--home 43.2936,-83.7166,0")), timeout=60)
    assert code == 3, out + err
    assert "abort: defender 1 (udpout:127.0.0.1:" in out and "m from the scenario's origin at the start, beyond its " \
        "world (1490 m)" in out
    assert "mission: origin" not in out and "final action LOITER" in out
