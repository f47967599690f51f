// The attackers' expected path: the shortest obstacle-free polyline from the ACoM to
// the protected area, over the visibility graph of the inflated rectangles' corners.
#pragma once

#include <vector>

#include "stringnet/superellipse.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

// Shortest polyline from start to goal that does not enter the interior of any
// rectangle grown by `margin` on every side. Nodes are the grown rectangles' corners
// (those not inside another grown rectangle) plus both ends; an edge is kept when it
// misses every open grown rectangle; Dijkstra finds the path. A rectangle that contains
// start or goal is ignored (the path may leave or enter it directly). If no path
// exists, the straight segment is returned and *found (when given) is false.
std::vector<Vec2> shortest_path(const Vec2& start, const Vec2& goal, const std::vector<Rectangle>& obstacles,
                                double margin, bool* found = nullptr);

// Does the segment [p, q] meet the open rectangle?
bool segment_hits_rectangle(const Vec2& p, const Vec2& q, const Rectangle& rect);

// Distance from a point, or from the segment [p, q], to a rectangle (0 inside or on it).
double rectangle_distance(const Rectangle& r, const Vec2& p);
double segment_rectangle_distance(const Vec2& p, const Vec2& q, const Rectangle& r);
// How far the rectangle's box can grow on every side before it holds p (0 inside).
double box_distance(const Rectangle& r, const Vec2& p);

// Where a polyline (its last vertex inside the disc) last enters the circle of
// radius rho around center, and the polyline's unit direction of travel there.
// found = false if the polyline never leaves the disc (then: its first vertex).
struct PathPoint {
  Vec2 point = Vec2::Zero();
  Vec2 direction = Vec2::UnitX();
  bool found = false;
};
PathPoint last_entry(const std::vector<Vec2>& path, const Vec2& center, double rho);

}  // namespace stringnet
