#include <gtest/gtest.h>

#include <random>

#include "eigen_testing.hpp"
#include "stringnet/barrier.hpp"

using namespace stringnet;

TEST(StringAgent, IsTheNearestSegmentPointAgainstBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (int k = 0; k < 1000; ++k) {
    const MovingPoint e0{{u(rng), u(rng)}, {u(rng), u(rng)}}, e1{{u(rng), u(rng)}, {u(rng), u(rng)}};
    const Vec2 r(u(rng) * 2, u(rng) * 2);
    const StringPoint s = string_agent(e0, e1, r);
    double best = INFINITY, best_t = 0.0;
    for (int j = 0; j <= 100000; ++j) {
      const double t = j / 100000.0;
      const double d = (e0.position + t * (e1.position - e0.position) - r).norm();
      if (d < best) best = d, best_t = t;
    }
    EXPECT_LE((s.point.position - r).norm(), best + 1e-12);
    EXPECT_NEAR(s.t, best_t, 2e-5);
    EXPECT_EIGEN_NEAR(s.point.velocity, Vec2((1 - s.t) * e0.velocity + s.t * e1.velocity), 1e-12);
  }
}

TEST(StringAgent, EndsAndDegenerateSegment) {
  const MovingPoint e0{{0.0, 0.0}, {1.0, 0.0}}, e1{{10.0, 0.0}, {0.0, 2.0}};
  EXPECT_EQ(string_agent(e0, e1, Vec2(-5.0, 3.0)).t, 0.0);
  EXPECT_EQ(string_agent(e0, e1, Vec2(15.0, 3.0)).t, 1.0);
  const StringPoint mid = string_agent(e0, e1, Vec2(5.0, -7.0));
  EXPECT_EIGEN_NEAR(mid.point.position, Vec2(5.0, 0.0), 1e-15);
  EXPECT_EIGEN_NEAR(mid.point.velocity, Vec2(0.5, 1.0), 1e-15);
  const StringPoint point = string_agent(e0, e0, Vec2(3.0, 4.0));
  EXPECT_EQ(point.t, 0.0);
  EXPECT_EIGEN_NEAR(point.point.position, e0.position, 0.0);
}
