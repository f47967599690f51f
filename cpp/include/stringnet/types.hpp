// Basic types shared by every block: planar vectors and per-agent arrays.
#pragma once

#include <Eigen/Core>

namespace stringnet {

using Vec2 = Eigen::Vector2d;

// One agent per row, x and y in the columns. Row-major so that a C-contiguous
// (N, 2) float64 NumPy array maps onto it without a copy.
using Points = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using PointsRef = Eigen::Ref<const Points>;

// A point that moves: the position and velocity of an agent or of a virtual agent
// (beta-agent on an obstacle contour, delta-agent on a circle, projection on a string).
struct MovingPoint {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
};

}  // namespace stringnet
