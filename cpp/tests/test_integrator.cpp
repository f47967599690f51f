#include <gtest/gtest.h>

#include <cmath>

#include "stringnet/integrator.hpp"

using namespace stringnet;

TEST(Integrator, ExactMatchesTheClosedFormAndRk4IsFourthOrder) {
  const double c = 1.5, u = 4.0;
  auto exact = [&](double t) {  // from r = 0, v = 1
    const double e = std::exp(-c * t);
    return std::pair{(1 - e) / c + u * (t / c - (1 - e) / (c * c)), e + u * (1 - e) / c};
  };
  auto error = [&](Integrator m, double h) {
    Eigen::Matrix<double, 1, 2> r = Eigen::Matrix<double, 1, 2>::Zero(), v, uu;
    v << 1.0, 0.0;
    uu << u, 0.0;
    for (int k = 0; k < std::lround(2.0 / h); ++k) integrate(m, c, h, r, v, uu);
    return std::abs(r(0) - exact(2.0).first) + std::abs(v(0) - exact(2.0).second);
  };
  EXPECT_LT(error(Integrator::Exact, 0.1), 1e-13);
  EXPECT_NEAR(error(Integrator::RK4, 0.1) / error(Integrator::RK4, 0.05), 16.0, 2.5);
  EXPECT_NEAR(error(Integrator::Euler, 0.01) / error(Integrator::Euler, 0.005), 2.0, 0.2);
}
