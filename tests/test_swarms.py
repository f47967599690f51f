"""The referee's sub-swarms (cpp/include/stringnet/swarms.hpp) as a run reports them, the
clustering against scikit-learn's DBSCAN, and the [swarms] table's errors. The clustering's
properties are proved in cpp/tests/test_swarms.cpp."""

import math

import numpy as np
import pytest
from sklearn.cluster import DBSCAN

import stringnet as sn
from stringnet.cli import swarm_lines, timeline_events
from stringnet.scenario import ScenarioError
from scenario_helpers import modified


def summary(mod=None) -> dict:
    return sn.simulate(modified(mod), record=False).summary


def two_groups(d: dict) -> None:
    """The paper's four attackers and four more 600 m south of them, flying the same way."""
    d["attackers"]["positions"] += [[x, y - 600.0] for x, y in d["attackers"]["positions"]]
    d["attackers"]["velocities"] += d["attackers"]["velocities"]
    d["simulation"]["duration"] = 5.0


def test_the_paper_scenario_reports_its_eps_and_the_guaranteed_one():
    s = summary(lambda d: d["simulation"].update(duration=5.0))
    sw = s["swarms"]
    assert sw["eps"] == 60.0  # attackers.neighbor_radius, the default
    # The net geometry's eps, by hand: 5 defenders hold (rho_sn_max - b_d) cos(pi / 5) - b_d;
    # 4 attackers: eps = 2 rho_bar / 3.
    d = s["derived"]
    rho_bar = (d["rho_sn_max"] - d["b_d"]) * math.cos(math.pi / 5) - d["b_d"]
    assert sw["eps_guaranteed"] == pytest.approx(2 * rho_bar / 3, rel=1e-12)
    assert [e["kind"] for e in sw["events"]] == ["formed"]
    assert sw["swarms"][0]["members"] == [0, 1, 2, 3] and sw["unclustered"] == []


def test_two_groups_far_apart_are_two_swarms_from_the_start():
    sw = summary(two_groups)["swarms"]
    assert [w["members"] for w in sw["swarms"]] == [[0, 1, 2, 3], [4, 5, 6, 7]]
    assert sw["largest_count"] == 2
    assert [(e["t"], e["kind"]) for e in sw["events"]] == [(0.0, "formed"), (0.0, "formed")]
    assert swarm_lines(sw) == []  # the start's swarms are the world's, not events


def test_a_split_is_said_in_words():
    sw = {"events": [{"t": 93.1, "kind": "split", "from": [0], "into": [0, 2]},
                     {"t": 120.0, "kind": "merge", "from": [0, 2], "into": [0]}]}
    assert swarm_lines(sw) == ["swarm 0 split into swarms 0, 2 at t = 93.10 s",
                               "swarms 0, 2 merged into swarm 0 at t = 120.00 s"]


def test_velocity_counts_toward_the_distance():
    """Attackers 0 and 1 of the first group fly at 6 m/s east and north, 8.5-11.6 m/s off the
    others: with a 10 s horizon that is over 100 m, past eps (60 m), so the first group is
    noise and a pair (below min_points): unclustered; with no horizon, still one swarm."""
    def apart(horizon):
        def mod(d):
            two_groups(d)
            d["attackers"]["velocities"][0] = [6.0, 0.0]
            d["attackers"]["velocities"][1] = [0.0, 6.0]
            d["simulation"]["duration"] = 0.5
            d["swarms"] = {"velocity_horizon": horizon}
        return mod
    weighted = summary(apart(10.0))["swarms"]
    assert [w["members"] for w in weighted["swarms"]] == [[4, 5, 6, 7]]
    assert weighted["unclustered"] == [0, 1, 2, 3]
    plain = summary(apart(0.0))["swarms"]
    assert [w["members"] for w in plain["swarms"]] == [[0, 1, 2, 3], [4, 5, 6, 7]]


@pytest.mark.parametrize("table, field, reason", [
    ({"eps": 0.0}, "swarms.eps", "must be"),
    ({"eps": -5.0}, "swarms.eps", "must be"),
    ({"min_points": 0}, "swarms.min_points", "at least 1"),
    ({"period": 0.0}, "swarms.period", "must be"),
    ({"check_period": 2.0, "period": 1.0}, "swarms.check_period", "swarms.period"),
    ({"velocity_horizon": -1.0}, "swarms.velocity_horizon", "must be"),
    ({"radius": 3.0}, "swarms.radius", "swarms.radius"),
])
def test_a_bad_swarms_table_names_the_key(table, field, reason):
    with pytest.raises((ScenarioError, ValueError)) as err:
        modified(lambda d: d.update(swarms=table))
    text = str(err.value)
    assert field in text, text
    assert reason in text, text


def test_the_swarms_params_are_a_core_struct_with_documented_defaults():
    p = sn.SwarmsParams()
    assert p.eps is None and p.min_points == 3 and p.velocity_horizon == 0.5
    assert p.period == 1.0 and p.check_period == 0.1
    with pytest.raises(ValueError, match="SwarmsParams.period"):
        sn.SwarmsParams(period=-1.0)
    with pytest.raises(TypeError, match="min_points"):
        sn.SwarmsParams(min_points=2.5)


def test_the_timeline_puts_replans_and_swarm_events_in_time_order():
    summary = {"replans": [{"t": 50.0, "why": "a", "what": "b"}, {"t": 120.0, "why": "c", "what": "d"}],
               "swarms": {"events": [{"t": 0.0, "kind": "formed", "from": [], "into": [0]},
                                     {"t": 90.0, "kind": "split", "from": [0], "into": [0, 1]},
                                     {"t": 120.0, "kind": "merge", "from": [0, 1], "into": [0]}]}}
    assert timeline_events(summary) == ["replanned at t = 50.00 s: a: b",
                                        "swarm 0 split into swarms 0, 1 at t = 90.00 s",
                                        "replanned at t = 120.00 s: c: d",
                                        "swarms 0, 1 merged into swarm 0 at t = 120.00 s"]


def test_the_clustering_is_scikit_learns_dbscan_on_random_swarms():
    """Random flocks (clumps, chains, scattered stragglers, velocities that part them): the
    core points fall into the same clusters as scikit-learn's DBSCAN over (x, y, h vx, h vy)
    finds, up to renaming; noise is noise in both; a border point joins a cluster one of
    whose cores is within eps of it (which one is the visiting order's choice in both). Ours
    drops a cluster left below min_points once earlier ones took its border points; those
    are the only cores it leaves unclustered."""
    rng = np.random.default_rng(2021)
    compared = dropped = 0
    for trial in range(300):
        n = int(rng.integers(1, 60))
        centres = rng.uniform(-400, 400, (int(rng.integers(1, 6)), 2))
        r = centres[rng.integers(0, len(centres), n)] + rng.normal(0, rng.uniform(5, 60), (n, 2))
        v = rng.normal(0, 3, (n, 2)) + (rng.uniform(-6, 6, 2) if rng.uniform() < 0.5 else 0.0)
        eps, min_points, h = float(rng.uniform(15, 80)), int(rng.integers(2, 6)), float(rng.uniform(0, 2))
        ours = np.asarray(sn.cluster_attackers(r, v, eps, min_points, h))
        state = np.hstack([r, h * v])
        theirs = DBSCAN(eps=eps, min_samples=min_points).fit(state).labels_
        near = np.linalg.norm(state[:, None] - state[None], axis=2) <= eps
        core = near.sum(axis=1) >= min_points
        # Cores: the same partition (ours may drop a whole undersized cluster).
        pairs = {}
        for i in np.flatnonzero(core):
            assert theirs[i] >= 0, f"trial {trial}: core {i} is noise to scikit-learn"
            if ours[i] < 0:
                members = np.flatnonzero(theirs == theirs[i])
                assert len(members) < min_points, f"trial {trial}: core {i} unclustered in a full cluster"
                dropped += 1
                continue
            assert pairs.setdefault(theirs[i], ours[i]) == ours[i], f"trial {trial}: core {i} split off"
        assert len(set(pairs.values())) == len(pairs), f"trial {trial}: two of scikit-learn's clusters merged"
        for i in np.flatnonzero(~core):
            cores_near = np.flatnonzero(near[i] & core)
            if len(cores_near) == 0:
                assert ours[i] == -1 and theirs[i] == -1, f"trial {trial}: noise point {i} clustered"
                continue
            assert theirs[i] in set(theirs[cores_near]), f"trial {trial}: border {i} (scikit-learn)"
            # Unclustered only where a dropped cluster had claimed it first.
            assert ours[i] in set(ours[cores_near]), f"trial {trial}: border {i}"
        # Numbered by their lowest member.
        firsts = [np.flatnonzero(ours == c)[0] for c in range(ours.max() + 1)]
        assert firsts == sorted(firsts)
        compared += int(core.sum())
    assert compared > 3000 and dropped < compared / 100


def test_cluster_attackers_names_a_bad_argument():
    with pytest.raises(ValueError, match="eps"):
        sn.cluster_attackers(np.zeros((2, 2)), np.zeros((2, 2)), -1.0)
    with pytest.raises(ValueError, match="same number of rows"):
        sn.cluster_attackers(np.zeros((2, 2)), np.zeros((3, 2)), 10.0)
