import subprocess
import sys

from stringnet.cli import main


def test_bounds_prints_b_d_and_n_d_min(capsys):
    assert main(["bounds"]) == 0
    out = capsys.readouterr().out
    assert "b_d = 106.4125 m" in out
    assert "N_d^min = 6 for rho_ac = 54 m, rho_sn_max = 300 m" in out
    assert main(["bounds", "--b-d", "15", "--rho-sn-max", "120"]) == 0
    assert "N_d^min = 4" in capsys.readouterr().out


def test_bad_geometry_is_one_line_and_status_2():
    proc = subprocess.run([sys.executable, "-m", "stringnet", "bounds", "--rho-sn-max", "50"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0
    assert "rho_sn_max = 50: must be greater than rho_ac + 2 b_d" in proc.stderr
