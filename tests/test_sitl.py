"""Opt-in: fly 3 ArduCopter SITL instances at --speedup 10 (pytest -m sitl).

Runs only when STRINGNET_ARDUCOPTER names an `arducopter` binary
(STRINGNET_ARDUCOPTER_DEFAULTS may name its copter.parm). Everything runs inside a
private network namespace with only `lo` (`unshare -n`, as root): every SITL listener
binds 0.0.0.0, and nothing of this test may leave the machine.
"""

import os
import shutil
import subprocess
import sys
import textwrap

import pytest

import stringnet as sn

pytestmark = pytest.mark.sitl


def test_three_sitl_copters_are_flown_to_herded(tmp_path):
    binary = os.environ.get("STRINGNET_ARDUCOPTER")
    if not binary or not os.access(binary, os.X_OK):
        pytest.skip("set STRINGNET_ARDUCOPTER to an arducopter binary")
    if os.geteuid() != 0 or shutil.which("unshare") is None or shutil.which("ip") is None:
        pytest.skip("needs root, unshare and ip for a loopback-only network namespace")
    scenario = tmp_path / "copter3.toml"
    scenario.write_text(sn.bundled_scenario("copter").read_text().replace(
        "positions = [[10.0, -25.0], [20.0, -10.0], [20.0, 10.0], [10.0, 25.0]]",
        "positions = [[10.0, -25.0], [20.0, 0.0], [10.0, 25.0]]"))
    origin = (42.2936, -83.7166)
    from stringnet.bridge import frames

    homes, urls, starts = [], [], []
    defaults = os.environ.get("STRINGNET_ARDUCOPTER_DEFAULTS")
    for n, (x, y) in enumerate(sn.load_scenario(scenario).defender_positions):
        lat, lon, _ = frames.enu_to_geodetic([x, y, 0.0], (*origin, 0.0))
        work = tmp_path / f"sitl{n}"
        work.mkdir()
        port = 14550 + 10 * n
        cmd = [binary, "--model", "+", "--speedup", "10", "-I", str(n), "--sysid", str(n + 1),
               "--home", f"{lat:.8f},{lon:.8f},0,0", "-w", "--serial0", f"udpclient:127.0.0.1:{port}"]
        if defaults:
            cmd += ["--defaults", defaults]
        starts.append(f"(cd {work} && exec {' '.join(cmd)} > {work}/sitl.log 2>&1) &")
        urls.append(f"udpin:127.0.0.1:{port}")
    bridge = (f"{sys.executable} -m stringnet bridge {scenario} --defenders {','.join(urls)} "
              f"--origin {origin[0]},{origin[1]} --out {tmp_path / 'out'} --tlog {tmp_path / 'sitl.tlog'}")
    script = textwrap.dedent(f"""
        set -u
        ip link set lo up
        {chr(10).join(starts)}
        {bridge}
        status=$?
        kill $(jobs -p) 2>/dev/null
        wait
        exit $status
    """)
    proc = subprocess.run(["unshare", "-n", "bash", "-c", script], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "outcome: herded" in proc.stdout
