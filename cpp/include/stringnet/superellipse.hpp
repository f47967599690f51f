// Rectangular obstacles and the superelliptic contours around them
// (eqs. superEllipticDist and pos_beta_agent).
//
//   E(r) = |(x - x_o)/a|^(2n) + |(y - y_o)/b|^(2n) - 1
//
// The beta-agent of an agent at r (and the delta-agents of defenders and of the
// herding virtual agent, each with its own contour) is the nearest point of the
// contour E = xi^m ("level" here); its velocity is the agent's velocity projected
// on the contour's tangent there (virtual_agent.hpp).
#pragma once

#include <string_view>

#include "stringnet/types.hpp"

namespace stringnet {

// An axis-aligned rectangle {|x - x_o| <= w/2, |y - y_o| <= h/2}.
struct Rectangle {
  Vec2 center = Vec2::Zero();
  double width = 1.0;   // w [m], along x
  double height = 1.0;  // h [m], along y

  void validate(std::string_view name = "Rectangle") const;
};

// The nearest point of a contour, with its outward unit normal and the unit tangent
// (the normal turned +90 degrees, i.e. counter-clockwise around the obstacle).
struct ContourPoint {
  Vec2 point = Vec2::Zero();
  Vec2 normal = Vec2::UnitX();
  Vec2 tangent = Vec2::UnitY();
  bool inside = false;  // the query point was strictly inside the contour (E < level)
};

struct Superellipse {
  Vec2 center = Vec2::Zero();
  double a = 1.0;      // a_ok [m]
  double b = 1.0;      // b_ok [m]
  double n = 1.0;      // n_ok >= 1 (exponent 2n; n = 1 is an ellipse)
  double level = 1.0;  // xi^m_ok > 0: the contour E = level carries the beta/delta-agents

  // The contour rule (REFERENCE_VALUES.md, "one published rule"): the base
  // superellipse E = 0 passes through the rectangle's corners,
  //   a = (w/2) 2^(1/(2n)),  b = (h/2) 2^(1/(2n)),  n = 1 / (1 - exp(-level)),
  // and level is the unique root of
  //   E(corner of the rectangle inflated by `clearance` on every side) = level,
  // so the contour passes through the inflated corners and, being convex, contains
  // the whole inflated rectangle. The root is unique because the left side decreases
  // with level (n does) while the right side increases; it is found by bisection.
  // Needs clearance > 0 (at clearance 0 the rule degenerates to n = infinity).
  static Superellipse around(const Rectangle& rect, double clearance);

  // Throws ParameterError unless a, b, level > 0, n >= 1 and the center is finite.
  void validate(std::string_view name = "Superellipse") const;

  // Half the sides of the smallest axis-aligned box around the contour E = level.
  Vec2 half_extent() const;

  // E(r); +infinity where the powers overflow (far away).
  double distance(const Vec2& r) const;

  // grad E(r).
  Vec2 gradient(const Vec2& r) const;

  // The nearest point of the contour E = level to r; see superellipse.cpp for the
  // method and why it converges. For r inside the contour the nearest contour point
  // is returned as well (inside = true); where it is not unique (the medial axis,
  // e.g. the center), one of the nearest points is returned.
  ContourPoint project(const Vec2& r) const;
};

}  // namespace stringnet
