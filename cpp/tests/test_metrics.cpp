#include <gtest/gtest.h>

#include "stringnet/metrics.hpp"

using namespace stringnet;

TEST(Assess, RatiosAndCollisions) {
  StringNetParams p;
  World world;
  SwarmState s;
  s.attacker_r.resize(2, 2);
  s.attacker_r << 0, 0, 12, 0;
  s.defender_r.resize(2, 2);
  s.defender_r << 0, 100, 10, 100;
  s.attacker_v.setZero(2, 2);
  s.defender_v.setZero(2, 2);
  NeighborGrid grid;
  Safety safe = assess(p, world, s, {}, StringModel::Barrier, grid);
  EXPECT_FALSE(safe.collision);
  EXPECT_NEAR(safe.ratios[kAA], 6.0 / 12.0, 1e-15);
  EXPECT_NEAR(safe.ratios[kDD], 5.0 / 10.0, 1e-15);
  EXPECT_NEAR(safe.ratios[kAD], 8.4 / 100.0, 1e-15);
  s.attacker_r(1, 0) = 6.0;  // at R_hat exactly: a collision
  const Safety hit = assess(p, world, s, {}, StringModel::Barrier, grid);
  EXPECT_TRUE(hit.collision);
  EXPECT_EQ(hit.reason, "attackers 0 and 1");
}
