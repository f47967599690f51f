import subprocess
import sys

import pytest

from stringnet.cli import main


def test_bounds_prints_b_d_and_n_d_min(capsys):
    assert main(["bounds"]) == 0
    out = capsys.readouterr().out
    assert "b_d = 106.4125 m" in out
    assert 'the error dynamics\' worst case (tracking_bound = "peak", a scenario\'s default): b_d = 19.8039 m' in out
    assert "N_d^min = 6 for rho_ac = 54 m, rho_sn_max = 300 m" in out
    assert main(["bounds", "--b-d", "15", "--rho-sn-max", "120"]) == 0
    assert "N_d^min = 4" in capsys.readouterr().out


def test_bad_geometry_is_one_line_and_status_2():
    proc = subprocess.run([sys.executable, "-m", "stringnet", "bounds", "--rho-sn-max", "50"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0
    assert "rho_sn_max = 50: must be greater than rho_ac + 2 b_d" in proc.stderr


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bridge", "--sim", "--telemetry-timeout", "-1"], "argument --telemetry-timeout: must be a positive finite number, got -1"),
        (["bridge", "--sim", "--telemetry-timeout", "nan"], "argument --telemetry-timeout: must be a positive finite number, got nan"),
        (["bridge", "--sim", "--arm-deadline", "-1"], "argument --arm-deadline: must be a positive finite number, got -1"),
        (["bridge", "--sim", "--speedup", "0"], "argument --speedup: must be a speedup in (0, 1000], got 0"),
        (["bridge", "--sim", "--speedup", "-5"], "argument --speedup: must be a speedup in (0, 1000], got -5"),
        (["bridge", "--sim", "--speedup", "1e9"], "argument --speedup: must be a speedup in (0, 1000], got 1e9"),
        (["bridge", "--sim", "--speedup", "fast"], "argument --speedup: must be a speedup in (0, 1000], got 'fast'"),
        (["bridge", "--sim", "--origin", "nan,nan"], "argument --origin: must be LAT,LON in degrees with |LAT| <= 90 and |LON| <= 180, got 'nan,nan'"),
        (["bridge", "--sim", "--origin", "91,0"], "argument --origin: must be LAT,LON in degrees with |LAT| <= 90 and |LON| <= 180, got '91,0'"),
        (["bridge", "--sim", "--origin", "north"], "argument --origin: must be LAT,LON in degrees, got 'north'"),
        (["bridge", "--sim", "--heartbeat-timeout", "inf"], "argument --heartbeat-timeout: must be a positive finite number, got inf"),
        (["bridge", "--sim", "--velocity-lag", "-0.1"], "argument --velocity-lag: must be a finite number >= 0, got -0.1"),
        (["vehicle", "--listen", "udpin:127.0.0.1:1", "--sysid", "0", "--home", "1,2"], "argument --sysid: must be a MAVLink system id in 1..255, got 0"),
        (["vehicle", "--listen", "udpin:127.0.0.1:1", "--sysid", "1", "--home", "1,2", "--loss", "1"], "argument --loss: must be a fraction in [0, 1), got 1"),
        (["bench", "--sizes", "-5"], "argument --sizes: must be an integer in 1..1000000, got -5"),
        (["bench", "--campaign-runs", "-1"], "argument --campaign-runs: must be an integer >= 0, got -1"),
        (["bench", "--seconds", "0"], "argument --seconds: must be a positive finite number, got 0"),
        (["bench", "--bridge-vehicles", "0"], "argument --bridge-vehicles: must be an integer in 1..64, got 0"),
        (["sweep", "frontier", "--workers", "0"], "argument --workers: must be an integer >= 1, got 0"),
        (["sweep", "frontier", "--batch", "2.5"], "argument --batch: must be an integer >= 1, got '2.5'"),
    ],
)
def test_numeric_options_are_checked_when_parsed(argv, message, capsys):
    from stringnet.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err == f"stringnet {argv[0]}: error: {message}\n"  # one line, no usage dump, no traceback


def test_version_is_the_packages():
    import tomllib
    from pathlib import Path

    import stringnet

    pyproject = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    proc = subprocess.run([sys.executable, "-m", "stringnet", "--version"], capture_output=True, text=True)
    assert (proc.returncode, proc.stdout) == (0, f"stringnet {pyproject['project']['version']}\n")
    assert stringnet.__version__ == pyproject["project"]["version"]


@pytest.mark.parametrize("command, shown", [
    ("bridge", ["--altitude ALTITUDE", "(default: 10.0)", "(default: loiter)"]),
    ("vehicle", ["(default: 1.0)"]),
    ("bench", ["(default: [16, 64, 256, 1024])", "(default: 64)", "(default: [4, 16])"]),
])
def test_help_gives_the_defaults(capsys, command, shown):
    with pytest.raises(SystemExit) as done:
        main([command, "--help"])
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    assert done.value.code == 0
    for text in shown:
        assert " ".join(text.split()) in out, text
    assert "(default: None)" not in out and "(default: False)" not in out


def test_bench_seconds_shortens_every_case(capsys):
    assert main(["bench", "--seconds", "0.5", "--sizes", "16", "--campaign-runs", "0", "--bridge-vehicles"]) == 0
    rows = [line[38:].split() for line in capsys.readouterr().out.splitlines()[1:]]  # after the case's name
    # 0.5 s at dt = 0.01: 50 steps for the paper scenario and the swarm alike (each too short to measure)
    assert [r[0] for r in rows] == ["50", "50"] and all("short" in r for r in rows)


def test_params_gives_every_derived_quantity_a_unit_and_a_meaning(capsys):
    import stringnet as sn
    from stringnet.cli import DERIVED_MEANING

    derived = sn._core.derive(sn.load_scenario(sn.bundled_scenario("cdc2019")))
    assert set(DERIVED_MEANING) == set(derived.as_dict())  # in step with the core's Derived
    assert main(["params"]) == 0
    out = capsys.readouterr().out
    assert "  b_d                  15.0000 m      given  the tracking bound in use" in out
    assert "  rho_sn               77.0000 m             radius of the StringNet formation" in out
    assert "  u_md_h                6.3000 m/s^2         input bound" in out
    assert "warning: the tracking bound b_d = 15 m is below" in out and "no broken assumptions" not in out


def test_params_says_when_no_assumption_is_broken(capsys):
    from pathlib import Path

    assert main(["params", str(Path(__file__).parents[1] / "scenarios" / "copter.toml")]) == 0
    out = capsys.readouterr().out
    assert "no broken assumptions" in out and "warning" not in out
