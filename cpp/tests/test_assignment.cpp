#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "stringnet/assignment.hpp"

using namespace stringnet;

TEST(Assignment, IsTheCheapestPermutation) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int n = 1; n <= 6; ++n)
    for (int trial = 0; trial < 30; ++trial) {
      Eigen::MatrixXd cost(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) cost(i, j) = u(rng);
      const std::vector<int> got = min_cost_assignment(cost);
      double got_cost = 0;
      for (int i = 0; i < n; ++i) got_cost += cost(i, got[static_cast<std::size_t>(i)]);
      std::vector<int> perm(n);
      std::iota(perm.begin(), perm.end(), 0);
      double best = 1e300;
      do {
        double c = 0;
        for (int i = 0; i < n; ++i) c += cost(i, perm[static_cast<std::size_t>(i)]);
        best = std::min(best, c);
      } while (std::next_permutation(perm.begin(), perm.end()));
      EXPECT_NEAR(got_cost, best, 1e-9);
    }
}

TEST(Assignment, PrefersTravelOverIndex) {
  Eigen::MatrixXd cost(3, 3);
  cost << 9, 1, 9, 1, 9, 9, 9, 9, 1;
  EXPECT_EQ(min_cost_assignment(cost), (std::vector<int>{1, 0, 2}));
}
