#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stringnet/herd_route.hpp"
#include "stringnet/path.hpp"
#include "stringnet/reference.hpp"
#include "stringnet/world.hpp"

using namespace stringnet;

namespace {

// A gap of 100 m between two 200 m walls across the straight line from the start (0, 0)
// to S at (600, 0); P far away behind the start.
const std::vector<Rectangle> kWalls{{{300, 150}, 40, 200}, {{300, -150}, 40, 200}};
const Disc kP{{-500, 0}, 50}, kS{{600, 0}, 95};

double clearance(const std::vector<Vec2>& path, const std::vector<Rectangle>& obstacles) {
  // Every route's polyline sampled every 10 cm: the least distance to any rectangle.
  double least = INFINITY;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const int n = static_cast<int>(std::ceil((path[k + 1] - path[k]).norm() / 0.1)) + 1;
    for (int i = 0; i <= n; ++i)
      for (const Rectangle& r : obstacles) least = std::min(least, rectangle_distance(r, path[k] + (path[k + 1] - path[k]) * i / n));
  }
  return least;
}

double length(const std::vector<Vec2>& path) {
  double L = 0.0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) L += (path[k + 1] - path[k]).norm();
  return L;
}

}  // namespace

TEST(HerdRoute, ANetNarrowerThanTheGapGoesThroughIt) {
  const HerdRoute r = herd_route({0, 0}, kP, kS, kWalls, {40.0, 40.0}, 40.0);  // an 80 m wide net, a 100 m gap
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(length(r.path), 600.0, 1e-6);  // straight through
  EXPECT_GE(clearance(r.path, kWalls), 40.0 - 1e-6);
}

TEST(HerdRoute, ANetWiderThanTheGapGoesRound) {
  const HerdRoute r = herd_route({0, 0}, kP, kS, kWalls, {60.0, 60.0}, 60.0);  // a 120 m wide net, a 100 m gap
  ASSERT_TRUE(r.found);
  // Round a wall's far end: out to |y| >= 250 + 60 m, so longer than 2 hypot(300, 310).
  EXPECT_GT(length(r.path), 2.0 * std::hypot(300.0 - 80.0, 250.0 + 60.0) - 1.0);
  double widest = 0.0;
  for (const Vec2& p : r.path) widest = std::max(widest, std::abs(p.y()));
  EXPECT_GE(widest, 250.0 + 60.0 - 1e-6);
  EXPECT_GE(clearance(r.path, kWalls), 60.0 - 1e-6);
}

TEST(HerdRoute, PIsAnObstacleToo) {
  // P straight between the start and S: the net's centre keeps the growth from its square.
  const Disc p{{300, 0}, 50};
  const HerdRoute r = herd_route({0, 0}, p, kS, {}, {}, 30.0);
  ASSERT_TRUE(r.found);
  EXPECT_GE(clearance(r.path, {Rectangle{p.center, 100, 100}}), 30.0 - 1e-6);
}

TEST(HerdRoute, AnEndNearAnObstacleShrinksOnlyThatObstacle) {
  // The start 20 m from a wall: that wall grows to 0.999 of 20 m, and the route still
  // keeps that much; the other wall keeps the whole growth.
  const std::vector<Rectangle> walls{{{0, 40}, 200, 40}, {{300, -100}, 40, 100}};
  const HerdRoute r = herd_route({0, 0}, kP, kS, walls, {60.0, 60.0}, 60.0);
  ASSERT_TRUE(r.found);
  EXPECT_GE(clearance(r.path, {walls[0]}), 0.999 * 20.0 - 1e-6);
  EXPECT_GE(clearance(r.path, {walls[1]}), 60.0 - 1e-6);
}

TEST(HerdRoute, AnEndDiagonalToAnObstacleStillKeepsItOut) {
  // S 107.7 m from the block's corner, but only 100 m from its box along x: grown by 105 m
  // the box would hold S and the planner drop the block; it grows to 99.9 m instead.
  const std::vector<Rectangle> block{{{300, 0}, 100, 100}};
  const Disc s{{450, 90}, 50};
  const HerdRoute r = herd_route({0, -60}, kP, s, block, {105.0}, 10.0);  // the straight line crosses it
  ASSERT_TRUE(r.found);
  EXPECT_GE(clearance(r.path, block), 0.999 * 100.0 - 1e-6);
  // Per obstacle: 45 m from the north wall, 40 m from the south one leave the line
  // y = 0 free (the gap is y in -50..50); 60 m from both would not.
  const HerdRoute two = herd_route({0, 0}, kP, kS, kWalls, {45.0, 40.0}, 10.0);
  ASSERT_TRUE(two.found);
  EXPECT_NEAR(length(two.path), 600.0, 1e-6);
}

TEST(WidestPassage, IsHalfTheOnlyGap) {
  // S inside a box of walls with one 100 m opening toward the start: the widest disc
  // that gets in has radius 50 m.
  const std::vector<Rectangle> box{{{600, 250}, 500, 40},   // north wall
                                   {{600, -250}, 500, 40},  // south wall
                                   {{850, 0}, 40, 540},     // east wall
                                   {{350, 160}, 40, 220},   // west wall, north of the opening
                                   {{350, -160}, 40, 220}}; // west wall, south of it
  EXPECT_NEAR(widest_passage({0, 0}, kP, {{600, 0}, 10}, box, 500.0), 50.0, 0.01);
  // A cap below the gap is returned as it is.
  EXPECT_DOUBLE_EQ(widest_passage({0, 0}, kP, {{600, 0}, 10}, box, 30.0), 30.0);
  // Sealed: no passage at all.
  std::vector<Rectangle> sealed = box;
  sealed.push_back({{350, 0}, 40, 120});
  EXPECT_DOUBLE_EQ(widest_passage({0, 0}, kP, {{600, 0}, 10}, sealed, 500.0), 0.0);
}

TEST(PathReference, BrakingBoundsTheDeceleration) {
  PathProfile profile;
  profile.input = 5.0;
  profile.drag = 1.5;
  profile.braking = 0.05;
  const PathReference ref({{0, 0}, {1000, 0}}, profile, 0.0);
  // Top speed u / C_d = 3.33 m/s; the stop takes v^2 / (2 b) = 111 m, so the reference
  // is still at speed 100 m before the end and slows at most at b.
  double least = INFINITY;
  for (double t = 0.0; t <= ref.duration(); t += 0.05) least = std::min(least, ref.at(t).acceleration.x());
  EXPECT_GE(least, -0.05 * (1 + 1e-6));
  double speed_100_before = 0.0;
  for (double t = 0.0; t <= ref.duration(); t += 0.05)
    if (ref.at(t).position.x() <= 900.0) speed_100_before = ref.at(t).velocity.x();
  EXPECT_NEAR(speed_100_before, std::sqrt(2.0 * 0.05 * 100.0), 0.05);
  EXPECT_NEAR(ref.at(ref.duration() + 1.0).position.x(), 1000.0, 1e-9);
}

namespace {

// A scenario whose herding route runs from (0, 0) to S at (600, 0), with the plan's
// quantities the growths read (rho_sn, rho_bar and the herd clearance, by derive()'s rule).
Scenario herd_scenario(const std::vector<Rectangle>& obstacles, const Disc& p) {
  Scenario s;
  s.obstacles = obstacles;
  s.protected_area = p;
  s.safe_area = kS;
  s.strategy.path_corner_cut = 5.0;
  return s;
}

Derived herd_derived(const Scenario& s) {
  Derived d;
  d.rho_sn = 40.0;
  d.rho_bar = 3.0;
  d.herd_clearance = d.rho_sn + s.params.defenders.radius + d.rho_bar + s.params.herding.obstacle.clearance;
  return d;
}

}  // namespace

TEST(HerdRoute, AScenariosRouteKeepsTheContourTheRHatAndTheCornerCutFromAnObstacle) {
  // A 40 x 200 m wall across the way: the net's centre keeps, from the rectangle, the
  // herding contour's widest extent beyond it (world.hpp's herd_contour), then the
  // obstacle potential's R_hat (where the virtual agent's avoidance starts), then what
  // the route's corner arcs may cut back.
  const std::vector<Rectangle> wall{{{300, 0}, 40, 200}};
  const Scenario s = herd_scenario(wall, kP);
  const Derived d = herd_derived(s);
  const Vec2 half = herd_contour(wall[0], s, d).half_extent();
  const double contour = std::max(half.x() - 20.0, half.y() - 100.0);
  ASSERT_GE(contour, d.herd_clearance);  // the contour holds the rectangle grown by the herd clearance
  const double keep = contour + s.params.herding.obstacle.potential.R_hat + s.strategy.path_corner_cut;
  const HerdRoute r = herd_route({0, 0}, s, d);
  ASSERT_TRUE(r.found);
  EXPECT_GE(clearance(r.path, wall), keep - 1e-6);
  EXPECT_NEAR(clearance(r.path, wall), keep, 1e-3);  // the shortest way round: along that growth
  // The rounded route, its arcs cutting at most path_corner_cut, still clears the contour by R_hat.
  PathProfile profile;
  profile.corner_cut = s.strategy.path_corner_cut;
  const PathReference ref(r.path, profile, 0.0);
  EXPECT_GE(clearance(ref.sampled(0.1), wall), contour + s.params.herding.obstacle.potential.R_hat - 1e-6);
}

TEST(HerdRoute, AScenariosRouteKeepsTheNetsFootprintFromP) {
  // P (radius 50 m) straight between the start and S: the centre keeps Theorem 2's
  // footprint rho_sn + rho_d + rho_bar, the P term's R_hat and the corner cut from P's square.
  const Disc p{{300, 0}, 50};
  const Scenario s = herd_scenario({}, p);
  const Derived d = herd_derived(s);
  const double keep = d.rho_sn + s.params.defenders.radius + d.rho_bar +
                      s.params.herding.protected_area.potential.R_hat + s.strategy.path_corner_cut;
  EXPECT_DOUBLE_EQ(herd_route_p_growth(s, d) + s.strategy.path_corner_cut, keep);
  const HerdRoute r = herd_route({0, 0}, s, d);
  ASSERT_TRUE(r.found);
  const Rectangle square{p.center, 100, 100};
  EXPECT_GE(clearance(r.path, {square}), keep - 1e-6);
  EXPECT_NEAR(clearance(r.path, {square}), keep, 1e-3);
}

TEST(HerdRoute, WithNoGapWideEnoughAScenariosRouteIsTheWidest) {
  // S boxed in by four walls (no way round) with one 40 m gap: no route keeps the net's
  // growth (some 80 m); the route taken keeps the largest share of it that passes, half
  // the gap, through the gap.
  const std::vector<Rectangle> box{{{600, 250}, 600, 100}, {{600, -250}, 600, 100},
                                   {{900, 0}, 100, 600},   {{300, 130}, 40, 220},
                                   {{300, -130}, 40, 220}};  // the west wall: a gap from y = -20 to 20
  Scenario s = herd_scenario(box, kP);
  s.safe_area = {{600, 0}, 60};
  const Derived d = herd_derived(s);
  std::vector<double> growths = herd_route_growths(s, d);
  for (double& g : growths) g += s.strategy.path_corner_cut;
  const double p_growth = herd_route_p_growth(s, d) + s.strategy.path_corner_cut;
  ASSERT_FALSE(herd_route({0, 0}, s.protected_area, s.safe_area, s.obstacles, growths, p_growth).found);
  const HerdRoute r = herd_route({0, 0}, s, d);
  ASSERT_TRUE(r.found);
  ASSERT_GT(r.share, 0.0);
  ASSERT_LT(r.share, 1.0);
  EXPECT_NEAR(r.share * growths[3], 20.0, 0.1);  // half the gap, within the bisection's 0.1 %
  EXPECT_GE(clearance(r.path, box), r.share * growths[3] - 1e-6);
  bool through = false;  // crosses the west wall's line within the gap
  for (std::size_t k = 0; k + 1 < r.path.size(); ++k) {
    const Vec2 a = r.path[k], b = r.path[k + 1];
    if ((a.x() - 300) * (b.x() - 300) <= 0 && a.x() != b.x()) {
      const double y = a.y() + (b.y() - a.y()) * (300 - a.x()) / (b.x() - a.x());
      through = through || std::abs(y) < 20;
    }
  }
  EXPECT_TRUE(through);
  // A wider share has no way.
  for (double& g : growths) g *= std::min(1.0, r.share + 2e-3);
  EXPECT_FALSE(herd_route({0, 0}, s.protected_area, s.safe_area, s.obstacles, growths, p_growth * (r.share + 2e-3)).found);
}

TEST(HerdRoute, AStartNearPGoesStraightOutBeforeItGoesRound) {
  // P at the origin (radius 50) grown by 80 m; the net starts 70 m north-east of P's
  // square, S to the west: the route leaves along P's bearing until it is 80 m out, and
  // from there keeps the whole growth from P's square (not only the start's distance).
  const Disc p{{0, 0}, 50}, s{{-600, 100}, 95};
  const Vec2 start(70, 90);
  const HerdRoute r = herd_route(start, p, s, {}, {}, 80.0);
  ASSERT_TRUE(r.found);
  ASSERT_GE(r.path.size(), 3u);
  EXPECT_EQ(r.path[0], start);
  const Vec2 out = r.path[1];
  EXPECT_NEAR((out.normalized() - start.normalized()).norm(), 0.0, 1e-9);  // along P's bearing
  EXPECT_NEAR(out.cwiseAbs().maxCoeff(), 50.0 + 80.0 / 0.999, 1e-3);     // the whole 80 m beyond the square
  const Rectangle square{p.center, 100, 100};
  std::vector<Vec2> rest(r.path.begin() + 1, r.path.end());
  EXPECT_GE(clearance(rest, {square}), 80.0 - 1e-3);
}
