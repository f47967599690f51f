// The static world as each kind of agent sees it: the obstacles' superelliptic
// contours for attackers (beta-agents), defenders and the herding virtual agent
// (delta-agents), each with its own clearance, and the protected and safe areas.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <vector>

#include "stringnet/scenario.hpp"
#include "stringnet/superellipse.hpp"

namespace stringnet {

// An obstacle's contour for one kind of agent, with the blending of its avoidance term
// (superelliptic levels xi^m + the offsets, or distances from the contour) and the
// half-extents of a box around the zone where that term is active, which rules most
// points out without a pow().
struct ObstacleZone {
  Superellipse contour;
  Doublet levels;                     // absolute superelliptic levels
  std::optional<Doublet> distances;   // set: blend over the distance from the contour [m]
  Vec2 half_extent = Vec2::Zero();
  Vec2 contour_half_extent = Vec2::Zero();  // of the contour itself

  explicit ObstacleZone(const Superellipse& c, const ObstacleAvoidance& term);
  // Is the term active at r (sigma > 0, the paper's N^o)? Then E (the superelliptic
  // distance), sigma and the nearest contour point are set. Tested on the box first.
  // The answers at the last few points within the box are remembered: the referee and
  // the next step's controllers ask at the same positions, and the projection is the
  // dearest part (an answer is only ever reused for the very same r, so bit for bit).
  // Not for use by two threads at once (each Simulator has its own World).
  bool active(const Vec2& r, double* E, double* sigma, ContourPoint* nearest) const;
  // A lower bound on the distance from r to the contour, without a pow(): to its box.
  double box_distance(const Vec2& r) const {
    return ((r - contour.center).cwiseAbs() - contour_half_extent).cwiseMax(0.0).norm();
  }

 private:
  // d: |r - the contour's centre| per axis, as active() has it.
  bool evaluate(const Vec2& r, const Vec2& d, double* E, double* sigma, ContourPoint* nearest) const;
  struct Answer {
    Vec2 r = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());  // never equal: empty
    bool active = false;
    double E = 0.0, sigma = 0.0;
    ContourPoint nearest;
  };
  static constexpr std::size_t kRemembered = 16;  // a power of two
  mutable std::array<Answer, kRemembered> answers_;
};

// The herding virtual agent's contour round an obstacle: the rectangle grown by the
// formation's footprint rho_sn + rho_d + rho_bar (Theorem 2), then the published contour
// rule with the herding clearance. (The rule applied with the whole herd_clearance of
// about 100 m makes a round contour that bulges up to twice that beyond the sides of a
// large obstacle: S could lie inside it and the virtual agent could never settle there.)
Superellipse herd_contour(const Rectangle& rect, const Scenario& s, const Derived& d);

struct World {
  Disc protected_area, safe_area;
  std::vector<Rectangle> obstacles;
  std::vector<ObstacleZone> attacker_zones, defender_zones, herd_zones;

  static World build(const Scenario& s, const Derived& d);
};

}  // namespace stringnet
