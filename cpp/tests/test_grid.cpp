#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "stringnet/grid.hpp"

using namespace stringnet;

TEST(NeighborGrid, FindsExactlyThePointsWithinTheRadius) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-500.0, 500.0);
  Points pts(600, 2);
  for (Eigen::Index i = 0; i < pts.rows(); ++i) pts.row(i) << u(rng), u(rng) * 0.3;
  NeighborGrid grid;
  for (double cell : {20.0, 60.0, 1000.0}) {
    grid.build(pts, cell);
    for (Eigen::Index i = 0; i < pts.rows(); i += 7) {
      std::vector<Eigen::Index> found, expected;
      const Vec2 p = pts.row(i).transpose();
      grid.for_each_within(pts, p, cell, [&](Eigen::Index j) { found.push_back(j); });
      for (Eigen::Index j = 0; j < pts.rows(); ++j)
        if ((pts.row(j).transpose() - p).norm() < cell) expected.push_back(j);
      std::sort(found.begin(), found.end());
      EXPECT_EQ(found, expected);
    }
  }
}

TEST(NeighborGrid, HandlesEmptyAndSpreadSets) {
  NeighborGrid grid;
  Points none(0, 2);
  grid.build(none, 10.0);
  int calls = 0;
  grid.for_each_within(none, Vec2::Zero(), 10.0, [&](Eigen::Index) { ++calls; });
  EXPECT_EQ(calls, 0);
  Points far(2, 2);
  far << 0.0, 0.0, 1e7, 1e7;  // coarsened cells stay correct
  grid.build(far, 1.0);
  grid.for_each_within(far, Vec2(1e7, 1e7), 1.0, [&](Eigen::Index j) { EXPECT_EQ(j, 1); ++calls; });
  EXPECT_EQ(calls, 1);
}
