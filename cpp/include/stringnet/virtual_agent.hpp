// Virtual agents: the moving points that agents keep their distance from.
//
// - beta-agents (attackers) and delta-agents (defenders, herding virtual agent) on an
//   obstacle's superelliptic contour: the nearest contour point, moving with the
//   agent's velocity projected on the contour's tangent, v_beta = (v . t) t;
// - the delta-agent on a circle (the boundary of the attackers' connectivity region
//   in eq. def_control2): the nearest point of the circle, moving with the circle's
//   center plus the tangential part of the agent's velocity relative to it, the same
//   rule as for beta-agents on a contour that itself moves;
// and the blended avoidance term sigma * u_p(x_i^virtual) that every controller adds.
#pragma once

#include "stringnet/blend.hpp"
#include "stringnet/potential.hpp"
#include "stringnet/superellipse.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

// beta/delta-agent of the agent `self` on contour `s`.
MovingPoint contour_agent(const Superellipse& s, const MovingPoint& self);
// The same from the contour point nearest to the agent, already found.
MovingPoint contour_agent(const ContourPoint& nearest, const MovingPoint& self);

// A circle that may move (center velocity), e.g. the attackers' connectivity region.
struct Circle {
  Vec2 center = Vec2::Zero();
  double radius = 1.0;
  Vec2 center_velocity = Vec2::Zero();
};

// delta-agent of `self` on the circle. At the center every circle point is nearest;
// the point in the +x direction is returned.
MovingPoint circle_agent(const Circle& c, const MovingPoint& self);

// sigma(delta) u_p(x_self^other): the blended potential control of every avoidance
// term in eqs. att_flock_control1-3, def_control2, def_collision_avoid_control1 and
// def_des_control3. Zero without evaluating the potential where sigma(delta) = 0.
// `delta` is the blending argument (a Euclidean or a superelliptic distance).
Vec2 blended_avoidance(const Potential& p, const Doublet& blend_range, double delta,
                       const MovingPoint& self, const MovingPoint& other);

// The avoidance term toward a virtual boundary (a string, the connectivity circle, the
// herding virtual agent's grown obstacles) that an agent may be pushed onto or across:
//   sigma [ -zeta (v_self - v_boundary) - mu V'(max(s, R^ + 1e-3 R~)) n ],
// with s the signed distance from the boundary point along n (the unit normal toward
// the agent's side). Where s > R^ this is exactly sigma u_p (the gradient of V is
// V'(R) n at the nearest point); at or inside R^ the repulsion stays at its value at
// R^ + 1e-3 R~ instead of becoming undefined, so a boundary can be overrun (an escape)
// but never yields NaN.
Vec2 clamped_avoidance(const Potential& p, double sigma, double s, const Vec2& n, const Vec2& v_self,
                       const Vec2& v_boundary);

}  // namespace stringnet
