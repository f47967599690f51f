"""A campaign's report and size limits, as the mutation check (tests/mutation/run) found them
untested: the herding-time statistics over herded runs only, the result table's order, what
results.csv, summary.json and the figures hold, and the limits at exactly their values."""

import csv
import json

import numpy as np
import pytest

import stringnet as sn
from scenario_helpers import modified
from stringnet import limits
from stringnet.campaign import cell_summaries, load_campaign, run_campaign
from stringnet.campaign.report import result_table

CAMPAIGN = """
[campaign]
name = "reported"
base = "cdc2019"
runs_per_cell = 2
master_seed = 5

[overrides]
"simulation.duration" = 1.0

[grid]
n_defenders = [3, 5]
"""


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    path = tmp_path_factory.mktemp("reported") / "reported.toml"
    path.write_text(CAMPAIGN)
    return load_campaign(path)


def test_herding_times_are_over_the_herded_runs_that_have_one(campaign):
    def row(cell, outcome, t):
        return {"cell": cell, "outcome": outcome, "herding_time": t}

    table = [row(0, "herded", 100.0), row(0, "herded", 300.0), row(0, "breached", 50.0), row(0, "herded", None),
             row(0, "herded", 200.0), row(1, "timeout", None), row(1, "escaped", 80.0)]
    c0, c1 = cell_summaries(campaign, table)
    assert c0["herded"] == 4 and c0["herding_time_median"] == 200.0
    assert c0["herding_time_p90"] == pytest.approx(280.0)  # numpy's linear rule over 100, 200, 300
    assert c0["herding_time_p90"] == float(np.percentile([100.0, 200.0, 300.0], 90))
    assert c1["herding_time_median"] is None and c1["herding_time_p90"] is None


def test_the_result_table_is_the_campaigns_runs_in_order_that_have_a_record(campaign):
    ids = [r["run_id"] for r in campaign.runs()]
    rows = {ids[3]: {"run_id": ids[3]}, ids[1]: {"run_id": ids[1]}, "elsewhere": {"run_id": "elsewhere"}}
    assert [r["run_id"] for r in result_table(campaign, rows)] == [ids[1], ids[3]]


def test_the_report_files_hold_the_journal(campaign, tmp_path):
    out = run_campaign(campaign, tmp_path / "out", workers=1, progress=False)
    with (tmp_path / "out" / "results.csv").open() as f:
        results = list(csv.DictReader(f))
    assert [r["run_id"] for r in results] == [r["run_id"] for r in campaign.runs()]
    first = results[0]
    assert first["outcome"] == "timeout" and first["t_final"] == repr(1.0) and first["t_herded"] == ""
    assert first["herding_time"] == "" and first["error"] == "" and first["contacts"] == "0"
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert (summary["campaign"], summary["runs"], summary["expected_runs"]) == ("reported", 4, 4)
    assert [c["n_defenders"] for c in summary["cells"]] == [3, 5]
    with (tmp_path / "out" / "cells.csv").open() as f:
        cells = list(csv.DictReader(f))
    assert [(c["cell"], c["n_defenders"], c["runs"], c["n_timeout"]) for c in cells] == [("0", "3", "2", "2"),
                                                                                          ("1", "5", "2", "2")]
    assert "outcomes" not in cells[0]
    assert out["figures"] and all(p.exists() and p.parent == tmp_path / "out" for p in out["figures"].values())


class Sized:
    """A run's scenario reduced to what limits.run_work reads."""

    def __init__(self, agents, steps):
        self.attacker_positions = [None] * (agents - 1)
        self.defender_positions = [None]
        self.simulation = type("S", (), {"duration": float(steps), "dt": 1.0})()


def test_each_limit_holds_at_exactly_its_value_and_refuses_past_it():
    # 2e9 agent-steps exactly is allowed; one agent-step more (2 agents x (1e9 + 1) steps) is not.
    limits.check_run(Sized(2, 10**9), "run.toml")
    past = r"2e\+09 agent-steps, past the limit of 2e\+09 \(some 16\.7 minutes at 2e\+06 agent-steps/s"
    with pytest.raises(limits.SizeError, match=past):
        limits.check_run(Sized(2, 10**9 + 1), "run.toml")
    limits.check_campaign_counts("c.toml", cells=limits.CAMPAIGN_CELLS, runs_per_cell=1)
    with pytest.raises(limits.SizeError, match=r"10001 cells"):
        limits.check_campaign_counts("c.toml", cells=limits.CAMPAIGN_CELLS + 1, runs_per_cell=1)
    limits.check_campaign_counts("c.toml", cells=10, runs_per_cell=limits.CAMPAIGN_RUNS // 10)
    with pytest.raises(limits.SizeError, match=r"100010 runs"):
        limits.check_campaign_counts("c.toml", cells=10, runs_per_cell=limits.CAMPAIGN_RUNS // 10 + 1)
    limits.check_campaign_work("c.toml", work=limits.CAMPAIGN_WORK, largest_run=limits.RUN_WORK)
    with pytest.raises(limits.SizeError, match=r"a run of 2e\+09 agent-steps .*some 16\.7 minutes"):
        limits.check_campaign_work("c.toml", work=1.0, largest_run=limits.RUN_WORK * (1 + 1e-12))
    with pytest.raises(limits.SizeError, match=r"1e\+11 agent-steps, past .*some 833 minutes at 2e\+06 agent-steps/s on"):
        limits.check_campaign_work("c.toml", work=limits.CAMPAIGN_WORK * (1 + 1e-12), largest_run=1.0)


def recorded(budget_rows: float, overflow: str):
    """The paper scenario over 1 s (100 steps), every 3rd step recorded, within a budget of
    `budget_rows` rows of 546 bytes (8 x (1 + 6 x 9 agents + 4 + 6 ratios) + 1 + 5 defenders'
    strings + 2 x 2 x 5 defenders' links and teams)."""
    mib = budget_rows * 546 / 1048576
    return sn.simulate(modified(lambda d: d["simulation"].update(duration=1.0, record_every=3, record_budget=mib,
                                                                  record_overflow=overflow)))


def test_a_recording_needs_a_row_for_the_last_step_when_the_stride_does_not_divide_the_run():
    """Steps 0, 3, ..., 99 and the last, 100: 35 rows. A budget of 35 holds them; of 34, it
    is refused, or decimated once to fit."""
    full = recorded(35.5, "refuse")
    assert len(full.time) == 35 and full.time[-1] == 1.0 and full.summary["recording"]["decimations"] == 0
    with pytest.raises(ValueError, match=r"the recording of 35 steps needs"):
        recorded(34.5, "refuse")
    halved = recorded(34.5, "decimate")
    assert halved.summary["recording"]["decimations"] == 1 and len(halved.time) <= 34
    assert halved.time[-1] == 1.0
