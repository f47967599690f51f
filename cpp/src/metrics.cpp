#include "stringnet/metrics.hpp"

#include <cmath>
#include <sstream>

#include "stringnet/barrier.hpp"
#include "stringnet/virtual_agent.hpp"

namespace stringnet {
namespace {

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
    double E, sigma;
    ContourPoint q;
    if (!zones[k].active(r, &E, &sigma, &q)) continue;
    const Superellipse& c = zones[k].contour;
    const double rk = E > 0.0 ? std::min(c.level / E, kRatioCap) : kRatioCap;
    ratio = std::max(ratio, rk);
    if (rk >= 1.0)
      flag(out, std::string(who) + ' ' + std::to_string(index) + " inside the safety contour of obstacle " + std::to_string(k));
    else if ((r - q.point).norm() <= potential.R_hat)
      flag(out, std::string(who) + ' ' + std::to_string(index) + " within R_hat of obstacle " + std::to_string(k) + "'s contour");
  }
}

}  // namespace

Safety assess(const StringNetParams& p, const World& world, const SwarmState& s,
              const std::vector<StringEdge>& strings, StringModel model, NeighborGrid& grid) {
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
      if (ratio >= 1.0 && !out.collision) {
        // Which of the two was closing on the other, for telling who caused it.
        const Vec2 apart = s.defender_r.row(j).transpose() - s.attacker_r.row(i).transpose();
        const Vec2 n = apart.norm() > 0.0 ? Vec2(apart.normalized()) : Vec2(Vec2::UnitX());
        const double defender_closing = -n.dot(s.defender_v.row(j).transpose());
        const double attacker_closing = n.dot(s.attacker_v.row(i).transpose());
        std::ostringstream why;
        why.setf(std::ios::fixed);
        why.precision(2);
        why << "attacker " << i << " and defender " << j << " (the defender closing at " << defender_closing
            << " m/s, the attacker at " << attacker_closing << " m/s)";
        flag(out, why.str());
      }
    }
  // Attacker-attacker: each attacker's nearest neighbour through the grid; a lone
  // attacker (none within the cell) falls back to all pairs. A small swarm is all pairs
  // at once: below kAllPairs attackers that is cheaper than building the grid (the
  // nearest is the same either way).
  constexpr Eigen::Index kAllPairs = 32;
  const double R_aa = p.attackers.neighbor.potential.R_hat;
  const bool small = na <= kAllPairs;
  if (!small) grid.build(s.attacker_r, p.attackers.neighbor_radius);
  for (Eigen::Index i = 0; i < na; ++i) {
    const Vec2 r = s.attacker_r.row(i).transpose();
    double nearest = INFINITY;
    Eigen::Index who = -1;
    auto visit = [&](Eigen::Index j) {
      if (j == i) return;
      const double d = (s.attacker_r.row(j).transpose() - r).norm();
      if (d < nearest) nearest = d, who = j;
    };
    if (!small) grid.for_each_within(s.attacker_r, r, p.attackers.neighbor_radius, visit);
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
  // Attacker-string: the nearest string to each attacker.
  const double R_as = model == StringModel::Sensed ? p.attackers.string.potential.R_hat : p.attackers.radius;
  for (const auto& [a, b] : strings) {
    const MovingPoint e0{s.defender_r.row(a).transpose(), Vec2::Zero()}, e1{s.defender_r.row(b).transpose(), Vec2::Zero()};
    for (Eigen::Index i = 0; i < na; ++i) {
      const Vec2 r = s.attacker_r.row(i).transpose();
      const double d = (r - string_agent(e0, e1, r).point.position).norm();
      out.string_distance = std::min(out.string_distance, d);
      out.ratios[kAS] = std::max(out.ratios[kAS], d > 0.0 ? std::min(R_as / d, kRatioCap) : kRatioCap);
    }
  }
  return out;
}

}  // namespace stringnet
