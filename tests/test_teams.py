"""Teams for several swarms from Python (issue 21, part 2): the bindings against brute force
written here, independently of the C++ tests."""

import itertools

import numpy as np
import pytest

import stringnet as sn


def brute_teams(travel, needed, served):
    """Least total travel with each served swarm given its need and at most its share of the
    spare defenders, in proportion to its need, rounded up."""
    spare = travel.shape[0] - sum(needed[k] for k in served)
    total = sum(needed[k] for k in served)
    most = {k: needed[k] + -(-spare * needed[k] // total) for k in served}
    best = np.inf
    for labels in itertools.product(range(len(served)), repeat=travel.shape[0]):
        counts = np.bincount(labels, minlength=len(served))
        if all(needed[k] <= counts[i] <= most[k] for i, k in enumerate(served)):
            best = min(best, sum(travel[j, served[i]] for j, i in enumerate(labels)))
    return best


def test_two_swarms_each_get_the_net_their_radius_needs_at_least_travel():
    """Swarms of radius 40 m and 15 m with the paper's b_d and rho_sn_max: the geometry's N_d^min
    each, the spare defenders shared by need where they travel least, the total as brute force
    finds it."""
    rng = np.random.default_rng(7)
    needed = [sn.minimum_defenders(40.0, 4.0, 80.0), sn.minimum_defenders(15.0, 4.0, 80.0)]
    assert needed == [4, 3]
    defenders = rng.uniform(-300, 300, (9, 2))
    centres = np.array([[400.0, 0.0], [-400.0, 100.0]])
    travel = np.linalg.norm(defenders[:, None, :] - centres[None, :, :], axis=2)
    plan = sn.assign_teams(travel, needed, [0, 1])
    assert isinstance(plan, sn.TeamPlan) and plan.served == [0, 1] and plan.left == []
    counts = np.bincount(plan.team_of, minlength=2)
    assert 4 <= counts[0] <= 6 and 3 <= counts[1] <= 4 and counts.sum() == 9  # spare shares: ceil(8/7), ceil(6/7)
    assert plan.cost == pytest.approx(brute_teams(travel, needed, [0, 1]), rel=1e-12)


def test_too_few_defenders_serve_the_first_swarms_and_say_which_were_left():
    travel = np.ones((5, 3))
    plan = sn.assign_teams(travel, [3, 4, 2], [0, 1, 2])
    assert plan.served == [0, 2] and plan.left == [1]
    assert plan.left_why == ["swarm 1 needs 4 defenders, only 2 left after the swarms served before it"]
    assert sorted(set(plan.team_of)) == [0, 2]


def test_a_split_line_keeps_each_piece_unbroken():
    line = np.column_stack([np.arange(12) * 20.0, np.zeros(12)])
    centres = np.array([[200.0, 60.0], [30.0, 50.0], [120.0, 80.0]])
    split = sn.split_line(line, centres, [3, 3, 3])
    assert isinstance(split, sn.LineSplit) and split.exact and split.order == [1, 2, 0]
    pieces = [k for k, _ in itertools.groupby(split.team_of)]
    assert pieces == split.order
    ordered = sn.split_line(line, centres, [3, 3, 3], exact_limit=0)
    assert not ordered.exact and ordered.cost >= split.cost - 1e-9
    assert sn.EXACT_SPLIT_CHILDREN == 6


def test_bad_input_is_a_value_error_naming_the_rule():
    with pytest.raises(ValueError, match="one column per swarm"):
        sn.assign_teams(np.ones((3, 2)), [1], [0])
    with pytest.raises(ValueError, match=r"needed\[0\] = 0: must be >= 1"):
        sn.split_line(np.zeros((3, 2)), np.zeros((1, 2)), [0])
    with pytest.raises(ValueError, match="the children need 4 defenders: the line has 3"):
        sn.split_line(np.zeros((3, 2)), np.zeros((2, 2)), [2, 2])
