import numpy as np
import pytest

import stringnet as sn


def test_sig_raises_the_norm_and_is_zero_at_zero(rng):
    x = rng.normal(size=(100, 2)) * 10
    x[0] = 0.0
    for alpha in (0.3, 0.818, 1.0, 2.0):
        s = sn.sig(x, alpha)
        n = np.linalg.norm(x, axis=1)
        np.testing.assert_allclose(np.linalg.norm(s, axis=1), n**alpha, rtol=1e-12)
        np.testing.assert_array_equal(s[0], [0.0, 0.0])
        np.testing.assert_allclose(np.sum(s[1:] * x[1:], axis=1), n[1:] ** (alpha + 1), rtol=1e-12)


def test_saturate_clamps_only_above_the_limit(rng):
    u = rng.normal(size=(200, 2)) * 5
    u[0] = 0.0
    out = sn.saturate(u, 3.0)
    n = np.linalg.norm(u, axis=1)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), np.minimum(n, 3.0), rtol=1e-12)
    np.testing.assert_array_equal(out[n <= 3.0], u[n <= 3.0])
    np.testing.assert_array_equal(out[0], [0.0, 0.0])


def test_bad_arguments():
    with pytest.raises(ValueError, match="alpha"):
        sn.sig([[1.0, 2.0]], 0.0)
    with pytest.raises(ValueError, match="u_max"):
        sn.saturate([[1.0, 2.0]], -1.0)
    with pytest.raises(ValueError, match="u: row 1 is not finite"):
        sn.saturate([[1.0, 2.0], [np.inf, 0.0]], 1.0)
