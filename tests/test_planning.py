"""Planned gathering: defenders go round obstacles to their slots along tracked references."""

import numpy as np
import pytest

import stringnet as sn
from scenario_helpers import modified, polygon_angles

# An obstacle between the defenders' start near P and their gathering slots.
BLOCK = {"center": [150.0, -35.0], "size": [60.0, 60.0]}


def blocked(route, safety_filter=True):
    def mod(d):
        d["obstacles"].append(dict(BLOCK))
        d.setdefault("strategy", {})["gathering_route"] = route
        d["safety"] = {"filter": safety_filter}
    return modified(mod)


def rect_distance(center, size, p):
    d = np.maximum(np.abs(np.asarray(p) - center) - np.asarray(size) / 2, 0.0)
    return np.hypot(d[..., 0], d[..., 1])


def test_defenders_behind_an_obstacle_go_round_it_to_their_slots():
    assert sn.StrategyParams().gathering_route == sn.GatheringRoute.planned  # the default
    s = sn.simulate(blocked("planned"), record=False).summary
    assert s["outcome"] == "herded", s["reason"]
    assert s["phase_times"]["gathered"] is not None and s["max_ratios"]["do"] < 1
    # Straight at the slots with the paper's law alone, the same defenders hit it; the
    # safety filter keeps them off it (the potentials then take them round).
    s = sn.simulate(blocked("direct", safety_filter=False), record=False).summary
    assert s["outcome"] == "collision" and s["reason"].startswith("defender") and "obstacle 3" in s["reason"]
    s = sn.simulate(blocked("direct"), record=False).summary
    assert s["outcome"] == "herded", s["reason"]
    assert s["max_ratios"]["do"] < 1 and max(s["saturation"]["gathering"]["filtered"]) > 0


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
    # Asked for more lead than any fitting formation gives: the one with the most, said.
    slow = modified(lambda d: d.setdefault("strategy", {}).update(gathering_lead=500.0))
    notes = [w for w in sn.broken_assumptions(slow, sn.derive(slow)) if "gathering formation" in w]
    assert len(notes) == 1 and notes[0].startswith("the gathering formation that fits gives the defenders only ")
    assert notes[0].endswith("s of the 500 s lead asked (strategy.gathering_lead)")
    lead = float(notes[0].split("only ")[1].split(" s")[0])
    assert 0.0 <= lead < 500.0
    # Defenders 5 km behind P reach no formation before the attackers: the paper's place.
    far = modified(lambda d: d["defenders"].update(positions=[[-5000.0 - 30 * k, 30.0 * k] for k in range(5)]))
    assert any(w.startswith("no gathering formation fits along the attackers' expected path")
               for w in sn.broken_assumptions(far, sn.derive(far)))


def test_the_net_closes_along_arcs_round_the_swarm():
    assert sn.StrategyParams().formation_route == sn.FormationRoute.arcs  # the default
    scenario = sn.load_scenario(sn.bundled_scenario())
    r = sn.simulate(scenario)
    s = r.summary
    assert s["outcome"] == "herded", s["reason"]
    forming = r.phase == sn.Phase.formation.value
    roles = s["roles"]
    rel = r.defender_positions[forming][:, roles] - r.acom[forming][:, None, :]
    # Angles about the ACoM from the polygon's reference direction, in role order:
    # the turns grow with the role, so neighbours never swap (each gap stays positive)
    # and the ring never folds over itself (the gaps add up to less than a turn).
    # (Read from pi / (2 N_d) before it: the last role ends pi / N_d short of a full turn.)
    # The first place's angle less pi / N_d is the polygon's reference direction.
    theta_s = polygon_angles(s["path_heading"] - np.pi / 2, len(roles))[0] - np.pi / len(roles)
    angle = np.mod(np.arctan2(rel[..., 1], rel[..., 0]) - theta_s + np.pi / (2 * len(roles)), 2 * np.pi)
    gaps = np.diff(angle, axis=1)
    assert gaps.min() > 0.0 and gaps.sum(axis=1).max() < 2 * np.pi
    # No defender cuts a chord toward the swarm: each stays on its arc, within b_d of
    # the net's radius (straight at their places, the closing ones are pushed in to the
    # connectivity region's edge: 48 m from the ACoM here, with rho_ac = 42 m).
    assert np.linalg.norm(rel, axis=2).min() > s["derived"]["rho_sn"] - s["derived"]["b_d"]


def test_the_herding_route_keeps_the_nets_footprint_off_the_obstacles():
    assert sn.StrategyParams().herding_route == sn.HerdingRoute.planned  # the default
    scenario = sn.load_scenario(sn.bundled_scenario())
    r = sn.simulate(scenario)
    h = r.summary["herding_route"]
    assert h["planned"] and h["found"] and h["duration"] > 0.0
    path = np.asarray(h["path"])
    np.testing.assert_allclose(path[-1], scenario.safe_area.center, atol=1e-9)  # it ends in r_s
    assert np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)) == pytest.approx(h["length"], rel=1e-3)
    # Theorem 2's footprint rho_sn + rho_d + rho_bar and the herding clearance, plus the
    # virtual agent's R_hat: kept from every rectangle (the route's 5 m samples, and the
    # recorded virtual agent while it tracked the route).
    d = r.summary["derived"]
    keep = d["herd_clearance"] + scenario.params.herding.obstacle.potential.R_hat
    herding = r.phase == sn.Phase.herding.value
    for ob in scenario.obstacles:
        size = np.array([ob.width, ob.height])
        assert rect_distance(ob.center, size, path).min() >= keep - 1e-6
        assert rect_distance(ob.center, size, r.virtual_agent[herding]).min() >= keep - 2.0
    # The paper's law alone: no route.
    direct = sn.simulate(modified(lambda d: d["strategy"].update(herding_route="direct")), record=False).summary
    assert direct["outcome"] == "herded" and not direct["herding_route"]["found"] and direct["herding_route"]["path"] == []


def test_overview_png_draws_the_plan(tmp_path, monkeypatch):
    # The overview carries the gathering formation and the herding route, at their places.
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from stringnet import plot

    scenario = sn.load_scenario(sn.bundled_scenario())
    result = sn.simulate(scenario)
    saved = {}
    monkeypatch.setattr(plt, "close", lambda fig: saved.setdefault("fig", fig))
    plot.plot_overview(result, scenario, tmp_path / "overview.png")
    ax = saved["fig"].axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    route = np.column_stack(lines["herding route (net's centre)"].get_data())
    np.testing.assert_allclose(route, result.summary["herding_route"]["path"])
    arc = np.column_stack(lines["gathering formation"].get_data())
    radius = np.linalg.norm(arc - result.summary["gathering_center"], axis=1)
    np.testing.assert_allclose(radius, result.summary["derived"]["rho_df_s"])
    assert (tmp_path / "overview.png").stat().st_size > 0


def test_the_clutter_scenario_herds_round_the_obstacles():
    # The authors' scale: 8 attackers about 1 km out, 8 defenders from spread starts, six
    # obstacles of 110-240 m, S of radius about 2 rho_ac; an 85 m gap on the straight way
    # to S, narrower than the net, that the herding route goes round.
    scenario = sn.load_scenario(sn.bundled_scenario("clutter"))
    assert len(scenario.obstacles) == 6 and all(110 <= max(o.width, o.height) <= 250 for o in scenario.obstacles)
    r = sn.simulate(scenario)
    s = r.summary
    assert s["outcome"] == "herded", s["reason"]
    assert all(v < 1 for v in s["max_ratios"].values()) and s["contacts"]["count"] == 0
    assert 1.8 < scenario.safe_area.radius / s["derived"]["rho_ac"] < 2.2
    # Every defender had a planned route, and the net's centre took a route that keeps
    # Theorem 2's footprint off every obstacle: longer than the straight line by a third.
    assert len(s["defender_routes"]) == 8 and all(len(route) > 1 for route in s["defender_routes"])
    h = s["herding_route"]
    path = np.asarray(h["path"])
    assert h["found"] and h["length"] > 1.15 * np.linalg.norm(path[-1] - path[0])
    keep = s["derived"]["herd_clearance"] + scenario.params.herding.obstacle.potential.R_hat
    west, east = scenario.obstacles[2], scenario.obstacles[5]
    assert east.center[0] - east.width / 2 - (west.center[0] + west.width / 2) < 2 * keep  # too narrow
    # At the gap's latitudes the route runs east of the eastern obstacle, not through the gap.
    beside = np.abs(path[:, 1] - east.center[1]) <= east.height / 2
    assert beside.any() and (path[beside, 0] >= east.center[0] + east.width / 2 + keep - 1e-6).all()
    for ob in scenario.obstacles:
        assert rect_distance(ob.center, np.array([ob.width, ob.height]), path).min() >= keep - 1e-6


def test_both_ends_close_the_net_in_half_the_turn():
    # The default split turns the paper's polygon by about -pi / 2: D_1 and D_N go round
    # opposite sides and the closing string forms behind the swarm; the paper's keeps D_1
    # nearly still and sends D_N almost half a turn round one side. A string's middle,
    # not a defender, faces the swarm's heading theta_ac*.
    assert sn.StrategyParams().formation_split == sn.FormationSplit.both_ends
    turns, durations, d_ac_max, ahead = {}, {}, {}, {}
    for split in ("both_ends", "paper"):
        scenario = modified(lambda d: d["strategy"].update(formation_split=split))
        r = sn.simulate(scenario)
        assert r.summary["outcome"] == "herded", r.summary["reason"]
        forming = np.flatnonzero(r.phase == sn.Phase.formation.value)
        roles = r.summary["roles"]
        rel = r.defender_positions[forming][:, roles] - r.acom[forming][:, None, :]
        angle = np.unwrap(np.arctan2(rel[..., 1], rel[..., 0]), axis=0)
        turns[split] = angle[-1] - angle[0]
        durations[split] = r.time[forming[-1]] - r.time[forming[0]]
        d_ac_max[split] = r.summary["derived"]["d_ac_max"]
        # The nearest defender to the heading, at the formation's end.
        off = np.angle(np.exp(1j * (angle[-1] - r.summary["path_heading"])))
        ahead[split] = np.abs(off).min()
    n = len(turns["paper"])
    both, paper = turns["both_ends"], turns["paper"]
    assert both[0] < 0.0 < both[-1] and np.abs(both).max() < 0.75 * np.abs(paper).max()
    assert paper.min() > -0.2 and paper[-1] > np.pi * (n - 1) / n  # measured about the ACoM
    assert durations["both_ends"] < 0.75 * durations["paper"]
    assert d_ac_max["both_ends"] < 0.7 * d_ac_max["paper"]  # the longest arc pi / 2 against 4 pi / 5
    # N_d = 5: the paper's polygon has a defender 18 degrees off the heading; both ends
    # put the heading mid-string, pi / 5 from the nearest defender.
    assert ahead["paper"] < 0.5 * np.pi / n and ahead["both_ends"] == pytest.approx(np.pi / n, abs=0.1)


def test_no_herding_route_is_a_warning_before_the_run():
    # S (at (-500, 1000), radius 95 m) walled in on every side but for a 40 m opening:
    # no net's footprint gets through.
    walls = [{"center": [-500.0, 1160.0], "size": [380.0, 40.0]},   # north
             {"center": [-500.0, 840.0], "size": [380.0, 40.0]},    # south
             {"center": [-670.0, 1000.0], "size": [40.0, 360.0]},   # west
             {"center": [-330.0, 1100.0], "size": [40.0, 160.0]},   # east, north of the opening
             {"center": [-330.0, 900.0], "size": [40.0, 160.0]}]    # east, south of it
    boxed = modified(lambda d: d["obstacles"].extend(walls))
    notes = sn.broken_assumptions(boxed, sn.derive(boxed))
    (note,) = [w for w in notes if w.startswith("no herding route for the net from the expected gathering center to S")]
    # The widest route instead: through the 40 m opening, a small share of the net's growth.
    share = float(note.split("the widest keeps ")[1].split(" %")[0])
    assert 0.0 < share < 50.0, note
    plain = sn.load_scenario(sn.bundled_scenario())
    assert not any("no herding route" in w for w in sn.broken_assumptions(plain, sn.derive(plain)))


def test_route_deconfliction_starts_the_longest_route_at_once_and_holds_back_one_that_would_meet_it():
    """Routes are fixed longest first (the formation is in place when the longest ends):
    it leaves at once, and a route whose reference would come within the defenders'
    blending distance of one already fixed waits at its start (its defender at rest, no
    input) until it clears. Starts where the second longest route would meet the longest."""
    starts = [[49.2, 112.9], [81.7, 69.6], [-50.3, -31.4], [-44.7, -73.6], [-21.5, 86.1]]
    def mod(d):
        d["defenders"]["positions"] = starts
        d["obstacles"].append(dict(BLOCK))
    scenario = modified(mod)
    sim = sn.Simulator(scenario)
    while sim.phase != sn.Phase.gathering:
        assert sim.step()
    for _ in range(30):  # 0.3 s into the gathering
        assert sim.step()
    roles = sim.roles
    lengths = [np.sum(np.linalg.norm(np.diff(np.asarray(r), axis=0), axis=1)) for r in sim.summary()["defender_routes"]]
    u = np.linalg.norm(sim.defender_controls, axis=1)[roles]  # by role
    speed = np.linalg.norm(sim.defender_velocities, axis=1)[roles]
    longest = int(np.argmax(lengths))
    asked = scenario.strategy.path_input * scenario.params.defenders.max_accel
    assert u[longest] > 0.5 * asked and speed[longest] > 1.0  # under way
    waiting = [k for k in range(len(roles)) if u[k] < 1e-6 and speed[k] < 1e-6]
    assert waiting and longest not in waiting  # someone does wait: the de-confliction acted
