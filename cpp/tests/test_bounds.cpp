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
