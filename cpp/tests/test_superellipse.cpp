#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eigen_testing.hpp"
#include "stringnet/superellipse.hpp"
#include "stringnet/validate.hpp"

using namespace stringnet;

namespace {

// Dense brute force: the nearest of many contour samples, taken uniformly in x
// (y from the contour's equation) and uniformly in y (x from it), on all four sides.
double brute_force_distance(const Superellipse& s, const Vec2& r, int samples = 20000) {
  const double p = 2.0 * s.n, scale = std::pow(1.0 + s.level, 1.0 / p);
  const double A = s.a * scale, B = s.b * scale;
  double best = INFINITY;
  for (int k = 0; k <= samples; ++k) {
    const double t = -1.0 + 2.0 * k / samples;
    const double other = std::pow(std::max(0.0, 1.0 - std::pow(std::abs(t), p)), 1.0 / p);
    for (double sign : {-1.0, 1.0}) {
      best = std::min(best, (s.center + Vec2(A * t, sign * B * other) - r).norm());
      best = std::min(best, (s.center + Vec2(sign * A * other, B * t) - r).norm());
    }
  }
  return best;
}

void expect_on_contour_and_normal(const Superellipse& s, const Vec2& r, const ContourPoint& q) {
  EXPECT_NEAR(s.distance(q.point), s.level, 1e-9 * (1.0 + s.level)) << r.transpose();
  const Vec2 g = s.gradient(q.point).normalized();
  EXPECT_NEAR(q.normal.dot(g), 1.0, 1e-10) << r.transpose();
  EXPECT_NEAR(q.tangent.dot(q.normal), 0.0, 1e-15);
  const Vec2 d = r - q.point;
  if (d.norm() > 1e-6) EXPECT_NEAR(std::abs(d.normalized().dot(g)), 1.0, 1e-9) << r.transpose();
}

}  // namespace

TEST(Superellipse, RuleGoesThroughTheInflatedCornersAndContainsTheInflatedRectangle) {
  for (auto [w, h, c] : {std::tuple{10.0, 10.0, 1.0}, {100.0, 10.0, 0.5}, {5.0, 50.0, 3.0}, {200.0, 200.0, 20.0}}) {
    const Rectangle rect{{7.0, -3.0}, w, h};
    const Superellipse s = Superellipse::around(rect, c);
    EXPECT_GE(s.n, 1.0);
    EXPECT_NEAR(s.n, 1.0 / (1.0 - std::exp(-s.level)), 1e-12);
    EXPECT_NEAR(s.a, w / 2 * std::pow(2.0, 1.0 / (2 * s.n)), 1e-12 * w);
    // E = 0 through the rectangle's corners, E = level through the inflated ones.
    EXPECT_NEAR(s.distance(rect.center + Vec2(w / 2, h / 2)), 0.0, 1e-12);
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0})
        EXPECT_NEAR(s.distance(rect.center + Vec2(sx * (w / 2 + c), sy * (h / 2 + c))), s.level, 1e-9 * s.level);
    for (int k = 0; k <= 100; ++k) {  // the inflated rectangle's sides lie inside the contour
      const double t = -1.0 + 2.0 * k / 100.0;
      EXPECT_LE(s.distance(rect.center + Vec2(t * (w / 2 + c), h / 2 + c)), s.level * (1 + 1e-12));
      EXPECT_LE(s.distance(rect.center + Vec2(w / 2 + c, t * (h / 2 + c))), s.level * (1 + 1e-12));
    }
  }
}

TEST(Superellipse, RuleRejectsBadInput) {
  EXPECT_THROW(Superellipse::around({{0, 0}, 10, 10}, 0.0), ParameterError);
  EXPECT_THROW(Superellipse::around({{0, 0}, -1, 10}, 1.0), ParameterError);
  EXPECT_THROW(Superellipse::around({{0, NAN}, 1, 10}, 1.0), ParameterError);
  EXPECT_THROW((Superellipse{{0, 0}, 1, 1, 0.5, 1}.validate()), ParameterError);
  EXPECT_THROW((Superellipse{{0, 0}, 1, 1, 2, 0}.validate()), ParameterError);
}

TEST(Superellipse, ProjectionOnTheAxesOfSymmetry) {
  const Superellipse s{{1.0, 2.0}, 3.0, 5.0, 2.5, 0.5};
  const double scale = std::pow(1.5, 1.0 / 5.0);
  for (double d : {0.01, 1.0, 100.0, 1e6}) {
    const auto qx = s.project(s.center + Vec2(3.0 * scale + d, 0.0));
    EXPECT_EIGEN_NEAR(qx.point, Vec2(s.center + Vec2(3.0 * scale, 0.0)), 1e-12);
    const auto qy = s.project(s.center + Vec2(0.0, -(5.0 * scale + d)));
    EXPECT_EIGEN_NEAR(qy.point, Vec2(s.center + Vec2(0.0, -5.0 * scale)), 1e-12);
    EXPECT_EIGEN_NEAR(qy.normal, Vec2(0.0, -1.0), 1e-12);
    EXPECT_FALSE(qy.inside);
  }
}

TEST(Superellipse, ProjectionIsTheNearestContourPointEverywhere) {
  std::mt19937_64 rng(20191211);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (double n : {1.0, 1.5, 2.0, 4.0, 10.0, 40.0}) {
    for (double aspect : {1.0, 3.0, 10.0}) {
      const Superellipse s{{-4.0, 9.0}, 10.0, 10.0 * aspect, n, 0.7};
      for (int k = 0; k < 150; ++k) {
        const double radius = 40.0 * aspect * unit(rng) * unit(rng), angle = 2 * M_PI * unit(rng);
        const Vec2 r = s.center + radius * Vec2(std::cos(angle), std::sin(angle));
        const ContourPoint q = s.project(r);
        expect_on_contour_and_normal(s, r, q);
        EXPECT_EQ(q.inside, s.distance(r) < s.level);
        EXPECT_LE((r - q.point).norm(), brute_force_distance(s, r) + 1e-6) << "n " << n << " r " << r.transpose();
      }
    }
  }
}

TEST(Superellipse, ProjectionNearCornersFarAwayAndAtTheCenter) {
  for (double n : {1.0, 3.0, 25.0}) {
    const Superellipse s = Superellipse{{0.0, 0.0}, 4.0, 1.0, n, 0.2};
    for (const Vec2& r : {Vec2(4.2, 1.05), Vec2(4.0001, 1.0001), Vec2(3.9, 0.9), Vec2(1e7, 3e6), Vec2(-1e-9, 1e-9), Vec2(0.0, 0.0)}) {
      const ContourPoint q = s.project(r);
      expect_on_contour_and_normal(s, r, q);
      EXPECT_LE((r - q.point).norm(), brute_force_distance(s, r) + 1e-6) << r.transpose();
    }
  }
}
