import numpy as np
import pytest

import stringnet as sn


def test_contour_agents_sit_on_the_contour_and_move_tangentially(rng):
    s = sn.Superellipse.around(sn.Rectangle(center=[0.0, 0.0], width=80.0, height=20.0), clearance=1.0)
    angle = rng.uniform(0, 2 * np.pi, 300)
    pts = np.column_stack([120 * np.cos(angle), 60 * np.sin(angle)])
    vel = rng.normal(size=(300, 2)) * 5
    r_beta, v_beta = sn.contour_agents(s, pts, vel)
    beta, _, tangent, _ = s.project(pts)
    np.testing.assert_array_equal(r_beta, beta)
    np.testing.assert_allclose(v_beta, np.sum(vel * tangent, axis=1, keepdims=True) * tangent, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(v_beta[:, 0] * tangent[:, 1] - v_beta[:, 1] * tangent[:, 0], 0.0, atol=1e-12)


def test_circle_agents_match_brute_force(rng):
    c = sn.Circle(center=[10.0, -20.0], radius=54.0, center_velocity=[1.0, 2.0])
    pts = rng.uniform(-200, 200, (300, 2))
    vel = rng.normal(size=(300, 2))
    r_d, v_d = sn.circle_agents(c, pts, vel)
    t = np.linspace(0, 2 * np.pi, 100_000, endpoint=False)
    circle = np.asarray(c.center) + c.radius * np.column_stack([np.cos(t), np.sin(t)])
    brute = np.min(np.linalg.norm(pts[:, None, :] - circle[None, :, :], axis=2), axis=1)
    dist = np.linalg.norm(pts - r_d, axis=1)
    assert np.all(dist <= brute + 1e-9)
    np.testing.assert_allclose(dist, brute, atol=1e-5)
    radial = (pts - c.center) / np.linalg.norm(pts - c.center, axis=1, keepdims=True)
    np.testing.assert_allclose(np.sum((v_d - c.center_velocity) * radial, axis=1), 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="radius = 0: must be positive"):
        sn.Circle(center=[0, 0], radius=0.0)


def test_string_agents_match_brute_force(rng):
    p0, p1 = rng.uniform(-50, 50, (300, 2)), rng.uniform(-50, 50, (300, 2))
    v0, v1 = rng.normal(size=(300, 2)), rng.normal(size=(300, 2))
    pts = rng.uniform(-100, 100, (300, 2))
    r_b, v_b, t = sn.string_agents(p0, v0, p1, v1, pts)
    ts = np.linspace(0, 1, 20001)
    seg = p0[:, None, :] + ts[None, :, None] * (p1 - p0)[:, None, :]
    d = np.linalg.norm(seg - pts[:, None, :], axis=2)
    assert np.all(np.linalg.norm(r_b - pts, axis=1) <= d.min(axis=1) + 1e-12)
    np.testing.assert_allclose(t, ts[d.argmin(axis=1)], atol=1e-4)
    np.testing.assert_allclose(v_b, (1 - t)[:, None] * v0 + t[:, None] * v1, rtol=1e-13)
    with pytest.raises(TypeError, match="end1_velocities: has 2 rows, points has 300"):
        sn.string_agents(p0, v0, p1, v1[:2], pts)


def test_blended_avoidance_is_sigma_times_up():
    p = sn.Potential(R_hat=8.4, R_tilde=66, mu=0.5, zeta=0.5)
    d = sn.Doublet(lo=61, hi=66)
    r_i = np.array([[0.0, 0.0], [0.0, 0.0]])
    r_j = np.array([[63.0, 0.0], [1.0, 0.0]])  # the second is inside R_hat, but sigma = 0 there
    v = np.zeros((2, 2))
    delta = np.array([63.0, 100.0])
    u = sn.blended_avoidance(p, d, delta, r_i, v, r_j, v)
    expected = sn.blend(d, 63.0) * sn.potential_control(p, r_i[:1], v[:1], r_j[:1], v[:1])[0]
    np.testing.assert_allclose(u[0], expected, rtol=1e-14)
    np.testing.assert_array_equal(u[1], [0.0, 0.0])
    with pytest.raises(ValueError, match="delta: element 1 is NaN"):
        sn.blended_avoidance(p, d, [1.0, np.nan], r_i, v, r_j, v)
    with pytest.raises(TypeError, match="delta"):
        sn.blended_avoidance(p, d, [1.0], r_i, v, r_j, v)
