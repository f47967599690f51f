#include "stringnet/virtual_agent.hpp"

#include <algorithm>

namespace stringnet {

MovingPoint contour_agent(const Superellipse& s, const MovingPoint& self) {
  return contour_agent(s.project(self.position), self);
}

MovingPoint contour_agent(const ContourPoint& q, const MovingPoint& self) {
  return {q.point, self.velocity.dot(q.tangent) * q.tangent};
}

MovingPoint circle_agent(const Circle& c, const MovingPoint& self) {
  const Vec2 d = self.position - c.center;
  const double R = d.norm();
  const Vec2 radial = R > 0.0 ? Vec2(d / R) : Vec2(Vec2::UnitX());
  const Vec2 tangent(-radial.y(), radial.x());
  const Vec2 relative = self.velocity - c.center_velocity;
  return {c.center + c.radius * radial, c.center_velocity + relative.dot(tangent) * tangent};
}

Vec2 blended_avoidance(const Potential& p, const Doublet& blend_range, double delta,
                       const MovingPoint& self, const MovingPoint& other) {
  const double sigma = blend(blend_range, delta);
  if (sigma == 0.0) return Vec2::Zero();
  return sigma * potential_control(p, self, other);
}

Vec2 clamped_avoidance(const Potential& p, double sigma, double s, const Vec2& n, const Vec2& v_self,
                       const Vec2& v_boundary) {
  if (sigma == 0.0) return Vec2::Zero();
  const double R = std::max(s, p.R_hat + 1e-3 * p.R_tilde);
  return sigma * (-p.zeta * (v_self - v_boundary) - p.mu * potential_derivative(p, R) * n);
}

}  // namespace stringnet
