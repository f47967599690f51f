"""Size checks before work starts: a run's agent-steps, a campaign's cells, runs and
agent-steps, refused past the documented limits (stringnet.limits) unless forced."""

import pytest

import stringnet as sn
from stringnet import limits
from stringnet.campaign import load_campaign
from stringnet.cli import main
from scenario_helpers import modified

CAMPAIGN = """
[campaign]
name = "sized"
base = "cdc2019"
runs_per_cell = {runs}
master_seed = 1

[grid]
{grid}
"""


def campaign_file(tmp_path, runs=1, grid="n_defenders = [3, 5]"):
    path = tmp_path / "sized.toml"
    path.write_text(CAMPAIGN.format(runs=runs, grid=grid))
    return path


def test_a_runs_work_is_its_agents_times_its_steps():
    paper = sn.load_scenario(sn.bundled_scenario("cdc2019"))
    # 4 attackers and 5 defenders over 900 s at dt = 0.01: 90,000 steps
    assert limits.run_work(paper) == 9 * 90_000
    assert limits.run_steps(1.0, 0.3) == 4 and limits.run_steps(0.9, 0.3) == 3


def test_a_run_past_the_limit_is_refused_naming_the_keys_unless_forced(tmp_path, capsys):
    long = modified(lambda d: d["simulation"].update(duration=1e7))
    with pytest.raises(limits.SizeError, match=r"^long\.toml: simulation\.duration / simulation\.dt = 1000000000 steps "
                                               r"x 9 agents = 9e\+09 agent-steps, past the limit of 2e\+09 .*--force"):
        limits.check_run(long, "long.toml")
    limits.check_run(long, "long.toml", force=True)
    path = tmp_path / "long.toml"
    path.write_text(sn.bundled_scenario("cdc2019").read_text().replace("duration = 900.0", "duration = 1e7"))
    assert "duration = 1e7" in path.read_text()
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "agent-steps, past the limit" in err[0]
    assert not (tmp_path / "out").exists()  # refused before anything was made


@pytest.mark.parametrize("runs, grid, message", [
    (10**12, "n_defenders = [3, 5]", r"2 x 1000000000000 = 2000000000000 runs, past the hard limit of 1000000"),
    (1, "\n".join(f'"strategy.{k}" = [{", ".join(str(10.0 + v) for v in range(1000))}]'
                  for k in ("b_close", "epsilon", "d_ac_max", "replan_period")),
     r"1000000000000 x 1 = 1000000000000 runs, past the hard limit"),
    (1, "\n".join(f'"strategy.{k}" = [{", ".join(str(10.0 + v) for v in range(1000))}]' for k in ("b_close", "epsilon")),
     r"grid: 1000000 cells, past the limit of 10000 \(--force"),
    (2_000, "n_defenders = [3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, "
            "28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 52, 53]",
     r"51 x 2000 = 102000 runs, past the limit of 100000 \(--force"),
])
def test_a_campaign_past_a_count_limit_is_refused_before_any_cell_is_built(tmp_path, capsys, runs, grid, message):
    path = campaign_file(tmp_path, runs, grid)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"stringnet sweep: {path}: ")
    assert __import__("re").search(message, err[0]), err[0]
    assert not (tmp_path / "out").exists()


def test_the_soft_limits_give_way_to_force(tmp_path, monkeypatch):
    path = campaign_file(tmp_path, runs=3)
    monkeypatch.setattr(limits, "CAMPAIGN_CELLS", 1)
    with pytest.raises(limits.SizeError, match=r"grid: 2 cells, past the limit of 1"):
        load_campaign(path)
    assert len(load_campaign(path, force=True).cells) == 2
    monkeypatch.setattr(limits, "CAMPAIGN_CELLS", 10)
    monkeypatch.setattr(limits, "CAMPAIGN_RUNS", 5)
    with pytest.raises(limits.SizeError, match=r"2 x 3 = 6 runs, past the limit of 5"):
        load_campaign(path)
    assert load_campaign(path, force=True)
    monkeypatch.setattr(limits, "CAMPAIGN_RUNS_HARD", 5)
    with pytest.raises(limits.SizeError, match=r"past the hard limit of 5"):
        load_campaign(path, force=True)


def test_a_campaigns_work_is_summed_over_its_runs(tmp_path, monkeypatch):
    path = campaign_file(tmp_path, runs=3)
    # 4 attackers with 3 and with 5 defenders over 90,000 steps, three runs each
    work = 3 * (7 + 9) * 90_000
    monkeypatch.setattr(limits, "CAMPAIGN_WORK", work - 1)
    with pytest.raises(limits.SizeError, match=r"the runs add up to 4\.32e\+06 agent-steps"):
        load_campaign(path)
    monkeypatch.setattr(limits, "CAMPAIGN_WORK", work)
    assert load_campaign(path)
    monkeypatch.setattr(limits, "RUN_WORK", 9 * 90_000 - 1)
    with pytest.raises(limits.SizeError, match=r"a run of 8\.1e\+05 agent-steps"):
        load_campaign(path)
    assert load_campaign(path, force=True)
