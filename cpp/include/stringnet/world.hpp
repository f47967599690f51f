// The static world as each kind of agent sees it: the obstacles' superelliptic
// contours for attackers (beta-agents), defenders and the herding virtual agent
// (delta-agents), each with its own clearance, and the protected and safe areas.
#pragma once

#include <vector>

#include "stringnet/scenario.hpp"
#include "stringnet/superellipse.hpp"

namespace stringnet {

// An obstacle's contour for one kind of agent, with the blending levels of its
// avoidance term (xi^m + the offsets) and the half-extents of the zone where that
// term is active (E < levels.hi), a box that rules most points out without a pow().
struct ObstacleZone {
  Superellipse contour;
  Doublet levels;
  Vec2 half_extent = Vec2::Zero();

  ObstacleZone(const Superellipse& c, const Doublet& offsets);
  // E < levels.hi, tested on the box first.
  bool active(const Vec2& r, double* E) const;
};

struct World {
  Disc protected_area, safe_area;
  std::vector<Rectangle> obstacles;
  std::vector<ObstacleZone> attacker_zones, defender_zones, herd_zones;

  static World build(const Scenario& s, const Derived& d);
};

}  // namespace stringnet
