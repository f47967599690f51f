"""Planned gathering: defenders go round obstacles to their slots along tracked references."""

import numpy as np
import pytest

import stringnet as sn
from scenario_helpers import modified

# An obstacle between the defenders' start near P and their gathering slots.
BLOCK = {"center": [300.0, -60.0], "size": [120.0, 120.0]}


def blocked(route):
    def mod(d):
        d["obstacles"].append(dict(BLOCK))
        d.setdefault("strategy", {})["gathering_route"] = route
    return modified(mod)


def rect_distance(center, size, p):
    d = np.maximum(np.abs(np.asarray(p) - center) - np.asarray(size) / 2, 0.0)
    return np.hypot(d[..., 0], d[..., 1])


def test_defenders_behind_an_obstacle_go_round_it_to_their_slots():
    assert sn.StrategyParams().gathering_route == sn.GatheringRoute.planned  # the default
    s = sn.simulate(blocked("planned"), record=False).summary
    assert s["outcome"] == "herded", s["reason"]
    assert s["phase_times"]["gathered"] is not None and s["max_ratios"]["do"] < 1
    # Straight at the slots, the same defenders hit it.
    s = sn.simulate(blocked("direct"), record=False).summary
    assert s["outcome"] == "collision" and s["reason"].startswith("defender") and "obstacle 3" in s["reason"]


def test_the_planned_routes_keep_off_the_obstacles():
    scenario = blocked("planned")
    sim = sn.Simulator(scenario)
    while sim.phase != sn.Phase.gathering:
        assert sim.step()
    routes = sim.summary()["defender_routes"]
    assert len(routes) == 5
    st = scenario.strategy
    r_hat = scenario.params.defenders.obstacle.potential.R_hat
    around = 0
    for route in routes:
        pts = np.asarray(route)
        for o in scenario.obstacles:
            gap = rect_distance(o.center, [o.width, o.height], pts)
            # Outside the rectangle by the defender's contour offset (>= 0), R_hat and the clearance;
            # an end nearer than that brings the bound down to it (its corner arcs then cut 1 cm).
            bound = min(r_hat + st.path_clearance, 0.999 * min(gap[0], gap[-1]) - 0.01)
            assert gap.min() >= bound - 1e-6
        around += rect_distance(BLOCK["center"], BLOCK["size"], pts).min() < 40.0
    assert around >= 1  # some route does go round the block, close by


@pytest.mark.parametrize(
    "strategy, message",
    [
        ({"gathering_route": "teleport"}, r"strategy\.gathering_route: must be one of planned, direct, got 'teleport'"),
        ({"path_input": 1.5}, r"strategy\.path_input = 1\.5: must be at most 1"),
        ({"path_clearance": -1.0}, r"strategy\.path_clearance = -1: must be non-negative"),
        ({"path_fillet": 0.0}, r"strategy\.path_fillet = 0: must be positive"),
    ],
)
def test_bad_planning_keys_name_the_key_and_the_rule(strategy, message):
    with pytest.raises(sn.ScenarioError, match=message):
        modified(lambda d: d.setdefault("strategy", {}).update(strategy))


def test_the_gathering_formation_is_the_farthest_that_fits_and_is_reported():
    s = sn.simulate(sn.load_scenario(sn.bundled_scenario()), record=False).summary
    g = s["gathering"]
    # Chosen with the 10 s lead; kept while the defenders stay ahead (the lead at the last check).
    assert g["found"] and g["lead_time"] >= 0.0
    assert g["distance_from_p"] > s["derived"]["rho_df_g"] + 300.0  # well beyond the paper's rule here
    # Where the paper's rule would put it with the defenders going straight: rho_df_g from P.
    direct = sn.simulate(modified(lambda d: d.setdefault("strategy", {}).update(gathering_route="direct")),
                         record=False).summary
    assert not direct["gathering"]["found"]
    assert np.linalg.norm(direct["gathering_center"]) == pytest.approx(direct["derived"]["rho_df_g"], rel=1e-6)


def test_no_formation_that_fits_is_a_warning_before_the_run():
    slow = modified(lambda d: d.setdefault("strategy", {}).update(gathering_lead=500.0))
    assert any(w.startswith("no gathering formation fits along the attackers' expected path")
               for w in sn.broken_assumptions(slow, sn.derive(slow)))
