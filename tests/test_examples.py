"""The examples a new user starts from: the commented minimal scenario, the script and the
notebook all run and herd."""

import subprocess
import sys
from pathlib import Path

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


def test_the_notebook_runs_in_a_kernel_and_shows_each_figure_once():
    """Executed as `jupyter execute` does (nbclient, an IPython kernel, from the notebook's
    folder): it runs clean, shows each of its two figures once, and prints plain numbers."""
    import nbclient
    import nbformat

    notebook = nbformat.read(EXAMPLES / "first_run.ipynb", as_version=4)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)  # committed clean
    client = nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(EXAMPLES)}})
    before = sorted(EXAMPLES.iterdir())
    client.execute()
    outputs = [o for c in notebook.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [c for c in notebook.cells if c.cell_type == "code"
              for o in c.outputs if "image/png" in o.get("data", {})]
    assert len(images) == 2 and len({id(c) for c in images}) == 2  # paths and metrics, each once
    text = "\n".join(o.get("text", "") + o.get("data", {}).get("text/plain", "") for o in outputs)
    assert "herded - the net is closed" in text
    assert "np.float64" not in text and "np.int64" not in text
    assert sorted(EXAMPLES.iterdir()) == before  # it writes no file
