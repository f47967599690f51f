"""`stringnet attack`: the attackers' choices, the search that finds a known weak spot, its
replayable worst attack, and a search that resumes from its journal as if never stopped."""

import json
import math
import re
import tomllib

import numpy as np
import pytest

import stringnet as sn
from stringnet.attack import CHOICES, AttackError, Target, attack_target, attack_world, decode, run_attack
from stringnet.cli import main
from stringnet.inputs import read_toml
from stringnet.scenario import scenario_toml


def test_the_choices_span_their_ranges():
    ends = {c.name: (c.value(0.0), c.value(1.0)) for c in CHOICES}
    assert ends["bearing"] == (-180.0, 180.0) and ends["k_goal"] == pytest.approx((0.003, 0.03))
    k_goal = next(c for c in CHOICES if c.name == "k_goal")
    assert k_goal.value(0.5) == pytest.approx(math.sqrt(0.003 * 0.03))  # log-scaled: the geometric mean
    assert decode([0.5] * len(CHOICES), 12)["groups"] == 3 and decode([1.0] * len(CHOICES), 2)["groups"] == 2
    trigger = next(c for c in CHOICES if c.name == "trigger")
    assert [trigger.value(u) for u in (0.0, 0.4, 1.0)] == ["detection", "distance", "net"]


def test_an_attack_moves_only_the_attackers_and_keeps_the_swarm_whole():
    world = read_toml(sn.bundled_scenario())
    values = dict(decode([0.5] * len(CHOICES), 4), bearing=90.0, distance=0.8, heading=30.0, speed=0.5, groups=1)
    out = attack_world(world, values, v_ma=6.0)
    for key in ("defenders", "obstacles", "protected_area", "safe_area"):
        assert out[key] == world[key]
    before, after = np.asarray(world["attackers"]["positions"]), np.asarray(out["attackers"]["positions"])
    pairwise = lambda r: np.linalg.norm(r[:, None] - r[None], axis=2)  # noqa: E731
    assert np.allclose(pairwise(before), pairwise(after))  # a rigid turn of the swarm
    c0, c1 = before.mean(axis=0), after.mean(axis=0)
    assert np.linalg.norm(c1) == pytest.approx(0.8 * np.linalg.norm(c0))  # P at the origin
    assert math.degrees(math.atan2(c1[1], c1[0]) - math.atan2(c0[1], c0[0])) == pytest.approx(90.0)
    v = np.asarray(out["attackers"]["velocities"])
    assert np.allclose(v, v[0]) and np.linalg.norm(v[0]) == pytest.approx(3.0)
    toward = -c1 / np.linalg.norm(c1)
    cross = toward[0] * v[0][1] - toward[1] * v[0][0]
    assert math.degrees(math.atan2(cross, toward @ v[0])) == pytest.approx(30.0)
    assert out["attackers"]["strategy"] == "flock" and "split" not in out["attackers"]
    split = attack_world(world, dict(values, groups=3, trigger="net"), v_ma=6.0)["attackers"]
    assert split["strategy"] == "split" and split["split"]["groups"] == 3 and split["split"]["trigger"] == "net"


def few_defenders() -> Target:
    """The paper's world held by three defenders (N_d^min is five): its own flock is herded."""
    world = read_toml(sn.bundled_scenario())
    world["defenders"]["positions"] = world["defenders"]["positions"][:3]
    return Target(world, "few-defenders", "the paper's world with three defenders")


def test_with_too_few_defenders_the_search_finds_a_breach_that_its_scenario_replays(tmp_path):
    target = few_defenders()
    given = sn.simulate(sn.scenario_from_dict(target.world, "given"), record=False).summary
    assert given["outcome"] == "herded" and given["protected_margin"]["distance"] > 100.0
    s = run_attack(target, tmp_path, budget=48, popsize=16, workers=1, progress=False)
    assert s["runs"] == 48 and s["worst"]["outcome"] == "breached" and s["worst"]["margin"] < 0.0
    assert s["given"]["margin"] == given["protected_margin"]["distance"]
    replay = sn.simulate(sn.load_scenario(tmp_path / "worst.toml"), record=False).summary
    assert replay["protected_margin"]["distance"] == s["worst"]["margin"]  # exactly
    assert replay["outcome"] == "breached" and replay["t_final"] == s["worst"]["t_final"]
    assert (tmp_path / "convergence.png").stat().st_size > 0
    written = json.loads((tmp_path / "summary.json").read_text())
    assert written["worst"]["margin"] == s["worst"]["margin"] and sum(written["outcomes"].values()) == 48


def journal(out):
    rows = map(json.loads, (out / "journal.jsonl").read_text().splitlines())
    return {r["run_id"]: (r["x"], r["margin"], r["outcome"]) for r in rows}


def test_a_search_resumed_with_a_larger_budget_is_the_search_run_at_once(tmp_path):
    target = few_defenders()
    first = run_attack(target, tmp_path / "a", budget=16, popsize=8, workers=2, progress=False)
    with (tmp_path / "a" / "journal.jsonl").open("a") as f:
        f.write('{"torn": ')  # a line cut by a kill
    resumed = run_attack(target, tmp_path / "a", budget=32, popsize=8, workers=2, progress=False)
    whole = run_attack(target, tmp_path / "b", budget=32, popsize=8, workers=1, progress=False)
    assert first["ran"] == 16 and resumed["ran"] == 16 and whole["ran"] == 32
    assert journal(tmp_path / "a") == journal(tmp_path / "b")
    assert resumed["worst"] == whole["worst"]
    assert "unfinished" in (tmp_path / "a" / "quarantine.jsonl").read_text()
    again = run_attack(target, tmp_path / "a", budget=16, popsize=8, workers=1, progress=False)
    assert again["ran"] == 0 and again["worst"] == first["worst"]  # a smaller budget reads, keeps the journal
    assert len(journal(tmp_path / "a")) == 32


def test_another_search_in_the_same_directory_is_refused(tmp_path):
    target = few_defenders()
    run_attack(target, tmp_path, budget=4, popsize=4, workers=1, progress=False)
    with pytest.raises(AttackError, match=r"--out .*holds another search \(seed 1 -> 2\)"):
        run_attack(target, tmp_path, budget=4, popsize=4, seed=2, workers=1, progress=False)


def test_a_campaign_run_is_a_target(tmp_path):
    target = attack_target("every_world", "c001-r002")
    assert target.label == "the bundled campaign every_world, run c001-r002"
    # Its world is the run's: the same scenario the sweep would build.
    from stringnet.campaign import build_scenario, bundled_campaign, load_campaign

    campaign = load_campaign(bundled_campaign("every_world"))
    run = campaign.expected()["c001-r002"]
    built = build_scenario(campaign.spec(), {k: run[k] for k in campaign.grid}, run["seed"])
    assert np.array_equal(sn.scenario_from_dict(target.world, "t").attacker_positions, built.attacker_positions)
    assert tomllib.loads(scenario_toml(target.world)) == target.world


@pytest.mark.parametrize("argv, message", [
    (["cdc2019", "--run", "c000-r000"], r"--run c000-r000: .* is a scenario, not a campaign"),
    (["every_world", "--run", "c000-r99"], r"--run c000-r99: not one of every_world's runs .*did you mean"),
    (["no-such-world"], r"no-such-world: no such file, bundled scenario or bundled campaign"),
    (["cdc2019", "--popsize", "2"], r"--popsize: .*must be an integer >= 4"),
    (["cdc2019", "--budget", "0"], r"--budget: .*must be an integer >= 1"),
])
def test_bad_attacks_exit_2_naming_the_option(argv, message, tmp_path, capsys):
    try:
        status = main(["attack", *argv, "--out", str(tmp_path)])
    except SystemExit as exc:  # argparse's own
        status = exc.code
    assert status == 2 and re.search(message, capsys.readouterr().err)
