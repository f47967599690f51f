"""The examples a new user starts from: the commented minimal scenario, the script and the
notebook all run and herd."""

import json
import subprocess
import sys
from pathlib import Path

import matplotlib.figure
import pytest

import stringnet as sn
from stringnet.cli import main

EXAMPLES = Path(__file__).parents[1] / "examples"


def test_the_minimal_scenario_herds_and_breaks_no_assumption(capsys):
    assert main(["params", str(EXAMPLES / "minimal.toml")]) == 0
    assert "no broken assumptions" in capsys.readouterr().out
    result = sn.simulate(sn.load_scenario(EXAMPLES / "minimal.toml"), record=False)
    assert result.summary["outcome"] == "herded", result.summary["reason"]
    # Its attackers are slower than the paper's 6.3 m/s^2 herding bound: derived, not fixed.
    assert sn.derive(sn.load_scenario(EXAMPLES / "minimal.toml")).u_md_h == pytest.approx(0.7 * 5.0)


def test_the_script_runs_and_writes_its_figures(tmp_path):
    proc = subprocess.run([sys.executable, str(EXAMPLES / "first_run.py"), str(EXAMPLES / "minimal.toml"),
                           str(tmp_path / "out")], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "outcome: herded" in proc.stdout
    assert {p.name for p in (tmp_path / "out").iterdir()} == {"paths.png", "metrics.png", "trajectory.npz"}


def test_the_notebook_runs_cell_by_cell(monkeypatch):
    """Its code cells, executed in order as a kernel would, from the notebook's folder."""
    notebook = json.loads((EXAMPLES / "first_run.ipynb").read_text())
    code = [c for c in notebook["cells"] if c["cell_type"] == "code"]
    assert code and all(not c["outputs"] and c["execution_count"] is None for c in code)  # committed clean
    monkeypatch.chdir(EXAMPLES)
    namespace: dict = {}
    for cell in code:
        exec(compile("".join(cell["source"]), "first_run.ipynb", "exec"), namespace)
    assert namespace["summary"]["outcome"] == "herded"
    assert isinstance(namespace["fig"], matplotlib.figure.Figure)
    assert namespace["metrics"].axes[0].get_xlim()[1] == pytest.approx(namespace["summary"]["phase_times"]["net_closed"] + 60)
    assert len(namespace["variants"]) == 3
    import matplotlib.pyplot as plt

    plt.close("all")
