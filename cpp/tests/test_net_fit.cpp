#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eigen_testing.hpp"
#include "stringnet/net_fit.hpp"
#include "stringnet/path.hpp"

using namespace stringnet;

namespace {

// Five places 40 m round the origin, P far off, a compact swarm at the centre.
NetFitRules rules() {
  NetFitRules r;
  r.rho_sn = 40.0;
  r.defenders = 5;
  r.place_margin = 10.0;
  r.p_clearance = 20.0;
  r.attacker_margin = 5.0;
  r.search_radius = 40.0;
  r.step = 5.0;
  r.turns = 6;
  return r;
}

const Disc kFarP{{1000.0, 0.0}, 20.0};
const std::vector<Vec2> kSwarm{{0, 0}, {8, 3}, {-5, 6}, {2, -7}};
const Disc kRegion{{1, 0.5}, 15.0};  // round kSwarm

std::vector<Vec2> places(const Vec2& c, double base, const NetFitRules& r) {
  std::vector<Vec2> out;
  for (int k = 0; k < r.defenders; ++k) out.push_back(net_place(c, base, r.rho_sn, r.defenders, k));
  return out;
}

// The conditions checked from the places alone, apart from net_slack's arithmetic:
// clearance by rectangle distance, containment by the winding of every side.
void expect_fits(const Vec2& c, double base, const NetFitRules& r, const std::vector<Vec2>& attackers,
                 const std::vector<Rectangle>& obstacles, const Disc& p) {
  const std::vector<Vec2> q = places(c, base, r);
  bool p_outside = false;
  for (const Vec2& x : q)
    for (const Rectangle& o : obstacles) EXPECT_GE(rectangle_distance(o, x), r.place_margin - 1e-9);
  for (std::size_t k = 0; k < q.size(); ++k) {
    const Vec2 a = q[k], b = q[(k + 1) % q.size()];
    const Vec2 n = Vec2(b.y() - a.y(), a.x() - b.x()).normalized();  // outward for counter-clockwise places
    for (const Vec2& x : attackers) EXPECT_LE((x - a).dot(n), -r.attacker_margin + 1e-9);
    EXPECT_GE((a - kRegion.center).norm(), kRegion.radius + r.attacker_margin - 1e-9);
    // P's centre: outside the side's line, or, if the side's foot is off the segment, far from its ends.
    const double along = std::clamp((p.center - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    EXPECT_GE((p.center - (a + along * (b - a))).norm(), r.p_clearance - 1e-9);
    p_outside = p_outside || (p.center - a).dot(n) > 0.0;
  }
  EXPECT_TRUE(p_outside);
}

}  // namespace

TEST(NetFit, PlacesFormARegularCounterClockwisePolygon) {
  const NetFitRules r = rules();
  const std::vector<Vec2> q = places({3, -2}, 0.4, r);
  const double side = 2.0 * r.rho_sn * std::sin(M_PI / r.defenders);
  for (std::size_t k = 0; k < q.size(); ++k) {
    const Vec2 a = q[k] - Vec2(3, -2), b = q[(k + 1) % q.size()] - Vec2(3, -2);
    EXPECT_NEAR(a.norm(), r.rho_sn, 1e-12);
    EXPECT_NEAR((b - a).norm(), side, 1e-9);
    EXPECT_GT(a.x() * b.y() - a.y() * b.x(), 0.0);
  }
}

TEST(NetFit, KeepsTheNominalPolygonWhenItsPlacesAreClear) {
  const NetFitRules r = rules();
  const std::vector<Rectangle> obstacles{{{200, 0}, 50, 50}};
  const std::vector<Vec2> defenders = places({0, 0}, 0.0, r);
  const NetFit f = fit_net({0, 0}, 0.0, r, defenders, kSwarm, kRegion, obstacles, kFarP);
  EXPECT_FALSE(f.moved);
  EXPECT_TRUE(f.fits);
  EXPECT_EQ(f.broken, "");
}

TEST(NetFit, MovesOffAnObstacleOverAPlaceAndTheResultFits) {
  const NetFitRules r = rules();
  // The obstacle sits on place 0 (at 36 degrees); the swarm is compact at the centre.
  const Vec2 p0 = net_place({0, 0}, 0.0, r.rho_sn, r.defenders, 0);
  const std::vector<Rectangle> obstacles{{p0 + Vec2(15, 10), 30, 30}};
  ASSERT_LT(rectangle_distance(obstacles[0], p0), r.place_margin);
  const std::vector<Vec2> defenders = places({0, 0}, 0.0, r);
  const NetFit f = fit_net({0, 0}, 0.0, r, defenders, kSwarm, kRegion, obstacles, kFarP);
  ASSERT_TRUE(f.moved);
  ASSERT_TRUE(f.fits) << f.broken;
  EXPECT_GE(f.score, 0.0);
  EXPECT_LE(f.shift.norm(), r.search_radius + 1e-9);
  EXPECT_LE(std::abs(f.turn), M_PI / r.defenders + 1e-9);
  expect_fits(f.shift, f.turn, r, kSwarm, obstacles, kFarP);
}

TEST(NetFit, ChoosesTheFitThatBringsTheFarthestDefenderNearest) {
  // Every candidate on the search grid checked by hand: the one chosen has the least
  // farthest way among those that fit.
  const NetFitRules r = rules();
  const Vec2 p0 = net_place({0, 0}, 0.0, r.rho_sn, r.defenders, 0);
  const std::vector<Rectangle> obstacles{{p0 + Vec2(10, 5), 20, 20}};
  std::vector<Vec2> defenders = places({0, 0}, 0.0, r);
  defenders[2] += Vec2(-30, 0);
  const NetFit f = fit_net({0, 0}, 0.0, r, defenders, kSwarm, kRegion, obstacles, kFarP);
  ASSERT_TRUE(f.fits);
  auto way = [&](const Vec2& c, double b) {
    double w = 0.0;
    const std::vector<Vec2> q = places(c, b, r);
    for (std::size_t k = 0; k < q.size(); ++k) w = std::max(w, (q[k] - defenders[k]).norm());
    return w;
  };
  const double chosen = way(f.shift, f.turn);
  const double sector = 2.0 * M_PI / r.defenders;
  for (int ring = 0; ring <= 8; ++ring) {
    const double rad = 5.0 * ring;
    const int n = ring == 0 ? 1 : std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * rad / 5.0)));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < r.turns; ++j) {
        double turn = sector * j / r.turns;
        if (turn > sector / 2 + 1e-12) turn -= sector;
        const Vec2 c = rad * Vec2(std::cos(2.0 * M_PI * i / n), std::sin(2.0 * M_PI * i / n));
        if (net_slack(c, turn, r, kSwarm, kRegion, obstacles, kFarP).score() >= 0.0) EXPECT_GE(way(c, turn), chosen - 1e-9);
      }
  }
}

TEST(NetFit, NeverTakesInPAndKeepsTheSwarmInside) {
  // Random worlds: an obstacle on a random place, P nearby on a random side. Whatever is
  // chosen and said to fit passes the independent check.
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const NetFitRules r = rules();
  int fitted = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double a = M_PI * u(gen);
    const Disc p{{90.0 * std::cos(a), 90.0 * std::sin(a)}, 20.0};
    const int k = static_cast<int>(std::floor(2.5 * (u(gen) + 1.0)));
    const Vec2 place = net_place({0, 0}, 0.0, r.rho_sn, r.defenders, std::min(k, 4));
    const std::vector<Rectangle> obstacles{{place + Vec2(10 * u(gen), 10 * u(gen)), 10 + 20 * (u(gen) + 1), 10 + 20 * (u(gen) + 1)}};
    const NetFit f = fit_net({0, 0}, 0.0, r, places({0, 0}, 0.0, r), kSwarm, kRegion, obstacles, p);
    if (!f.fits) continue;
    ++fitted;
    expect_fits(f.shift, f.turn, r, kSwarm, obstacles, p);
  }
  EXPECT_GT(fitted, 100);  // the check is not vacuous
}

TEST(NetFit, SaysWhatItBreaksWhenNothingFits) {
  // An obstacle round the whole swarm: no polygon's places clear it.
  const NetFitRules r = rules();
  const std::vector<Rectangle> obstacles{{{0, 0}, 300, 300}};
  const NetFit f = fit_net({0, 0}, 0.0, r, places({0, 0}, 0.0, r), kSwarm, kRegion, obstacles, kFarP);
  EXPECT_FALSE(f.fits);
  EXPECT_LT(f.score, 0.0);
  EXPECT_NE(f.broken.find("(a)"), std::string::npos);
  EXPECT_FALSE(f.moved);  // nothing breaks less: the nominal stays
}
