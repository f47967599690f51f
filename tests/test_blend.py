import numpy as np
import pytest

import stringnet as sn


@pytest.mark.parametrize("lo, hi", [(19.0, 22.5), (0.0, 1.0), (61.0, 66.0)])
def test_blend_is_one_zero_and_c1(lo, hi):
    d = sn.Doublet(lo=lo, hi=hi)
    assert np.all(sn.blend(d, [lo - 10, lo]) == 1.0)
    assert np.all(sn.blend(d, [hi, hi + 10, np.inf]) == 0.0)
    h = 1e-7 * (hi - lo)
    for end in (lo, hi):
        left = (sn.blend(d, end) - sn.blend(d, end - h)) / h
        right = (sn.blend(d, end + h) - sn.blend(d, end)) / h
        assert abs(left - right) < 1e-6
    a, b, c, dd = sn.blend_coefficients(d)
    x = np.linspace(lo, hi, 101)
    np.testing.assert_allclose(sn.blend(d, x), ((a * x + b) * x + c) * x + dd, atol=1e-9)
    np.testing.assert_allclose(sn.blend_derivative(d, x), (3 * a * x + 2 * b) * x + c, atol=1e-9)


def test_blend_rejects_nan_and_bad_doublets():
    with pytest.raises(ValueError, match="delta"):
        sn.blend(sn.Doublet(lo=0, hi=1), [0.5, np.nan])
    with pytest.raises(ValueError, match="delta"):
        sn.blend_derivative(sn.Doublet(lo=0, hi=1), np.nan)
    with pytest.raises(ValueError, match=r"Doublet\.hi = 1: must be greater than Doublet\.lo \(2\)"):
        sn.Doublet(lo=2, hi=1)
    bad = sn.Doublet()
    bad.lo = 5.0  # fields can be set freely; every use validates
    with pytest.raises(ValueError, match="blend.hi"):
        sn.blend(bad, 1.0)
    with pytest.raises(ValueError, match="blend_coefficients.hi"):
        sn.blend_coefficients(bad)
    with pytest.raises(ValueError, match=r"Doublet\.lo = -1: must be non-negative"):
        sn.Doublet(lo=-1.0, hi=1.0)
