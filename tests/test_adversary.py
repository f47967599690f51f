"""The adversary that splits on purpose ([attackers] strategy = "split";
cpp/include/stringnet/adversary.hpp) as a run reports it, and its keys' errors. The
parting itself (groups, aim points, triggers) is proved in cpp/tests/test_adversary.cpp."""

import pytest

import stringnet as sn
from stringnet.cli import timeline_events
from stringnet.scenario import ScenarioError, scenario_from_dict
from scenario_helpers import modified, paper_dict


def nine_attackers(d: dict, **split) -> None:
    """The paper's world with nine attackers in a 3 x 3 block where its four start."""
    d["attackers"]["positions"] = [[1500.0 + 25.0 * (i % 3), 420.0 + 25.0 * (i // 3)] for i in range(9)]
    d["attackers"]["velocities"] = [[-5.5, -1.5]] * 9
    d["attackers"]["strategy"] = "split"
    d["attackers"]["split"] = {"groups": 3, "trigger": "distance", "distance": 400.0, **split}
    d["simulation"]["duration"] = 200.0


def test_the_paper_swarm_never_splits_on_purpose():
    s = sn.simulate(modified(lambda d: d["simulation"].update(duration=30.0)), record=False).summary
    assert s["attackers_split"] == {"t": None, "groups": 1}
    assert not any("the attackers split" in line for line in timeline_events(s))


def test_a_splitting_swarm_parts_in_three_when_a_defender_comes_near():
    res = sn.simulate(modified(nine_attackers), record=True)
    s = res.summary
    t = s["attackers_split"]["t"]
    assert t is not None and s["attackers_split"]["groups"] == 3
    # Split when a defender was first within 400 m of an attacker (the recorded states).
    import numpy as np
    gap = np.linalg.norm(res.attacker_positions[:, :, None, :] - res.defender_positions[:, None, :, :], axis=-1).min(axis=(1, 2))
    first = res.time[np.argmax(gap <= 400.0)]
    assert t == pytest.approx(first, abs=2 * 0.01)
    line = f"the attackers split into 3 groups at t = {t:.2f} s, each for its own aim point on P"
    assert line in timeline_events(s)
    # The referee sees the swarm come apart after that.
    assert any(e["kind"] in ("split", "dispersed") and e["t"] > t for e in s["swarms"]["events"])


def test_the_split_is_the_same_from_run_to_run():
    a = sn.simulate(modified(nine_attackers), record=False).summary
    b = sn.simulate(modified(nine_attackers), record=False).summary
    assert a["attackers_split"] == b["attackers_split"] and a["t_final"] == b["t_final"]


@pytest.mark.parametrize("split, field, reason", [
    ({"groups": 1}, "attackers.split.groups", "must be at least 2"),
    ({"groups": 65}, "attackers.split.groups", "must be at most 64"),
    ({"distance": 0.0}, "attackers.split.distance", "must be positive"),
    ({"aim_spread": 4.0}, "attackers.split.aim_spread", "must be at most pi"),
])
def test_bad_split_keys_are_named(split, field, reason):
    d = paper_dict()
    nine_attackers(d, **split)
    with pytest.raises(ScenarioError, match=field.replace(".", r"\.") + ".*" + reason):
        scenario_from_dict(d, "x.toml")


def test_an_unknown_strategy_or_trigger_is_named():
    for key, value in (("strategy", "swarm"), ("split.trigger", "sometime")):
        d = paper_dict()
        nine_attackers(d)
        if key == "strategy":
            d["attackers"]["strategy"] = value
        else:
            d["attackers"]["split"]["trigger"] = value
        with pytest.raises(ScenarioError, match=r"attackers\." + key.replace(".", r"\.")):
            scenario_from_dict(d, "x.toml")


def test_the_split_keys_are_a_core_struct_with_documented_defaults():
    p = sn.FlockingParams()
    assert p.strategy == sn.AttackerStrategy.flock
    assert (p.split.groups, p.split.trigger, p.split.distance, p.split.aim_spread) == (
        3, sn.SplitTrigger.distance, 300.0, 1.0)
    with pytest.raises(ValueError, match=r"SplitParams\.groups = 1: must be at least 2"):
        sn.SplitParams(groups=1)
    d = paper_dict()
    nine_attackers(d, trigger="net")
    s = scenario_from_dict(d, "x.toml")
    assert s.params.attackers.strategy == sn.AttackerStrategy.split
    assert s.params.attackers.split.trigger == sn.SplitTrigger.net
