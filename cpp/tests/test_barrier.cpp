#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "eigen_testing.hpp"
#include "stringnet/barrier.hpp"
#include "stringnet/integrator.hpp"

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

TEST(CrossesString, SweepsAndPassesAreCrossingsTouchesAreNot) {
  // The attacker walks through the middle of a resting string.
  EXPECT_TRUE(crosses_string({0, -1}, {0, 1}, {-1, 0}, {-1, 0}, {1, 0}, {1, 0}));
  // It walks past its end.
  EXPECT_FALSE(crosses_string({2, -1}, {2, 1}, {-1, 0}, {-1, 0}, {1, 0}, {1, 0}));
  // The string sweeps over a resting attacker.
  EXPECT_TRUE(crosses_string({0, 0}, {0, 0}, {-1, 1}, {-1, -1}, {1, 1}, {1, -1}));
  // Both move the same way: no relative motion across the string.
  EXPECT_FALSE(crosses_string({0, -1}, {0, 1}, {-1, 0}, {-1, 2}, {1, 0}, {1, 2}));
  // A string that turns about its middle passes over an attacker near one end.
  EXPECT_TRUE(crosses_string({0.8, 0.05}, {0.8, 0.05}, {-1, -0.2}, {-1, 0.2}, {1, 0.2}, {1, -0.2}));
}

TEST(CrossesString, EitherRootOfTheQuadraticCanBeTheCrossing) {
  // Everything moving at once makes the side test c(t) quadratic with two roots, of which
  // only one is a crossing within the string. Each case was found crossing by sampling
  // c(t) and the projection on 20,001 times of the step (an independent method); the
  // first two cross at the root -(c1 + sign(c1) sqrt(disc)) / (2 c2), the last two at the
  // other, c0 / q, so dropping either root fails two of them.
  EXPECT_TRUE(crosses_string({0.5, -1.0}, {0.2, 0.7}, {-1.2, 2.0}, {1.0, 1.8}, {-0.8, -0.2}, {-1.0, -1.8}));
  EXPECT_TRUE(crosses_string({1.6, -1.6}, {-0.8, -0.1}, {-0.3, -1.1}, {0.9, 1.4}, {-1.1, -1.3}, {0.1, -1.4}));
  EXPECT_TRUE(crosses_string({1.2, -0.7}, {-1.4, 0.8}, {-0.2, 1.2}, {-1.1, -0.7}, {1.2, 0.0}, {0.0, -1.1}));
  EXPECT_TRUE(crosses_string({-0.1, 1.8}, {-0.7, -0.4}, {-2.0, -0.3}, {0.5, 1.7}, {1.7, -0.7}, {2.0, -1.2}));
}


// A resting string along the x axis from (-10, 0) to (10, 0); attackers of radius 0.5.
constexpr double kRadius = 0.5;
const Vec2 kLeft(-10, 0), kRight(10, 0);
const MovingPoint kLeftAtRest{kLeft, Vec2::Zero()}, kRightAtRest{kRight, Vec2::Zero()};

TEST(StringContact, AnAttackerThatGoesThroughIsStoppedOnItsSideWithItsNormalSpeedRemoved) {
  // From 0.6 m above to 0.2 m below in one step, at 80 m/s down and 5 m/s along.
  const MovingPoint end{{1.05, -0.2}, {5.0, -80.0}};
  const StringContact c = string_contact(kLeft, kRight, kLeftAtRest, kRightAtRest, {1.0, 0.6}, end, kRadius, +1);
  ASSERT_TRUE(c.contact);
  EXPECT_EIGEN_NEAR(c.attacker.position, Vec2(1.05, 0.5), 1e-12);  // moved along the normal only
  EXPECT_EIGEN_NEAR(c.attacker.velocity, Vec2(5.0, 0.0), 1e-12);   // tangential part kept
  EXPECT_DOUBLE_EQ(c.normal_speed, 80.0);
}

TEST(StringContact, AStringSweptOntoAnAttackerCarriesItAlong) {
  // The string moves down from y = 1 to y = -0.2 at 120 m/s; the attacker rests at the origin, below it.
  const MovingPoint p1{{-10, -0.2}, {0, -120}}, q1{{10, -0.2}, {0, -120}};
  const int side = side_of({-10, 1}, {10, 1}, Vec2::Zero());
  ASSERT_EQ(side, -1);
  const StringContact c = string_contact({-10, 1}, {10, 1}, p1, q1, Vec2::Zero(), {Vec2::Zero(), Vec2::Zero()}, kRadius, side);
  ASSERT_TRUE(c.contact);
  EXPECT_EIGEN_NEAR(c.attacker.position, Vec2(0.0, -0.7), 1e-12);
  EXPECT_EIGEN_NEAR(c.attacker.velocity, Vec2(0.0, -120.0), 1e-12);  // the string's own velocity
  EXPECT_DOUBLE_EQ(c.normal_speed, 120.0);
}

TEST(StringContact, OverlapWhileLeavingIsOnlyPushedOutAndFarOrPastTheEndsIsNoContact) {
  const StringContact leaving =
      string_contact(kLeft, kRight, kLeftAtRest, kRightAtRest, {0, 0.3}, {{0, 0.35}, {0, 2.0}}, kRadius, +1);
  ASSERT_TRUE(leaving.contact);
  EXPECT_EIGEN_NEAR(leaving.attacker.position, Vec2(0.0, 0.5), 1e-12);
  EXPECT_EIGEN_NEAR(leaving.attacker.velocity, Vec2(0.0, 2.0), 1e-12);
  EXPECT_EQ(leaving.normal_speed, 0.0);
  EXPECT_FALSE(string_contact(kLeft, kRight, kLeftAtRest, kRightAtRest, {0, 3}, {{0, 0.6}, {0, -5}}, kRadius, +1).contact);
  // Past the end of the string: around it, not through it.
  EXPECT_FALSE(string_contact(kLeft, kRight, kLeftAtRest, kRightAtRest, {10.4, 1}, {{10.4, -1}, {0, -5}}, kRadius, +1).contact);
  // A string of zero length (its defenders coincident, a collision) stops nothing.
  EXPECT_FALSE(string_contact(kLeft, kLeft, kLeftAtRest, kLeftAtRest, {-10, 1}, {{-10, -1}, {0, -5}}, kRadius, +1).contact);
}

TEST(InsidePolygon, ConvexConcaveAndEitherOrientation) {
  const std::vector<Vec2> square{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  const std::vector<Vec2> reversed(square.rbegin(), square.rend());
  const std::vector<Vec2> ell{{0, 0}, {10, 0}, {10, 4}, {4, 4}, {4, 10}, {0, 10}};  // an L
  for (const auto& poly : {square, reversed}) {
    EXPECT_TRUE(inside_polygon(poly, {5, 5}));
    EXPECT_FALSE(inside_polygon(poly, {15, 5}));
    EXPECT_FALSE(inside_polygon(poly, {-0.001, 5}));
  }
  EXPECT_TRUE(inside_polygon(ell, {2, 8}));
  EXPECT_TRUE(inside_polygon(ell, {8, 2}));
  EXPECT_FALSE(inside_polygon(ell, {8, 8}));  // the notch
  EXPECT_FALSE(inside_polygon({{0, 0}, {10, 0}}, {5, 0}));  // two defenders enclose nothing
}

// A square net of four defenders (half-size 20 m) holds an attacker pushed by a constant input,
// in every direction (toward sides and corners), at several input magnitudes, the net still,
// translating, or spinning about its centre, its strings in either order: 1e5 steps, never
// through, never closer than rho_a.
TEST(StopAtStrings, AConstantPushNeverGetsThroughAClosedNet) {
  const double drag = 1.5, dt = 0.01, half = 20.0;
  int contacts_seen = 0;
  for (double u_norm : {2.0, 9.0, 60.0})
    for (double angle_deg : {0.0, 45.0, 100.0, 225.0})
      for (int motion = 0; motion < 4; ++motion) {
        Points attacker_r(1, 2), attacker_v(1, 2), u(1, 2);
        attacker_r << 0.0, 0.0;
        attacker_v << 0.0, 0.0;
        const double a = angle_deg * M_PI / 180.0;
        u << u_norm * std::cos(a), u_norm * std::sin(a);
        auto net_at = [&](double t, Points& r, Points& v) {
          const Vec2 center = motion == 1 ? Vec2(3.0 * t, -1.0 * t) : Vec2::Zero();
          const Vec2 center_v = motion == 1 ? Vec2(3.0, -1.0) : Vec2::Zero();
          const double spin = motion == 2 ? 0.2 : 0.0;  // rad/s
          r.resize(4, 2);
          v.resize(4, 2);
          for (int k = 0; k < 4; ++k) {
            const double th = M_PI / 4 + k * M_PI / 2 + spin * t;
            const Vec2 off = std::sqrt(2.0) * half * Vec2(std::cos(th), std::sin(th));
            r.row(k) = (center + off).transpose();
            v.row(k) = (center_v + spin * Vec2(-off.y(), off.x())).transpose();
          }
        };
        std::vector<BarrierString> strings;
        const bool clockwise = motion == 3;  // the still net, its strings listed the other way round
        for (int k = 0; k < 4; ++k) strings.push_back(clockwise ? BarrierString{k, (k + 1) % 4, k} : BarrierString{k, k, (k + 1) % 4});
        BarrierContacts contacts(1, 4);
        Points def_r, def_v, def_before, att_before;
        net_at(0.0, def_r, def_v);
        for (long step = 1; step <= 100000; ++step) {
          def_before = def_r;
          att_before = attacker_r;
          integrate(Integrator::RK4, EnvironmentParams{drag}, dt, attacker_r, attacker_v, u);
          net_at(step * dt, def_r, def_v);
          stop_at_strings(strings, def_before, def_r, def_v, att_before, attacker_r, attacker_v, kRadius, contacts);
          std::vector<Vec2> polygon;
          for (int k = 0; k < 4; ++k) polygon.push_back(def_r.row(k).transpose());
          const Vec2 r = attacker_r.row(0).transpose();
          ASSERT_TRUE(inside_polygon(polygon, r)) << "through at step " << step << ", u " << u_norm << ", angle "
                                                  << angle_deg << ", motion " << motion;
          for (int k = 0; k < 4; ++k) {
            const MovingPoint e0{polygon[k], Vec2::Zero()}, e1{polygon[(k + 1) % 4], Vec2::Zero()};
            ASSERT_GE((r - string_agent(e0, e1, r).point.position).norm(), kRadius - 1e-9) << "step " << step;
          }
        }
        contacts_seen += contacts.stats.contacts > 0;
        EXPECT_GT(contacts.stats.max_normal_speed, 0.0);
      }
  EXPECT_EQ(contacts_seen, 3 * 4 * 4);  // every push reached the net
}
