"""Seeded obstacle fields: reproducible, within their keys, clear where they promise."""

import math

import numpy as np
import pytest

import stringnet as sn
from stringnet.campaign import CampaignError, build_scenario, load_campaign
from stringnet.fields import FIELD_DEFAULTS, FieldError, field_dict, field_scenario
from scenario_helpers import paper_dict


def rect_distance(center, size, p):
    d = np.maximum(np.abs(np.asarray(p) - center) - np.asarray(size) / 2, 0.0)
    return float(np.hypot(*d))


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("start", ["near_p", "spread", "mixed"])
def test_a_field_keeps_its_keys_and_its_clearances(seed, start):
    keys = {"defender_start": start, "clearance": 40.0}
    data = field_dict(paper_dict(), keys, seed)
    s = sn.scenario_from_dict(data)  # a valid scenario
    attackers, defenders = np.asarray(s.attacker_positions), np.asarray(s.defender_positions)
    lo, hi = FIELD_DEFAULTS["n_attackers"]
    assert lo <= len(attackers) <= hi
    lo, hi = FIELD_DEFAULTS["n_defenders"]
    assert lo <= len(defenders) <= hi
    lo, hi = FIELD_DEFAULTS["n_obstacles"]
    assert lo <= len(s.obstacles) <= hi
    distance = np.linalg.norm(attackers.mean(axis=0))
    assert 900.0 - 1e-9 <= distance <= 1100.0 + 1e-9
    if start == "near_p":
        assert np.all((np.linalg.norm(defenders, axis=1) >= 60.0) & (np.linalg.norm(defenders, axis=1) <= 100.0))
    else:
        assert np.all(np.linalg.norm(defenders, axis=1) <= FIELD_DEFAULTS["field_radius"])
    # S holds the net the rule gives with b_d to spare, rounded up to 5 m (obstacles may
    # shrink the net in use, never S).
    d = sn.derive(s)
    need = d.rho_ac + 2 * d.b_d + s.params.formation.connectivity.blend.hi + s.params.defenders.radius
    assert d.rho_sn <= need - d.b_d - s.params.defenders.radius + 1e-9
    assert s.safe_area.radius == 5.0 * math.ceil(need / 5.0)
    # Obstacles: sides in range, clear of P, S, every start and each other by the clearance.
    P, S = s.protected_area, s.safe_area
    for k, o in enumerate(s.obstacles):
        size = np.array([o.width, o.height])
        assert np.all((size >= 20.0) & (size <= 250.0))
        assert rect_distance(o.center, size, P.center) > P.radius + 40.0
        assert rect_distance(o.center, size, S.center) > S.radius + 40.0
        for p in np.vstack([attackers, defenders]):
            assert rect_distance(o.center, size, p) > 40.0
        for q in s.obstacles[k + 1:]:
            gap = np.maximum(np.abs(np.asarray(o.center) - q.center) - (size + [q.width, q.height]) / 2, 0.0)
            assert np.hypot(*gap) > 40.0
    assert "the start state is a collision" not in " ".join(sn.broken_assumptions(s, d))


@pytest.mark.parametrize("seed", range(8))
def test_near_p_obstacles_stand_across_the_approach_and_spread_defenders_keep_clear_of_the_swarm(seed):
    keys = {"n_obstacles": 0, "n_near_p": 2, "near_p_distance": [120.0, 190.0], "defender_start": "spread",
            "clearance": 40.0, "net_fits": False, "swarm_holds": False}
    s = field_scenario(paper_dict(), keys, seed)
    assert len(s.obstacles) == 2
    attackers = np.asarray(s.attacker_positions)
    toward = attackers.mean(axis=0) / np.linalg.norm(attackers.mean(axis=0))
    for o in s.obstacles:
        c = np.asarray(o.center)
        along, across = c @ toward, abs(c[0] * toward[1] - c[1] * toward[0])
        assert 120.0 - 1e-9 <= along <= 190.0 + 1e-9  # on the swarm's side of P, that far out
        assert across <= max(o.width, o.height) + 1e-9  # offset by at most one obstacle size
    for d in np.asarray(s.defender_positions):
        assert np.linalg.norm(attackers - d, axis=1).min() > 40.0


def test_only_worlds_where_a_stringnet_fits_unless_asked_otherwise():
    # Six to eight obstacles on the approach and the route to S: most draws close every
    # passage wide enough for a net (rho_sn_max <= rho_ac + 2 b_d, so N_d^min = 0).
    crowded = {"n_obstacles": [6, 8], "on_route": 1.0}
    kept = [sn.derive(field_scenario(paper_dict(), dict(crowded, net_fits=False), seed)) for seed in range(8)]
    assert sum(d.n_d_min == 0 for d in kept) >= 4
    for seed in range(8):
        s = field_scenario(paper_dict(), dict(crowded, swarm_holds=False), seed)  # net_fits: the default
        d = sn.derive(s)
        assert 6 <= len(s.obstacles) <= 8
        assert d.rho_sn_max > d.rho_ac + 2 * d.b_d and d.n_d_min > 0
        assert not any(w.startswith("no StringNet fits") for w in sn.broken_assumptions(s, d))


def flown_alone(s):
    """The attackers of a scenario with the defenders out of reach: the run's summary and
    the attackers' last positions."""
    data = field_like(s)
    r = sn.simulate(sn.scenario_from_dict(data))
    return r.summary, r.attacker_positions[-1]


def field_like(s):
    """A scenario dict of `s`'s world with the defenders 3 km beyond P, sensing only P."""
    data = paper_dict()
    data["protected_area"] = {"center": list(s.protected_area.center), "radius": s.protected_area.radius}
    data["safe_area"] = {"center": list(s.safe_area.center), "radius": s.safe_area.radius}
    data["obstacles"] = [{"center": list(o.center), "size": [o.width, o.height]} for o in s.obstacles]
    data["attackers"]["positions"] = np.asarray(s.attacker_positions).tolist()
    data["attackers"]["velocities"] = np.asarray(s.attacker_velocities).tolist()
    far = -3000.0 * np.asarray(s.attacker_positions).mean(axis=0) / np.linalg.norm(np.asarray(s.attacker_positions).mean(axis=0))
    data["defenders"]["positions"] = [far.tolist(), (far + [0.0, 50.0]).tolist()]
    data["defenders"]["sensing_radius"] = 1.001 * s.protected_area.radius
    data["simulation"]["duration"] = 900.0
    return data


def test_only_worlds_the_undefended_swarm_crosses_whole_unless_asked_otherwise():
    # Four to six obstacles on the approach and the route to S: in some draws the
    # undefended swarm leaves an attacker behind an obstacle, or stalls.
    crowded = {"n_obstacles": [4, 6], "on_route": 1.0, "net_fits": False}
    split = 0
    for seed in range(6):
        kept = field_scenario(paper_dict(), dict(crowded, swarm_holds=False), seed)
        summary, last = flown_alone(kept)
        rho_ac = sn.derive(kept).rho_ac
        split += summary["outcome"] != "breached" or np.linalg.norm(last - last.mean(axis=0), axis=1).max() > 2 * rho_ac
        s = field_scenario(paper_dict(), crowded, seed)  # swarm_holds: the default
        summary, last = flown_alone(s)
        assert summary["outcome"] == "breached", (seed, summary["reason"])
        assert np.linalg.norm(last - last.mean(axis=0), axis=1).max() <= 2 * sn.derive(s).rho_ac
    assert split >= 2  # the rule has worlds to refuse


def test_the_same_seed_draws_the_same_field_and_another_seed_another():
    a, b, c = (field_dict(paper_dict(), {}, seed) for seed in (5, 5, 6))
    assert a == b and a != c


def test_fixed_values_are_kept():
    s = field_scenario(paper_dict(), {"n_attackers": 4, "n_defenders": 6, "n_obstacles": 3,
                                      "attacker_distance": 1000.0}, seed=3)
    assert (len(s.attacker_positions), len(s.defender_positions), len(s.obstacles)) == (4, 6, 3)
    assert np.linalg.norm(np.asarray(s.attacker_positions).mean(axis=0)) == pytest.approx(1000.0)


@pytest.mark.parametrize(
    "keys, message",
    [
        ({"n_trees": 3}, r"field\.n_trees: unknown key"),
        ({"n_obstacles": [3, 1]}, r"field\.n_obstacles: must be a number or a range \[lo, hi\] with lo <= hi"),
        ({"n_attackers": 2.5}, r"field\.n_attackers: must be whole numbers"),
        ({"n_defenders": 1}, r"field\.n_defenders: must be at least 2"),
        ({"obstacle_size": [-5.0, 20.0]}, r"field\.obstacle_size: must be positive"),
        ({"on_route": 1.5}, r"field\.on_route: is a share, at most 1"),
        ({"defender_start": "everywhere"}, r"field\.defender_start: must be one of near_p, spread, mixed"),
        ({"attacker_distance": float("nan")}, r"field\.attacker_distance: must be a number"),
        ({"net_fits": "yes"}, r"field\.net_fits: must be true or false, got 'yes'"),
        ({"net_fits": 1}, r"field\.net_fits: must be true or false, got 1"),
        ({"swarm_holds": "no"}, r"field\.swarm_holds: must be true or false, got 'no'"),
    ],
)
def test_bad_keys_name_the_key_and_the_rule(keys, message):
    with pytest.raises(FieldError, match=message):
        field_dict(paper_dict(), keys, 0)


def test_an_impossible_field_is_refused_not_hung():
    with pytest.raises(FieldError, match=r"no placement of the obstacles found in 200 draws"):
        field_dict(paper_dict(), {"n_obstacles": 1, "clearance": 3000.0}, 0)  # nowhere is 3 km from every start


CAMPAIGN = """
[campaign]
name = "fields"
base = "cdc2019"
runs_per_cell = 2
master_seed = 3

[field]
n_obstacles = [2, 4]
defender_start = "mixed"

[grid]
n_defenders = [5, 6]
"""


def test_a_campaign_field_draws_each_run_from_its_seed(tmp_path):
    path = tmp_path / "fields.toml"
    path.write_text(CAMPAIGN)
    campaign = load_campaign(path)
    runs = campaign.runs()
    worlds = [build_scenario(campaign.spec(), {"n_defenders": r["n_defenders"]}, r["seed"]) for r in runs]
    assert [len(w.defender_positions) for w in worlds] == [r["n_defenders"] for r in runs]
    assert len({tuple(np.asarray(w.attacker_positions).ravel()) for w in worlds}) == len(runs)  # every run its own world
    again = build_scenario(campaign.spec(), {"n_defenders": runs[0]["n_defenders"]}, runs[0]["seed"])
    assert np.array_equal(again.attacker_positions, worlds[0].attacker_positions)
    path.write_text(CAMPAIGN + "\n[perturb]\nacom_radius = 10.0\n")
    with pytest.raises(CampaignError, match=r"perturb: cannot go with \[field\]"):
        load_campaign(path)
    path.write_text(CAMPAIGN.replace('defender_start = "mixed"', 'defender_start = "far"'))
    with pytest.raises(CampaignError, match=r"field\.defender_start: must be one of"):
        load_campaign(path)


SEVERAL = {"n_swarms": 3, "n_attackers": [9, 20], "n_obstacles": [0, 3], "swarm_holds": False, "net_fits": False}


def _bearing_gap(a: float, b: float) -> float:
    return abs(math.remainder(a - b, 2 * math.pi))


@pytest.mark.parametrize("seed", range(8))
def test_several_swarms_come_from_their_own_bearings_each_with_its_own_safe_area(seed):
    data = field_dict(paper_dict(), SEVERAL, seed)
    s = sn.scenario_from_dict(data)
    assert "safe_area" not in data and len(data["safe_areas"]) == 3
    attackers = np.asarray(s.attacker_positions)
    n = len(attackers)
    sizes = [n // 3 + (k < n % 3) for k in range(3)]  # in drawing order, sizes within one of each other
    starts = np.cumsum([0, *sizes])
    flocks = [attackers[starts[k]:starts[k + 1]] for k in range(3)]
    assert min(sizes) >= 3
    bearings = [math.atan2(*f.mean(axis=0)[::-1]) for f in flocks]
    for i in range(3):
        assert 900.0 - 1e-6 <= np.linalg.norm(flocks[i].mean(axis=0)) <= 1100.0 + 1e-6
        for j in range(i):
            assert _bearing_gap(bearings[i], bearings[j]) >= math.radians(25) - 1e-9
    areas = [s.safe_area, *s.extra_safe_areas]
    assert len({a.radius for a in areas}) == 1  # one radius: the largest any swarm's net needs
    for k, a in enumerate(areas):
        angle = math.atan2(a.center[1], a.center[0])
        assert all(_bearing_gap(angle, b) >= math.radians(30) - 1e-9 for b in bearings)
        for b in areas[:k]:
            assert np.linalg.norm(np.subtract(a.center, b.center)) > a.radius + b.radius
    # Every flock heads for P.
    velocities = np.asarray(s.attacker_velocities)
    for k, f in enumerate(flocks):
        v = velocities[starts[k]:starts[k + 1]]
        c = -f.mean(axis=0)
        assert np.allclose(v[:, 0] * c[1] - v[:, 1] * c[0], 0.0, atol=1e-6 * np.linalg.norm(c))  # along c
        assert np.all(v @ c > 0)  # toward P


def test_defenders_by_need_scale_the_same_world():
    """The world is drawn before the defenders, so the same seed with 1.0 and 1.5 times the
    need draws the same swarms (unless a later check drew the whole field again), and then
    1.5 times as many defenders, rounded up."""
    compared = 0
    for seed in range(10):
        one = field_dict(paper_dict(), {**SEVERAL, "defenders_per_need": 1.0}, seed)
        more = field_dict(paper_dict(), {**SEVERAL, "defenders_per_need": 1.5}, seed)
        need = len(one["defenders"]["positions"])
        assert need >= 3 * 3  # three nets of three at least
        if one["attackers"] != more["attackers"]:
            continue  # drawn again (a crowded ring, overlapping safe areas): another world
        compared += 1
        assert len(more["defenders"]["positions"]) == math.ceil(1.5 * need)
    assert compared >= 5


@pytest.mark.parametrize("keys, message", [
    ({"n_swarms": 2}, r"field\.swarm_holds: only with n_swarms = 1"),
    ({"n_swarms": 2, "swarm_holds": False}, r"field\.net_fits: only with n_swarms = 1"),
    ({"n_swarms": 4, "n_attackers": [3, 11], "swarm_holds": False, "net_fits": False},
     r"field\.n_attackers: at most 11, too few for n_swarms = 4"),
    ({"n_swarms": 9}, r"field\.n_swarms: must be at most 8"),
    ({"n_swarms": 0}, r"field\.n_swarms: must be at least 1"),
    ({"defenders_per_need": -1.0}, r"field\.defenders_per_need"),
])
def test_bad_swarm_keys_name_the_key_and_the_rule(keys, message):
    with pytest.raises(FieldError, match=message):
        field_dict(paper_dict(), keys, 0)
