#include "stringnet/barrier.hpp"

#include <algorithm>
#include <cmath>

namespace stringnet {

StringPoint string_agent(const MovingPoint& end0, const MovingPoint& end1, const Vec2& r) {
  const Vec2 span = end1.position - end0.position;
  const double length2 = span.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((r - end0.position).dot(span) / length2, 0.0, 1.0) : 0.0;
  StringPoint out;
  out.t = t;
  out.point.position = end0.position + t * span;
  out.point.velocity = (1.0 - t) * end0.velocity + t * end1.velocity;
  return out;
}

}  // namespace stringnet

namespace stringnet {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

bool crosses_string(const Vec2& a0, const Vec2& a1, const Vec2& p0, const Vec2& p0_end, const Vec2& q0,
                    const Vec2& q0_end) {
  // e(t) = q(t) - p(t), w(t) = a(t) - p(t), both linear in t in [0, 1].
  const Vec2 e0 = q0 - p0, de = (q0_end - p0_end) - e0;
  const Vec2 w0 = a0 - p0, dw = (a1 - p0_end) - w0;
  const double c0 = cross(e0, w0), c1 = cross(e0, dw) + cross(de, w0), c2 = cross(de, dw);
  auto within = [&](double t) {
    const Vec2 e = e0 + t * de, w = w0 + t * dw;
    const double L2 = e.squaredNorm();
    if (L2 == 0.0) return false;
    const double u = w.dot(e) / L2;
    return u >= 0.0 && u <= 1.0;
  };
  // Candidate times: the roots of c(t) = c0 + c1 t + c2 t^2.
  double roots[2];
  int count = 0;
  const double scale = std::abs(c0) + std::abs(c1) + std::abs(c2);
  if (scale == 0.0) return false;
  if (std::abs(c2) <= 1e-14 * scale) {
    if (c1 != 0.0) roots[count++] = -c0 / c1;
  } else {
    const double disc = c1 * c1 - 4 * c2 * c0;
    if (disc <= 0.0) return false;  // no sign change (a double root only touches)
    const double sq = std::sqrt(disc);
    const double qq = -0.5 * (c1 + std::copysign(sq, c1));
    roots[count++] = qq / c2;
    if (qq != 0.0) roots[count++] = c0 / qq;
  }
  // Distinct roots are sign changes. A root at t = 1 is left to the next step, which
  // sees it at t = 0.
  for (int k = 0; k < count; ++k) {
    const double t = roots[k];
    if (t >= 0.0 && t < 1.0 && within(t)) return true;
  }
  return false;
}

int side_of(const Vec2& end0, const Vec2& end1, const Vec2& r) {
  const double c = cross(end1 - end0, r - end0);
  return c > 0.0 ? 1 : (c < 0.0 ? -1 : 0);
}

StringContact string_contact(const Vec2& end0_before, const Vec2& end1_before, const MovingPoint& end0,
                             const MovingPoint& end1, const Vec2& attacker_before, const MovingPoint& attacker,
                             double radius, int side) {
  StringContact out;
  out.attacker = attacker;
  const Vec2 span = end1.position - end0.position;
  const double length = span.norm();
  if (!(length > 0.0) || side == 0) return out;
  const Vec2 normal = side * Vec2(-span.y(), span.x()) / length;  // toward the attacker's side
  const Vec2 w = attacker.position - end0.position;
  const double t = w.dot(span) / (length * length);
  const double distance = w.dot(normal);  // signed: negative once through
  // (Strictly inside: an attacker just put at rho_a, to rounding, is not touched again.)
  const bool near = t >= 0.0 && t <= 1.0 && distance < radius * (1.0 - 1e-12);
  if (!near && !crosses_string(attacker_before, attacker.position, end0_before, end0.position, end1_before, end1.position))
    return out;
  out.contact = true;
  out.attacker.position += (radius - distance) * normal;
  const double u = std::clamp(t, 0.0, 1.0);
  const Vec2 v_string = (1.0 - u) * end0.velocity + u * end1.velocity;
  const double closing = (attacker.velocity - v_string).dot(normal);
  if (closing < 0.0) {
    out.attacker.velocity -= closing * normal;
    out.normal_speed = -closing;
  }
  return out;
}

BarrierContacts::BarrierContacts(Eigen::Index attackers, int edges)
    : edges(edges), touching(static_cast<std::size_t>(attackers * edges), 0) {
  stats.max_impulse.assign(static_cast<std::size_t>(edges), 0.0);
}

void stop_at_strings(const std::vector<BarrierString>& strings, const Points& defenders_before,
                     const Points& defender_r, const Points& defender_v, const Points& attackers_before,
                     Points& attacker_r, Points& attacker_v, double radius, BarrierContacts& contacts) {
  const Vec2 centroid = defenders_before.colwise().mean().transpose();
  constexpr int kPasses = 4;
  for (int pass = 0; pass < kPasses; ++pass) {
    bool moved = false;
    for (const BarrierString& s : strings) {
      const Vec2 p0 = defenders_before.row(s.end0).transpose(), q0 = defenders_before.row(s.end1).transpose();
      const MovingPoint p1{defender_r.row(s.end0).transpose(), defender_v.row(s.end0).transpose()};
      const MovingPoint q1{defender_r.row(s.end1).transpose(), defender_v.row(s.end1).transpose()};
      const double reach = (p1.position - p0).norm() + (q1.position - q0).norm();
      for (Eigen::Index i = 0; i < attacker_r.rows(); ++i) {
        const Vec2 a0 = attackers_before.row(i).transpose();
        const MovingPoint a1{attacker_r.row(i).transpose(), attacker_v.row(i).transpose()};
        const double distance = (a1.position - string_agent(p1, q1, a1.position).point.position).norm();
        std::uint8_t& touching = contacts.touching[static_cast<std::size_t>(i * contacts.edges + s.edge)];
        // A contact lasts until the attacker is a body radius clear of the string.
        if (distance > 2.0 * radius) touching = 0;
        // No contact possible: farther than its body plus everything's motion this step.
        if (distance > radius + (a1.position - a0).norm() + reach) continue;
        int side = side_of(p0, q0, a0);
        if (side == 0) side = side_of(p0, q0, centroid);
        const StringContact c = string_contact(p0, q0, p1, q1, a0, a1, radius, side);
        if (!c.contact) continue;
        moved = true;
        attacker_r.row(i) = c.attacker.position.transpose();
        attacker_v.row(i) = c.attacker.velocity.transpose();
        ContactStats& stats = contacts.stats;
        if (!touching) {
          touching = 1;
          ++stats.contacts;
          stats.max_normal_speed = std::max(stats.max_normal_speed, c.normal_speed);
        }
        double& impulse = stats.max_impulse[static_cast<std::size_t>(s.edge)];
        impulse = std::max(impulse, c.normal_speed);
      }
    }
    if (!moved) return;
  }
}

bool inside_polygon(const std::vector<Vec2>& vertices, const Vec2& r) {
  int winding = 0;
  const std::size_t n = vertices.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = vertices[k];
    const Vec2& b = vertices[(k + 1) % n];
    if (a.y() <= r.y()) {
      if (b.y() > r.y() && cross(b - a, r - a) > 0.0) ++winding;
    } else if (b.y() <= r.y() && cross(b - a, r - a) < 0.0) {
      --winding;
    }
  }
  return winding != 0;
}

}  // namespace stringnet
