#include <gtest/gtest.h>

#include "stringnet/metrics.hpp"

using namespace stringnet;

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
  Safety safe = assess(p, world, s, grid);
  EXPECT_FALSE(safe.collision);
  EXPECT_NEAR(safe.ratios[kAA], 6.0 / 12.0, 1e-15);
  EXPECT_NEAR(safe.ratios[kDD], 5.0 / 10.0, 1e-15);
  EXPECT_NEAR(safe.ratios[kAD], 8.4 / 100.0, 1e-15);
  s.attacker_r(1, 0) = 6.0;  // at R_hat exactly: a collision
  const Safety hit = assess(p, world, s, grid);
  EXPECT_TRUE(hit.collision);
  EXPECT_EQ(hit.reason, "attackers 0 and 1");
}
