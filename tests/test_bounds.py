import math

import numpy as np
import pytest

import stringnet as sn


def test_net_defenders_is_the_fewest_sides_whose_inscribed_circle_holds_the_swarm():
    # The paper's net, 77 m round rho_ac + b_d = 42 + 15 m: 77 cos(pi / 4) = 54.4 < 57 <= 77 cos(pi / 5) = 62.3.
    assert sn.net_defenders(rho_sn=77.0, rho_ac=42.0, b_d=15.0) == 5
    for rho_sn in np.linspace(60.0, 300.0, 41):
        brute = next(n for n in range(3, 65) if rho_sn * math.cos(math.pi / n) >= 57.0)
        assert sn.net_defenders(rho_sn, 42.0, 15.0) == brute
    assert sn.net_defenders(50.0, 42.0, 15.0, most=12) == 12  # no polygon of 50 m holds 57 m
    with pytest.raises(ValueError, match=r"rho_sn = 0: must be positive"):
        sn.net_defenders(0.0, 42.0, 15.0)


def test_defenders_needed_is_n_d_min_where_a_net_fits_else_the_tightest_nets_sides_round_rho_ac():
    from scenario_helpers import modified

    paper = sn.derive(modified())
    assert paper.n_d_min == 5 and sn.defenders_needed(paper) == 5
    # rho_sn_max = 60 m < rho_ac + 2 b_d = 72 m: no net fits; the tightest, rho_ac + b_d +
    # b_close = 62 m, holds rho_ac = 42 m with 4 sides (62 cos(pi / 4) = 43.8), not 3 (31).
    tight = sn.derive(modified(lambda d: d["strategy"].update(rho_sn_max=60.0)))
    assert (tight.n_d_min, tight.rho_sn, tight.rho_ac) == (0, 62.0, 42.0)
    assert sn.defenders_needed(tight) == sn.net_defenders(62.0, 42.0, 0.0) == 4


def test_minimum_defenders_by_hand():
    assert sn.minimum_defenders(rho_ac=54.0, b_d=15.0, rho_sn_max=120.0) == math.ceil(math.pi / math.acos(69 / 105)) == 4
    assert sn.minimum_defenders(rho_ac=30.0, b_d=5.0, rho_sn_max=45.0) == math.ceil(math.pi / math.acos(35 / 40)) == 7
    with pytest.raises(ValueError, match=r"rho_sn_max = 84: must be greater than rho_ac \+ 2 b_d \(84\)"):
        sn.minimum_defenders(54.0, 15.0, 84.0)


@pytest.mark.parametrize("k1, k2, g, c0, expected", [(1.5, 1.0, 18.0, 0.9, 106.41248), (4.0, 4.0, 9.0, 0.5, 117.08525)])
def test_tracking_error_bound_by_hand(k1, k2, g, c0, expected):
    tb = sn.tracking_error_bound(k1, k2, disturbance=g, c0=c0)
    p12 = 1 / (2 * k1)
    p22 = (1 + 1 / k1) / (2 * k2)
    p11 = k2 * p12 + k1 * p22
    np.testing.assert_allclose(tb.P, [[p11, p12], [p12, p22]], rtol=1e-12)
    lmin, lmax = np.linalg.eigvalsh(tb.P)
    assert (tb.c1, tb.c2, tb.c3, tb.c4) == pytest.approx((lmin, lmax, 1.0, 2 * lmax), rel=1e-12)
    assert tb.bound == pytest.approx(2 * lmax * math.sqrt(lmax / lmin) * g / c0, rel=1e-12)
    assert tb.bound == pytest.approx(expected, abs=1e-4)
    assert isinstance(tb, sn.TrackingBound) and "TrackingBound(" in repr(tb)


def test_solve_lyapunov_and_rho_bar():
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    Q = np.array([[2.0, 0.3], [0.3, 1.0]])
    P = sn.solve_lyapunov(A, Q)
    np.testing.assert_allclose(A.T @ P + P @ A, -Q, atol=1e-12)
    with pytest.raises(ValueError, match="Hurwitz"):
        sn.solve_lyapunov(np.eye(2), np.eye(2))
    assert sn.herding_overshoot(6.3, 1.5) == pytest.approx(6.3 * (1 - math.log(2)) / 1.5**2, rel=1e-15)
    with pytest.raises(ValueError, match="drag = 0: must be positive"):
        sn.herding_overshoot(6.3, 0.0)
    with pytest.raises(ValueError, match=r"c0 = 1: must be in the open interval \(0, 1\)"):
        sn.tracking_error_bound(1.0, 1.0, 9.0, 1.0)


@pytest.mark.parametrize("k1, k2", [(1.5, 1.0), (4.0, 1.0), (4.0, 5.0), (1.0, 3.0)])
def test_peak_tracking_error_is_the_l1_norm_of_the_impulse_response(k1, k2):
    # h from the state-space matrix exponential (eigen-decomposition: distinct poles), |h| summed by the
    # trapezoid rule: independent of the closed form in the core.
    A = np.array([[0.0, 1.0], [-k1, -k2]])
    lam, V = np.linalg.eig(A)
    Vinv = np.linalg.inv(V)
    t = np.linspace(0.0, 120.0, 600_001)
    h = np.real(np.einsum("j,jt,j->t", V[0], np.exp(np.outer(lam, t)), Vinv[:, 1]))
    assert sn.peak_tracking_error(k1, k2, 2.0) == pytest.approx(2.0 * np.trapezoid(np.abs(h), t), rel=1e-5)
    assert sn.peak_tracking_error(k1, k2, 2.0) >= 2.0 / k1 - 1e-12  # never below the static gain
    with pytest.raises(ValueError, match="disturbance = -1: must be non-negative"):
        sn.peak_tracking_error(k1, k2, -1.0)
