import numpy as np
import pytest

import stringnet as sn

PAIRS = [sn.Potential(R_hat=6, R_tilde=30, mu=10, zeta=0.1), sn.Potential(R_hat=5, R_tilde=20, mu=0.5, zeta=0.3)]


def numpy_v(p, R):
    d = R - p.R_hat
    return np.log(p.R_tilde / d + d / p.R_tilde)


@pytest.mark.parametrize("p", PAIRS)
def test_value_matches_the_formula_blows_up_and_has_its_minimum_at_r_hat_plus_r_tilde(p):
    R = p.R_hat + np.geomspace(1e-6, 50 * p.R_tilde, 2000)
    np.testing.assert_allclose(sn.potential_value(p, R), numpy_v(p, R), rtol=1e-12)
    assert sn.potential_value(p, p.R_hat + 1e-12) > 25
    assert sn.potential_value(p, p.R_hat + p.R_tilde) == pytest.approx(np.log(2), abs=1e-15)
    v = sn.potential_value(p, R)
    assert np.all(v >= np.log(2))
    d = sn.potential_derivative(p, R)
    assert np.all(d[R > p.R_hat + p.R_tilde + 1e-9] > 0)
    assert np.all(d[R < p.R_hat + p.R_tilde - 1e-9] < 0)


@pytest.mark.parametrize("p", PAIRS)
def test_gradient_matches_central_differences(p, rng):
    r_j = rng.uniform(-50, 50, size=(500, 2))
    direction = rng.normal(size=(500, 2))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    gap = rng.uniform(0.01, 5, size=(500, 1)) * p.R_tilde
    r_i = r_j + (p.R_hat + gap) * direction
    g = sn.potential_gradient(p, r_i, r_j)
    h = 1e-6
    for axis in range(2):
        e = np.zeros(2)
        e[axis] = h
        fd = (numpy_v(p, np.linalg.norm(r_i + e - r_j, axis=1)) - numpy_v(p, np.linalg.norm(r_i - e - r_j, axis=1))) / (2 * h)
        np.testing.assert_allclose(g[:, axis], fd, rtol=1e-6, atol=1e-9)


def test_control_is_damping_plus_gradient(rng):
    p = PAIRS[0]
    r_i, r_j = rng.uniform(-5, 5, (50, 2)), rng.uniform(-5, 5, (50, 2)) + 100
    v_i, v_j = rng.normal(size=(50, 2)), rng.normal(size=(50, 2))
    u = sn.potential_control(p, r_i, v_i, r_j, v_j)
    np.testing.assert_allclose(u, -p.zeta * (v_i - v_j) - p.mu * sn.potential_gradient(p, r_i, r_j), rtol=1e-13)


def test_evaluating_inside_the_safety_distance_is_an_error():
    p = PAIRS[0]
    with pytest.raises(ValueError, match="safety distance"):
        sn.potential_value(p, [10.0, 6.0])
    with pytest.raises(ValueError, match="safety distance"):
        sn.potential_derivative(p, 1.0)
    with pytest.raises(ValueError, match="safety distance"):
        sn.potential_gradient(p, [[0.0, 0.0]], [[3.0, 0.0]])


def test_bad_parameters_and_shapes():
    with pytest.raises(ValueError, match=r"Potential\.R_tilde = 5: must be greater than Potential\.R_hat \(6\)"):
        sn.Potential(R_hat=6, R_tilde=5)
    for field, value, rule in [("R_hat", 0.0, "positive"), ("mu", -1.0, "positive"), ("zeta", -1.0, "non-negative"),
                               ("R_hat", np.nan, "finite"), ("R_tilde", np.inf, "finite")]:
        with pytest.raises(ValueError, match=rf"Potential\.{field} = .*: must be .*{rule}"):
            sn.Potential(**{field: value})
    p = sn.Potential(R_hat=1, R_tilde=2)
    with pytest.raises(TypeError, match="r_j: has 1 rows, r_i has 2"):
        sn.potential_gradient(p, np.zeros((2, 2)), np.zeros((1, 2)))
    with pytest.raises(TypeError, match=r"v_j: expected shape \(N, 2\)"):
        sn.potential_control(p, np.zeros((2, 2)), np.zeros((2, 2)), np.ones((2, 2)) * 9, np.zeros((2, 3)))
