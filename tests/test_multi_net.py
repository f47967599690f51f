"""Several StringNets at once (issue 21, part 3; cpp/include/stringnet/multi_defense.hpp):
a swarm that splits is taken by one team per part, each herding its own net to its own
safe area; a closed net holds a split inside it; the referee judges each net by its own
attackers. The assignment and the line's cut are proved in test_teams.py and
cpp/tests/test_teams.cpp; here, end to end."""

import re
import tomllib

import numpy as np
import pytest

import stringnet as sn
from stringnet import _core
from stringnet.cli import timeline_events
from stringnet.scenario import ScenarioError, scenario_from_dict
from scenario_helpers import modified, paper_dict


def split_dict() -> dict:
    return tomllib.loads(sn.bundled_scenario("split").read_text())


def final_teams(summary: dict) -> list[dict]:
    return [t for t in summary["teams"] if t["dissolved"] is None]


@pytest.fixture(scope="module")
def split_run():
    return sn.simulate(scenario_from_dict(split_dict(), "split.toml"), record=True)


def test_the_split_swarm_is_herded_by_one_net_per_part(split_run):
    s = split_run.summary
    assert s["outcome"] == "herded", s["reason"]
    teams = final_teams(s)
    assert len(teams) == 3
    # Every attacker in exactly one net, every defender in one team, each net closed in
    # its own safe area (three areas, three nets).
    assert sorted(a for t in teams for a in t["attackers"]) == list(range(12))
    assert sorted(j for t in teams for j in t["defenders"]) == list(range(15))
    assert all(t["net_closed"] and t["phase"] == "herding" for t in teams)
    assert sorted(t["safe_area"] for t in teams) == [0, 1, 2]
    scenario = scenario_from_dict(split_dict(), "split.toml")
    areas = [scenario.safe_area, *scenario.extra_safe_areas]
    end_a, end_d = split_run.attacker_positions[-1], split_run.defender_positions[-1]
    for t in teams:
        area = areas[t["safe_area"]]
        for r in (*end_a[t["attackers"]], *end_d[t["defenders"]]):
            assert np.linalg.norm(r - np.asarray(area.center)) + 0.5 <= area.radius
    assert s["untaken"] == []


def test_the_timeline_shows_the_split_and_each_reassignment(split_run):
    lines = timeline_events(split_run.summary)
    assert any(line.startswith("the attackers split into 3 groups") for line in lines)
    assert any(line.startswith("swarm 0 split into swarms") for line in lines)
    regroups = [line for line in lines if "takes swarm" in line]
    assert regroups and "the gathering line cut into consecutive teams" in regroups[0]
    # The one net the run started with is team 0, dissolved at the first re-assignment.
    first = split_run.summary["teams"][0]
    assert first["id"] == 0 and first["defenders"] == list(range(15)) and first["dissolved"] is not None
    assert f"replanned at t = {first['dissolved']:.2f} s" in regroups[0]


def test_each_team_is_one_unbroken_piece_of_the_line_it_was_cut_from(split_run):
    """The papers' contiguity: a line cut among the split's parts keeps each part's
    defenders consecutive along it (the one net's roles)."""
    teams = split_run.summary["teams"]
    one = teams[0]
    cut_at = one["dissolved"]
    children = [t for t in teams if t["formed"] == cut_at]
    assert len(children) >= 2
    line = one["roles"]
    for child in children:
        places = sorted(line.index(j) for j in child["defenders"])
        assert places == list(range(places[0], places[0] + len(places)))


def test_the_recording_draws_each_net_by_its_team(split_run):
    r = split_run
    last = -1
    teams = {t["id"]: t for t in final_teams(r.summary)}
    for j, k in enumerate(r.links[last]):
        assert k >= 0  # every defender's string exists: three closed nets
        assert r.team[last, j] == r.team[last, k]  # a string joins two defenders of one team
        assert j in teams[int(r.team[last, j])]["defenders"]
    assert not r.strings[last].any()  # the one net's strings are gone
    # While the one net ran, team 0 and its strings in role order.
    assert (r.team[0] == 0).all()


def test_one_team_keeps_the_paper_net_whatever_the_swarm_does():
    assert sn.StrategyParams().teams == sn.Teams.per_swarm  # the default
    d = split_dict()
    d["strategy"]["teams"] = "one"
    d["simulation"]["duration"] = 150.0
    scenario = scenario_from_dict(d, "split.toml")
    assert scenario.strategy.teams == sn.Teams.one
    s = sn.simulate(scenario, record=False).summary
    assert s["teams"] == []
    assert not any("takes swarm" in line for line in timeline_events(s))


def test_a_split_that_stands_less_than_team_hold_keeps_the_teams():
    d = split_dict()
    d["strategy"]["team_hold"] = 1e6
    d["simulation"]["duration"] = 150.0
    s = sn.simulate(scenario_from_dict(d, "split.toml"), record=False).summary
    assert any(e["kind"] == "split" for e in s["swarms"]["events"])  # the referee saw it
    assert s["teams"] == []


def run_until(sim, done, limit=900.0):
    while sim.step():
        if done(sim):
            return True
        if sim.time > limit:
            break
    return False


def test_an_attacker_outside_its_own_net_has_escaped_even_inside_another_teams():
    sim = _core.Simulator(scenario_from_dict(split_dict(), "split.toml"))
    closed = lambda s: s.teams_active and s.phase == sn.Phase.herding  # every team herding: every net closed
    assert run_until(sim, closed)
    teams = final_teams(sim.summary())
    mine, other = teams[0], teams[1]
    r = np.array(sim.defender_positions)
    polygon = r[other["roles"]]
    attackers = np.array(sim.attacker_positions)
    # A place inside the other net, clear of every agent: halfway from its centre to a corner.
    centre = polygon.mean(axis=0)
    spot = next(p for p in (centre + 0.5 * (v - centre) for v in polygon)
                if np.linalg.norm(attackers - p, axis=1).min() > 20 and np.linalg.norm(r - p, axis=1).min() > 20)
    who = mine["attackers"][0]
    attackers[who] = spot
    sim.set_attackers(attackers, np.zeros_like(attackers))
    sim.step()
    assert sim.outcome == "escaped"
    assert sim.reason == f"attacker {who} is outside team {mine['id']}'s closed net"


def test_a_split_inside_a_closed_net_is_held_by_it():
    """The paper's run: once its net is closed, two of the four attackers are moved to
    the far side of the net from the other two (inside it). The referee's clustering
    sees the swarm come apart (into pairs, too small to be swarms: dispersed); the net
    holds them all, no team is formed, and the run is herded."""
    sim = _core.Simulator(modified())
    assert run_until(sim, lambda s: s.phase == sn.Phase.herding)
    r = np.array(sim.defender_positions)
    polygon = r[sim.roles]
    centre = polygon.mean(axis=0)
    a = np.array(sim.attacker_positions)
    # Two attackers 40 m one side of the centre, two the other: 80 m apart, beyond the
    # clustering's eps (the attackers' neighbour radius, 60 m).
    axis = (polygon[0] - centre) / np.linalg.norm(polygon[0] - centre)
    side = np.array([-axis[1], axis[0]])
    a = centre + np.array([[40, 10], [40, -10], [-40, 10], [-40, -10]]) @ np.vstack([axis, side])
    sim.set_attackers(a, np.zeros_like(a))
    moved = sim.time
    while sim.step():
        pass
    s = sim.summary()
    assert s["outcome"] == "herded", s["reason"]
    assert any(e["kind"] in ("split", "dispersed") and e["t"] > moved for e in s["swarms"]["events"])
    assert s["teams"] == []


def test_two_open_teams_whose_swarms_merge_are_taken_by_one_net():
    """The split run once its three teams gather: one team's swarm is moved round another
    team's, 50 m from its centre, moving with it. The referee sees the two merge; after
    team_hold one team takes the merged swarm with both teams' defenders."""
    sim = _core.Simulator(scenario_from_dict(split_dict(), "split.toml"))
    assert run_until(sim, lambda s: s.teams_active and len(final_teams(s.summary())) == 3)
    a_team, b_team = final_teams(sim.summary())[:2]
    assert a_team["phase"] == b_team["phase"] == "gathering"
    r, v = np.array(sim.attacker_positions), np.array(sim.attacker_velocities)
    centre, moving = r[a_team["attackers"]].mean(axis=0), v[a_team["attackers"]].mean(axis=0)
    for k, i in enumerate(b_team["attackers"]):
        angle = np.pi / 2 * k + np.pi / 4
        r[i], v[i] = centre + 50.0 * np.array([np.cos(angle), np.sin(angle)]), moving
    sim.set_attackers(r, v)
    moved = sim.time
    assert run_until(sim, lambda s: any("merged" in e["why"] and e["t"] > moved for e in s.summary()["replans"]))
    s = sim.summary()
    assert any(e["kind"] == "merge" and e["t"] > moved for e in s["swarms"]["events"])
    merged = next(e for e in s["replans"] if "merged" in e["why"] and e["t"] > moved)
    assert merged["t"] >= moved + sn.StrategyParams().team_hold - 1.0  # it stood for team_hold (on a 1 s clustering)
    one = [t for t in final_teams(s) if set(t["attackers"]) >= set(a_team["attackers"]) | set(b_team["attackers"])]
    assert len(one) == 1
    assert set(one[0]["defenders"]) == set(a_team["defenders"]) | set(b_team["defenders"])
    assert {a_team["id"], b_team["id"]} <= {t["id"] for t in s["teams"] if t["dissolved"] is not None}


def two_swarms(d: dict, gap: float) -> None:
    """Two flocks of four, `gap` metres apart across their way in, each heading for P."""
    base = np.array([[1500.0, 420.0], [1530.0, 440.0], [1510.0, 385.0], [1545.0, 405.0]])
    across = np.array([-0.26, 0.97])  # across the way toward P (the way is about (-0.96, -0.27))
    d["attackers"]["positions"] = [*(base + gap / 2 * across).tolist(), *(base - gap / 2 * across).tolist()]
    d["attackers"]["velocities"] = [[-5.5, -1.5]] * 8
    d["attackers"].pop("strategy", None)
    d["attackers"].pop("split", None)


def test_two_swarms_at_once_are_herded_by_two_nets():
    d = split_dict()
    two_swarms(d, 500.0)
    d["defenders"]["positions"] = d["defenders"]["positions"][:10]
    s = sn.simulate(scenario_from_dict(d, "two.toml"), record=False).summary
    assert s["outcome"] == "herded", s["reason"]
    teams = final_teams(s)
    assert len(teams) == 2 and sorted(len(t["attackers"]) for t in teams) == [4, 4]
    assert len({t["safe_area"] for t in teams}) == 2


def test_too_few_defenders_for_a_net_each_keep_their_one_net_and_say_so():
    d = split_dict()
    two_swarms(d, 500.0)
    d["defenders"]["positions"] = d["defenders"]["positions"][:5]
    d["simulation"]["duration"] = 150.0
    s = sn.simulate(scenario_from_dict(d, "two.toml"), record=False).summary
    assert s["teams"] == []
    kept = [e for e in s["replans"] if e["what"].startswith("the teams keep their swarms")]
    assert len(kept) == 1  # said once
    needs = re.search(r"their nets need (\d+) \(swarm \d+\) \+ (\d+) \(swarm \d+\) defenders, the open teams have 5",
                      kept[0]["what"])
    assert needs and int(needs[1]) + int(needs[2]) > 5


# --- the scenario keys ---------------------------------------------------------------

def test_safe_areas_list_the_first_as_s_and_the_rest_after_it():
    s = scenario_from_dict(split_dict(), "split.toml")
    assert tuple(s.safe_area.center) == (-500.0, 1000.0)
    assert [tuple(a.center) for a in s.extra_safe_areas] == [(-1000.0, 200.0), (400.0, 1200.0)]
    assert modified().extra_safe_areas == []  # [safe_area] alone: S only


@pytest.mark.parametrize("change, message", [
    (lambda d: d.update(safe_area={"center": [0, 900], "radius": 90}), r"safe_areas: give \[safe_area\] or \[\[safe_areas\]\], not both"),
    (lambda d: d.update(safe_areas=[]), r"safe_areas: must be an array of one or more tables"),
    (lambda d: d["safe_areas"][0].update(center=[0.0, 100.0]), r"safe_areas\[0\]: must not overlap the protected area"),
    (lambda d: d["safe_areas"][2].update(center=[20.0, 100.0]), r"safe_areas\[2\]: must not overlap the protected area"),
    (lambda d: d["safe_areas"][1].update(radius=-3.0), r"safe_areas\[1\]\.radius"),
    (lambda d: d["safe_areas"][1].pop("radius"), r"safe_areas\[1\]\.radius"),
    (lambda d: d["safe_areas"][2].update(center=[1150.0, 560.0]), r"obstacles\[0\].*safe area safe_areas\[2\]"),
    (lambda d: d["strategy"].update(team_hold=-1.0), r"strategy\.team_hold"),
    (lambda d: d["strategy"].update(teams="many"), r"strategy\.teams"),
])
def test_bad_team_and_safe_area_keys_are_named(change, message):
    d = split_dict()
    change(d)
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(d, "split.toml")
