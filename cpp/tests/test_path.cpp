#include <gtest/gtest.h>

#include <cmath>

#include "eigen_testing.hpp"
#include "stringnet/path.hpp"

using namespace stringnet;

TEST(Path, StraightWhenClearAroundWhenBlocked) {
  const std::vector<Rectangle> none;
  auto path = shortest_path({0, 0}, {10, 0}, none, 1.0);
  ASSERT_EQ(path.size(), 2u);
  const std::vector<Rectangle> wall{{{5.0, 0.0}, 2.0, 4.0}};
  path = shortest_path({0, 0}, {10, 0}, wall, 0.5);
  ASSERT_EQ(path.size(), 4u);
  double length = 0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    length += (path[k] - path[k - 1]).norm();
    EXPECT_FALSE(segment_hits_rectangle(path[k - 1], path[k], Rectangle{{5.0, 0.0}, 3.0 - 1e-6, 5.0 - 1e-6}));
  }
  EXPECT_NEAR(length, 2 * std::hypot(3.5, 2.5) + 3.0, 1e-5);
}

TEST(Path, SegmentRectangleIntersection) {
  const Rectangle r{{0.0, 0.0}, 2.0, 2.0};
  EXPECT_TRUE(segment_hits_rectangle({-3, 0}, {3, 0}, r));
  EXPECT_TRUE(segment_hits_rectangle({0, 0}, {0.5, 0.5}, r));   // inside
  EXPECT_FALSE(segment_hits_rectangle({-3, 1}, {3, 1}, r));     // along a side: touching only
  EXPECT_FALSE(segment_hits_rectangle({-3, 3}, {3, 2.5}, r));
  EXPECT_FALSE(segment_hits_rectangle({1, 1}, {3, 3}, r));      // from a corner outward
}

TEST(Path, LastEntryIntoTheDisc) {
  const std::vector<Vec2> path{{100, 0}, {50, 50}, {0, 0}};
  const PathPoint p = last_entry(path, Vec2::Zero(), 30.0);
  ASSERT_TRUE(p.found);
  EXPECT_NEAR(p.point.norm(), 30.0, 1e-9);
  EXPECT_EIGEN_NEAR(p.direction, Vec2(Vec2(-1, -1).normalized()), 1e-12);
  const PathPoint inside = last_entry({{1, 0}, {0, 0}}, Vec2::Zero(), 30.0);
  EXPECT_FALSE(inside.found);
}
