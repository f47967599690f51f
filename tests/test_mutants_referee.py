"""Crafted cases that the mutation check (tests/mutation/run) found no test for: the start
state's ratios, "wholly inside S", the attackers' goal law, and the defence's rules for
forming strings, starting the formation and starting to herd, each pinned on one step."""

import itertools

import numpy as np
import pytest

import stringnet as sn
from scenario_helpers import modified, polygon_angles


def stepped_to(phase: sn.Phase, scenario=None) -> sn.Simulator:
    sim = sn.Simulator(scenario or sn.load_scenario(sn.bundled_scenario()))
    while sim.phase != phase:
        assert sim.step(), sim.reason
    return sim


def gathering_slots(sim) -> np.ndarray:
    """The semicircle's slots by role: r_df^g + rho_df^s (cos, sin)(theta_g + pi k / (N_d - 1))."""
    s = sim.summary()
    n = len(sim.roles)
    angles = s["path_heading"] - np.pi / 2 + np.pi * np.arange(n) / (n - 1)
    return np.asarray(s["gathering_center"]) + sim.derived.rho_df_s * np.column_stack([np.cos(angles),
                                                                                        np.sin(angles)])


def by_role(sim, places) -> np.ndarray:
    """Defender positions (by defender index) that put role k's defender at places[k]."""
    r = np.empty_like(places)
    r[sim.roles] = places
    return r


# ---------------------------------------------------------------- the ratios of the start state

def test_two_attackers_farther_apart_than_the_neighbour_radius_still_give_their_ratio():
    """Attackers 100 m apart, past the 60 m neighbour radius (no neighbour in the grid): the
    aa ratio is R_hat / the nearest distance all the same, 6 / 100."""
    lone = [[1500.0, 400.0], [1600.0, 400.0], [1500.0, 700.0], [1800.0, 700.0]]
    scenario = modified(lambda d: d["attackers"].update(positions=lone))
    ratios = sn.Simulator(scenario).summary()["max_ratios"]
    assert ratios["aa"] == pytest.approx(scenario.params.attackers.neighbor.potential.R_hat / 100.0)


def test_a_defender_near_an_obstacle_raises_the_defenders_obstacle_ratio_only():
    """Defender 0 beside an obstacle, every attacker far from all of them: do > 0, ao = 0."""
    scenario = sn.load_scenario(sn.bundled_scenario())
    o = scenario.obstacles[2]
    near = np.asarray(o.center) - [0.0, o.height / 2 + 12.0]  # 12 m below its lower side
    r = np.asarray(scenario.defender_positions).copy()
    r[0] = near
    scenario.defender_positions = r
    a = np.array([[-800.0, -900.0], [-700.0, -900.0], [-800.0, -800.0], [-700.0, -800.0]])
    scenario.attacker_positions = a
    ratios = sn.Simulator(scenario).summary()["max_ratios"]
    assert ratios["do"] > 0.0 and ratios["ao"] == 0.0


def test_wholly_inside_s_counts_the_bodys_radius():
    """Two attackers whose centres are inside S, one within rho_a of its edge: one is wholly
    inside (|r - c| + rho_a <= rho_s), the other is not."""
    scenario = sn.load_scenario(sn.bundled_scenario())
    S, rho_a = scenario.safe_area, scenario.params.attackers.radius
    c = np.asarray(S.center)
    sim = stepped_to(sn.Phase.gathering, scenario)
    straddling = c + [S.radius - rho_a / 2, 0.0]
    inside = c + [-(S.radius - 2 * rho_a), 0.0]
    far = np.array([[-400.0, 600.0], [-600.0, 600.0]])  # outside S, clear of everything
    sim.set_attackers(np.vstack([straddling, inside, far]), np.zeros((4, 2)))
    assert sim.step() and sim.outcome == "running"
    after = np.linalg.norm(np.asarray(sim.attacker_positions) - c, axis=1)
    assert after[0] + rho_a > S.radius >= after[1] + rho_a
    assert sim.summary()["attackers_in_safe_area"] == 1


# ---------------------------------------------------------------- the attackers' law

def test_a_lone_attacker_flies_the_goal_law_with_its_damping_and_drag():
    """Attackers far from each other, the defenders, the strings and the obstacles: each input is
    u = k_goal (r_P - r) - k_v v + C_d v, saturated at u_ma."""
    scenario = sn.load_scenario(sn.bundled_scenario())
    a = scenario.params.attackers
    drag = scenario.params.environment.drag
    sim = sn.Simulator(scenario)
    r = np.array([[-300.0, -300.0], [-300.0, 300.0], [300.0, -300.0], [-500.0, 0.0]])
    v = np.array([[4.0, 1.0], [0.0, -3.0], [-2.0, 2.0], [1.0, 0.5]])
    sim.set_attackers(r, v)
    sim.step()
    for i in range(4):
        u = a.k_goal * (np.asarray(scenario.protected_area.center) - r[i]) - a.k_goal_velocity * v[i] + drag * v[i]
        assert np.linalg.norm(u) < a.max_accel  # unsaturated, so every term shows
        np.testing.assert_allclose(sim.attacker_controls[i], u, rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------- the defence's rules

def test_while_gathering_a_string_forms_only_between_two_defenders_in_place():
    sim = stepped_to(sn.Phase.gathering, modified(lambda d: d["strategy"].update(gathering_route="direct")))
    slots = gathering_slots(sim)
    n = len(sim.roles)
    away = slots + 3 * sim.derived.b_close * np.array([1.0, 0.0])  # every defender off its slot...
    away[[0, 2]] = slots[[0, 2]]  # ...but roles 0 and 2: no two neighbours in place
    sim.set_defenders(by_role(sim, away), np.zeros((n, 2)))
    assert sim.step() and sim.phase == sn.Phase.gathering
    assert not any(sim.strings)
    away[1] = slots[1]  # role 1 too: the strings 0-1 and 1-2 form
    sim.set_defenders(by_role(sim, away), np.zeros((n, 2)))
    assert sim.step()
    assert list(sim.strings) == [True, True] + [False] * (n - 2)


def gathered_with_attackers(attackers):
    """Every defender on its gathering slot, at rest, the attackers (at rest) where given."""
    sim = stepped_to(sn.Phase.gathering, modified(lambda d: d["strategy"].update(gathering_route="direct")))
    slots = gathering_slots(sim)
    sim.set_defenders(by_role(sim, slots), np.zeros_like(slots))
    attackers = np.asarray(attackers(np.asarray(sim.summary()["gathering_center"]), sim), dtype=float)
    sim.set_attackers(attackers, np.zeros_like(attackers))
    return sim


def swarm(center, sim, straggler: float):
    """Three attackers round `center` and one (attacker 0) `straggler` x rho_ac from it behind
    the semicircle's open side, their mean at `center` exactly."""
    heading = sim.summary()["path_heading"]
    back = -np.array([np.cos(heading), np.sin(heading)])  # toward where the swarm comes from
    d = straggler * sim.derived.rho_ac * back
    angles = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    ring = 8.0 * np.column_stack([np.cos(angles), np.sin(angles)])
    return np.vstack([center + d, center - d / 3 + ring])


def test_the_formation_starts_once_gathered_with_the_swarm_in_its_connectivity_region():
    sim = gathered_with_attackers(lambda c, sim: swarm(c, sim, straggler=0.5))
    assert sim.step() and sim.phase == sn.Phase.formation


def test_a_straggler_outside_the_connectivity_region_holds_the_formation_back():
    """The same gathering, attacker 0 at 1.5 rho_ac from the swarm's centre (the last attacker
    near it): the swarm's spread is its largest distance, so the defenders keep gathering."""
    sim = gathered_with_attackers(lambda c, sim: swarm(c, sim, straggler=1.5))
    assert sim.step() and sim.outcome == "running"
    assert sim.phase == sn.Phase.gathering


def formation_around_the_swarm(displaced_role: int):
    """In formation, the defenders at rest on their polygon places round the swarm's centre C
    but the one of `displaced_role`, 3 b_close farther out; the attackers round C."""
    sim = stepped_to(sn.Phase.formation, modified(lambda d: d["strategy"].update(formation_route="direct")))
    assert not sim.strings[-1]
    C = np.array([300.0, 150.0])
    angles = np.pi / 2 + 2 * np.pi * np.arange(4) / 4
    sim.set_attackers(C + 8.0 * np.column_stack([np.cos(angles), np.sin(angles)]), np.zeros((4, 2)))
    n = len(sim.roles)
    theta = polygon_angles(sim.summary()["path_heading"] - np.pi / 2, n)
    radius = np.full(n, sim.derived.rho_sn)
    radius[displaced_role] += 3 * sim.derived.b_close
    places = C + radius[:, None] * np.column_stack([np.cos(theta), np.sin(theta)])
    sim.set_defenders(by_role(sim, places), np.zeros((n, 2)))
    return sim


def test_the_closing_string_waits_for_both_of_its_defenders():
    """Role 0 off its place: the string between the last role and role 0 does not close."""
    sim = formation_around_the_swarm(displaced_role=0)
    assert sim.step() and sim.phase == sn.Phase.formation
    assert not sim.strings[-1] and all(sim.strings[:-1])


def test_herding_waits_for_every_defender_in_place_after_the_net_closes():
    """Role 1 off its place, the closing string's two ends in place: the net closes, and the
    defenders stay in formation until role 1 is in place too."""
    sim = formation_around_the_swarm(displaced_role=1)
    assert sim.step() and all(sim.strings)
    assert sim.phase == sn.Phase.formation


def test_the_slots_go_to_the_defenders_by_least_total_distance():
    """Straight routes, the paper's defenders listed as 1, 3, 2, 0, 4: the least total distance
    gives slots 0, 1, 2 to defenders 1, 2, 0 (a 3-cycle, not its own inverse: the paper's order
    has a reflection there, which is). The roles are that assignment."""
    def reordered(d):
        d["strategy"].update(gathering_route="direct")
        p = d["defenders"]["positions"]
        d["defenders"]["positions"] = [p[1], p[3], p[2], p[0], p[4]]
    sim = stepped_to(sn.Phase.gathering, modified(reordered))
    slots = gathering_slots(sim)
    r = np.asarray(sim.defender_positions)

    def total(roles):
        return sum(np.linalg.norm(r[j] - slots[k]) for k, j in enumerate(roles))

    best, second = sorted(itertools.permutations(range(len(slots))), key=total)[:2]
    assert total(second) - total(best) > 1.0  # one clear least
    assert list(best) == [1, 2, 0, 3, 4] and list(np.argsort(best)) != list(best)
    assert list(sim.roles) == list(best)


def test_a_defender_in_place_is_pushed_away_from_a_defender_that_comes_close():
    """Straight routes, every defender at rest on its slot: no input to speak of. Role 1's
    defender then 10 m from role 0's (within the 19 m blend, beyond R_hat = 5 m): role 0's
    input is the defenders' avoidance alone (about 0.09 m/s^2 with mu = 0.5), away from role 1."""
    sim = stepped_to(sn.Phase.gathering, modified(lambda d: d["strategy"].update(gathering_route="direct")))
    slots = gathering_slots(sim)
    n = len(sim.roles)
    sim.set_defenders(by_role(sim, slots), np.zeros((n, 2)))
    assert sim.step()
    assert np.linalg.norm(sim.defender_controls[sim.roles[0]]) < 1e-3
    places = gathering_slots(sim)
    toward = (places[1] - places[0]) / np.linalg.norm(places[1] - places[0])
    places[1] = places[0] + 10.0 * toward
    sim.set_defenders(by_role(sim, places), np.zeros((n, 2)))
    assert sim.step() and sim.outcome == "running"
    u = np.asarray(sim.defender_controls[sim.roles[0]])
    assert np.linalg.norm(u) > 0.05 and np.dot(u, -toward) > 0.99 * np.linalg.norm(u)


def test_the_papers_herding_law_alone_brings_the_net_into_the_safe_area():
    """Without a planned herding route the virtual agent follows -k (r - r_s) (and its
    obstacle and P terms): the paper scenario is herded."""
    s = sn.simulate(modified(lambda d: d["strategy"].update(herding_route="direct")), record=False).summary
    assert s["outcome"] == "herded", s["reason"]
    assert not s["herding_route"]["found"]
