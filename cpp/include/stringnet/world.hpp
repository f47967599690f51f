// The static world as each kind of agent sees it: the obstacles' superelliptic
// contours for attackers (beta-agents), defenders and the herding virtual agent
// (delta-agents), each with its own clearance, and the protected and safe areas.
#pragma once

#include <vector>

#include "stringnet/scenario.hpp"
#include "stringnet/superellipse.hpp"

namespace stringnet {

struct World {
  Disc protected_area, safe_area;
  std::vector<Rectangle> obstacles;
  std::vector<Superellipse> attacker_contours, defender_contours, herd_contours;

  static World build(const Scenario& s, const Derived& d);
};

// The blending levels of an obstacle term on a contour: xi^m + the offsets.
inline Doublet contour_levels(const Superellipse& c, const Doublet& offsets) {
  return {c.level + offsets.lo, c.level + offsets.hi};
}

}  // namespace stringnet
