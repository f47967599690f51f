"""Campaigns: determinism on every executor, no lost work, the bundled frontier."""

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import stringnet as sn
from stringnet.campaign import (CampaignError, bundled_campaign, build_scenario, load_campaign, read_journal,
                                run_campaign, wilson_interval)

SMALL = """
[campaign]
name = "small"
base = "cdc2019"
runs_per_cell = {runs}
master_seed = 7

[overrides]
"simulation.duration" = {duration}

[perturb]
acom_radius = 150.0
heading_deg = 20.0
rotate = true
speed = [4.0, 6.0]
swarm_scale = [0.9, 1.1]
defender_jitter = 5.0
obstacle_jitter = 5.0

[grid]
n_defenders = [3, 5]
noise = [0.0, 4.0]
"""


def small_path_for_spec(duration=20.0) -> Path:
    import tempfile

    path = Path(tempfile.mkdtemp()) / "small.toml"
    path.write_text(SMALL.format(runs=1, duration=duration))
    return path


def small(tmp_path, runs=2, duration=150.0, name="small.toml"):
    path = tmp_path / name
    path.write_text(SMALL.format(runs=runs, duration=duration))
    return path


def table(out: Path) -> list[dict]:
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r.pop("wall_seconds")
    return rows


def test_wilson_interval_by_hand():
    # 8 of 10: center (0.8 + 1.92/10) / 1.384, half 1.96 sqrt(0.016 + 0.0096) / 1.384
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 12) == pytest.approx((0.0, 0.2425), abs=1e-4)
    assert wilson_interval(12, 12) == pytest.approx((0.7575, 1.0), abs=1e-4)
    assert wilson_interval(0, 12)[0] == 0.0 and wilson_interval(12, 12)[1] == 1.0  # exactly, for the tables
    # No judged run says nothing: the whole interval, not a division by zero.
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_herding_time_runs_from_detection_to_herded():
    from stringnet.campaign.execute import _row

    times = {"detected": 42.5, "gathered": 130.0, "net_closed": 171.0, "herded": 600.25}
    summary = {"outcome": "herded", "reason": "r", "phase_times": times, "t_final": 600.25, "steps": 60025,
               "max_ratios": dict.fromkeys(("dd", "ad", "aa", "ao", "do", "as"), 0.5),
               "tracking_error": {"formation": 3.0, "herding": 4.0}, "contacts": {"count": 0}}
    row = _row({"run_id": "c000-r000", "seed": 1, "cell": 0}, summary, None, 0.2)
    assert row["herding_time"] == 600.25 - 42.5 and row["t_herded"] == 600.25
    # Not herded: no herding time.
    row = _row({"run_id": "c000-r000", "seed": 1, "cell": 0},
               {**summary, "outcome": "breached", "phase_times": {**times, "herded": None}}, None, 0.2)
    assert row["herding_time"] is None


def test_runs_have_stable_ids_and_seeds(tmp_path):
    a, b = load_campaign(small(tmp_path)), load_campaign(small(tmp_path))
    assert [r["run_id"] for r in a.runs()] == ["c000-r000", "c000-r001", "c001-r000", "c001-r001", "c002-r000",
                                               "c002-r001", "c003-r000", "c003-r001"]
    assert a.runs() == b.runs()
    assert len({r["seed"] for r in a.runs()}) == 8
    run = a.runs()[3]  # c001: n_defenders = 3, noise = 4
    values = {k: run[k] for k in a.grid}
    s1, s2 = build_scenario(a.spec(), values, run["seed"]), build_scenario(a.spec(), values, run["seed"])
    assert (s1.attacker_positions == s2.attacker_positions).all() and s1.sensing.seed == run["seed"]
    assert s1.sensing.position_noise == 4.0 and len(s1.defender_positions) == 3
    other = build_scenario(a.spec(), values, a.runs()[2]["seed"])
    assert not (other.attacker_positions == s1.attacker_positions).all()


def test_the_same_campaign_gives_identical_tables_on_the_pool_and_on_dask(tmp_path):
    campaign = load_campaign(small(tmp_path))
    run_campaign(campaign, tmp_path / "pool1", workers=2, progress=False)
    run_campaign(campaign, tmp_path / "pool2", workers=2, batch=3, progress=False)
    run_campaign(campaign, tmp_path / "serial", workers=1, threads=2, batch=4, progress=False)
    run_campaign(campaign, tmp_path / "dask", workers=2, dask="local", progress=False)
    reference = table(tmp_path / "pool1")
    assert len(reference) == 8 and [r["run_id"] for r in reference] == sorted(r["run_id"] for r in reference)
    for other in ("pool2", "serial", "dask"):
        assert table(tmp_path / other) == reference, other
    # 150 s ends every run before its net closes (the paper scenario's closes at 170 s): all
    # timeouts, each detected at its own time, most gathered, so the tables compared above
    # hold eight different runs, not eight copies of one outcome.
    assert [r["outcome"] for r in reference] == ["timeout"] * 8 and {r["t_final"] for r in reference} == {"150.0"}
    assert len({r["t_detected"] for r in reference}) == 8 and all(r["t_net_closed"] == "" for r in reference)
    assert sum(r["t_gathered"] != "" for r in reference) >= 6


def test_a_killed_campaign_resumes_without_rerunning_finished_runs(tmp_path):
    path = small(tmp_path, runs=6, duration=300.0)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "stringnet", "sweep", str(path), "--out", str(out), "--workers", "2", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    journal = out / "journal.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if journal.exists() and len(journal.read_bytes().splitlines()) >= 5:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    campaign = load_campaign(path)
    before = read_journal(campaign, out)
    assert 5 <= len(before) < 24, len(before)
    with journal.open("ab") as f:  # a torn last line, as a kill mid-write leaves it
        f.write(b'{"run_id": "c003-r005", "outco')
    resumed = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    lines = [json.loads(line) for line in journal.read_bytes().splitlines()]
    ids = [row["run_id"] for row in lines]
    assert len(ids) == len(set(ids)) == 24  # nothing ran twice
    assert all(lines[k] == before[ids[k]] for k in range(len(before)))  # the finished runs were kept as they were
    torn = [json.loads(line) for line in (out / "quarantine.jsonl").read_text().splitlines()]
    assert [(q["reason"], q["text"]) for q in torn][-1] == ("an unfinished last line (an interrupted write)",
                                                            '{"run_id": "c003-r005", "outco')
    assert "set aside to quarantine.jsonl (an unfinished last line" in resumed.stderr
    fresh = tmp_path / "fresh"
    run_campaign(load_campaign(path), fresh, workers=2, progress=False)
    assert table(out) == table(fresh)


def test_a_swarm_squeezed_into_collision_is_a_collision_at_the_start(tmp_path):
    # Squeezing the swarm below a fifth of its size starts attackers within R_hat of each other:
    # not a broken run but an outcome, a collision at t = 0.
    text = SMALL.format(runs=3, duration=100.0).replace("swarm_scale = [0.9, 1.1]", "swarm_scale = [0.02, 0.6]")
    path = tmp_path / "wide.toml"
    path.write_text(text)
    rows = run_campaign(load_campaign(path), tmp_path / "wide", workers=2, progress=False)["table"]
    assert len(rows) == 12
    at_start = [r for r in rows if r["outcome"] == "collision" and r["t_final"] == 0.0]
    assert at_start and all(r["reason"].startswith("attackers") and r["reason"].endswith("at the start") for r in at_start)
    assert not [r for r in rows if r["outcome"] == "error"]
    assert any(r["t_final"] > 0.0 for r in rows)


def test_a_run_that_raises_is_recorded_and_the_others_run():
    from stringnet.campaign import execute_runs

    spec = load_campaign(small_path_for_spec()).spec()
    runs = [{"run_id": "c000-r000", "seed": 11, "cell": 0, "n_defenders": 3, "noise": 0.0},
            {"run_id": "c000-r001", "seed": -1, "cell": 0, "n_defenders": 3, "noise": 0.0},  # no such seed
            {"run_id": "c000-r002", "seed": 12, "cell": 0, "n_defenders": 3, "noise": 0.0}]
    rows = execute_runs(spec, runs)
    assert [r["outcome"] == "error" for r in rows] == [False, True, False]
    assert "ValueError" in rows[1]["error"] and rows[1]["run_id"] == "c000-r001"


def test_a_changed_campaign_refuses_to_resume_into_the_old_directory(tmp_path):
    path = small(tmp_path, runs=1, duration=1.0)
    out = tmp_path / "o"
    run_campaign(load_campaign(path), out, workers=1, progress=False)
    path.write_text(path.read_text().replace("master_seed = 7", "master_seed = 8"))
    with pytest.raises(CampaignError, match=r"holds the journal of another campaign \(master_seed 7 -> 8\); use another --out"):
        run_campaign(load_campaign(path), out, workers=1, progress=False)
    # From the command line: refused before the campaign's header line, in one line.
    res = subprocess.run([sys.executable, "-m", "stringnet", "sweep", str(path), "--out", str(out)],
                         capture_output=True, text=True, timeout=60)
    assert (res.returncode, res.stdout) == (2, "")
    assert res.stderr.count("\n") == 1 and "master_seed 7 -> 8" in res.stderr
    # Without campaign.json the journal's campaign cannot be told: refused, not mixed in.
    (out / "campaign.json").unlink()
    with pytest.raises(CampaignError, match=r"holds a journal but no campaign\.json"):
        run_campaign(load_campaign(path), out, workers=1, progress=False)
    (out / "campaign.json").write_text("{}")  # even read as this campaign's, the seed-7 lines do not count
    assert read_journal(load_campaign(path), out) == {}
    assert len((out / "journal.jsonl").read_bytes().splitlines()) == 4  # untouched: the seed-7 runs only


def test_errors_are_counted_apart_from_the_outcomes(tmp_path):
    from stringnet.campaign import cell_summaries

    campaign = load_campaign(small(tmp_path))

    def rows(cell, outcomes):
        return [{"cell": cell, "outcome": o, "herding_time": 100.0 if o == "herded" else None} for o in outcomes]

    table = rows(0, ["herded", "error", "timeout", "error"]) + rows(1, ["error", "error"])
    cells = cell_summaries(campaign, table)
    # Cell 0: 1 herded of the 2 judged runs, 2 errors apart; Wilson over 2, not 4.
    assert (cells[0]["runs"], cells[0]["judged"], cells[0]["errors"], cells[0]["herded"]) == (4, 2, 2, 1)
    assert cells[0]["success_rate"] == 0.5
    assert (cells[0]["wilson_low"], cells[0]["wilson_high"]) == wilson_interval(1, 2)
    # Cell 1: every run an error says nothing of the defence: no rate, the whole interval.
    assert (cells[1]["judged"], cells[1]["errors"], cells[1]["success_rate"]) == (0, 2, None)
    assert (cells[1]["wilson_low"], cells[1]["wilson_high"]) == (0.0, 1.0)
    assert cells[1]["outcomes"]["error"] == 2


@pytest.fixture(scope="module")
def frontier(tmp_path_factory):
    out = tmp_path_factory.mktemp("frontier")
    campaign = load_campaign(bundled_campaign("frontier"))
    assert len(campaign.cells) * campaign.runs_per_cell <= 200
    return run_campaign(campaign, out, progress=False)


def _cell(cells, **values):
    (match,) = [c for c in cells if all(c[k] == v for k, v in values.items())]
    return match


def test_bundled_campaign_shows_where_the_method_breaks(frontier):
    cells = frontier["cell_summaries"]
    n_min = _cell(cells, n_defenders=5, speed_ratio=1.5)["n_d_min"]
    # N_d^min = ceil(pi / acos((rho_ac + b_d) / (rho_sn_max - b_d))): rho_ac = 42 m (the paper
    # swarm), b_d = 15 m (given), and the 300 m safe area lets the widest net that passes to it
    # be rho_sn_max = 257.6 m (the obstacles on the way limit it): pi / acos(57 / 242.6) = 2.36.
    campaign = load_campaign(bundled_campaign("frontier"))
    d = sn.derive(build_scenario(campaign.spec(), {"n_defenders": 5, "speed_ratio": 1.5}, seed=None))
    assert (d.rho_ac, d.b_d) == (42.0, 15.0) and d.rho_sn_max == pytest.approx(257.585, abs=1e-3)
    assert n_min == math.ceil(math.pi / math.acos((d.rho_ac + d.b_d) / (d.rho_sn_max - d.b_d))) == 3
    enough, short = _cell(cells, n_defenders=n_min, speed_ratio=1.5), _cell(cells, n_defenders=n_min - 1, speed_ratio=1.5)
    assert enough["success_rate"] > short["success_rate"] and enough["wilson_low"] > short["wilson_high"]
    fast, slow = _cell(cells, n_defenders=5, speed_ratio=1.5), _cell(cells, n_defenders=5, speed_ratio=0.4)
    assert fast["success_rate"] > slow["success_rate"] and fast["wilson_low"] > slow["success_rate"]
    for c in cells:
        assert sum(c["outcomes"].values()) == c["runs"] == 12
        if c["herded"]:
            assert c["herding_time_median"] <= c["herding_time_p90"]
    for name in ("results.csv", "cells.csv", "summary.json", "success_rate.png", "outcomes.png", "herding_times.png"):
        assert frontier["results"].with_name(name).exists()


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace('noise = [0.0, 4.0]', 'warp_factor = [1, 2]'), "grid.warp_factor: unknown parameter"),
        (lambda t: t.replace('noise = [0.0, 4.0]', '"attackers.no_such" = [1.0]'), "grid.attackers.no_such: unknown parameter"),
        (lambda t: t[: t.index("[grid]")], "grid: is empty"),
        (lambda t: t.replace("n_defenders = [3, 5]", "n_defenders = []"), "grid.n_defenders: must be a non-empty list"),
        (lambda t: t.replace("runs_per_cell = 2", "runs_per_cell = -1"), "campaign.runs_per_cell: must be at least 1, got -1"),
        (lambda t: "campaign = 5\n" + t[t.index("[overrides]"):], "campaign: must be a table ([campaign]), got 5"),
        (lambda t: t.replace("n_defenders = [3, 5]", "n_defenders = [3, -5]"), "grid.n_defenders: must list integers from 2 to 1000, got -5"),
        # Found by tests/test_input_mutations.py: each once a traceback, a message naming no
        # file, two lines, or silently accepted.
        (lambda t: t.replace("n_defenders = [3, 5]", "n_defenders = [3, 18446744073709551615]"),
         "grid.n_defenders: must list integers from 2 to 1000, got 18446744073709551615"),
        (lambda t: t.replace("[overrides]", "[overrides]\nbogus = {}"), "bogus: unknown section (known:"),
        (lambda t: t.replace('base = "cdc2019"', 'base = "' + "x" * 300 + '"'), "campaign.base: cannot be a file name (File name too long)"),
        (lambda t: t.replace('base = "cdc2019"', 'base = "line\\nbreak.toml"'), "campaign.base: no scenario file"),
        (lambda t: t.replace("acom_radius = 150.0", "acom_radius = -1.0"), "perturb.acom_radius: must be a non-negative number"),
        (lambda t: t.replace("[perturb]", "[perturb]\nwobble = 1"), "perturb.wobble: unknown key"),
        (lambda t: t.replace('"simulation.duration"', '"simulation.durration"'), "overrides (on cdc2019.toml)"),
        # The name makes the default output directory: never a path out of the working directory.
        (lambda t: t.replace('name = "small"', 'name = "../escape"'), "campaign.name: must be a plain name"),
        (lambda t: t.replace('name = "small"', 'name = "/tmp/x"'), "campaign.name: must be a plain name"),
        (lambda t: t.replace('name = "small"', 'name = ".."'), "campaign.name: must be a plain name"),
        (lambda t: t.replace('name = "small"', 'name = 5'), "campaign.name: must be a plain name (up to 100 letters, digits, '_', '-', '.'; not starting with '.' or '-'), got 5"),
    ],
)
def test_bad_campaigns_exit_2_before_any_run(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    path.write_text(edit(SMALL.format(runs=2, duration=100.0)))
    proc = subprocess.run([sys.executable, "-m", "stringnet", "sweep", str(path), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert message in proc.stderr
    assert not (tmp_path / "o" / "journal.jsonl").exists()


def test_a_scheduler_that_does_not_answer_exits_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "stringnet", "sweep", str(small(tmp_path)), "--out", str(tmp_path / "o"),
                           "--dask", "tcp://127.0.0.1:9"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "the scheduler does not answer" in proc.stderr and proc.stderr.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_campaign_errors_are_value_errors(tmp_path):
    assert issubclass(CampaignError, ValueError)
    with pytest.raises(CampaignError, match="no such file"):
        load_campaign(tmp_path / "none.toml")


def test_a_running_scheduler_is_used_by_address(tmp_path):
    from distributed import LocalCluster

    campaign = load_campaign(small(tmp_path, runs=1))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        res = run_campaign(campaign, tmp_path / "remote", dask=cluster.scheduler_address, progress=False)
    run_campaign(campaign, tmp_path / "pool", workers=2, progress=False)
    assert res["ran"] == 4 and table(tmp_path / "remote") == table(tmp_path / "pool")
