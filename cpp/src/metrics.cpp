#include "stringnet/metrics.hpp"

#include <cmath>

#include "stringnet/virtual_agent.hpp"

namespace stringnet {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

void flag(Safety& out, const std::string& what) {
  if (!out.collision) {
    out.collision = true;
    out.reason = what;
  }
}

// Obstacle ratio xi^m / E over the obstacles whose term is active (the paper's
// N^o: sigma > 0), and the contour's own collision test.
void check_zones(const std::vector<ObstacleZone>& zones, const Potential& potential, const Vec2& r, const char* who,
                 Eigen::Index index, double& ratio, Safety& out) {
  for (std::size_t k = 0; k < zones.size(); ++k) {
    double E;
    if (!zones[k].active(r, &E)) continue;
    const Superellipse& c = zones[k].contour;
    const double rk = E > 0.0 ? std::min(c.level / E, kRatioCap) : kRatioCap;
    ratio = std::max(ratio, rk);
    if (rk >= 1.0)
      flag(out, std::string(who) + ' ' + std::to_string(index) + " inside the safety contour of obstacle " + std::to_string(k));
    else if ((r - c.project(r).point).norm() <= potential.R_hat)
      flag(out, std::string(who) + ' ' + std::to_string(index) + " within R_hat of obstacle " + std::to_string(k) + "'s contour");
  }
}

}  // namespace

Safety assess(const StringNetParams& p, const World& world, const SwarmState& s, NeighborGrid& grid) {
  Safety out;
  const Eigen::Index na = s.attacker_r.rows(), nd = s.defender_r.rows();
  // Defender-defender and attacker-defender: few defenders, all pairs.
  for (Eigen::Index j = 0; j < nd; ++j)
    for (Eigen::Index k = j + 1; k < nd; ++k) {
      const double ratio = p.defenders.defender.potential.R_hat / (s.defender_r.row(j) - s.defender_r.row(k)).norm();
      out.ratios[kDD] = std::max(out.ratios[kDD], std::min(ratio, kRatioCap));
      if (ratio >= 1.0) flag(out, "defenders " + std::to_string(j) + " and " + std::to_string(k));
    }
  for (Eigen::Index i = 0; i < na; ++i)
    for (Eigen::Index j = 0; j < nd; ++j) {
      const double ratio = p.attackers.defender.potential.R_hat / (s.attacker_r.row(i) - s.defender_r.row(j)).norm();
      out.ratios[kAD] = std::max(out.ratios[kAD], std::min(ratio, kRatioCap));
      if (ratio >= 1.0) flag(out, "attacker " + std::to_string(i) + " and defender " + std::to_string(j));
    }
  // Attacker-attacker: each attacker's nearest neighbour through the grid; a lone
  // attacker (none within the cell) falls back to all pairs.
  const double R_aa = p.attackers.neighbor.R_hat;
  grid.build(s.attacker_r, p.attackers.neighbor_radius);
  for (Eigen::Index i = 0; i < na; ++i) {
    const Vec2 r = s.attacker_r.row(i).transpose();
    double nearest = INFINITY;
    Eigen::Index who = -1;
    auto visit = [&](Eigen::Index j) {
      if (j == i) return;
      const double d = (s.attacker_r.row(j).transpose() - r).norm();
      if (d < nearest) nearest = d, who = j;
    };
    grid.for_each_within(s.attacker_r, r, p.attackers.neighbor_radius, visit);
    if (who < 0)
      for (Eigen::Index j = 0; j < na; ++j) visit(j);
    if (who < 0) continue;
    const double ratio = R_aa / nearest;
    out.ratios[kAA] = std::max(out.ratios[kAA], std::min(ratio, kRatioCap));
    if (ratio >= 1.0) flag(out, "attackers " + std::to_string(std::min(i, who)) + " and " + std::to_string(std::max(i, who)));
  }
  for (Eigen::Index i = 0; i < na; ++i)
    check_zones(world.attacker_zones, p.attackers.obstacle.potential, s.attacker_r.row(i).transpose(), "attacker", i,
                out.ratios[kAO], out);
  for (Eigen::Index j = 0; j < nd; ++j)
    check_zones(world.defender_zones, p.defenders.obstacle.potential, s.defender_r.row(j).transpose(), "defender", j,
                out.ratios[kDO], out);
  return out;
}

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

}  // namespace stringnet
