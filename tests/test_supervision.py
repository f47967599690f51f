"""The supervisor (cpp/include/stringnet/supervision.hpp): a plan that is failing is
replaced, and the run's timeline says so; the outcomes that stand in for broken
inequalities (given_up, contained)."""

import copy
import math

import numpy as np
import pytest

import stringnet as sn
from stringnet.cli import main
from stringnet.inputs import read_toml
from stringnet.scenario import ScenarioError, scenario_from_dict, scenario_toml


def read_toml_text(text: str) -> dict:
    import tomllib

    return tomllib.loads(text)


def paper() -> dict:
    return read_toml(sn.bundled_scenario("cdc2019"), ScenarioError)


def summary_of(data: dict) -> dict:
    return sn.simulate(scenario_from_dict(data), record=False).summary


def middle_slot_blocked(supervise: bool) -> dict:
    """The paper's gathering (its place, straight at the slots) with a 30 m block on the
    middle slot: Assumption 1a broken on purpose."""
    d = paper()
    d["strategy"]["gathering_route"] = "direct"
    sim = sn.Simulator(scenario_from_dict(copy.deepcopy(d)))
    while sim.phase != sn.Phase.gathering:
        sim.step()
    plan = sim.summary()
    theta = plan["path_heading"]  # the middle of the semicircle's five slots: theta_df^{g*} + pi / 2
    middle = np.asarray(plan["gathering_center"]) + sn.derive(sim_scenario(d)).rho_df_s * np.array(
        [math.cos(theta), math.sin(theta)])
    d["obstacles"].append({"center": middle.tolist(), "size": [30.0, 30.0]})
    d["strategy"]["supervise"] = supervise
    return d


def sim_scenario(d: dict):
    return scenario_from_dict(copy.deepcopy(d))


def test_the_paper_scenario_runs_to_its_plan_without_a_replan():
    s = summary_of(paper())
    assert s["outcome"] == "herded" and s["replans"] == []
    assert s["phase_times"]["in_place"] < s["phase_times"]["gathered"]  # in their slots before the swarm came


def test_a_slot_inside_an_obstacle_moves_the_gathering_and_the_swarm_is_herded():
    off = summary_of(middle_slot_blocked(supervise=False))
    assert off["outcome"] == "timeout" and off["phase_times"]["in_place"] is None and off["replans"] == []
    on = summary_of(middle_slot_blocked(supervise=True))
    assert on["outcome"] == "herded", on["reason"]
    late = [e for e in on["replans"] if "is late for its slot" in e["why"]]
    assert late and all(e["what"].startswith("the gathering moved") for e in late)
    assert on["phase_times"]["in_place"] > late[0]["t"]  # in place only after the move
    assert [e["t"] for e in on["replans"]] == sorted(e["t"] for e in on["replans"])


def test_a_swarm_held_at_the_semicircle_is_enclosed_where_it_is():
    # epsilon = 1 m: the paper's trigger (the ACoM within epsilon of the semicircle's
    # centre) never fires, the swarm pressing on the open net short of it.
    d = paper()
    d["strategy"].update(epsilon=1.0, supervise=False)
    assert summary_of(copy.deepcopy(d))["outcome"] == "timeout"
    d["strategy"]["supervise"] = True
    s = summary_of(d)
    assert s["outcome"] == "herded", s["reason"]
    (event,) = s["replans"]
    assert event["why"].startswith("the swarm stalled at the semicircle") and "for 30.0 s" in event["why"]
    assert event["what"] == "the net closes round it from where the defenders are"
    assert s["phase_times"]["gathered"] == pytest.approx(event["t"])


def test_run_prints_each_replan_in_the_timeline(tmp_path, capsys):
    path = tmp_path / "blocked.toml"
    path.write_text(scenario_toml(middle_slot_blocked(supervise=True)))
    assert main(["run", str(path)]) == 0
    out = capsys.readouterr().out
    replans = [line for line in out.splitlines() if line.startswith("  replanned at t = ")]
    late = [line for line in replans if "is late for its slot" in line]
    assert late and all(": the gathering moved" in line for line in late)


def test_a_scenario_written_as_toml_reads_back_the_same():
    d = middle_slot_blocked(supervise=True)
    d["description"] = 'quotes " and \\ and a tab\t'
    assert read_toml_text(scenario_toml(d)) == d
    with pytest.raises(ValueError, match="no TOML form"):
        scenario_toml({"x": math.nan})


def test_the_parameters_are_checked_and_the_supervisor_can_be_turned_off():
    p = sn.StrategyParams()
    assert (p.supervise, p.late_margin, p.stall_time, p.stall_distance) == (True, 15.0, 30.0, 10.0)
    with pytest.raises(ValueError, match=r"StrategyParams\.stall_time = 0: must be positive"):
        sn.StrategyParams(stall_time=0.0)
    d = paper()
    d["strategy"]["supervise"] = "yes"
    with pytest.raises(ScenarioError, match=r"strategy\.supervise: must be true or false, got 'yes'"):
        scenario_from_dict(d)


def test_a_safe_area_too_small_for_the_net_ends_contained():
    # S of 70 m: no net fits the paper's interval (the tightest that holds the swarm,
    # 42 + 15 + 5 = 62 m) and S cannot hold it with b_d to spare (62 + 15 + 0.5 m).
    d = paper()
    d["safe_area"]["radius"] = 70.0
    scenario = scenario_from_dict(copy.deepcopy(d))
    derived = sn.derive(scenario)
    assert not sn.safe_area_holds_net(scenario, derived)
    s = summary_of(d)
    assert (s["outcome"], s["reason"]) == (
        "contained", "the net is closed and every attacker is inside the safe area, which cannot hold the net")
    assert s["attackers_in_safe_area"] == 4 and s["defenders_in_safe_area"] < 5
    assert s["phase_times"]["herded"] == pytest.approx(s["t_final"])
    assert s["given_up"] == list(sn.given_up(scenario, derived)) and "contained" in s["given_up"][1]


def test_the_formation_centre_is_the_acom_until_the_net_would_reach_p_then_held_there():
    scenario = scenario_from_dict(paper())
    d = sn.derive(scenario)
    P = scenario.protected_area
    hold = P.radius + d.rho_sn + scenario.params.defenders.radius + d.b_d
    sim = sn.Simulator(scenario)
    while sim.phase != sn.Phase.formation:
        sim.step()
    assert np.allclose(sim.formation_center, sim.acom)  # the paper's law: 700 m out
    # The swarm moved, shape and velocities kept, to rho_ac + 10 m beyond P's boundary on
    # its bearing (every attacker still outside P).
    r, v = np.asarray(sim.attacker_positions), np.asarray(sim.attacker_velocities)
    acom = r.mean(axis=0)
    bearing = (acom - P.center) / np.linalg.norm(acom - P.center)
    sim.set_attackers(r - acom + np.asarray(P.center) + (P.radius + d.rho_ac + 10.0) * bearing, v)
    assert sim.step(), sim.reason
    centre = np.asarray(sim.formation_center)
    assert np.linalg.norm(centre - P.center) == pytest.approx(hold, rel=1e-12)
    away = (np.asarray(sim.acom) - P.center) / np.linalg.norm(np.asarray(sim.acom) - P.center)
    assert np.allclose((centre - P.center) / hold, away, atol=1e-12)  # on the swarm's bearing from P


def test_a_closed_net_held_off_p_herds_though_a_defender_is_off_its_place():
    # A short warning (every_world's c000-r037): the swarm 350-600 m out reaches the net
    # while it closes near P; the net closes but does not settle round the held centre.
    from stringnet.fields import field_scenario

    keys = {"n_attackers": [3, 8], "n_defenders": [5, 8], "n_obstacles": [1, 8], "obstacle_size": [20.0, 250.0],
            "on_route": 0.6, "n_near_p": [0, 2], "net_fits": False, "swarm_holds": True, "defender_start": "near_p",
            "attacker_distance": [350.0, 600.0]}
    base = paper()
    base["strategy"]["tracking_bound"] = "peak"
    seed = 6301342622773477660
    world = field_scenario(base, keys, seed)
    world.sensing.seed = seed
    s = sn.simulate(world, record=False).summary
    assert s["outcome"] == "herded", s["reason"]
    (unsettled,) = [e for e in s["replans"] if e["what"] == "herding starts with the defenders where they are"]
    assert unsettled["why"].startswith("the net closed at t = ")
    assert unsettled["t"] == pytest.approx(s["phase_times"]["net_closed"] + world.strategy.stall_time, abs=0.011)


def test_a_net_that_lags_its_places_as_a_whole_still_forms_its_strings():
    """frontier's c012-r001 (5 defenders, 0.6 of the attackers' accel): the swarm stalls at
    the semicircle before one open-net string has formed, and the net then circles P
    behind its places, its two ends never in place at once. The string forms once the two
    stand to each other as their places do, and the net closes (it never did when each
    end had to be in place)."""
    from stringnet.campaign import build_scenario, bundled_campaign, load_campaign

    campaign = load_campaign(bundled_campaign("frontier"))
    run = {r["run_id"]: r for r in campaign.runs()}["c012-r001"]
    values = {k: v for k, v in run.items() if k not in ("run_id", "seed", "cell")}
    sim = sn.Simulator(build_scenario(campaign.spec(), values, run["seed"]))
    while sim.phase != sn.Phase.formation:
        sim.step()
    missing = [k for k, formed in enumerate(sim.strings) if not formed]
    assert 0 in missing  # the open net's first string: not formed while gathering
    while sim.phase == sn.Phase.formation and sim.summary()["t_final"] < 900.0:
        sim.step()
    s = sim.summary()
    assert s["phase_times"]["net_closed"] is not None and all(sim.strings), s["outcome"]


def every_world_run(run_id: str, net_fit: bool):
    """One world of the every_world campaign as its sweep draws it."""
    from stringnet.campaign import build_scenario, bundled_campaign, load_campaign

    campaign = load_campaign(bundled_campaign("every_world"))
    (run,) = [r for r in campaign.runs() if r["run_id"] == run_id]
    values = {k: v for k, v in run.items() if k not in ("run_id", "seed", "cell")}
    scenario = build_scenario(campaign.spec(), values, run["seed"])
    scenario.strategy.net_fit = net_fit
    return scenario


def test_a_net_whose_place_an_obstacle_blocks_stands_off_it_and_is_herded():
    # A short-warning world whose swarm stops beside an obstacle: the polygon round the
    # held ACoM has a place inside the obstacle's zone, and its closing is re-planned to
    # the end without ever closing. Fitted, the net stands off the obstacle and herds.
    off = sn.simulate(every_world_run("c000-r005", net_fit=False), record=False).summary
    assert off["outcome"] == "timeout"
    assert off["replans"] and not any("place of the net" in e["why"] for e in off["replans"])
    on = sn.simulate(every_world_run("c000-r005", net_fit=True), record=False).summary
    assert on["outcome"] == "herded", on["reason"]
    fits = [e for e in on["replans"] if e["why"] == "a place of the net is within its margin of an obstacle"]
    assert fits and fits[0]["what"].startswith("the net stands ") and fits[0]["what"].endswith("(every place clear)")
    assert fits[0]["t"] == pytest.approx(on["phase_times"]["gathered"])  # fitted as the formation starts


def test_the_net_fit_is_a_documented_strategy_switch():
    assert sn.StrategyParams().net_fit is True
    d = paper()
    d["strategy"]["net_fit"] = 1
    with pytest.raises(ScenarioError, match=r"strategy\.net_fit: must be true or false, got 1"):
        scenario_from_dict(d)
