#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eigen_testing.hpp"
#include "stringnet/virtual_agent.hpp"

using namespace stringnet;

TEST(ContourAgent, SitsOnTheContourAndMovesAlongItsTangent) {
  const Superellipse s = Superellipse::around({{50.0, 20.0}, 40.0, 10.0}, 1.0);
  const MovingPoint self{{50.0, 45.0}, {3.0, -4.0}};  // above the top side, moving down and right
  const MovingPoint beta = contour_agent(s, self);
  EXPECT_NEAR(s.distance(beta.position), s.level, 1e-9);
  EXPECT_NEAR(beta.position.x(), 50.0, 1e-9);  // on the axis of symmetry
  EXPECT_EIGEN_NEAR(beta.velocity, Vec2(3.0, 0.0), 1e-9);  // the tangential part only
}

TEST(ContourAgent, ServesDefendersAndTheVirtualAgentWithTheirOwnContours) {
  // One rectangle, two clearances: the herding virtual agent's contour is larger.
  const Rectangle rect{{0.0, 0.0}, 30.0, 60.0};
  const Superellipse defender = Superellipse::around(rect, 1.0), herd = Superellipse::around(rect, 70.0);
  const MovingPoint self{{200.0, 10.0}, {-1.0, 1.0}};
  const MovingPoint d = contour_agent(defender, self), h = contour_agent(herd, self);
  EXPECT_GT(h.position.x(), d.position.x() + 60.0);
  EXPECT_LT(herd.n, defender.n);  // more clearance, rounder contour
  EXPECT_NEAR(herd.distance(h.position), herd.level, 1e-9 * herd.level);
}

TEST(CircleAgent, IsTheNearestCirclePointAgainstBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  for (int k = 0; k < 500; ++k) {
    const Circle c{{u(rng), u(rng)}, 5.0 + std::abs(u(rng)) / 2, {u(rng) / 10, u(rng) / 10}};
    const MovingPoint self{{u(rng), u(rng)}, {u(rng) / 10, u(rng) / 10}};
    const MovingPoint delta = circle_agent(c, self);
    EXPECT_NEAR((delta.position - c.center).norm(), c.radius, 1e-9);
    double best = INFINITY;
    for (int j = 0; j < 20000; ++j) {
      const double t = 2 * M_PI * j / 20000;
      best = std::min(best, (c.center + c.radius * Vec2(std::cos(t), std::sin(t)) - self.position).norm());
    }
    EXPECT_LE((delta.position - self.position).norm(), best + 1e-9);
    EXPECT_NEAR(std::abs((self.position - c.center).norm() - c.radius), (delta.position - self.position).norm(), 1e-9);
    // Velocity: the circle's, plus the tangential part of the relative velocity.
    const Vec2 radial = (self.position - c.center).normalized();
    EXPECT_NEAR((delta.velocity - c.center_velocity).dot(radial), 0.0, 1e-12);
    EXPECT_NEAR((delta.velocity - self.velocity).dot(Vec2(-radial.y(), radial.x())), 0.0, 1e-12);
  }
}

TEST(CircleAgent, AtTheCenterPicksADocumentedPoint) {
  const Circle c{{1.0, 1.0}, 2.0, {0.0, 0.0}};
  EXPECT_EIGEN_NEAR(circle_agent(c, {{1.0, 1.0}, {0.0, 0.0}}).position, Vec2(3.0, 1.0), 0.0);
}

TEST(BlendedAvoidance, IsSigmaTimesUpAndSkipsThePotentialWhereSigmaIsZero) {
  const Potential p{8.4, 66.0, 0.5, 0.5};
  const Doublet d{61.0, 66.0};
  const MovingPoint self{{0.0, 0.0}, {1.0, 0.0}}, other{{63.0, 0.0}, {0.0, 0.0}};
  EXPECT_EIGEN_NEAR(blended_avoidance(p, d, 63.0, self, other), Vec2(blend(d, 63.0) * potential_control(p, self, other)), 1e-15);
  // Far away sigma = 0 and nothing is evaluated, not even a potential inside R_hat.
  const MovingPoint inside{{1.0, 0.0}, {0.0, 0.0}};
  EXPECT_EIGEN_NEAR(blended_avoidance(p, d, 100.0, self, inside), Vec2(0.0, 0.0), 0.0);
}
