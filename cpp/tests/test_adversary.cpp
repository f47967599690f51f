#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "eigen_testing.hpp"
#include "stringnet/adversary.hpp"
#include "stringnet/flocking.hpp"
#include "stringnet/virtual_agent.hpp"
#include "stringnet/world.hpp"

using namespace stringnet;

namespace {

// Nine attackers in a 3 x 3 block 1 km east of P, heading west; one defender.
SwarmState block(const Vec2& defender) {
  SwarmState s;
  s.attacker_r.resize(9, 2);
  s.attacker_v.setZero(9, 2);
  for (int i = 0; i < 9; ++i) s.attacker_r.row(i) << 1000.0 + 20.0 * (i % 3), 20.0 * (i / 3 - 1);
  s.defender_r.resize(1, 2);
  s.defender_r.row(0) = defender.transpose();
  s.defender_v.setZero(1, 2);
  return s;
}

FlockingParams splitting(SplitTrigger trigger) {
  FlockingParams p;
  p.strategy = AttackerStrategy::Split;
  p.split.trigger = trigger;
  p.split.groups = 3;
  p.split.distance = 300.0;
  p.split.aim_spread = 0.6;
  return p;
}

const Disc kP{{0.0, 0.0}, 45.0};

}  // namespace

TEST(SplitAdversary, TheFlockNeverSplits) {
  FlockingParams p;  // strategy = flock
  SplitAdversary a(p, kP);
  EXPECT_FALSE(a.update(0.0, block({1010, 0}), {}, true));
  EXPECT_FALSE(a.split());
}

TEST(SplitAdversary, SplitsOnceADefenderComesWithinItsDistance) {
  const FlockingParams p = splitting(SplitTrigger::Distance);
  SplitAdversary a(p, kP);
  EXPECT_FALSE(a.update(1.0, block({600, 0}), {}, true));  // 400 m off
  EXPECT_TRUE(a.update(2.0, block({750, 0}), {}, true));   // 250 m
  ASSERT_TRUE(a.split_time().has_value());
  EXPECT_EQ(*a.split_time(), 2.0);
  EXPECT_FALSE(a.update(3.0, block({990, 0}), {}, true));  // once
  // Across the way west (the y coordinate, signed): rows of three, y = -20, 0, 20.
  const std::vector<int>& g = a.groups();
  for (int i = 0; i < 9; ++i) EXPECT_EQ(g[static_cast<std::size_t>(i)], g[static_cast<std::size_t>(3 * (i / 3))]) << i;
  EXPECT_EQ(std::set<int>(g.begin(), g.end()).size(), 3u);
  // Aim points on P's boundary, +-0.6 rad about the swarm's bearing (east), in the same
  // order across the way as their groups.
  ASSERT_EQ(a.aims().size(), 3u);
  std::vector<double> bearings;
  for (const Vec2& aim : a.aims()) {
    EXPECT_NEAR(aim.norm(), 45.0, 1e-9);
    bearings.push_back(std::atan2(aim.y(), aim.x()));
  }
  std::vector<double> sorted = bearings;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_NEAR(sorted[0], -0.6, 1e-12);
  EXPECT_NEAR(sorted[1], 0.0, 1e-12);
  EXPECT_NEAR(sorted[2], 0.6, 1e-12);
  // The southern row (y = -20) aims south of the others.
  const Vec2 south = a.aims()[static_cast<std::size_t>(g[0])], north = a.aims()[static_cast<std::size_t>(g[6])];
  EXPECT_LT(south.y(), north.y());
}

TEST(SplitAdversary, GroupSizesDifferByOneAtMost) {
  FlockingParams p = splitting(SplitTrigger::Detection);
  for (int k : {2, 4, 5, 9}) {
    p.split.groups = k;
    SplitAdversary a(p, kP);
    ASSERT_TRUE(a.update(0.0, block({0, 0}), {}, true));
    std::vector<int> sizes(static_cast<std::size_t>(k), 0);
    for (int g : a.groups()) ++sizes[static_cast<std::size_t>(g)];
    EXPECT_LE(*std::max_element(sizes.begin(), sizes.end()) - *std::min_element(sizes.begin(), sizes.end()), 1) << k;
  }
}

TEST(SplitAdversary, DetectionAndNetTriggers) {
  SplitAdversary at_detection(splitting(SplitTrigger::Detection), kP);
  EXPECT_FALSE(at_detection.update(0.0, block({0, 0}), {}, false));
  EXPECT_TRUE(at_detection.update(0.5, block({0, 0}), {}, true));
  // A string: between the defender and a second one, 250 m from the block (within the
  // 300 m string sensing), then one 500 m off.
  SwarmState s = block({750, -100});
  s.defender_r.conservativeResize(2, 2);
  s.defender_v.setZero(2, 2);
  s.defender_r.row(1) << 750, 100;
  SplitAdversary at_net(splitting(SplitTrigger::Net), kP);
  EXPECT_FALSE(at_net.update(0.0, s, {}, true));  // no string
  SwarmState far = s;
  far.defender_r.col(0).setConstant(500.0);
  EXPECT_FALSE(at_net.update(0.5, far, {{0, 1}}, true));
  EXPECT_TRUE(at_net.update(1.0, s, {{0, 1}}, true));
}

TEST(SplitAdversary, ASplitAttackerFliesAtItsGroupsAimFlocksWithItsGroupAndKeepsOffTheOthers) {
  // Attackers at rest, nothing near them but each other: the goal term is k_goal times
  // the way to the aim point; neighbours across groups add nothing.
  const FlockingParams p = splitting(SplitTrigger::Detection);
  Scenario sc;
  sc.params.attackers = p;
  sc.protected_area = kP;
  const World w = World::build(sc, Derived{});
  SwarmState s = block({-5000, 0});
  SplitAdversary a(p, kP);
  ASSERT_TRUE(a.update(0.0, s, {}, true));
  NeighborGrid grid;
  Points u, flock;
  attacker_controls(p, sc.params.environment, w, s, {}, grid, u, {&a.groups(), &a.aims()});
  attacker_controls(p, sc.params.environment, w, s, {}, grid, flock);
  for (int i = 0; i < 9; ++i) {
    const Vec2 r = s.attacker_r.row(i).transpose();
    Vec2 expected = p.k_goal * (a.aims()[static_cast<std::size_t>(a.groups()[static_cast<std::size_t>(i)])] - r);
    // The same group's neighbours (20 m apart along x, in the same row) as the flock has
    // them; another row's only within the lattice's spacing, R^ + R~ = 36 m (straight
    // across, 20 m, and diagonally, 28 m; not two columns over, 45 m).
    for (int j = 0; j < 9; ++j) {
      const Vec2 o = s.attacker_r.row(j).transpose();
      const bool same = a.groups()[static_cast<std::size_t>(j)] == a.groups()[static_cast<std::size_t>(i)];
      if (j == i || (!same && (r - o).norm() >= 36.0)) continue;
      const MovingPoint self{r, Vec2::Zero()}, other{o, Vec2::Zero()};
      expected += blended_avoidance(p.neighbor.potential, p.neighbor.blend, (r - other.position).norm(), self, other);
    }
    EXPECT_NEAR((u.row(i).transpose() - expected).norm(), 0.0, 1e-12) << i;
    EXPECT_GT((u.row(i) - flock.row(i)).norm(), 1e-6) << i;  // not the flock's input
  }
}

TEST(SplitAdversary, FlankingGroupsGoBesideTheWayFirstThenToTheirAims) {
  // The block 1 km east of P, heading west: halfway is x = 1010 (the block's centre is
  // x = 1020); the flank points 400 m either side of the way, the middle group on it.
  FlockingParams p = splitting(SplitTrigger::Detection);
  p.split.flank = 400.0;
  SplitAdversary a(p, kP);
  SwarmState s = block({0, 0});
  ASSERT_TRUE(a.update(0.0, s, {}, true));
  const std::vector<int> g = a.groups();
  const Vec2 south = a.aims()[static_cast<std::size_t>(g[0])], middle = a.aims()[static_cast<std::size_t>(g[3])],
             north = a.aims()[static_cast<std::size_t>(g[6])];
  EXPECT_NEAR((south - Vec2(510.0, -400.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((middle - Vec2(510.0, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((north - Vec2(510.0, 400.0)).norm(), 0.0, 1e-9);
  // The southern group within a quarter of the flank (100 m) of its point: its aim is
  // on P's boundary now, south of the bearing; the others still fly to their flank points.
  for (int i = 0; i < 3; ++i) s.attacker_r.row(i) << 520.0 + 10.0 * i, -330.0;
  EXPECT_FALSE(a.update(1.0, s, {}, true));
  EXPECT_NEAR(a.aims()[static_cast<std::size_t>(g[0])].norm(), 45.0, 1e-9);
  EXPECT_LT(a.aims()[static_cast<std::size_t>(g[0])].y(), 0.0);
  EXPECT_NEAR((a.aims()[static_cast<std::size_t>(g[6])] - Vec2(510.0, 400.0)).norm(), 0.0, 1e-9);
}
