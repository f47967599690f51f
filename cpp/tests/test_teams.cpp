#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numeric>
#include <random>

#include "stringnet/teams.hpp"
#include "stringnet/validate.hpp"

using namespace stringnet;

namespace {

// Every labelling of n defenders with `labels` values, as a counter in base `labels`.
template <class F>
void each_labelling(int n, int labels, F&& visit) {
  std::vector<int> label(n, 0);
  while (true) {
    visit(label);
    int i = 0;
    while (i < n && ++label[i] == labels) label[i++] = 0;
    if (i == n) return;
  }
}

std::vector<int> counts(const std::vector<int>& team_of, int swarms) {
  std::vector<int> c(swarms, 0);
  for (int k : team_of)
    if (k >= 0) ++c[k];
  return c;
}

}  // namespace

TEST(AssignTeams, IsTheCheapestFeasibleAssignmentByBruteForce) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 7), swarms = 1 + static_cast<int>(rng() % 3);
    std::vector<int> needed(swarms);
    for (int& x : needed) x = 1 + static_cast<int>(rng() % 3);
    std::vector<int> priority(swarms);
    std::iota(priority.begin(), priority.end(), 0);
    std::shuffle(priority.begin(), priority.end(), rng);
    Eigen::MatrixXd travel(n, swarms);
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < swarms; ++k) travel(j, k) = u(rng);

    const TeamPlan plan = assign_teams(travel, needed, priority);
    // The served swarms by the rule, worked out again here.
    std::vector<int> served;
    int free = n;
    for (int k : priority)
      if (needed[k] <= free) served.push_back(k), free -= needed[k];
    ASSERT_EQ(plan.served, served);
    ASSERT_EQ(plan.served.size() + plan.left.size(), static_cast<std::size_t>(swarms));
    if (served.empty()) {
      EXPECT_TRUE(std::all_of(plan.team_of.begin(), plan.team_of.end(), [](int k) { return k == -1; }));
      continue;
    }
    double best = 1e300;
    const int s = static_cast<int>(served.size());
    int total_need = 0;
    for (int k : served) total_need += needed[k];
    // At most its share of the spare ones, in proportion to its need, rounded up.
    auto most = [&](int k) { return needed[k] + (free * needed[k] + total_need - 1) / total_need; };
    each_labelling(n, s, [&](const std::vector<int>& label) {
      std::vector<int> c(s, 0);
      double cost = 0.0;
      for (int j = 0; j < n; ++j) ++c[label[j]], cost += travel(j, served[label[j]]);
      for (int i = 0; i < s; ++i)
        if (c[i] < needed[served[i]] || c[i] > most(served[i])) return;
      best = std::min(best, cost);
    });
    EXPECT_NEAR(plan.cost, best, 1e-9) << "trial " << trial;
    const std::vector<int> got = counts(plan.team_of, swarms);
    double cost = 0.0;
    for (int j = 0; j < n; ++j) {
      ASSERT_TRUE(std::find(served.begin(), served.end(), plan.team_of[j]) != served.end());
      cost += travel(j, plan.team_of[j]);
    }
    EXPECT_NEAR(cost, plan.cost, 1e-9);
    for (int k : served) {
      EXPECT_GE(got[k], needed[k]);
      EXPECT_LE(got[k], most(k));
    }
  }
}

TEST(AssignTeams, SwarmsAreServedInPriorityOrderWhileTheirNeedsFit) {
  const Eigen::MatrixXd travel = Eigen::MatrixXd::Ones(6, 3);
  TeamPlan plan = assign_teams(travel, {5, 3, 2}, {0, 1, 2});
  EXPECT_EQ(plan.served, (std::vector<int>{0}));
  EXPECT_EQ(plan.left, (std::vector<int>{1, 2}));
  ASSERT_EQ(plan.left_why.size(), 2u);
  EXPECT_EQ(plan.left_why[0], "swarm 1 needs 3 defenders, only 1 left after the swarms served before it");
  EXPECT_EQ(counts(plan.team_of, 3), (std::vector<int>{6, 0, 0}));  // the spare one too

  plan = assign_teams(travel, {5, 3, 2}, {1, 0, 2});  // the 5 does not fit after the 3; the 2 still does
  EXPECT_EQ(plan.served, (std::vector<int>{1, 2}));
  EXPECT_EQ(plan.left, (std::vector<int>{0}));
  const std::vector<int> c = counts(plan.team_of, 3);
  EXPECT_EQ(c[0], 0);
  EXPECT_EQ(c[1] + c[2], 6);
  EXPECT_GE(c[1], 3);
  EXPECT_GE(c[2], 2);
}

TEST(AssignTeams, SpareDefendersAreSharedByNeedAndGoWhereTheyTravelLeast) {
  // Four defenders beside swarm 0, two beside swarm 1; each needs two, and each takes at
  // most one of the two spare: the one of swarm 0's four cheapest to move over
  // (3 -> 40: +37) goes to swarm 1.
  Eigen::MatrixXd travel(6, 2);
  travel << 1, 50, 2, 60, 1, 55, 3, 40, 70, 2, 80, 1;
  const TeamPlan plan = assign_teams(travel, {2, 2}, {1, 0});
  EXPECT_EQ(plan.team_of, (std::vector<int>{0, 0, 0, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(plan.cost, 47.0);
  // Swarm 0 needs one, swarm 1 three: of the two spare, swarm 0 may take one (ceil 2/4),
  // swarm 1 two (ceil 6/4): swarm 0 keeps the two that would travel farthest to swarm 1
  // (defenders 1 and 2: 58 and 54 more), the rest go.
  const TeamPlan more = assign_teams(travel, {1, 3}, {1, 0});
  EXPECT_EQ(more.team_of, (std::vector<int>{1, 0, 0, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(more.cost, 50 + 2 + 1 + 40 + 2 + 1);
  EXPECT_EQ(spare_seats(2, 1, 4), 1);
  EXPECT_EQ(spare_seats(2, 3, 4), 2);
  EXPECT_EQ(spare_seats(0, 3, 4), 0);
  EXPECT_EQ(spare_seats(9, 4, 7), 6);  // ceil(36 / 7)
}

TEST(AssignTeams, NoDefendersOrNoSwarmsAreNotErrors) {
  const TeamPlan none = assign_teams(Eigen::MatrixXd(0, 2), {1, 1}, {0, 1});
  EXPECT_TRUE(none.served.empty());
  EXPECT_EQ(none.left, (std::vector<int>{0, 1}));
  const TeamPlan idle = assign_teams(Eigen::MatrixXd(3, 0), {}, {});
  EXPECT_EQ(idle.team_of, (std::vector<int>{-1, -1, -1}));
}

TEST(AssignTeams, BadInputNamesTheFieldAndTheRule) {
  const Eigen::MatrixXd travel = Eigen::MatrixXd::Ones(3, 2);
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { assign_teams(travel, {1}, {0}); }).find("one column per swarm"), std::string::npos);
  EXPECT_NE(message([&] { assign_teams(travel, {1, 0}, {0, 1}); }).find("needed[1] = 0: must be >= 1"),
            std::string::npos);
  EXPECT_NE(message([&] { assign_teams(travel, {1, 1}, {0, 0}); }).find("priority = 0: must list every swarm"),
            std::string::npos);
  EXPECT_NE(message([&] { assign_teams(travel, {1, 1}, {0}); }).find("must list every swarm once"), std::string::npos);
  Eigen::MatrixXd bad = travel;
  bad(1, 1) = std::nan("");
  EXPECT_NE(message([&] { assign_teams(bad, {1, 1}, {0, 1}); }).find("finite and >= 0"), std::string::npos);
  bad(1, 1) = -1.0;
  EXPECT_NE(message([&] { assign_teams(bad, {1, 1}, {0, 1}); }).find("finite and >= 0"), std::string::npos);
}

namespace {

Points random_line(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> jitter(0.0, 3.0);
  Points line(n, 2);
  for (int t = 0; t < n; ++t) line.row(t) << 20.0 * t + jitter(rng), jitter(rng);
  return line;
}

// The cheapest contiguous split by brute force over every labelling.
double brute_split(const Points& line, const Points& centres, const std::vector<int>& needed) {
  const int n = static_cast<int>(line.rows()), m = static_cast<int>(centres.rows());
  double best = 1e300;
  each_labelling(n, m, [&](const std::vector<int>& label) {
    std::vector<int> c(m, 0), last(m, -2);
    double cost = 0.0;
    for (int t = 0; t < n; ++t) {
      const int k = label[t];
      if (last[k] >= 0 && last[k] != t - 1) return;  // a child's piece broken by another's
      last[k] = t;
      ++c[k];
      cost += (line.row(t) - centres.row(k)).norm();
    }
    for (int k = 0; k < m; ++k)
      if (c[k] < needed[k]) return;
    best = std::min(best, cost);
  });
  return best;
}

}  // namespace

TEST(SplitLine, IsTheCheapestContiguousSplitByBruteForce) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> u(-40.0, 180.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int m = 1 + static_cast<int>(rng() % 3), n = m + static_cast<int>(rng() % (9 - m));
    std::vector<int> needed(m, 1);
    int spare = n - m;
    for (int& x : needed) {
      const int extra = spare > 0 ? static_cast<int>(rng() % (spare + 1)) / 2 : 0;
      x += extra, spare -= extra;
    }
    const Points line = random_line(rng, n);
    Points centres(m, 2);
    for (int k = 0; k < m; ++k) centres.row(k) << u(rng), u(rng) / 3;
    const LineSplit split = split_line(line, centres, needed);
    EXPECT_TRUE(split.exact);
    EXPECT_NEAR(split.cost, brute_split(line, centres, needed), 1e-9) << "trial " << trial;
    // What it returns is what it says: contiguous pieces in `order`, sizes met, the cost.
    std::vector<int> along;
    double cost = 0.0;
    for (int t = 0; t < n; ++t) {
      if (along.empty() || along.back() != split.team_of[t]) along.push_back(split.team_of[t]);
      cost += (line.row(t) - centres.row(split.team_of[t])).norm();
    }
    EXPECT_EQ(along, split.order);
    EXPECT_NEAR(cost, split.cost, 1e-9);
    const std::vector<int> c = counts(split.team_of, m);
    for (int k = 0; k < m; ++k) EXPECT_GE(c[k], needed[k]);
  }
}

TEST(SplitLine, ASwarmSplittingAcrossTheLineKeepsEachEndOnItsSide) {
  // Ten defenders along x; children ahead of each half: the left five take the left child.
  Points line(10, 2), centres(2, 2);
  for (int t = 0; t < 10; ++t) line.row(t) << 10.0 * t, 0.0;
  centres << 75.0, 40.0, 15.0, 40.0;
  const LineSplit split = split_line(line, centres, {4, 4});
  EXPECT_EQ(split.order, (std::vector<int>{1, 0}));
  EXPECT_EQ(split.team_of, (std::vector<int>{1, 1, 1, 1, 1, 0, 0, 0, 0, 0}));
}

TEST(SplitLine, TheOrderedRuleIsNeverBetterAndItsGapIsSmall) {
  // The rule used past kExactSplitChildren children, measured against the exact answer
  // on lines like a gathering's (defenders 20 m apart, children ahead of the line).
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double total_gap = 0.0, worst_gap = 0.0;
  int cases = 0, worse = 0;
  for (int m = 2; m <= kExactSplitChildren; ++m)
    for (int trial = 0; trial < 60; ++trial) {
      const int n = 3 * m + static_cast<int>(rng() % (m + 1));
      const Points line = random_line(rng, n);
      Points centres(m, 2);
      for (int k = 0; k < m; ++k) centres.row(k) << u(rng) * 20.0 * (n - 1), 30.0 + 120.0 * u(rng);
      const std::vector<int> needed(m, 3);
      const LineSplit exact = split_line(line, centres, needed);
      const LineSplit ordered = split_line(line, centres, needed, 0);
      EXPECT_FALSE(ordered.exact);
      ASSERT_GE(ordered.cost, exact.cost - 1e-9);
      const double gap = ordered.cost / exact.cost - 1.0;
      total_gap += gap, worst_gap = std::max(worst_gap, gap), worse += gap > 1e-12, ++cases;
    }
  const double mean_gap = total_gap / cases;
  std::cout << "split_line's ordered rule against the exact split, " << cases << " lines of 2-"
            << kExactSplitChildren << " children: worse on " << worse << ", mean gap " << 100 * mean_gap
            << " %, worst " << 100 * worst_gap << " %\n";
  RecordProperty("mean_gap_percent", std::to_string(100 * mean_gap));
  RecordProperty("worst_gap_percent", std::to_string(100 * worst_gap));
  EXPECT_LT(mean_gap, 0.01);  // measured 0.40 %, worst 7.2 %, worse on 63 of 300
  EXPECT_LT(worst_gap, 0.15);
}

TEST(SplitLine, BadInputNamesTheFieldAndTheRule) {
  Points line(3, 2), centres(2, 2);
  line << 0, 0, 10, 0, 20, 0;
  centres << 0, 10, 20, 10;
  EXPECT_THROW(split_line(line, centres, {2, 2}), ParameterError);  // four needed of three
  EXPECT_THROW(split_line(line, centres, {1}), ParameterError);
  EXPECT_THROW(split_line(line, centres, {1, 0}), ParameterError);
  EXPECT_THROW(split_line(Points(0, 2), centres, {1, 1}), ParameterError);
  EXPECT_THROW(split_line(line, centres, {1, 1}, -1), ParameterError);
  centres(1, 0) = std::nan("");
  try {
    split_line(line, centres, {1, 1});
    FAIL() << "a NaN centre was taken";
  } catch (const ParameterError& e) {
    EXPECT_STREQ(e.what(), "split_line: centres: every coordinate must be finite");
  }
}
