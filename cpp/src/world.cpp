#include "stringnet/world.hpp"

namespace stringnet {

World World::build(const Scenario& s, const Derived& d) {
  World w;
  w.protected_area = s.protected_area;
  w.safe_area = s.safe_area;
  w.obstacles = s.obstacles;
  for (const auto& rect : s.obstacles) {
    w.attacker_contours.push_back(Superellipse::around(rect, s.params.attackers.obstacle.clearance));
    w.defender_contours.push_back(Superellipse::around(rect, s.params.defenders.obstacle.clearance));
    w.herd_contours.push_back(Superellipse::around(rect, d.herd_clearance));
  }
  return w;
}

}  // namespace stringnet
