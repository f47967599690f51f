import json
import subprocess
import sys

import numpy as np
import pytest

import stringnet as sn
from stringnet.cli import main


def test_run_writes_the_summary_arrays_and_figures(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path), "--animate"]) == 0
    out = capsys.readouterr().out
    assert "outcome: herded" in out and "phase timeline" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("outcome", "t_final", "phase_times", "max_ratios", "attackers_in_safe_area", "defenders_in_safe_area",
                "contacts", "saturation", "steps", "wall_seconds", "warnings", "derived"):
        assert key in summary
    assert set(summary["phase_times"]) == {"detected", "in_place", "gathered", "net_closed", "herded"}
    assert set(summary["max_ratios"]) == {"dd", "ad", "aa", "ao", "do", "as"}
    assert all(v < 1 for v in summary["max_ratios"].values())
    assert summary["attackers_in_safe_area"] == 4 and summary["defenders_in_safe_area"] == 5
    # N_d^min = ceil(pi / acos((rho_ac + b_d) / (rho_sn_max - b_d))) with rho_ac = 42 m (the lattice
    # 36 sqrt(4) / 2 = 36 m beats the 29.7 m spread, plus R_hat 6), b_d = 15 m and rho_sn_max = rho_s - rho_d
    # = 94.5 m: acos(57 / 79.5) = 0.772 rad, pi / 0.772 = 4.07, so 5.
    assert summary["derived"]["rho_ac"] == 42.0 and summary["derived"]["rho_sn_max"] == 94.5
    assert summary["derived"]["n_d_min"] == 5
    assert set(summary["saturation"]) == {"idle", "gathering", "formation", "herding"}
    assert "saturated:" not in out  # no phase whose proof assumes unsaturated inputs ran at u_md
    # The paper's four attackers part round the middle obstacle before the net forms.
    assert "  swarm 0 dispersed (its attackers unclustered) at t = 84.00 s" in out.splitlines()
    data = np.load(tmp_path / "trajectory.npz")
    assert set(sn.SimulationResult.ARRAYS) <= set(data.files)
    assert data["attacker_positions"].shape[1:] == (4, 2)
    # The files decode to real images (what is drawn is checked on the figures' data in
    # test_plot.py): a PNG of some hundreds of pixels a side with ink on it, a GIF of frames.
    import matplotlib.image
    from PIL import Image

    for name in ("paths.png", "metrics.png"):
        image = matplotlib.image.imread(tmp_path / name)
        assert min(image.shape[:2]) >= 400 and image[..., :3].std() > 0.05, name
    with Image.open(tmp_path / "animation.gif") as gif:
        assert gif.n_frames >= 100 and min(gif.size) >= 400


def test_params_prints_the_plan(capsys):
    assert main(["params"]) == 0
    out = capsys.readouterr().out
    for key in ("rho_ac", "rho_sn", "rho_sn_max", "rho_df_g", "rho_df_s", "d_ac_max", "n_d_min"):
        assert key in out


def test_bench_prints_figures(capsys):
    # The paper scenario to its end (0.2-0.3 s today) 96 times: enough work to measure the
    # pool (SHORTEST_CAMPAIGN) even at 10,000x real time (0.06 s a run); 24 fell short at 0.21 s.
    assert main(["bench", "--sizes", "16", "--campaign-runs", "96", "--bridge-vehicles"]) == 0
    out = capsys.readouterr().out
    assert "steps/s" in out and "16 attackers" in out and "parallel efficiency" in out
    assert "not measured" not in out and "too short" not in out


def test_bench_says_when_a_case_is_too_short_to_measure(capsys):
    """--seconds 2: a few milliseconds a case, whose rates and parallel efficiency would be
    the set-up's: said beside each, and no efficiency given."""
    from stringnet.bench import SHORTEST
    from stringnet.bench import run_benchmarks

    rows = run_benchmarks(seconds=2, sizes=[16], campaign_runs=8)
    out = capsys.readouterr().out
    assert all(r["wall"] < SHORTEST and r["too_short"] for r in rows)
    lines = [line for line in out.splitlines() if line.startswith(("cdc2019", "16 attackers"))]
    assert len(lines) == 2 and all("too short to measure" in line for line in lines)
    assert "parallel efficiency: not measured" in out and "% (cores busy" not in out


@pytest.mark.parametrize("n", [16, 100_000, 1_000_000])
def test_every_bench_swarm_size_starts_clear_of_p_and_the_obstacles(n):
    """--sizes takes up to 1e6: each case's swarm must be a valid start (it once reached P
    at 1e5). Its near edge keeps the small swarm's distance from P, 2840 m."""
    from stringnet.bench import bench_swarm

    s = sn.load_scenario(sn.bundled_scenario("cdc2019"))
    p = s.params.attackers.neighbor.potential
    pos = bench_swarm(n, p.R_hat + p.R_tilde)
    assert len(pos) == n and np.linalg.norm(pos, axis=1).min() >= np.hypot(2200.0, 1800.0) - 1e-6
    if n <= 100_000:  # the start checks, as the benchmark meets them
        s.attacker_positions = pos
        s.attacker_velocities = np.tile(s.attacker_velocities[:1], (n, 1))
        sim = s.simulation
        sim.duration = sim.dt
        s.simulation = sim
        assert sn._core.run(s, False)[0]["outcome"] == "timeout"


def test_animate_needs_out():
    proc = subprocess.run([sys.executable, "-m", "stringnet", "run", "--animate"], capture_output=True, text=True)
    assert proc.returncode == 2 and "--animate needs --out" in proc.stderr


def test_bench_json_records_each_case_with_its_spread_and_the_machine(tmp_path, capsys):
    import json

    record = tmp_path / "bench.json"
    assert main(["bench", "--seconds", "2", "--sizes", "16", "--campaign-runs", "0", "--repeat", "3",
                 "--bridge-vehicles", "--json", str(record)]) == 0
    out = capsys.readouterr().out
    assert "(slowest-fastest)" in out and f"wrote {record}" in out
    data = json.loads(record.read_text())
    assert [c["case"] for c in data["cases"]] == ["cdc2019 (4 attackers, 5 defenders)", "16 attackers"]
    for c in data["cases"]:
        assert len(c["walls"]) == 3 and c["wall"] == sorted(c["walls"])[1]  # the median
        assert c["steps_per_s"] == c["steps"] / c["wall"] and c["steps"] == 200
    assert data["options"] == {"seconds": 2.0, "sizes": [16], "campaign_runs": 0, "repeat": 3, "bridge_vehicles": []}
    assert data["machine"]["cpus"] >= 1 and data["campaign"] is None
    # The record compares against itself and against an older one with a case it lacks.
    assert main(["bench", "--seconds", "2", "--sizes", "16", "--campaign-runs", "0", "--bridge-vehicles",
                 "--compare", str(record)]) == 0
    out = capsys.readouterr().out
    assert f"against {record}" in out and out.count(" x") >= 2


def test_bench_measures_the_bridge_loop_on_emulated_vehicles(tmp_path, capsys):
    """--bridge-vehicles 2: `stringnet bridge --sim` flies two emulators; the line and the
    record give its work per control period, which the loop's steps and its mission bound."""
    import json

    from stringnet.bench import BRIDGE_SECONDS

    record = tmp_path / "bench.json"
    assert main(["bench", "--seconds", "2", "--sizes", "16", "--campaign-runs", "0", "--bridge-vehicles", "2",
                 "--json", str(record)]) == 0
    out = capsys.readouterr().out
    line = next(line for line in out.splitlines() if line.startswith("bridge loop, 2 emulated vehicles at speedup 5: "))
    assert "ms of work per control period" in line and "the loop's own CPU time" in line and "periods skipped" in line
    (loop,) = json.loads(record.read_text())["bridge"]
    assert loop["vehicles"] == 2 and loop["rate"] == 10.0
    assert loop["steps"] + loop["late_periods"] >= 0.9 * BRIDGE_SECONDS * loop["rate"]  # the mission ran its time
    assert 0 < loop["ms_per_period"] <= loop["max_ms"]
    assert 0 < loop["cpu_ms_per_period"] <= 1.05 * loop["ms_per_period"] + 0.05
    # Against a record that has the loop, a run without it says so.
    assert main(["bench", "--seconds", "2", "--sizes", "16", "--campaign-runs", "0", "--bridge-vehicles",
                 "--compare", str(record)]) == 0
    row = next(line for line in capsys.readouterr().out.splitlines() if "bridge loop, 2 vehicles (periods/s)" in line)
    assert row.split()[-1] == "then", row


def test_bench_compare_pairs_the_cases_by_name():
    from stringnet.bench import compare

    now = {"cases": [{"case": "a", "steps_per_s": 200.0}, {"case": "new", "steps_per_s": 1.0}], "campaign": {"pool": 90.0}}
    then = {"cases": [{"case": "gone", "steps_per_s": 5.0}, {"case": "a", "steps_per_s": 100.0}], "campaign": {"pool": 60.0}}
    assert compare(now, then) == [("a", 100.0, 200.0), ("new", None, 1.0), ("gone", 5.0, None),
                                  ("campaign runs/min", 60.0, 90.0)]
    assert compare({"cases": [], "campaign": None}, {"cases": []}) == []


@pytest.mark.parametrize("text, why", [
    (None, "cannot read it"),
    ("{", "not a bench record (not JSON"),
    ('{"cases": [{"case": "a", "steps_per_s": "fast"}]}', "a positive 'steps_per_s'"),
    ('[1, 2]', "it needs 'cases'"),
    ('{"cases": [], "campaign": {"pool": -1}}', "its 'campaign' needs a positive 'pool'"),
])
def test_bench_compare_refuses_a_bad_record_before_measuring(tmp_path, capsys, text, why):
    path = tmp_path / "old.json"
    if text is not None:
        path.write_text(text)
    assert main(["bench", "--compare", str(path)]) == 2  # the default minutes of cases never start
    err = capsys.readouterr().err
    assert err.startswith(f"stringnet bench: --compare {path}: ") and why in err, err
