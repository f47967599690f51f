#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "stringnet/bounds.hpp"
#include "stringnet/swarms.hpp"
#include "stringnet/validate.hpp"

using namespace stringnet;

namespace {

Points line_of(int n, double spacing, const Vec2& start = Vec2::Zero()) {
  Points p(n, 2);
  for (int i = 0; i < n; ++i) p.row(i) = (start + Vec2(spacing * i, 0.0)).transpose();
  return p;
}

Points zeros(Eigen::Index n) { return Points::Zero(n, 2); }

// Independent of the BFS: core points are in one cluster exactly when the eps-graph
// restricted to core points connects them (a union-find over all pairs).
std::vector<int> core_components(const Points& r, const Points& v, const ClusterRule& rule, std::vector<bool>& core) {
  const Eigen::Index n = r.rows();
  auto d2 = [&](Eigen::Index i, Eigen::Index j) {
    return (r.row(i) - r.row(j)).squaredNorm() +
           rule.velocity_horizon * rule.velocity_horizon * (v.row(i) - v.row(j)).squaredNorm();
  };
  core.assign(static_cast<std::size_t>(n), false);
  for (Eigen::Index i = 0; i < n; ++i) {
    int count = 0;
    for (Eigen::Index j = 0; j < n; ++j) count += d2(i, j) < rule.eps * rule.eps;
    core[static_cast<std::size_t>(i)] = count >= rule.min_points;
  }
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = static_cast<int>(i);
  auto find = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)];
    return i;
  };
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (core[static_cast<std::size_t>(i)] && core[static_cast<std::size_t>(j)] && d2(i, j) < rule.eps * rule.eps)
        parent[static_cast<std::size_t>(find(static_cast<int>(i)))] = find(static_cast<int>(j));
  std::vector<int> out(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = find(static_cast<int>(i));
  return out;
}

}  // namespace

TEST(ClusterAttackers, SeparatesGroupsAndNumbersThemByTheirLowestMember) {
  Points r(7, 2);
  r << 500, 0, 0, 0, 10, 0, 510, 0, 5, 8, 520, 0, 2000, 0;  // groups {1, 2, 4}, {0, 3, 5}; 6 alone
  NeighborGrid grid;
  ClusterRule rule;
  rule.eps = 30.0;
  const std::vector<int> label = cluster_attackers(r, zeros(7), rule, grid);
  EXPECT_EQ(label, (std::vector<int>{0, 1, 1, 0, 1, 0, -1}));
}

TEST(ClusterAttackers, AChainHoldsUnderEpsAndBreaksOverIt) {
  NeighborGrid grid;
  ClusterRule rule;
  rule.eps = 10.0;
  const std::vector<int> held = cluster_attackers(line_of(12, 9.9), zeros(12), rule, grid);
  EXPECT_TRUE(std::all_of(held.begin(), held.end(), [](int l) { return l == 0; }));
  const std::vector<int> broken = cluster_attackers(line_of(12, 10.1), zeros(12), rule, grid);
  EXPECT_TRUE(std::all_of(broken.begin(), broken.end(), [](int l) { return l == -1; }));
}

TEST(ClusterAttackers, GroupsBelowMinPointsAreUnclustered) {
  NeighborGrid grid;
  ClusterRule rule;
  rule.eps = 10.0;
  const std::vector<int> pair = cluster_attackers(line_of(2, 1.0), zeros(2), rule, grid);
  EXPECT_EQ(pair, (std::vector<int>{-1, -1}));
  rule.min_points = 2;
  EXPECT_EQ(cluster_attackers(line_of(2, 1.0), zeros(2), rule, grid), (std::vector<int>{0, 0}));
}

TEST(ClusterAttackers, VelocityCountsAsTheGapItOpensOverTheHorizon) {
  // Six attackers in one spot, half flying east and half west at 10 m/s: 20 m/s apart.
  Points r = zeros(6), v(6, 2);
  v << 10, 0, -10, 0, 10, 0, -10, 0, 10, 0, -10, 0;
  NeighborGrid grid;
  ClusterRule rule;
  rule.eps = 15.0;
  rule.velocity_horizon = 0.5;  // 20 m/s x 0.5 s = 10 m < 15 m: one swarm
  EXPECT_EQ(cluster_attackers(r, v, rule, grid), (std::vector<int>(6, 0)));
  rule.velocity_horizon = 1.0;  // 20 m > 15 m: two
  EXPECT_EQ(cluster_attackers(r, v, rule, grid), (std::vector<int>{0, 1, 0, 1, 0, 1}));
}

TEST(ClusterAttackers, MatchesTheCoreComponentsOfAnIndependentUnionFind) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(0.0, 400.0), vel(-6.0, 6.0);
  NeighborGrid grid;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 5 + trial * 3;
    Points r(n, 2), v(n, 2);
    for (int i = 0; i < n; ++i) r.row(i) << pos(rng), pos(rng) * 0.5, v.row(i) << vel(rng), vel(rng);
    ClusterRule rule;
    rule.eps = 20.0 + trial;
    rule.velocity_horizon = 0.1 * (trial % 5);
    rule.min_points = 2 + trial % 3;
    const std::vector<int> label = cluster_attackers(r, v, rule, grid);
    std::vector<bool> core;
    const std::vector<int> comp = core_components(r, v, rule, core);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        // Core points in clusters kept (a cluster whose border points earlier clusters
        // took may fall below min_points and go unclustered as a whole).
        if (!core[static_cast<std::size_t>(i)] || !core[static_cast<std::size_t>(j)]) continue;
        if (label[static_cast<std::size_t>(i)] < 0 || label[static_cast<std::size_t>(j)] < 0) continue;
        EXPECT_EQ(label[static_cast<std::size_t>(i)] == label[static_cast<std::size_t>(j)],
                  comp[static_cast<std::size_t>(i)] == comp[static_cast<std::size_t>(j)])
            << "trial " << trial << ", core points " << i << " and " << j;
      }
  }
}

TEST(ClusterAttackers, EveryClusterMeetsTheRadiusBound) {
  // The header's bound: a cluster of n members has radius <= eps (n - 1) / 2 about its
  // centre, reached by n members evenly spaced on a line.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(0.0, 300.0);
  NeighborGrid grid;
  ClusterRule rule;
  rule.eps = 25.0;
  rule.min_points = 2;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 3 + trial;
    Points r(n, 2);
    for (int i = 0; i < n; ++i) r.row(i) << pos(rng), pos(rng) * 0.2;
    const std::vector<int> label = cluster_attackers(r, zeros(n), rule, grid);
    const int found = *std::max_element(label.begin(), label.end()) + 1;
    for (int c = 0; c < found; ++c) {
      Vec2 center = Vec2::Zero();
      int size = 0;
      for (int i = 0; i < n; ++i)
        if (label[static_cast<std::size_t>(i)] == c) center += r.row(i).transpose(), ++size;
      center /= size;
      for (int i = 0; i < n; ++i)
        if (label[static_cast<std::size_t>(i)] == c)
          EXPECT_LE((r.row(i).transpose() - center).norm(), rule.eps * (size - 1) / 2.0 + 1e-9);
    }
  }
  const int n = 9;
  const double s = 0.999 * rule.eps;
  const Points line = line_of(n, s);
  ASSERT_EQ(cluster_attackers(line, zeros(n), rule, grid), std::vector<int>(n, 0));
  const double end_to_center = (line.row(0) - line.colwise().mean()).norm();  // the bound, nearly reached
  EXPECT_LE(end_to_center, rule.eps * (n - 1) / 2.0);
  EXPECT_GE(end_to_center, 0.998 * rule.eps * (n - 1) / 2.0);
}

TEST(ClusterAttackers, TheGuaranteedEpsKeepsEveryClusterHoldable) {
  // n defenders hold radius rho_bar; with eps = 2 rho_bar / (N_a - 1) even the widest
  // cluster of N_a attackers (a line at spacing just under eps) fits.
  const double b_d = 15.0, rho_sn_max = 94.5;
  for (int nd = 3; nd <= 10; ++nd) {
    const double rho_bar = holdable_radius(nd, b_d, rho_sn_max);
    ASSERT_GT(rho_bar, 0.0);
    for (int na : {2, 4, 8, 25}) {
      const double eps = guaranteed_eps(rho_bar, na);
      NeighborGrid grid;
      ClusterRule rule;
      rule.eps = eps;
      rule.min_points = 2;
      const Points r = line_of(na, 0.999 * eps);
      ASSERT_EQ(cluster_attackers(r, zeros(na), rule, grid), std::vector<int>(static_cast<std::size_t>(na), 0));
      const Vec2 center = r.colwise().mean().transpose();
      double radius = 0.0;
      for (int i = 0; i < na; ++i) radius = std::max(radius, (r.row(i).transpose() - center).norm());
      EXPECT_LE(radius, rho_bar);
    }
  }
  EXPECT_TRUE(std::isinf(guaranteed_eps(10.0, 1)));
}

TEST(HoldableRadius, IsTheInverseOfMinimumDefenders) {
  const double b_d = 15.0, rho_sn_max = 120.0;
  for (double rho_ac : {10.0, 30.0, 42.0, 60.0, 80.0}) {
    const int n = minimum_defenders(rho_ac, b_d, rho_sn_max);
    EXPECT_GE(holdable_radius(n, b_d, rho_sn_max), rho_ac - 1e-9) << rho_ac;
    if (n > 3) EXPECT_LT(holdable_radius(n - 1, b_d, rho_sn_max), rho_ac) << rho_ac;
  }
  EXPECT_EQ(holdable_radius(2, b_d, rho_sn_max), 0.0);
}

TEST(ClusterAttackers, RefusesBadInputNamingTheField) {
  NeighborGrid grid;
  ClusterRule rule;
  rule.eps = 0.0;
  try {
    cluster_attackers(line_of(3, 1.0), zeros(3), rule, grid);
    FAIL() << "eps = 0 accepted";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("eps"), std::string::npos) << e.what();
  }
  rule.eps = 10.0;
  rule.min_points = 0;
  EXPECT_THROW(cluster_attackers(line_of(3, 1.0), zeros(3), rule, grid), ParameterError);
  rule.min_points = 3;
  Points bad = line_of(3, 1.0);
  bad(1, 0) = NAN;
  EXPECT_THROW(cluster_attackers(bad, zeros(3), rule, grid), ParameterError);
  EXPECT_THROW(cluster_attackers(bad, zeros(2), rule, grid), ParameterError);
  EXPECT_THROW(SwarmTracker(rule, 0.0, 0.1), ParameterError);
}

TEST(SwarmTracker, KeepsIdsThroughASplitAndAMerge) {
  ClusterRule rule;
  rule.eps = 30.0;
  SwarmTracker tracker(rule, 1.0, 0.1);
  // Six attackers together, then four and two... two are too few: seven, so 4 + 3.
  Points r = line_of(7, 20.0);
  const Points v = zeros(7);
  ASSERT_TRUE(tracker.update(0.0, r, v));
  ASSERT_EQ(tracker.swarms().size(), 1u);
  EXPECT_EQ(tracker.swarms()[0].id, 0);
  EXPECT_EQ(tracker.events().size(), 1u);
  EXPECT_EQ(tracker.events()[0].kind, "formed");
  EXPECT_FALSE(tracker.update(0.05, r, v));  // before check_period
  // Members 4, 5, 6 fly 500 m off: a split, the four keeping id 0.
  for (int i = 4; i < 7; ++i) r(i, 1) += 500.0;
  ASSERT_TRUE(tracker.update(1.0, r, v));
  ASSERT_EQ(tracker.swarms().size(), 2u);
  EXPECT_EQ(tracker.swarms()[0].id, 0);
  EXPECT_EQ(tracker.swarms()[0].members, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(tracker.swarms()[1].id, 1);
  EXPECT_EQ(tracker.swarms()[1].members, (std::vector<int>{4, 5, 6}));
  const SwarmEvent split = tracker.events().back();
  EXPECT_EQ(split.kind, "split");
  EXPECT_DOUBLE_EQ(split.t, 1.0);
  EXPECT_EQ(split.from, (std::vector<int>{0}));
  EXPECT_EQ(split.into, (std::vector<int>{0, 1}));
  EXPECT_EQ(tracker.largest_count(), 2);
  // Back together: a merge into the swarm that brings most members.
  for (int i = 4; i < 7; ++i) r(i, 1) -= 500.0;
  ASSERT_TRUE(tracker.update(2.0, r, v));
  ASSERT_EQ(tracker.swarms().size(), 1u);
  EXPECT_EQ(tracker.swarms()[0].id, 0);
  const SwarmEvent merge = tracker.events().back();
  EXPECT_EQ(merge.kind, "merge");
  EXPECT_EQ(merge.from, (std::vector<int>{0, 1}));
  EXPECT_EQ(merge.into, (std::vector<int>{0}));
  // All apart: the swarm disperses, every attacker unclustered.
  for (int i = 0; i < 7; ++i) r(i, 0) = 1000.0 * i;
  ASSERT_TRUE(tracker.update(3.0, r, v));
  EXPECT_TRUE(tracker.swarms().empty());
  EXPECT_EQ(tracker.unclustered().size(), 7u);
  EXPECT_EQ(tracker.events().back().kind, "dispersed");
  EXPECT_EQ(tracker.events().back().from, (std::vector<int>{0}));
  // Together again: the same id, "regrouped".
  r = line_of(7, 20.0);
  ASSERT_TRUE(tracker.update(4.0, r, v));
  ASSERT_EQ(tracker.swarms().size(), 1u);
  EXPECT_EQ(tracker.swarms()[0].id, 0);
  EXPECT_EQ(tracker.events().back().kind, "regrouped");
}

TEST(SwarmTracker, AStragglerThatJoinsAnotherSwarmIsNoMerge) {
  ClusterRule rule;
  rule.eps = 30.0;
  SwarmTracker tracker(rule, 1.0, 0.1);
  Points r(7, 2);
  r << 0, 0, 20, 0, 40, 0, 60, 0, 1000, 0, 1020, 0, 1040, 0;  // swarms {0..3} and {4, 5, 6}
  const Points v = zeros(7);
  ASSERT_TRUE(tracker.update(0.0, r, v));
  ASSERT_EQ(tracker.swarms().size(), 2u);
  r(3, 0) = 500.0;  // attacker 3 strays (unclustered) ...
  ASSERT_TRUE(tracker.update(1.0, r, v));
  EXPECT_EQ(tracker.unclustered(), (std::vector<int>{3}));
  const std::size_t before = tracker.events().size();
  r(3, 0) = 1060.0;  // ... and joins the other swarm: no merge, no split
  ASSERT_TRUE(tracker.update(2.0, r, v));
  EXPECT_EQ(tracker.events().size(), before);
  EXPECT_EQ(tracker.swarms()[1].members, (std::vector<int>{3, 4, 5, 6}));
  EXPECT_EQ(tracker.swarms()[0].id, 0);
}

TEST(SwarmTracker, AStretchedSwarmIsClusteredAgainBeforeItsPeriod) {
  ClusterRule rule;
  rule.eps = 30.0;
  SwarmTracker tracker(rule, 1000.0, 0.1);
  Points r = line_of(6, 10.0);
  const Points v = zeros(6);
  ASSERT_TRUE(tracker.update(0.0, r, v));
  const double limit = tracker.swarms()[0].radius_limit;
  EXPECT_DOUBLE_EQ(limit, rule.eps * 5 / 2.0);
  EXPECT_FALSE(tracker.update(0.1, r, v));  // radius within its limit, period far off
  for (int i = 3; i < 6; ++i) r(i, 0) += 200.0;  // radius now about 110 m > 75 m
  EXPECT_TRUE(tracker.update(0.2, r, v));
  ASSERT_EQ(tracker.swarms().size(), 2u);
  EXPECT_EQ(tracker.events().back().kind, "split");
}
