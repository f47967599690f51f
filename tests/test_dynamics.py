"""The core's helpers for the closed loop, against independent computations."""

import itertools
import math

import numpy as np
import pytest

import stringnet as sn


def exact_zoh(r, v, u, c, h):
    e = math.exp(-c * h)
    return r + v * (1 - e) / c + u * (h / c - (1 - e) / c**2), v * e + u * (1 - e) / c


def test_integrators_match_the_closed_form_solution(rng):
    r, v, u = rng.normal(size=(20, 2)) * 10, rng.normal(size=(20, 2)) * 3, rng.normal(size=(20, 2)) * 5
    c, h = 1.5, 0.01
    r_ex, v_ex = exact_zoh(r, v, u, c, h)
    r1, v1 = sn.integrate(sn.Integrator.exact, c, h, r, v, u)
    np.testing.assert_allclose(r1, r_ex, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(v1, v_ex, rtol=1e-13, atol=1e-12)
    r4, v4 = sn.integrate(sn.Integrator.rk4, c, h, r, v, u)
    assert np.abs(v4 - v_ex).max() < 1e-10 * (1 + np.abs(v_ex).max())  # RK4: local error O(h^5)
    assert np.abs(r4 - r_ex).max() < 1e-10 * (1 + np.abs(r_ex).max())
    re, ve = sn.integrate(sn.Integrator.euler, c, h, r, v, u)
    np.testing.assert_allclose(re, r + h * v)
    assert 1e-7 < np.abs(ve - v_ex).max() < 10 * h**2 * np.abs(u - c * v).max()  # first order: O(h^2) a step
    # RK4's global error shrinks like h^4.
    def rk4_error(h):
        rr, vv = r[:1].copy(), v[:1].copy()
        for _ in range(int(round(1.0 / h))):
            rr, vv = sn.integrate(sn.Integrator.rk4, c, h, rr, vv, u[:1])
        return np.abs(rr - exact_zoh(r[:1], v[:1], u[:1], c, 1.0)[0]).max()
    assert rk4_error(0.1) / rk4_error(0.05) == pytest.approx(16, rel=0.15)


def brute_cross(a0, a1, p0, p1, q0, q1, n=20001):
    t = np.linspace(0, 1, n)[:, None]
    a, p, q = a0 + t * (a1 - a0), p0 + t * (p1 - p0), q0 + t * (q1 - q0)
    e, w = q - p, a - p
    c = e[:, 0] * w[:, 1] - e[:, 1] * w[:, 0]
    u = np.sum(w * e, axis=1) / np.sum(e * e, axis=1)
    k = np.flatnonzero(np.sign(c[:-1]) * np.sign(c[1:]) < 0)
    return bool(np.any((u[k] >= 0) & (u[k] <= 1)))


def test_crossing_test_matches_a_fine_time_sampling(rng):
    agree = crossings = 0
    for _ in range(1500):
        a0, p0, q0 = rng.uniform(-10, 10, (3, 2))
        a1, p1, q1 = a0 + rng.normal(size=2) * 6, p0 + rng.normal(size=2) * 6, q0 + rng.normal(size=2) * 6
        exact = sn.crosses_string(a0, a1, p0, p1, q0, q1)
        agree += exact == brute_cross(a0, a1, p0, p1, q0, q1)
        crossings += exact
    assert crossings > 150
    assert agree >= 1495  # grazing cases can differ at the sampling's resolution
    # A string that sweeps over a resting attacker is a crossing; one that stops short is not.
    assert sn.crosses_string([0, 0], [0, 0], [-1, 1], [-1, -1], [1, 1], [1, -1])
    assert not sn.crosses_string([0, 0], [0, 0], [-1, 1], [-1, 0.1], [1, 1], [1, 0.1])
    assert not sn.crosses_string([3, -1], [3, 1], [-1, 0], [-1, 0], [1, 0], [1, 0])  # beyond the end


def test_assignment_is_the_minimum_over_all_permutations(rng):
    for n in (1, 2, 3, 5, 6):
        for _ in range(20):
            cost = rng.uniform(0, 100, (n, n))
            cols = sn.min_cost_assignment(cost)
            assert sorted(cols) == list(range(n))
            best = min(sum(cost[i, p[i]] for i in range(n)) for p in itertools.permutations(range(n)))
            assert sum(cost[i, cols[i]] for i in range(n)) == pytest.approx(best, rel=1e-12)
    with pytest.raises(ValueError, match="square"):
        sn.min_cost_assignment(np.zeros((2, 3)))


def test_shortest_path_goes_around_the_grown_rectangle():
    rect = sn.Rectangle([5.0, 0.0], 2.0, 4.0)
    path = sn.shortest_path([0.0, 0.0], [10.0, 0.0], [rect], 0.5)
    assert path.shape == (4, 2)
    # Around a corner of the rectangle grown to 3 x 5: via (3.5, -2.5) and (6.5, -2.5), or the mirror.
    np.testing.assert_allclose(np.abs(path[1:3]), [[3.5, 2.5], [6.5, 2.5]], atol=1e-5)
    length = np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1))
    assert length == pytest.approx(2 * math.hypot(3.5, 2.5) + 3.0, abs=1e-5)
    np.testing.assert_array_equal(sn.shortest_path([0.0, 0.0], [10.0, 0.0], [], 0.5), [[0, 0], [10, 0]])
    with pytest.raises(ValueError, match="margin"):
        sn.shortest_path([0.0, 0.0], [1.0, 0.0], [], -1.0)
