import json
import subprocess
import sys

import numpy as np

import stringnet as sn
from stringnet.cli import main


def test_run_writes_the_summary_arrays_and_figures(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path), "--animate"]) == 0
    out = capsys.readouterr().out
    assert "outcome: herded" in out and "phase timeline" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("outcome", "t_final", "phase_times", "max_ratios", "attackers_in_safe_area", "steps", "wall_seconds",
                "warnings", "derived"):
        assert key in summary
    assert set(summary["phase_times"]) == {"detected", "gathered", "net_closed", "herded"}
    assert set(summary["max_ratios"]) == {"dd", "ad", "aa", "ao", "do"}
    assert summary["derived"]["n_d_min"] == 5
    data = np.load(tmp_path / "trajectory.npz")
    assert set(sn.SimulationResult.ARRAYS) <= set(data.files)
    assert data["attacker_positions"].shape[1:] == (4, 2)
    for name in ("paths.png", "metrics.png", "animation.gif"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_params_prints_the_plan(capsys):
    assert main(["params"]) == 0
    out = capsys.readouterr().out
    for key in ("rho_ac", "rho_sn", "rho_sn_max", "rho_df_g", "rho_df_s", "d_ac_max", "n_d_min"):
        assert key in out


def test_bench_prints_figures(capsys):
    assert main(["bench", "--seconds", "0.5", "--sizes", "16", "--campaign-runs", "8"]) == 0
    out = capsys.readouterr().out
    assert "steps/s" in out and "16 attackers" in out and "parallel efficiency" in out


def test_animate_needs_out():
    proc = subprocess.run([sys.executable, "-m", "stringnet", "run", "--animate"], capture_output=True, text=True)
    assert proc.returncode == 2 and "--animate needs --out" in proc.stderr
