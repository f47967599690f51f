"""The beta-agent projection against independent NumPy geometry."""

import numpy as np
import pytest

import stringnet as sn


def numpy_E(s, pts):
    return np.abs((pts[:, 0] - s.center[0]) / s.a) ** (2 * s.n) + np.abs((pts[:, 1] - s.center[1]) / s.b) ** (2 * s.n) - 1


def numpy_grad(s, pts):
    p = 2 * s.n
    X, Y = (pts[:, 0] - s.center[0]) / s.a, (pts[:, 1] - s.center[1]) / s.b
    return np.column_stack([p / s.a * np.sign(X) * np.abs(X) ** (p - 1), p / s.b * np.sign(Y) * np.abs(Y) ** (p - 1)])


def dense_contour(s, samples=4000):
    """Contour points sampled uniformly in x (y from the equation) and in y (x from it)."""
    p = 2 * s.n
    scale = (1 + s.level) ** (1 / p)
    A, B = s.a * scale, s.b * scale
    t = np.linspace(-1, 1, samples)
    other = np.maximum(0, 1 - np.abs(t) ** p) ** (1 / p)
    pts = [np.column_stack([A * t, sg * B * other]) for sg in (-1, 1)] + [
        np.column_stack([sg * A * other, B * t]) for sg in (-1, 1)
    ]
    return np.vstack(pts) + np.asarray(s.center)


def test_ten_thousand_random_points_project_onto_the_nearest_contour_point():
    rng = np.random.default_rng(2019)
    checked = 0
    for _ in range(100):
        aspect = rng.uniform(1, 10)
        n = rng.choice([1.0, 4.0]) if rng.uniform() < 0.2 else rng.uniform(1, 4)
        a = rng.uniform(2, 60)
        a, b = (a, a * aspect) if rng.uniform() < 0.5 else (a * aspect, a)
        s = sn.Superellipse(center=rng.uniform(-500, 500, 2), a=a, b=b, n=n, level=rng.uniform(0.05, 3))
        scale = (1 + s.level) ** (1 / (2 * n))
        A, B = s.a * scale, s.b * scale
        k = 100
        angle = rng.uniform(0, 2 * np.pi, k)
        radius = rng.uniform(0.0, 3.0, k) * np.hypot(A, B)
        pts = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
        pts[:5, 1] = 0.0  # on the axes of symmetry, where the sig terms vanish
        pts[5:10, 0] = 0.0
        pts[10:15] = np.column_stack([A, B]) * 2 ** (-1 / (2 * n)) * rng.uniform(0.97, 1.03, (5, 2))  # corners
        pts += np.asarray(s.center)

        beta, normal, tangent, inside = s.project(pts)
        assert np.all(np.abs(numpy_E(s, beta) - s.level) < 1e-9)
        g = numpy_grad(s, beta)
        g /= np.linalg.norm(g, axis=1, keepdims=True)
        np.testing.assert_allclose(np.sum(normal * g, axis=1), 1.0, atol=1e-10)
        np.testing.assert_allclose(np.sum(tangent * normal, axis=1), 0.0, atol=1e-14)
        d = pts - beta
        dist = np.linalg.norm(d, axis=1)
        far = dist > 1e-9 * np.hypot(A, B)
        cross = np.abs(d[far, 0] * g[far, 1] - d[far, 1] * g[far, 0]) / dist[far]
        assert np.all(cross < 1e-8), cross.max()
        np.testing.assert_array_equal(inside, numpy_E(s, pts) < s.level)

        contour = dense_contour(s)
        nearest = np.min(np.linalg.norm(pts[:, None, :] - contour[None, :, :], axis=2), axis=1)
        assert np.all(dist <= nearest + 1e-9 * (1 + nearest)), np.max(dist - nearest)
        checked += len(pts)
    assert checked >= 10_000


def test_large_n_and_far_points():
    s = sn.Superellipse(center=[0.0, 0.0], a=50.0, b=5.0, n=30.0, level=0.5)
    pts = np.array([[0.0, 6.0], [20.0, 5.3], [49.9, 5.2], [60.0, 0.0], [1e6, 2e5], [-3e5, -1e7]])
    beta, normal, _, inside = s.project(pts)
    assert np.all(np.abs(numpy_E(s, beta) - s.level) < 1e-9)
    assert not inside.any()
    contour = dense_contour(s, 20000)
    nearest = np.min(np.linalg.norm(pts[:, None, :] - contour[None, :, :], axis=2), axis=1)
    assert np.all(np.linalg.norm(pts - beta, axis=1) <= nearest + 1e-6)


def test_inside_points_return_the_nearest_contour_point_flagged():
    s = sn.Superellipse(center=[10.0, -5.0], a=20.0, b=8.0, n=2.0, level=0.3)
    pts = np.array([[10.0, -5.0], [12.0, -4.0], [25.0, 0.0], [10.0, 0.0]])
    beta, _, _, inside = s.project(pts)
    assert inside.all()
    contour = dense_contour(s, 20000)
    nearest = np.min(np.linalg.norm(pts[:, None, :] - contour[None, :, :], axis=2), axis=1)
    np.testing.assert_allclose(np.linalg.norm(pts - beta, axis=1), nearest, atol=1e-4)


def test_around_rule_and_distance_gradient():
    rect = sn.Rectangle(center=[100.0, 50.0], width=40.0, height=10.0)
    s = sn.Superellipse.around(rect, clearance=2.0)
    assert s.n >= 1 and s.n == pytest.approx(1 / (1 - np.exp(-s.level)), rel=1e-12)
    corners = np.array([[122.0, 57.0], [78.0, 43.0]])
    np.testing.assert_allclose(s.distance(corners), s.level, rtol=1e-9)
    pts = np.array([[130.0, 70.0], [90.0, 30.0]])
    np.testing.assert_allclose(s.gradient(pts), numpy_grad(s, pts), rtol=1e-12)
    np.testing.assert_allclose(s.distance(pts), numpy_E(s, pts), rtol=1e-12)
    assert "Rectangle(" in repr(rect) and "Superellipse(" in repr(s)
    rect.validate()
    s.validate()


def test_bad_input():
    with pytest.raises(ValueError, match=r"Superellipse\.n = 0\.5: must be at least 1"):
        sn.Superellipse(center=[0, 0], a=1, b=1, n=0.5, level=1)
    with pytest.raises(ValueError, match=r"Rectangle\.width = -1: must be positive"):
        sn.Rectangle(center=[0, 0], width=-1, height=1)
    with pytest.raises(ValueError, match="clearance = 0: must be positive"):
        sn.Superellipse.around(sn.Rectangle(center=[0, 0], width=1, height=1), 0.0)
    with pytest.raises(ValueError, match=r"center\[1\] = nan"):
        sn.Rectangle(center=[0, np.nan], width=1, height=1)
    s = sn.Superellipse(center=[0, 0], a=1, b=1, n=1, level=1)
    with pytest.raises(TypeError, match=r"points: expected shape \(N, 2\), got \(2,\)"):
        s.project(np.zeros(2))
    with pytest.raises(ValueError, match="points: row 0 is not finite"):
        s.distance([[np.nan, 0.0]])
