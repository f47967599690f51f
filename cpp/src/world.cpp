#include "stringnet/world.hpp"

#include <cmath>

namespace stringnet {

ObstacleZone::ObstacleZone(const Superellipse& c, const Doublet& offsets)
    : contour(c), levels{c.level + offsets.lo, c.level + offsets.hi} {
  const double scale = std::pow(1.0 + levels.hi, 1.0 / (2.0 * c.n));
  half_extent = Vec2(c.a * scale, c.b * scale);
}

bool ObstacleZone::active(const Vec2& r, double* E) const {
  const Vec2 d = (r - contour.center).cwiseAbs();
  if (d.x() >= half_extent.x() || d.y() >= half_extent.y()) return false;
  *E = contour.distance(r);
  return *E < levels.hi;
}

World World::build(const Scenario& s, const Derived& d) {
  World w;
  w.protected_area = s.protected_area;
  w.safe_area = s.safe_area;
  w.obstacles = s.obstacles;
  for (const auto& rect : s.obstacles) {
    w.attacker_zones.emplace_back(Superellipse::around(rect, s.params.attackers.obstacle.clearance),
                                  s.params.attackers.obstacle.level_offsets);
    w.defender_zones.emplace_back(Superellipse::around(rect, s.params.defenders.obstacle.clearance),
                                  s.params.defenders.obstacle.level_offsets);
    w.herd_zones.emplace_back(Superellipse::around(rect, d.herd_clearance), s.params.herding.obstacle.level_offsets);
  }
  return w;
}

}  // namespace stringnet
