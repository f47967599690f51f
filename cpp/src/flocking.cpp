#include "stringnet/flocking.hpp"

#include "stringnet/barrier.hpp"
#include "stringnet/vector_ops.hpp"
#include "stringnet/virtual_agent.hpp"

namespace stringnet {

void attacker_controls(const FlockingParams& p, const EnvironmentParams& env, const World& world, const SwarmState& s,
                       const std::vector<StringEdge>& strings, NeighborGrid& grid, Points& u, const SplitGroups& split) {
  const bool parted = split.group && split.aim && static_cast<Eigen::Index>(split.group->size()) == s.attacker_r.rows();
  const Eigen::Index na = s.attacker_r.rows(), nd = s.defender_r.rows();
  u.resize(na, 2);
  grid.build(s.attacker_r, p.neighbor_radius);
  for (Eigen::Index i = 0; i < na; ++i) {
    const MovingPoint self{s.attacker_r.row(i).transpose(), s.attacker_v.row(i).transpose()};
    // u^f: gamma-agent (position and velocity feedback, r_p at rest), neighbours, beta-agents.
    const int mine = parted ? (*split.group)[static_cast<std::size_t>(i)] : 0;
    const Vec2 goal = parted ? (*split.aim)[static_cast<std::size_t>(mine)] : world.protected_area.center;
    Vec2 total = p.k_goal * (goal - self.position) - p.k_goal_velocity * self.velocity;
    // Split: a group flocks with its own only; another group's attacker still repels
    // inside the lattice's spacing R^ + R~ (the potential's minimum: no one flies through).
    const double spacing = p.neighbor.potential.R_hat + p.neighbor.potential.R_tilde;
    grid.for_each_within(s.attacker_r, self.position, p.neighbor_radius, [&](Eigen::Index j) {
      if (j == i) return;
      const MovingPoint other{s.attacker_r.row(j).transpose(), s.attacker_v.row(j).transpose()};
      const double R = (self.position - other.position).norm();
      if (parted && (*split.group)[static_cast<std::size_t>(j)] != mine && R >= spacing) return;
      total += blended_avoidance(p.neighbor.potential, p.neighbor.blend, R, self, other);
    });
    for (const auto& zone : world.attacker_zones) {
      double E, sigma;
      ContourPoint q;
      if (!zone.active(self.position, &E, &sigma, &q)) continue;
      total += sigma * potential_control(p.obstacle.potential, self, contour_agent(q, self));
    }
    // u^d: defenders inside the sensing zone.
    for (Eigen::Index j = 0; j < nd; ++j) {
      const MovingPoint other{s.defender_r.row(j).transpose(), s.defender_v.row(j).transpose()};
      const double R = (self.position - other.position).norm();
      if (R >= p.defender_sensing_radius) continue;
      total += blended_avoidance(p.defender.potential, p.defender.blend, R, self, other);
    }
    // u^b: strings inside the sensing zone (they may be overrun: clamped barrier).
    for (const auto& [a, b] : strings) {
      const MovingPoint e0{s.defender_r.row(a).transpose(), s.defender_v.row(a).transpose()};
      const MovingPoint e1{s.defender_r.row(b).transpose(), s.defender_v.row(b).transpose()};
      const StringPoint q = string_agent(e0, e1, self.position);
      const Vec2 d = self.position - q.point.position;
      const double R = d.norm();
      if (R >= p.string_sensing_radius) continue;
      const double sigma = blend(p.string.blend, R);
      if (sigma == 0.0) continue;
      Vec2 n = d / R;
      if (!(R > 0.0)) {  // exactly on the string: push off its left side
        const Vec2 span = (e1.position - e0.position).normalized();
        n = Vec2(-span.y(), span.x());
      }
      total += clamped_avoidance(p.string.potential, sigma, R, n, self.velocity, q.point.velocity);
    }
    u.row(i) = saturate(total + env.accel(self.velocity), p.max_accel).transpose();
  }
}

}  // namespace stringnet
