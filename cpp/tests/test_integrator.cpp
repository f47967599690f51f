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
    for (int k = 0; k < std::lround(2.0 / h); ++k) integrate(m, EnvironmentParams{c}, h, r, v, uu);
    return std::abs(r(0) - exact(2.0).first) + std::abs(v(0) - exact(2.0).second);
  };
  EXPECT_LT(error(Integrator::Exact, 0.1), 1e-13);
  EXPECT_NEAR(error(Integrator::RK4, 0.1) / error(Integrator::RK4, 0.05), 16.0, 2.5);
  EXPECT_NEAR(error(Integrator::Euler, 0.01) / error(Integrator::Euler, 0.005), 2.0, 0.2);
}

TEST(Integrator, QuadraticDragMatchesTheClosedFormAndReachesItsTerminalSpeed) {
  // From rest under a constant input u along x with F(v) = C |v| v:
  //   v(t) = sqrt(u / C) tanh(t sqrt(u C)),  x(t) = ln(cosh(t sqrt(u C))) / C,
  // the terminal speed sqrt(u / C).
  const EnvironmentParams env{0.2, DragModel::Quadratic};
  const double u = 22.14, k = std::sqrt(u * env.drag), top = std::sqrt(u / env.drag);
  EXPECT_NEAR(env.top_speed(u), top, 1e-12);
  auto error = [&](Integrator m, double h, double T) {
    Eigen::Matrix<double, 1, 2> r = Eigen::Matrix<double, 1, 2>::Zero(), v = r, uu;
    uu << u, 0.0;
    for (int s = 0; s < std::lround(T / h); ++s) integrate(m, env, h, r, v, uu);
    return std::abs(r(0) - std::log(std::cosh(k * T)) / env.drag) + std::abs(v(0) - top * std::tanh(k * T)) +
           std::abs(r(1)) + std::abs(v(1));
  };
  EXPECT_LT(error(Integrator::RK4, 0.01, 3.0), 1e-7);  // of some 150 m and 10 m/s
  EXPECT_NEAR(error(Integrator::RK4, 0.1, 3.0) / error(Integrator::RK4, 0.05, 3.0), 16.0, 3.0);
  EXPECT_NEAR(error(Integrator::Euler, 0.002, 3.0) / error(Integrator::Euler, 0.001, 3.0), 2.0, 0.2);
  // Long after the start: the terminal speed.
  Eigen::Matrix<double, 1, 2> r = Eigen::Matrix<double, 1, 2>::Zero(), v = r, uu;
  uu << u, 0.0;
  for (int s = 0; s < 3000; ++s) integrate(Integrator::RK4, env, 0.01, r, v, uu);
  EXPECT_NEAR(v(0), top, 1e-9);
}

TEST(Integrator, QuadraticDragInThePlaneAgreesWithAFineReference) {
  // An input at an angle to the velocity (the drag couples the axes through |v|): RK4 at
  // dt = 0.01 against RK4 at dt = 1e-5 (fourth order: its error is some 1e-12 of the
  // coarse one's), agent by agent, several agents at once.
  const EnvironmentParams env{0.2, DragModel::Quadratic};
  Points r0(3, 2), v0(3, 2), u(3, 2);
  r0 << 0, 0, 10, -5, -3, 7;
  v0 << 8, 0, -2, 6, 0, 0;
  u << 0, 15, 10, 10, -22, 1;
  auto fly = [&](double h) {
    Points r = r0, v = v0;
    for (long s = 0; s < std::lround(5.0 / h); ++s) integrate(Integrator::RK4, env, h, r, v, u);
    return std::pair{r, v};
  };
  const auto coarse = fly(0.01), fine = fly(1e-5);
  EXPECT_LT((coarse.first - fine.first).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((coarse.second - fine.second).cwiseAbs().maxCoeff(), 1e-7);
  // And each row alone is the same flight: no coupling between agents.
  Points r = r0.row(1), v = v0.row(1);
  const Points u1 = u.row(1);
  for (int s = 0; s < 500; ++s) integrate(Integrator::RK4, env, 0.01, r, v, u1);
  EXPECT_LT((r - coarse.first.row(1)).cwiseAbs().maxCoeff(), 1e-12);
}
