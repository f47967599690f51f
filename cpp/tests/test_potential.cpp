#include <gtest/gtest.h>

#include <cmath>

#include "eigen_testing.hpp"
#include "stringnet/potential.hpp"
#include "stringnet/validate.hpp"

using namespace stringnet;

namespace {
const Potential kPairs[] = {{6.0, 30.0, 10.0, 0.1}, {8.4, 66.0, 0.5, 0.5}, {5.0, 20.0, 0.5, 0.3}, {1.0, 1.5, 1.0, 0.0}};
}

TEST(Potential, BlowsUpAtTheSafetyDistance) {
  for (const auto& p : kPairs) {
    double previous = potential_value(p, p.R_hat + 1.0);
    for (int k = 1; k <= 12; ++k) {
      const double v = potential_value(p, p.R_hat + std::pow(10.0, -k));
      EXPECT_GT(v, previous);
      previous = v;
    }
    const double gap = (p.R_hat + 1e-12) - p.R_hat;  // the gap actually represented
    EXPECT_NEAR(previous, std::log(p.R_tilde / gap), 1e-9);  // V ~ ln(R~ / (R - R^))
    EXPECT_LT(potential_derivative(p, p.R_hat + 1e-9), -1e8);
  }
}

TEST(Potential, UniqueMinimumLn2AtRHatPlusRTilde) {
  for (const auto& p : kPairs) {
    const double R_min = p.R_hat + p.R_tilde;
    EXPECT_NEAR(potential_value(p, R_min), std::log(2.0), 1e-15);
    EXPECT_NEAR(potential_derivative(p, R_min), 0.0, 1e-15);
    for (int k = 1; k < 2000; ++k) {
      const double R = p.R_hat + 4.0 * p.R_tilde * k / 2000.0;
      if (std::abs(R - R_min) < 1e-12) continue;
      EXPECT_GT(potential_value(p, R), std::log(2.0));
      EXPECT_EQ(potential_derivative(p, R) > 0.0, R > R_min) << R;
    }
  }
}

TEST(Potential, DerivativeAndGradientMatchCentralDifferences) {
  for (const auto& p : kPairs) {
    for (double gap : {1e-3, 0.1, 0.5, 1.0, 2.0, 10.0, 100.0}) {
      const double R = p.R_hat + gap * p.R_tilde;
      const double h = 1e-6 * (R - p.R_hat);
      const double fd = (potential_value(p, R + h) - potential_value(p, R - h)) / (2 * h);
      const double d = potential_derivative(p, R);
      EXPECT_NEAR(d, fd, 1e-6 * std::abs(fd) + 1e-10) << "R = " << R;
      const Vec2 r_j(3.0, -2.0), dir = Vec2(0.6, 0.8);
      const Vec2 r_i = r_j + R * dir;
      const Vec2 g = potential_gradient(p, r_i, r_j);
      for (int axis = 0; axis < 2; ++axis) {
        Vec2 e = Vec2::Zero();
        e[axis] = h;
        const double fda = (potential_value(p, (r_i + e - r_j).norm()) - potential_value(p, (r_i - e - r_j).norm())) / (2 * h);
        EXPECT_NEAR(g[axis], fda, 1e-6 * g.norm() + 1e-10);
      }
    }
  }
}

TEST(Potential, ControlRepelsInsideAttractsOutsideAndDampsRelativeVelocity) {
  const Potential p{6.0, 30.0, 10.0, 0.1};
  MovingPoint i{{10.0, 0.0}, {0.0, 0.0}}, j{{0.0, 0.0}, {0.0, 0.0}};
  EXPECT_GT(potential_control(p, i, j).x(), 0.0);  // R = 10 < 36: pushed away from j
  i.position = {50.0, 0.0};
  EXPECT_LT(potential_control(p, i, j).x(), 0.0);  // R = 50 > 36: pulled toward j
  i.position = {36.0, 0.0};
  i.velocity = {1.0, 2.0};
  j.velocity = {0.5, -1.0};
  EXPECT_EIGEN_NEAR(potential_control(p, i, j), Vec2(-0.05, -0.3), 1e-12);
}

TEST(Potential, RefusesToEvaluateAtOrInsideTheSafetyDistance) {
  const Potential p{6.0, 30.0, 10.0, 0.1};
  EXPECT_THROW(potential_value(p, 6.0), DomainError);
  EXPECT_THROW(potential_value(p, 1.0), DomainError);
  EXPECT_THROW(potential_derivative(p, NAN), DomainError);
  EXPECT_THROW(potential_gradient(p, Vec2(1.0, 0.0), Vec2(0.0, 0.0)), DomainError);
  EXPECT_TRUE(std::isfinite(potential_value(p, 1e300)));
  EXPECT_TRUE(std::isfinite(potential_derivative(p, 1e300)));
}

TEST(Potential, ValidateNamesTheFieldAndTheRule) {
  auto message = [](Potential p) {
    try {
      p.validate("attackers.neighbor");
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({-1.0, 30.0, 1.0, 0.0}).find("attackers.neighbor.R_hat"), std::string::npos);
  EXPECT_NE(message({6.0, 5.0, 1.0, 0.0}).find("attackers.neighbor.R_tilde = 5: must be greater than attackers.neighbor.R_hat (6)"),
            std::string::npos)
      << message({6.0, 5.0, 1.0, 0.0});
  EXPECT_NE(message({6.0, 30.0, 0.0, 0.0}).find("mu = 0: must be positive"), std::string::npos);
  EXPECT_NE(message({6.0, 30.0, 1.0, -1.0}).find("zeta"), std::string::npos);
  EXPECT_NE(message({6.0, INFINITY, 1.0, 0.0}).find("finite"), std::string::npos);
  EXPECT_EQ(message({6.0, 30.0, 1.0, 0.0}), "");
}
