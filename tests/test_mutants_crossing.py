"""Crafted crossings that the mutation check (tests/mutation/run) found no test for: an exact
double root of the crossing quadratic (a touch), a root exactly at the step's end, and a
barrier string crossed by an attacker fast enough to land beyond its body's reach."""

import numpy as np
import pytest

import stringnet as sn
from scenario_helpers import net_facing_up


def crosses(a0, a1, p0, p1, q0, q1) -> bool:
    return sn.crosses_string(*(np.asarray(x, dtype=float) for x in (a0, a1, p0, p1, q0, q1)))


def test_a_touch_at_an_exact_double_root_is_not_a_crossing():
    """End p rests at the origin, end q moves from (1, -1/2) to (1, 1/2), the attacker from
    (0, -1/4) to (1, 1/4). With e = q - p and w = a - p, cross(e, w) = -(t - 1/2)^2 (every
    coefficient exact in binary: -1/4, 1, -1): the attacker meets the string's middle at t = 1/2
    and goes back to the side it came from."""
    p, q0, q1 = (0.0, 0.0), (1.0, -0.5), (1.0, 0.5)
    a0, a1 = (0.0, -0.25), (1.0, 0.25)
    for t in (0.25, 0.5, 0.75):  # the construction: a(t) on the string at t = 1/2 only
        e = np.add(q0, t * np.subtract(q1, q0))
        w = np.add(a0, t * np.subtract(a1, a0))
        assert e[0] * w[1] - e[1] * w[0] == -(t - 0.5) ** 2
    assert not crosses(a0, a1, p, p, q0, q1)
    # Run on past the touch to the other side: a crossing (a simple root at t = 1 - 1/sqrt(2)).
    assert crosses(a0, (1.0, 1.25), p, p, q0, q1)


def test_a_crossing_that_ends_on_the_string_is_left_to_the_next_step():
    """A resting string from (0, 0) to (1, 0); the attacker reaches it exactly at the step's end
    (t = 1): not this step's crossing, but the next step's, from t = 0."""
    p, q = (0.0, 0.0), (1.0, 0.0)
    assert not crosses((0.5, -1.0), (0.5, 0.0), p, p, q, q)
    assert crosses((0.5, 0.0), (0.5, 1.0), p, p, q, q)


def test_a_barrier_string_holds_an_attacker_that_would_land_beyond_its_bodys_reach():
    """Barrier strings, a closed net at rest; attacker 0 2 cm short of touching its top string
    at 200 m/s: one step of 0.01 s would take it 2 m, 1.5 m beyond the string. The string
    stops it on its side, rho_a from the string, and counts the contact."""
    scenario = sn.load_scenario(sn.bundled_scenario())
    rho_a = scenario.params.attackers.radius
    sim = sn.Simulator(scenario)
    while sim.phase != sn.Phase.herding:
        assert sim.step(), sim.reason
    assert sim.step() and sim.outcome == "running"
    center = np.array([0.0, 600.0])  # open ground, clear of P, S and the obstacles
    apothem = net_facing_up(sim, center, 110.0)
    before = sim.summary()["contacts"]["count"]
    angles = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    others = center + 15.0 * np.column_stack([np.cos(angles), np.sin(angles)])
    start = center + [0.0, apothem - rho_a - 0.02]
    sim.set_attackers(np.vstack([start, others]), np.vstack([[0.0, 200.0], np.zeros((3, 2))]))
    assert sim.step(), sim.reason
    assert sim.outcome == "running"
    # On its side of the string (which its defenders moved by under a millimetre), rho_a from it.
    p, q = (np.asarray(sim.defender_positions[sim.roles[k]]) for k in (0, 1))
    a = np.asarray(sim.attacker_positions[0])
    u = np.clip(np.dot(a - p, q - p) / np.dot(q - p, q - p), 0.0, 1.0)
    assert np.linalg.norm(a - (p + u * (q - p))) == pytest.approx(rho_a, abs=1e-9)
    assert a[1] < p[1] + u * (q[1] - p[1]) and a[1] == pytest.approx(center[1] + apothem - rho_a, abs=1e-2)
    assert sim.attacker_velocities[0][1] <= 1e-9  # its speed into the string removed
    assert sim.summary()["contacts"]["count"] == before + 1
