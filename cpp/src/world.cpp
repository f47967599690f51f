#include "stringnet/world.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace stringnet {

ObstacleZone::ObstacleZone(const Superellipse& c, const ObstacleAvoidance& term)
    : contour(c), levels{c.level + term.level_offsets.lo, c.level + term.level_offsets.hi},
      contour_half_extent(c.half_extent()) {
  if (term.blend_over == ObstacleBlend::Distance) {
    distances = term.distance_blend;
    // The contour's own half-extents, grown by the band.
    const double scale = std::pow(1.0 + c.level, 1.0 / (2.0 * c.n));
    half_extent = Vec2(c.a * scale + distances->hi, c.b * scale + distances->hi);
  } else {
    const double scale = std::pow(1.0 + levels.hi, 1.0 / (2.0 * c.n));
    half_extent = Vec2(c.a * scale, c.b * scale);
  }
}

bool ObstacleZone::active(const Vec2& r, double* E, double* sigma, ContourPoint* nearest) const {
  const Vec2 d = (r - contour.center).cwiseAbs();
  if (d.x() >= half_extent.x() || d.y() >= half_extent.y()) return false;
  std::uint64_t x, y;
  std::memcpy(&x, &r.x(), sizeof x);
  std::memcpy(&y, &r.y(), sizeof y);
  Answer& a = answers_[((x ^ (y * 0x9E3779B97F4A7C15ull)) * 0xBF58476D1CE4E5B9ull) >> 60 & (kRemembered - 1)];
  if (!(a.r.x() == r.x() && a.r.y() == r.y())) {
    a.r = r;
    a.active = evaluate(r, d, &a.E, &a.sigma, &a.nearest);
  }
  if (!a.active) return false;
  *E = a.E, *sigma = a.sigma, *nearest = a.nearest;
  return true;
}

bool ObstacleZone::evaluate(const Vec2& r, const Vec2& d, double* E, double* sigma, ContourPoint* nearest) const {
  if (!distances) {
    *E = contour.distance(r);
    if (!(*E < levels.hi)) return false;
    *sigma = blend(levels, *E);
    *nearest = contour.project(r);
    return true;
  }
  // The contour lies within its bounding box: a point that far from the box is farther
  // from the contour, a test without a pow().
  const Vec2 outside = (d - (half_extent - Vec2::Constant(distances->hi))).cwiseMax(0.0);
  if (outside.squaredNorm() >= distances->hi * distances->hi) return false;
  *E = contour.distance(r);
  *nearest = contour.project(r);
  const double from_contour = nearest->inside ? 0.0 : (r - nearest->point).norm();
  if (!(from_contour < distances->hi)) return false;
  *sigma = blend(*distances, from_contour);
  return true;
}

Superellipse herd_contour(const Rectangle& rect, const Scenario& s, const Derived& d) {
  const double footprint = d.herd_clearance - s.params.herding.obstacle.clearance;
  const Rectangle grown{rect.center, rect.width + 2.0 * footprint, rect.height + 2.0 * footprint};
  return Superellipse::around(grown, s.params.herding.obstacle.clearance);
}

World World::build(const Scenario& s, const Derived& d) {
  World w;
  w.protected_area = s.protected_area;
  w.safe_area = s.safe_area;
  w.obstacles = s.obstacles;
  for (const auto& rect : s.obstacles) {
    const StringNetParams& p = s.params;
    w.attacker_zones.emplace_back(Superellipse::around(rect, p.attackers.obstacle.clearance), p.attackers.obstacle);
    w.defender_zones.emplace_back(Superellipse::around(rect, p.defenders.obstacle.clearance), p.defenders.obstacle);
    w.herd_zones.emplace_back(herd_contour(rect, s, d), p.herding.obstacle);
  }
  return w;
}

}  // namespace stringnet
