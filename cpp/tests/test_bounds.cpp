#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "eigen_testing.hpp"
#include "stringnet/bounds.hpp"
#include "stringnet/validate.hpp"

using namespace stringnet;

namespace {

// Theorem 1 by hand for A = [[0, 1], [-k1, -k2]], Q = I: the Lyapunov equation's
// three scalar equations give p12 = 1/(2 k1), p22 = (1 + 1/k1)/(2 k2),
// p11 = k2 p12 + k1 p22; the eigenvalues of the symmetric 2x2 P follow from its
// trace and determinant.
double hand_bound(double k1, double k2, double g, double c0) {
  const double p12 = 1.0 / (2 * k1), p22 = (1 + 1 / k1) / (2 * k2), p11 = k2 * p12 + k1 * p22;
  const double tr = p11 + p22, det = p11 * p22 - p12 * p12;
  const double disc = std::sqrt(tr * tr / 4 - det);
  const double lmax = tr / 2 + disc, lmin = tr / 2 - disc;
  return 2 * lmax / 1.0 * std::sqrt(lmax / lmin) * g / c0;
}

}  // namespace

TEST(Bounds, MinimumDefendersMatchesHandValues) {
  // pi / acos(69/105) = 3.68 -> 4 and pi / acos(35/40) = 6.22 -> 7.
  EXPECT_EQ(minimum_defenders(54.0, 15.0, 120.0), 4);
  EXPECT_EQ(minimum_defenders(30.0, 5.0, 45.0), 7);
  // Exactly pi / (pi / 5) = 5 must not round up to 6.
  EXPECT_EQ(minimum_defenders(std::cos(M_PI / 5), 0.0, 1.0), 5);
  // Roomier corridor, fewer defenders; a polygon always needs at least 3 sides.
  EXPECT_LE(minimum_defenders(54.0, 15.0, 1000.0), minimum_defenders(54.0, 15.0, 120.0));
  EXPECT_GE(minimum_defenders(1.0, 0.0, 1e9), 3);
}

TEST(Bounds, MinimumDefendersRejectsImpossibleGeometry) {
  EXPECT_THROW(minimum_defenders(54.0, 15.0, 84.0), ParameterError);  // rho_ac + 2 b_d = 84
  EXPECT_THROW(minimum_defenders(-1.0, 15.0, 200.0), ParameterError);
  EXPECT_THROW(minimum_defenders(54.0, -1.0, 200.0), ParameterError);
  EXPECT_THROW(minimum_defenders(54.0, 15.0, NAN), ParameterError);
}

TEST(Bounds, LyapunovSolutionSatisfiesTheEquation) {
  Eigen::MatrixXd A(3, 3), Q(3, 3);
  A << -1, 2, 0, -3, -4, 1, 0, 0, -2;
  Q << 2, 0.5, 0, 0.5, 1, 0, 0, 0, 3;
  const Eigen::MatrixXd P = solve_lyapunov(A, Q);
  EXPECT_EIGEN_NEAR(Eigen::MatrixXd(A.transpose() * P + P * A), Eigen::MatrixXd(-Q), 1e-12);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff(), 0.0);
  Eigen::MatrixXd unstable(2, 2);
  unstable << 0, 1, 1, 0;
  EXPECT_THROW(solve_lyapunov(unstable, Eigen::MatrixXd::Identity(2, 2)), ParameterError);
  Eigen::MatrixXd indefinite(2, 2);
  indefinite << 1, 0, 0, -1;
  EXPECT_THROW(solve_lyapunov(-Eigen::MatrixXd::Identity(2, 2), indefinite), ParameterError);
}

TEST(Bounds, TrackingErrorBoundMatchesHandValues) {
  // Set 1: the reference formation gains, disturbance 2 u_ma = 18, c0 = 0.9.
  const TrackingBound one = tracking_error_bound(1.5, 1.0, 18.0, 0.9);
  Eigen::Matrix2d P1;
  P1 << 19.0 / 12.0, 1.0 / 3.0, 1.0 / 3.0, 5.0 / 6.0;
  EXPECT_EIGEN_NEAR(one.P, P1, 1e-12);
  EXPECT_NEAR(one.bound, hand_bound(1.5, 1.0, 18.0, 0.9), 1e-9);
  EXPECT_NEAR(one.bound, 106.4125, 1e-3);
  EXPECT_NEAR(one.c4, 2 * one.c2, 0.0);
  EXPECT_NEAR(one.c3, 1.0, 1e-15);
  // Set 2: k1 = k2 = 4, disturbance 9, c0 = 0.5.
  const TrackingBound two = tracking_error_bound(4.0, 4.0, 9.0, 0.5);
  Eigen::Matrix2d P2;
  P2 << 1.125, 0.125, 0.125, 0.15625;
  EXPECT_EIGEN_NEAR(two.P, P2, 1e-12);
  EXPECT_NEAR(two.bound, hand_bound(4.0, 4.0, 9.0, 0.5), 1e-9);
  EXPECT_NEAR(two.bound, 117.0852, 1e-3);
  // Q = q I gives the same bound; the bound is linear in the disturbance.
  EXPECT_NEAR(tracking_error_bound(1.5, 1.0, 18.0, 0.9, 7.0 * Eigen::Matrix2d::Identity()).bound, one.bound, 1e-9);
  EXPECT_NEAR(tracking_error_bound(1.5, 1.0, 9.0, 0.9).bound, one.bound / 2, 1e-9);
}

TEST(Bounds, TrackingErrorBoundRejectsBadInput) {
  EXPECT_THROW(tracking_error_bound(0.0, 1.0, 9.0, 0.9), ParameterError);
  EXPECT_THROW(tracking_error_bound(1.0, -1.0, 9.0, 0.9), ParameterError);
  EXPECT_THROW(tracking_error_bound(1.0, 1.0, -9.0, 0.9), ParameterError);
  EXPECT_THROW(tracking_error_bound(1.0, 1.0, 9.0, 1.0), ParameterError);
  EXPECT_THROW(tracking_error_bound(1.0, 1.0, 9.0, 0.0), ParameterError);
}

TEST(Bounds, HerdingOvershoot) {
  // 6.3 (1 - ln 2) / 1.5^2
  EXPECT_NEAR(herding_overshoot(6.3, 1.5), 0.8591879, 1e-7);
  EXPECT_NEAR(herding_overshoot(1.0, 1.0), 1.0 - std::log(2.0), 1e-15);
  EXPECT_THROW(herding_overshoot(1.0, 0.0), ParameterError);
  EXPECT_THROW(herding_overshoot(-1.0, 1.0), ParameterError);
}

namespace {

// The position error at time T of e'' = -k1 e - k2 e' + g from rest, by RK4 with
// step dt: an independent route to the peak bound.
template <class Disturbance>
double error_at(double k1, double k2, double T, double dt, Disturbance g) {
  double e = 0.0, de = 0.0, peak = 0.0;
  for (double t = 0.0; t < T - 0.5 * dt; t += dt) {
    auto f = [&](double tt, double x, double v) { return std::pair{v, -k1 * x - k2 * v + g(tt)}; };
    const auto [a1, b1] = f(t, e, de);
    const auto [a2, b2] = f(t + dt / 2, e + dt / 2 * a1, de + dt / 2 * b1);
    const auto [a3, b3] = f(t + dt / 2, e + dt / 2 * a2, de + dt / 2 * b2);
    const auto [a4, b4] = f(t + dt, e + dt * a3, de + dt * b3);
    e += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    de += dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
    peak = std::max(peak, std::abs(e));
  }
  return peak;
}

}  // namespace

TEST(Bounds, PeakTrackingErrorIsTheIntegralOfTheImpulseResponse) {
  // The reference gains: poles -0.5 +- 1.118i, q = exp(-0.5 pi / 1.118) = 0.2456.
  const double w = std::sqrt(1.5 - 0.25);
  double integral = 0.0;  // trapezoid over |e^{-t/2} sin(w t) / w| out to t = 80 s
  const double h = 1e-4;
  for (double t = 0.0; t < 80.0; t += h)
    integral += 0.5 * h * (std::abs(std::exp(-0.5 * t) * std::sin(w * t)) + std::abs(std::exp(-0.5 * (t + h)) * std::sin(w * (t + h)))) / w;
  EXPECT_NEAR(peak_tracking_error(1.5, 1.0, 1.0), integral, 1e-6);
  EXPECT_NEAR(peak_tracking_error(1.5, 1.0, 18.0), 19.80, 0.01);  // 2 u_ma of the reference attackers
  // Real poles (critical or over-damped): h >= 0, the static gain 1 / k1.
  EXPECT_NEAR(peak_tracking_error(4.0, 4.0, 9.0), 9.0 / 4.0, 1e-12);
  EXPECT_NEAR(peak_tracking_error(1.0, 3.0, 2.0), 2.0, 1e-12);
  EXPECT_THROW(peak_tracking_error(0.0, 1.0, 1.0), ParameterError);
  EXPECT_THROW(peak_tracking_error(1.0, 0.0, 1.0), ParameterError);
  EXPECT_THROW(peak_tracking_error(1.0, 1.0, -1.0), ParameterError);
}

TEST(Bounds, PeakTrackingErrorIsReachedAndNeverExceeded) {
  const double k1 = 1.5, k2 = 1.0, D = 18.0, T = 40.0, dt = 1e-3;
  const double bound = peak_tracking_error(k1, k2, D);
  const double w = std::sqrt(k1 - k2 * k2 / 4);
  // The worst disturbance: D sign h(T - t), bang-bang at h's zeros.
  auto worst = [&](double t) { return std::sin(w * (T - t)) >= 0 ? D : -D; };
  const double reached = error_at(k1, k2, T, dt, worst);
  EXPECT_GT(reached, 0.999 * bound);
  EXPECT_LT(reached, 1.0 + bound);  // the tail after T and the step's rounding
  // Random switching and smooth disturbances within D stay inside the bound.
  std::uint64_t seed = 12345;
  for (int trial = 0; trial < 20; ++trial) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    const double period = 0.2 + (seed >> 40) % 1000 / 100.0, phase = (seed >> 20) % 628 / 100.0;
    auto g = [&](double t) { return trial % 2 ? D * std::sin(t / period + phase) : (std::sin(t / period + phase) > 0 ? D : -D); };
    EXPECT_LE(error_at(k1, k2, T, 1e-2, g), bound);
  }
}

TEST(NetDefenders, TheFewestSidesWhoseInscribedCircleHoldsTheSwarm) {
  // The paper's scenario: rho_sn = 77 m round rho_ac + b_d = 42 + 15 m. Four sides give
  // 77 cos(pi / 4) = 54.4 m, five 77 cos(pi / 5) = 62.3 m: five.
  EXPECT_EQ(net_defenders(77.0, 42.0, 15.0), 5);
  // A net twice the swarm's reach: a triangle (inscribed radius 0.5 rho_sn) is just short
  // at 1.9 times, three sides do at 2.1 times.
  EXPECT_EQ(net_defenders(2.1 * 57.0, 42.0, 15.0), 3);
  EXPECT_EQ(net_defenders(1.9 * 57.0, 42.0, 15.0), 4);
  // Every n: the answer holds and one side fewer does not.
  for (double rho_sn = 58.0; rho_sn < 200.0; rho_sn += 3.7) {
    const int n = net_defenders(rho_sn, 42.0, 15.0);
    EXPECT_GE(rho_sn * std::cos(M_PI / n), 57.0) << rho_sn;
    if (n > 3) EXPECT_LT(rho_sn * std::cos(M_PI / (n - 1)), 57.0) << rho_sn;
  }
  // No polygon of that radius holds it: the cap.
  EXPECT_EQ(net_defenders(57.0, 42.0, 15.0, 20), 20);
  EXPECT_THROW(net_defenders(0.0, 42.0, 15.0), ParameterError);
  EXPECT_THROW(net_defenders(77.0, 42.0, 15.0, 2), ParameterError);
}
