"""The referee: strings that hold, a net that must hold every attacker, an honest herded,
coincident agents as collisions, saturation reported."""

import numpy as np
import pytest

import stringnet as sn
from scenario_helpers import modified, net_facing_up, polygon_angles


def stepped_to(phase: sn.Phase, scenario=None) -> sn.Simulator:
    """The paper scenario stepped until the defenders enter `phase`."""
    sim = sn.Simulator(scenario or sn.load_scenario(sn.bundled_scenario()))
    while sim.phase != phase:
        assert sim.step(), sim.reason
    return sim


def ring(center, radius, n, phase=0.0):
    angles = phase + 2 * np.pi * np.arange(n) / n
    return np.asarray(center) + radius * np.column_stack([np.cos(angles), np.sin(angles)])


@pytest.fixture(scope="module")
def herding():
    return stepped_to(sn.Phase.herding)


def test_the_net_is_closed_when_herding_starts(herding):
    assert all(herding.strings) and herding.outcome == "running"


def test_an_attacker_outside_the_net_when_it_closes_has_escaped():
    sim = stepped_to(sn.Phase.formation)
    assert not sim.strings[-1]  # the closing string is still missing
    # The defenders on their polygon places around the attackers' centre C, so that the closing
    # string forms at once; attacker 0 far outside the polygon, the others inside it, their mean C.
    C = np.array([300.0, 150.0])
    d = np.array([0.0, 150.0])
    attackers = np.vstack([C + d, C - d / 3 + ring([0.0, 0.0], 8.0, 3)])
    assert np.allclose(attackers.mean(axis=0), C)
    nd = len(sim.roles)
    theta_g = sim.summary()["path_heading"] - np.pi / 2
    angles = polygon_angles(theta_g, nd)
    r = np.empty((nd, 2))
    r[sim.roles] = C + sim.derived.rho_sn * np.column_stack([np.cos(angles), np.sin(angles)])
    sim.set_defenders(r, np.zeros_like(r))
    sim.set_attackers(attackers, np.zeros_like(attackers))
    assert sim.step() and all(sim.strings)  # closed between steps
    assert not sim.step()
    assert sim.outcome == "escaped" and sim.reason == "attacker 0 was outside the net when it closed"


def place_net(sim, center, radius, attackers):
    """Defenders on a ring in role order (so the polygon is the ring), attackers where given."""
    roles = sim.roles
    r = np.empty((len(roles), 2))
    r[roles] = ring(center, radius, len(roles))
    sim.set_defenders(r, np.zeros_like(r))
    sim.set_attackers(np.asarray(attackers, dtype=float), np.zeros((len(attackers), 2)))


def test_an_attacker_placed_outside_the_closed_net_has_escaped():
    sim = stepped_to(sn.Phase.herding)
    assert sim.step()  # the net's first judged step: every attacker inside it
    center = np.array([0.0, 600.0])  # open ground, clear of P, S and the obstacles
    inside = ring(center, 20.0, 4)
    place_net(sim, center, 80.0, np.vstack([inside[:3], center + [200.0, 0.0]]))
    assert not sim.step()
    assert sim.outcome == "escaped" and sim.reason == "attacker 3 is outside the closed net"


def test_herded_waits_for_every_defender_to_be_inside_the_safe_area():
    scenario = sn.load_scenario(sn.bundled_scenario())
    S = scenario.safe_area
    center = np.asarray(S.center)
    attackers = ring(center, 20.0, 4)
    # All attackers inside S and inside the closed net, one defender a metre outside S: running.
    sim = stepped_to(sn.Phase.herding, scenario)
    place_net(sim, center, 80.0, attackers)
    r = np.asarray(sim.defender_positions).copy()
    out = sim.roles[0]
    r[out] = center + (S.radius + 1.0) * (r[out] - center) / np.linalg.norm(r[out] - center)
    sim.set_defenders(r, np.zeros_like(r))
    assert sim.step() and sim.outcome == "running"
    assert sim.summary()["attackers_in_safe_area"] == 4 and sim.summary()["defenders_in_safe_area"] == 4
    # The same net wholly inside S: herded at once.
    place_net(sim, center, 80.0, attackers)
    assert not sim.step()
    assert sim.outcome == "herded"
    assert sim.summary()["defenders_in_safe_area"] == 5


@pytest.mark.parametrize("phase", list(sn.Phase.__members__.values()))
def test_coincident_defenders_are_a_collision_in_every_phase(phase):
    sim = stepped_to(phase)
    r, v = np.asarray(sim.defender_positions).copy(), np.asarray(sim.defender_velocities).copy()
    r[1] = r[0]
    sim.set_defenders(r, v)
    assert not sim.step()  # never an exception
    assert sim.outcome == "collision"
    assert sim.reason == "defenders 0 and 1 in the state set from outside"
    assert sim.summary()["outcome"] == "collision" and not sim.step()


@pytest.mark.parametrize("phase", [sn.Phase.idle, sn.Phase.formation])
def test_coincident_attackers_are_a_collision(phase):
    sim = stepped_to(phase)
    r, v = np.asarray(sim.attacker_positions).copy(), np.asarray(sim.attacker_velocities).copy()
    r[2] = r[3]
    sim.set_attackers(r, v)
    assert not sim.step() and sim.outcome == "collision" and sim.reason.startswith("attackers 2 and 3")


def test_a_measured_state_must_be_finite():
    sim = sn.Simulator(sn.load_scenario(sn.bundled_scenario()))
    r = np.asarray(sim.defender_positions).copy()
    r[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"set_defenders: r\[2\]\[1\]: must be finite"):
        sim.set_defenders(r, np.zeros_like(r))
    with pytest.raises(ValueError, match=r"set_attackers: v\[0\]\[0\]: must be finite"):
        sim.set_attackers(sim.attacker_positions, np.full((4, 2), np.inf))


def test_saturation_fractions_match_the_recorded_inputs():
    scenario = sn.load_scenario(sn.bundled_scenario())
    result = sn.simulate(scenario)
    sat = result.summary["saturation"]
    # Controls recorded at step k were applied over the step that ended there, in the phase
    # recorded at step k - 1 (phases change between steps).
    phase_of_step = result.phase[:-1]
    u_d = result.defender_control_norms[1:]
    u_a = result.attacker_control_norms[1:]
    for code, name in enumerate(sn.PHASE_NAMES):
        steps = phase_of_step == code
        assert sat[name]["steps"] == steps.sum()
        if steps.any():
            at_md = (u_d[steps] >= scenario.params.defenders.max_accel * (1 - 1e-9)).mean(axis=0)
            at_ma = (u_a[steps] >= scenario.params.attackers.max_accel * (1 - 1e-9)).mean(axis=0)
            np.testing.assert_allclose(sat[name]["defenders"], at_md)
            np.testing.assert_allclose(sat[name]["attackers"], at_ma)
    # Along arcs the formation's reference asks half of u_md: no phase is at u_md for long.
    assert sn.saturation_notes(result.summary) == []
    assert max(sat["formation"]["defenders"]) < 0.1
    # Straight at the places (eq. def_control2 alone) the closing defenders run at u_md.
    direct = sn.simulate(modified(lambda d: d["strategy"].update(formation_route="direct")), record=False)
    notes = sn.saturation_notes(direct.summary)
    assert [n.split(":")[0] for n in notes] == ["formation"]  # the one phase at u_md more than half its steps
    assert "Theorem 1 assumes unsaturated inputs" in notes[0]


def test_the_sensed_model_reports_its_own_outcome_and_ratio():
    s = sn.simulate(modified(lambda d: d.update(strings={"model": "sensed"})), record=False).summary
    assert s["outcome"] == "herded", s["reason"]
    # The string potential's R_hat over the closest approach: the reference attackers come within
    # centimetres of it, which only the potential's steepness holds.
    assert s["max_ratios"]["as"] == pytest.approx(8.4 / s["contacts"]["closest_approach"])
    assert 0.98 < s["max_ratios"]["as"] < 1.0 and s["contacts"]["count"] == 0


def test_a_bad_string_model_names_the_key_and_the_choices():
    with pytest.raises(sn.ScenarioError, match=r"strings\.model: must be one of barrier, sensed, got 'rope'"):
        modified(lambda d: d.update(strings={"model": "rope"}))
    with pytest.raises(sn.ScenarioError, match=r"strings\.tension: unknown key"):
        modified(lambda d: d.update(strings={"tension": 3.0}))


def sensed_herding():
    sim = stepped_to(sn.Phase.herding, modified(lambda d: d.update(strings={"model": "sensed"})))
    assert sim.step() and sim.outcome == "running"
    return sim


def test_an_attacker_crossing_a_resting_string_from_2_cm_at_5_m_s_has_escaped_through_it():
    """One step of 0.01 s moves the attacker 5 cm across a string whose ends barely move: the
    crossing test must allow for the attacker's own motion, not only the string's."""
    sim = sensed_herding()
    center = np.array([0.0, 600.0])  # open ground, clear of P, S and the obstacles
    apothem = net_facing_up(sim, center, 110.0)
    edge = (sim.roles[0], sim.roles[1])
    string = np.linalg.norm(sim.defender_positions[edge[0]] - sim.defender_positions[edge[1]])
    assert string == pytest.approx(2 * 110.0 * np.sin(np.pi / len(sim.roles)))  # 129 m with 5 defenders
    others = ring(center, 15.0, 3)
    attackers = np.vstack([center + [0.0, apothem - 0.02], others])
    velocities = np.vstack([[0.0, 5.0], np.zeros((3, 2))])
    sim.set_attackers(attackers, velocities)
    assert not sim.step()
    assert sim.outcome == "escaped"
    assert sim.reason.startswith("attacker 0 crossed the string between defenders ")
    assert {int(w) for w in sim.reason.split()[-3::2]} == set(edge)


def test_a_crossing_and_a_breach_in_the_same_step_read_escaped():
    """The README's order on a tie: escaped before breached. The string lies 1 cm outside P's
    edge; the attacker crosses it from 2 cm inside the net and lands 2 cm inside P."""
    sim = sensed_herding()
    P = sn.load_scenario(sn.bundled_scenario()).protected_area
    radius = 110.0
    apothem = radius * np.cos(np.pi / len(sim.roles))
    center = np.asarray(P.center) - [0.0, P.radius + 0.01 + apothem]  # the string's middle 1 cm below P
    net_facing_up(sim, center, radius)
    attacker = center + [0.0, apothem - 0.02]
    attackers = np.vstack([attacker, ring(center, 15.0, 3)])
    sim.set_attackers(attackers, np.vstack([[0.0, 5.0], np.zeros((3, 2))]))
    assert not sim.step()
    after = sim.attacker_positions[0]
    assert np.linalg.norm(after - P.center) < P.radius  # it is in P: a breach too
    assert sim.outcome == "escaped" and "crossed the string" in sim.reason


def test_the_protected_margin_is_the_recorded_closest_approach_to_p():
    # Every step recorded: the least of |r_ai - r_p| - rho_p over the recording is the
    # summary's margin, with its attacker and time; a breach leaves it negative.
    scenario = sn.load_scenario(sn.bundled_scenario())
    scenario.simulation.record_every = 1
    scenario.simulation.duration = 200.0
    result = sn.simulate(scenario)
    margin = result.summary["protected_margin"]
    P = scenario.protected_area
    depth = np.linalg.norm(result.attacker_positions[1:] - np.asarray(P.center), axis=2) - P.radius
    step, attacker = np.unravel_index(np.argmin(depth), depth.shape)
    assert margin["distance"] == pytest.approx(depth.min(), abs=1e-9) and margin["distance"] > 0
    assert margin["attacker"] == attacker and margin["t"] == pytest.approx(result.time[1 + step])
    # Aimed straight at P with nobody to stop it: breached, the margin within a step's travel below zero.
    scenario.defender_positions = np.asarray(scenario.defender_positions) + [0.0, 5000.0]
    scenario.sensing_radius = 50.0
    scenario.simulation.duration = 900.0
    breached = sn.simulate(scenario, record=False).summary
    assert breached["outcome"] == "breached"
    v_ma = sn.derive(scenario).v_ma
    assert -v_ma * scenario.simulation.dt <= breached["protected_margin"]["distance"] <= 0.0
