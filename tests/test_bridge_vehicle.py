"""The vehicle emulator against the ArduCopter behaviours it must reproduce."""

import math
import socket
import threading
import time

import numpy as np
import pytest
from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from stringnet.bridge import frames, setpoints
from stringnet.bridge.vehicle import BRAKE, GUIDED, LAND, LOITER, RTL, Copter, serve

HOME = (42.2936, -83.7166, 260.0)


def run_for(copter, seconds, dt=0.01):
    for _ in range(int(round(seconds / dt))):
        copter.step(dt)


def airborne(alt=10.0, response="arducopter"):
    c = Copter(1, HOME, response=response)
    run_for(c, 44.0)
    assert c.set_mode(GUIDED) and c.arm(True)[0] and c.takeoff(alt)
    run_for(c, 12.0)
    return c


def test_arming_is_refused_during_the_warm_up():
    c = Copter(1, HOME)
    run_for(c, 30.0)
    ok, text = c.arm(True)
    assert not ok and "Need Position Estimate" in text
    run_for(c, 14.0)
    assert c.arm(True)[0] and c.armed


def test_an_armed_copter_that_does_not_take_off_disarms_after_ten_seconds():
    c = Copter(1, HOME)
    run_for(c, 44.0)
    c.set_mode(GUIDED)
    c.arm(True)
    run_for(c, 9.5)
    assert c.armed
    run_for(c, 1.0)
    assert not c.armed


def test_takeoff_climbs_to_the_altitude_and_holds():
    c = airborne(5.0)
    assert c.altitude == pytest.approx(5.0, abs=0.1) and abs(c.vel[2]) < 0.05
    run_for(c, 5.0)
    assert c.altitude <= 5.0 + 1e-9  # no overshoot


def test_the_first_order_option_has_a_lag_and_an_acceleration_limit():
    c = airborne(response="first-order")
    c.velocity_command(mavlink.MAV_FRAME_LOCAL_NED, setpoints.VELOCITY_TYPE_MASK, np.array([2.0, 1.0, 0.0]))
    speeds = []
    for _ in range(250):
        c.step(0.01)
        speeds.append(np.linalg.norm(c.vel[:2]))
        c.setpoint_at = c.t  # a fresh setpoint every step
    assert np.max(np.diff(speeds)) <= 2.5 * 0.01 + 1e-9  # WPNAV_ACCEL
    np.testing.assert_allclose(c.vel[:2], [2.0, 1.0], atol=0.02)  # the facts: (2.00, 1.01) after 2.5 s


def test_a_guided_step_responds_as_the_sitl_measurements():
    # ARDUCOPTER_FACTS.md: a 2 m/s step reaches 10 % at 0.40 s, 63 % at 0.88 s, 90 % at
    # 1.42 s, with a peak acceleration of 2.5 m/s^2; nothing moves for the first 0.2 s.
    c = airborne()
    c.velocity_command(mavlink.MAV_FRAME_LOCAL_NED, setpoints.VELOCITY_TYPE_MASK, np.array([2.0, 0.0, 0.0]))
    t0, dt, speeds = c.t, 0.01, []
    for _ in range(300):
        c.step(dt)
        speeds.append(c.vel[0])
    speeds = np.array(speeds)
    times = (np.arange(len(speeds)) + 1) * dt

    def reached(fraction):
        return times[np.argmax(speeds >= fraction * 2.0)]

    assert abs(speeds[int(0.15 / dt)]) < 0.03
    for fraction, measured in ((0.1, 0.40), (0.63, 0.88), (0.9, 1.42)):
        assert abs(reached(fraction) - measured) < 0.15, (fraction, reached(fraction))  # 90 %: 1.55 s here
    assert 2.3 < np.max(np.diff(speeds)) / dt < 2.9
    assert speeds.max() < 2.0 * 1.03  # a small overshoot at most


def test_setpoints_are_ignored_outside_guided_and_stop_after_guid_timeout():
    c = airborne()
    c.set_mode(LOITER)
    c.velocity_command(mavlink.MAV_FRAME_LOCAL_NED, setpoints.VELOCITY_TYPE_MASK, np.array([3.0, 0.0, 0.0]))
    run_for(c, 2.0)
    assert np.linalg.norm(c.vel[:2]) < 1e-9
    c.set_mode(GUIDED)
    c.velocity_command(mavlink.MAV_FRAME_LOCAL_NED, setpoints.VELOCITY_TYPE_MASK, np.array([3.0, 0.0, 0.0]))
    run_for(c, 2.9)
    assert c.vel[0] > 2.5
    run_for(c, 3.0)  # no new setpoint for more than GUID_TIMEOUT
    assert abs(c.vel[0]) < 0.05


def test_a_bad_frame_or_force_bit_holds():
    for frame, mask in [(mavlink.MAV_FRAME_GLOBAL, setpoints.VELOCITY_TYPE_MASK),
                        (mavlink.MAV_FRAME_LOCAL_NED, mavlink.POSITION_TARGET_TYPEMASK_FORCE_SET)]:
        c = airborne()
        c.velocity_command(mavlink.MAV_FRAME_LOCAL_NED, setpoints.VELOCITY_TYPE_MASK, np.array([3.0, 0.0, 0.0]))
        run_for(c, 2.0)
        c.velocity_command(frame, mask, np.array([3.0, 0.0, 0.0]))
        c.setpoint_at = c.t
        run_for(c, 4.0)  # ArduCopter's brake from 3 m/s: a jerk-limited ramp, then the drag's tail
        assert abs(c.vel[0]) < 0.05 and c.hold


def test_land_and_rtl_come_down_and_disarm():
    c = airborne(5.0)
    c.set_mode(LAND)
    run_for(c, 15.0)
    assert c.on_ground and not c.armed
    c = airborne(5.0)
    c.velocity_command(mavlink.MAV_FRAME_LOCAL_NED, setpoints.VELOCITY_TYPE_MASK, np.array([0.0, 4.0, 0.0]))
    run_for(c, 2.5)
    c.set_mode(RTL)
    run_for(c, 60.0)
    assert c.on_ground and not c.armed and np.linalg.norm(c.pos[:2]) < 1.0
    assert c.set_mode(BRAKE) and not c.set_mode(99)


def test_positions_are_relative_to_the_own_home():
    c = airborne(5.0)
    c.pos = np.array([30.0, -40.0, -5.0])  # NED
    lat, lon, h = c.global_position()
    np.testing.assert_allclose(frames.geodetic_to_enu(lat, lon, h, HOME), [-40.0, 30.0, 5.0], atol=1e-6)


def test_latency_delays_what_the_vehicle_sends():
    port = free_port()
    vehicle = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=4, dialect="ardupilotmega")
    stop = threading.Event()
    thread = threading.Thread(target=serve, args=(vehicle, Copter(4, HOME)),
                              kwargs={"speedup": 10.0, "latency": 5.0, "stop": stop.is_set}, daemon=True)
    thread.start()
    gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, dialect="ardupilotmega")
    try:
        gcs.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        start = time.monotonic()
        pos = gcs.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=5)
        assert pos is not None and time.monotonic() - start > 0.3  # 5 s of vehicle time at speedup 10
        assert pos.time_boot_ms <= 1000  # stamped when sent by the vehicle, delivered 5 s later
    finally:
        stop.set()
        thread.join(5)
        gcs.close()
        vehicle.close()


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_mavlink_sequence_of_the_facts_over_loopback():
    port = free_port()
    vehicle = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=3, dialect="ardupilotmega")
    copter = Copter(3, HOME)
    stop = threading.Event()
    thread = threading.Thread(target=serve, args=(vehicle, copter), kwargs={"speedup": 20.0, "stop": stop.is_set},
                              daemon=True)
    thread.start()
    gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, source_component=190,
                                     dialect="ardupilotmega")
    try:
        gcs.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        hb = gcs.recv_match(type="HEARTBEAT", blocking=True, timeout=5)
        assert hb is not None and hb.get_srcSystem() == 3
        assert gcs.WIRE_PROTOCOL_VERSION == "2.0"

        def command(cmd, *params):
            gcs.mav.command_long_send(3, 1, cmd, 0, *params, *([0.0] * (7 - len(params))))
            ack = gcs.recv_match(type="COMMAND_ACK", blocking=True, timeout=5)
            assert ack is not None and ack.command == cmd
            return ack.result

        assert command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 33, 50000) == mavlink.MAV_RESULT_ACCEPTED
        assert command(mavlink.MAV_CMD_DO_SET_MODE, 1, GUIDED) == mavlink.MAV_RESULT_ACCEPTED
        assert command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) != mavlink.MAV_RESULT_ACCEPTED  # warm-up
        deadline = time.monotonic() + 10
        while command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) != mavlink.MAV_RESULT_ACCEPTED:
            assert time.monotonic() < deadline
            time.sleep(0.05)
        assert command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 5.0) == mavlink.MAV_RESULT_ACCEPTED
        gcs.mav.param_request_read_send(3, 1, b"WPNAV_SPEED", -1)
        param = gcs.recv_match(type="PARAM_VALUE", blocking=True, timeout=5)
        assert param is not None and param.param_value == 1000.0
        time.sleep(0.6)  # 12 s of vehicle time: at altitude
        for _ in range(40):  # 0.4 s of wall time, 8 s of vehicle time, a setpoint every 0.2 s
            gcs.mav.send(setpoints.set_position_target(gcs.mav, 0, 3, np.array([2.0, 1.0, 0.0])))
            time.sleep(0.01)
        while gcs.recv_match(blocking=False) is not None:  # drop what is queued
            pass
        pos = gcs.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=5)
        assert pos is not None and pos.relative_alt > 4000 and pos.vx > 100  # cm/s north
        assert command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 32, 100000) == mavlink.MAV_RESULT_ACCEPTED
        local = gcs.recv_match(type="LOCAL_POSITION_NED", blocking=True, timeout=5)
        assert local is not None and local.z < -4.0 and local.vx > 1.0  # NED from its own home
        lat, lon = pos.lat * 1e-7, pos.lon * 1e-7
        enu = frames.geodetic_to_enu(lat, lon, HOME[2], HOME)
        assert abs(enu[1] - local.x) < 3.0 and abs(enu[0] - local.y) < 3.0  # the same place, some ms apart
    finally:
        stop.set()
        thread.join(5)
        gcs.close()
        vehicle.close()


def test_bad_command_parameters_are_denied_and_the_vehicle_flies_on():
    """NaN or infinite parameters once killed the emulator (int(nan), OverflowError); ArduPilot
    answers such commands with a COMMAND_ACK and keeps flying."""
    port = free_port()
    vehicle = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=5, dialect="ardupilotmega")
    stop = threading.Event()
    thread = threading.Thread(target=serve, args=(vehicle, Copter(5, HOME)), kwargs={"speedup": 20.0, "stop": stop.is_set},
                              daemon=True)
    thread.start()
    gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, dialect="ardupilotmega")
    try:
        gcs.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        assert gcs.recv_match(type="HEARTBEAT", blocking=True, timeout=5) is not None

        def command(cmd, *params):
            gcs.mav.command_long_send(5, 1, cmd, 0, *params, *([0.0] * (7 - len(params))))
            ack = gcs.recv_match(type="COMMAND_ACK", blocking=True, timeout=5)
            assert ack is not None and ack.command == cmd
            return ack.result

        nan, inf = math.nan, math.inf
        for cmd, params in [(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (nan, 100000)),
                            (mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (33, nan)),
                            (mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (inf, 100000)),
                            (mavlink.MAV_CMD_DO_SET_MODE, (nan, GUIDED)),
                            (mavlink.MAV_CMD_DO_SET_MODE, (1, inf)),
                            (mavlink.MAV_CMD_DO_SET_MODE, (1, 4.5)),
                            (mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (nan,)),
                            (mavlink.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, 0, 0, 0, nan))]:
            assert command(cmd, *params) == mavlink.MAV_RESULT_DENIED, (cmd, params)
        # Still there, and still obeying good commands.
        assert command(mavlink.MAV_CMD_DO_SET_MODE, 1, GUIDED) == mavlink.MAV_RESULT_ACCEPTED
        while gcs.recv_match(blocking=False) is not None:
            pass
        hb = gcs.recv_match(type="HEARTBEAT", blocking=True, timeout=5)
        assert hb is not None and hb.custom_mode == GUIDED and thread.is_alive()
    finally:
        stop.set()
        thread.join(5)
        gcs.close()
        vehicle.close()


def test_the_narrator_says_each_state_change_once_with_the_vehicle_time():
    from stringnet.bridge.vehicle import Narrator

    lines = []
    c = Copter(1, HOME, warmup=1.0)
    narrator = Narrator(lines.append)
    narrator.reset(c)

    def fly(seconds, dt=0.05):
        for _ in range(int(round(seconds / dt))):
            c.step(dt)
            narrator.copter(c)

    fly(2.0)
    assert lines == []  # nothing changed
    c.set_mode(GUIDED)
    c.arm(True)
    narrator.copter(c)
    c.takeoff(5.0)
    fly(15.0)
    c.set_mode(LAND)
    narrator.copter(c)
    fly(15.0)
    assert [line.split(": ", 1)[1] for line in lines] == [
        "mode GUIDED", "armed", "reached the takeoff altitude: 4.8 m of 5 m", "mode LAND", "landed", "disarmed"]
    times = [float(line.split()[2]) for line in lines]
    assert times[:2] == [2.0, 2.0] and times == sorted(times) and lines[0] == "t =    2.00 s: mode GUIDED"


def read_lines(stream, into):
    for line in stream:
        into.put(line.rstrip("\n"))


def test_stringnet_vehicle_says_what_it_listens_on_then_each_state_change():
    import os
    import queue
    import subprocess
    import sys

    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "stringnet", "vehicle", "--listen", f"udpin:127.0.0.1:{port}",
                             "--sysid", "7", "--home", "42.2936,-83.7166,260", "--speedup", "20", "--warmup", "0",
                             "--parent", str(os.getpid())],
                            stdout=subprocess.PIPE, text=True, start_new_session=True)
    lines: queue.Queue = queue.Queue()
    reader = threading.Thread(target=read_lines, args=(proc.stdout, lines), daemon=True)
    reader.start()
    gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, dialect="ardupilotmega")
    try:
        first = lines.get(timeout=30)  # said once it listens
        assert first == (f"stringnet vehicle: system 7 listening on udpin:127.0.0.1:{port}, home 42.2936000,-83.7166000,"
                         "260, speedup 20")
        said = []
        deadline = time.monotonic() + 20
        while not any(line.endswith(": mode GUIDED") for line in said) and time.monotonic() < deadline:
            gcs.mav.command_long_send(7, 1, mavlink.MAV_CMD_DO_SET_MODE, 0, 1, GUIDED, 0, 0, 0, 0, 0)
            time.sleep(0.05)
            while not lines.empty():
                said.append(lines.get())
        assert [line.split(": ", 1)[1] for line in said] == ["link: first message, from system 255", "mode GUIDED"]
        t_heard, t_mode = (float(line.split("t = ")[1].split()[0]) for line in said)
        assert said[0].startswith("system 7, t = ") and 0 <= t_heard <= t_mode  # printed to 0.1 s: the first message may come at 0.0
    finally:
        gcs.close()
        proc.terminate()
        proc.wait(10)
        reader.join(10)  # to the end of its output
        proc.stdout.close()
    rest = []
    while not lines.empty():
        rest.append(lines.get())
    assert rest[-1].startswith("system 7, t = ") and rest[-1].endswith(": stopped (SIGTERM)")


@pytest.mark.parametrize("lockstep, behind", [(False, 0.0), (True, 5.0)])
def test_a_starved_emulator_makes_up_the_time_it_missed_unless_lock_step(monkeypatch, lockstep, behind):
    """A process starved for 1 s of wall time at speedup 5: by default the emulator steps
    through the 5 s it missed (a real vehicle lives through them); with lockstep, as SITL,
    its clock stood still and stays that far behind the wall clock's."""
    import stringnet.bridge.vehicle as vehicle

    wall = [100.0]
    monkeypatch.setattr(vehicle.time, "monotonic", lambda: wall[0])
    monkeypatch.setattr(vehicle.time, "sleep", lambda s: wall.__setitem__(0, wall[0] + max(s, 1e-4)))

    class Silent:
        mav = mavlink.MAVLink(None)

        def recv_match(self, blocking=False):
            if abs(wall[0] - 101.0) < 0.004:  # starved once, 1 s into the run
                wall[0] += 1.0
            return None

        def write(self, packet):
            pass

    copter = Copter(5, HOME)
    serve(Silent(), copter, speedup=5.0, duration=15.0, stop=lambda: wall[0] > 103.0, lockstep=lockstep)
    assert copter.t == pytest.approx(5.0 * (wall[0] - 100.0) - behind, abs=0.3)


def test_an_emulator_whose_parent_is_killed_outright_stops(tmp_path):
    """--parent (what bridge --sim passes): a parent gone by SIGKILL, which can reap no child,
    leaves no emulator flying behind; the emulator says why it stopped."""
    import os
    import signal
    import subprocess
    import sys

    log = tmp_path / "vehicle.log"
    spawn = ("import os, subprocess, sys, time\n"
             f"cmd = [sys.executable, '-m', 'stringnet', 'vehicle', '--listen', 'udpin:127.0.0.1:{free_port()}',"
             " '--sysid', '3', '--home', '42.2936,-83.7166', '--parent', str(os.getpid())]\n"
             f"child = subprocess.Popen(cmd, stdout=open({str(log)!r}, 'w'))\n"
             "print(child.pid, flush=True)\n"
             "time.sleep(600)\n")
    parent = subprocess.Popen([sys.executable, "-c", spawn], stdout=subprocess.PIPE, text=True, start_new_session=True)
    try:
        child = int(parent.stdout.readline())
        deadline = time.monotonic() + 60
        while "listening on" not in (log.read_text() if log.exists() else "") and time.monotonic() < deadline:
            time.sleep(0.05)
        assert "listening on" in log.read_text()
        parent.kill()
        parent.wait(10)
        deadline = time.monotonic() + 30
        while "stopped" not in log.read_text() and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        parent.kill()
        parent.stdout.close()
    last = log.read_text().splitlines()[-1]
    assert last.startswith("system 3, t = ") and last.endswith(f": stopped (its parent, process {parent.pid}, is gone)")
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:  # gone, or a zombie that nobody in this container reaps
        try:
            with open(f"/proc/{child}/stat") as stat:
                state = stat.read().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            break
        if state == "Z":
            break
        time.sleep(0.05)
    else:
        os.kill(child, signal.SIGKILL)
        raise AssertionError(f"the emulator, process {child}, still runs after its parent's death")


def test_a_parent_that_is_not_the_parent_is_refused():
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "stringnet", "vehicle", "--listen", f"udpin:127.0.0.1:{free_port()}",
                           "--sysid", "3", "--home", "42.2936,-83.7166", "--parent", "1"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stderr.startswith("stringnet vehicle: bad argument: --parent 1: not this process's parent (that is ")
