"""A disk that fills (issue 22, findings 1 and 12): a small tmpfs in a private mount
namespace (`unshare -m`, as root; skipped otherwise), filled from outside through
/proc/PID/root while the bridge flies. The tlog and the outputs stop with a warning naming
them; the vehicles still get the safe stop; nothing is left half-written."""

import os
import signal
import subprocess
import sys
import time

import pytest

from bridge_helpers import finish, read_until, taken

import stringnet as sn

COPTER = str(sn.bundled_scenario("copter"))
MOUNT = 'mount -t tmpfs -o size={size}k stringnet-test "$0" && exec "$@"'


def tmpfs_available():
    if os.geteuid() != 0:
        return False
    probe = subprocess.run(["unshare", "-m", "sh", "-c", MOUNT.format(size=16), "/mnt", "true"], capture_output=True)
    return probe.returncode == 0


pytestmark = pytest.mark.skipif(not tmpfs_available(), reason="needs root and unshare -m (a private tmpfs)")


def in_tmpfs(disk, size_kib, cmd, **kwargs):
    """`cmd` with a tmpfs of size_kib mounted at `disk`, seen by it (and its children) alone."""
    disk.mkdir(exist_ok=True)
    return subprocess.Popen(["unshare", "-m", "sh", "-c", MOUNT.format(size=size_kib), str(disk), *cmd], **kwargs)


def fill(pid, disk):
    """Fill the tmpfs that process `pid` sees at `disk`, from outside its namespace."""
    with open(f"/proc/{pid}/root{disk}/filler", "wb") as f:
        try:
            while True:
                f.write(b"\0" * 65536)
                f.flush()
        except OSError as exc:
            assert exc.errno == 28  # ENOSPC


def test_a_disk_that_fills_mid_mission_stops_the_tlog_and_the_outputs_never_the_safe_stop(tmp_path):
    disk = tmp_path / "disk"
    logs = [tmp_path / f"vehicle{k}.jsonl" for k in range(4)]  # on the real disk
    faults = [a for log in logs for a in ("--sim-fault", f"--warmup 2 --record {log}")]
    bridge = in_tmpfs(disk, 4096, [sys.executable, "-m", "stringnet", "bridge", COPTER, "--sim", "--speedup", "5",
                                   *faults, "--telemetry-timeout", "3", "--tlog", str(disk / "t.tlog"),
                                   "--out", str(disk / "o")],
                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out = []
        read_until(bridge, "mission: origin", out)
        time.sleep(0.5)
        fill(bridge.pid, disk)
        filled = time.monotonic()
        read_until(bridge, "warning: --tlog", out)  # the tlog fills with the next packets
        time.sleep(0.5)  # flying on without it
        bridge.send_signal(signal.SIGTERM)
        rest, err = bridge.communicate(timeout=60)
    finally:
        finish(bridge)
    out = "".join(out) + rest
    assert bridge.returncode == 143 and "Traceback" not in err, out + err
    assert f"warning: --tlog {disk / 't.tlog'}: no space left on device: nothing more is recorded there" in out
    assert f"warning: --out {disk / 'o'}: cannot write summary.json (No space left on device)" in out
    assert "safe stop: zero velocity sent, final action LOITER" in out
    assert "all MAVLink traffic to" not in out  # the tlog is not said to be whole
    for log in logs:  # every vehicle got the zero setpoint, then LOITER, after the disk filled
        done = taken(log)
        setpoints = [r for r in done if r["type"] == "SET_POSITION_TARGET_LOCAL_NED"]
        assert setpoints[-1]["v"] == [0.0, 0.0, 0.0] and setpoints[-1]["wall"] > filled
        modes = [r for r in done if r["type"] == "COMMAND_LONG" and r["command"] == 176]
        assert modes[-1]["params"][1] == 5 and modes[-1]["wall"] >= setpoints[-1]["wall"]


def test_run_on_a_full_disk_names_the_file_and_leaves_nothing_half_written(tmp_path):
    disk = tmp_path / "disk"
    script = f'{sys.executable} -m stringnet run --out "$1"; echo "status $?"; ls -A "$1"'
    run = in_tmpfs(disk, 32, ["sh", "-c", script, "sh", str(disk)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                   text=True)
    out, err = run.communicate(timeout=120)
    assert err == f"stringnet run: --out {disk}: cannot write summary.json (No space left on device)\n"
    assert out.splitlines()[-1] == "status 2"  # and `ls` found nothing: no summary.json, no temporary file
