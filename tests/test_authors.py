"""The authors' own scenario (scenarios/authors.toml, their MATLAB code's initial
conditions, obstacles and quadratic drag) is herded, and its run is printed beside theirs."""

import stringnet as sn
from stringnet.cli import main
from stringnet.inputs import read_toml
from stringnet.scenario import ScenarioError, published_timeline


def test_the_authors_scenario_is_herded_with_every_ratio_below_one():
    scenario = sn.load_scenario(sn.bundled_scenario("authors"))
    assert scenario.params.environment.drag_model == sn.DragModel.quadratic
    assert (len(scenario.attacker_positions), len(scenario.defender_positions), len(scenario.obstacles)) == (8, 6, 6)
    s = sn.simulate(scenario, record=False).summary
    assert s["outcome"] == "herded", s["reason"]
    assert max(s["max_ratios"].values()) < 1
    times = s["phase_times"]
    assert 0 <= times["detected"] < times["in_place"] < times["gathered"] < times["net_closed"] < times["herded"]
    assert s["safety_filter"]["infeasible_steps"] == 0


def test_run_prints_the_published_times_beside_its_own(capsys):
    published = published_timeline(read_toml(sn.bundled_scenario("authors"), ScenarioError))
    assert published == {"source": "Chipade & Panagou, T-RO 2021", "in_place": 99.3, "net_closed": 117.6}
    assert main(["run", "authors"]) == 0
    out = capsys.readouterr().out.splitlines()
    header = next(line for line in out if line.startswith("phase timeline:"))
    assert header.endswith("published (Chipade & Panagou, T-RO 2021)")
    in_place = next(line for line in out if line.startswith("  defenders in their slots"))
    closed = next(line for line in out if line.startswith("  net closed, herding"))
    assert in_place.endswith("99.30 s") and closed.endswith("117.60 s")
    assert any(line.startswith("outcome: herded at t = ") for line in out)


def test_a_published_table_is_checked_like_the_rest():
    import copy

    import pytest

    from stringnet.scenario import scenario_from_dict

    data = read_toml(sn.bundled_scenario("authors"), ScenarioError)
    for table, message in (({"net_closed": 1.0}, r"published\.source: missing \(required\)"),
                           ({"source": "x", "closed": 1.0}, r"published\.closed: unknown key \(did you mean"),
                           ({"source": "x", "herded": "soon"}, r"published\.herded: must be a number"),
                           ({"source": 3}, r"published\.source: must be a string")):
        d = copy.deepcopy(data)
        d["published"] = table
        with pytest.raises(ScenarioError, match=message):
            scenario_from_dict(d, "a.toml")
