"""Every option of `stringnet bridge` and `stringnet vehicle` is checked before anything
opens or arms (issue 22, findings 4, 11, 14 and 16): a value the mission cannot fly, an
address that cannot be bound, an output that cannot be written is one line on stderr
naming the option and the rule, and exit status 2; with --sim no emulator is started."""

import socket
from pathlib import Path

import pytest

import stringnet as sn
from stringnet.bridge.link import BridgeInputError
from stringnet.cli import main

COPTER = str(sn.bundled_scenario("copter"))
# With the emulators (speedup 5, a 2 s warm-up), so that an option let through would arm.
SIM = ["--sim", "--speedup", "5", *[a for _ in range(4) for a in ("--sim-fault", "--warmup 2")]]
UDP = ",".join(f"udpout:127.0.0.1:{p}" for p in (9, 10, 11, 12))
GUIDED_WHY = "(ArduCopter stops after GUID_TIMEOUT (3 s) without a setpoint, and fixes come at 20 Hz)"


@pytest.mark.parametrize("args, message", [
    (["--rate", "1e9"], f"--rate 1e+09: must be in [1, 50] Hz {GUIDED_WHY}"),
    (["--rate", "0.01"], f"--rate 0.01: must be in [1, 50] Hz {GUIDED_WHY}"),
    (["--altitude", "1e6"], "--altitude 1e+06: must be above 0 and at most 120 m (the climb is waited for 60 s of "
                            "vehicle time)"),
    (["--telemetry-timeout", "1e9"], "--telemetry-timeout 1e+09: must be above 0 and at most 10 s (older telemetry is "
                                     "no state to fly on)"),
    (["--arm-deadline", "1e9"], "--arm-deadline 1e+09: must be above 0 and at most 3600 s"),
    (["--preflight-timeout", "1e9"], "--preflight-timeout 1e+09: must be above 0 and at most 3600 s"),
    (["--heartbeat-timeout", "1e9"], "--heartbeat-timeout 1e+09: must be above 0 and at most 3600 s"),
    (["--velocity-lag", "1e300"], "--velocity-lag 1e+300: must be in [0, 5] s"),
    (["--tlog", "."], "--tlog .: is a directory (name a file)"),
    (["--out", "o" * 300], f"--out {'o' * 300}: cannot write there (File name too long)"),
])
def test_an_option_the_mission_cannot_fly_is_refused_before_any_emulator_starts(args, message, capsys, tmp_path,
                                                                                  monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["bridge", COPTER, *SIM, *args]) == 2
    out, err = capsys.readouterr()
    assert err == f"stringnet bridge: {message}\n" and out == ""


def test_a_scenario_the_control_rate_breaks_is_refused_naming_both(tmp_path, capsys):
    # rk4's stability limit for the drag: a period of 1 s is too long at C_d = 3.
    text = Path(COPTER).read_text()
    assert "drag = 0.5" in text
    scenario = tmp_path / "draggy.toml"
    scenario.write_text(text.replace("drag = 0.5", "drag = 3.0").replace("max_accel = 2.5", "max_accel = 15.0"))
    assert main(["bridge", str(scenario), *SIM, "--rate", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"stringnet bridge: --rate 1: {scenario} stepped every 1 s: simulation.dt = 1: must be "
                          "less than 2.7853 / environment.drag") and err.count("\n") == 1


@pytest.mark.parametrize("url, why", [("udpin:192.0.2.1:14550", "cannot listen there (cannot assign requested address)"),
                                      ("udpin:300.1.1.1:14550", "cannot listen there (name or service not known)")])
def test_an_address_that_cannot_be_bound_is_refused_naming_the_link(url, why, capsys):
    urls = ",".join([url, *UDP.split(",")[1:]])
    assert main(["bridge", COPTER, "--defenders", urls, "--heartbeat-timeout", "1"]) == 2
    out, err = capsys.readouterr()
    assert err == f"stringnet bridge: defender 0 ({url}): {why}\n" and "armed" not in out


@pytest.mark.parametrize("args, message", [
    (["--home", "1,2,1e300"], "--home '1,2,1e300': must be LAT,LON[,ALT] (degrees within +-90, +-180; metres within "
                              "+-10000)"),
    (["--mode-at", "x"], "--mode-at 'x': must be T:MODE with T a number of vehicle seconds >= 0"),
    (["--mode-at", "nan:LOITER"], "--mode-at 'nan:LOITER': must be T:MODE with T a number of vehicle seconds >= 0"),
    (["--mode-at", "5:FLY"], "--mode-at '5:FLY': MODE must be one of STABILIZE, GUIDED, LOITER, RTL, LAND, BRAKE"),
    (["--param-at", "x:WPNAV_ACCEL=100"], "--param-at 'x:WPNAV_ACCEL=100': must be T:NAME=VALUE with T a number of "
                                          "vehicle seconds >= 0"),
    (["--listen", "udpin:192.0.2.1:14550"], "--listen udpin:192.0.2.1:14550: cannot listen there (cannot assign "
                                            "requested address)"),
    (["--listen", "tcpin:300.1.1.1:5760"], "--listen tcpin:300.1.1.1:5760: cannot listen there (name or service not "
                                           "known)"),
])
def test_a_vehicle_option_it_cannot_use_names_the_option(args, message, capsys):
    base = {"--listen": "udpin:127.0.0.1:9", "--sysid": "3", "--home": "42,-83"}
    for k in range(0, len(args), 2):
        base[args[k]] = args[k + 1]
    extra = [a for k in range(0, len(args), 2) if args[k] not in ("--listen", "--home") for a in args[k:k + 2]]
    argv = ["vehicle", "--listen", base["--listen"], "--sysid", base["--sysid"], "--home", base["--home"], *extra]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert err == f"stringnet vehicle: bad argument: {message}\n", err


def test_an_emulator_port_is_free_below_the_ephemeral_range_and_not_one_already_given(monkeypatch):
    # The bridge's own links take ephemeral ports: an emulator's port is chosen below that
    # range (Linux's first ephemeral port here), bindable, never one already handed out.
    import random

    from stringnet.bridge.runner import emulator_port

    low = int(Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    taken: set[int] = set()
    for _ in range(20):
        port = emulator_port(taken)
        assert 10000 <= port < low and port not in taken
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.bind(("127.0.0.1", port))
        taken.add(port)
    # Every candidate taken or in use: one line saying so, not a loop without end.
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as held:
        held.bind(("127.0.0.1", 0))
        busy = held.getsockname()[1]
        monkeypatch.setattr(random, "randrange", lambda a, b: busy)
        with pytest.raises(BridgeInputError, match="no free loopback UDP port"):
            emulator_port(set())
