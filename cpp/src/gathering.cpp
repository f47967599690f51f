#include "stringnet/gathering.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stringnet/assignment.hpp"
#include "stringnet/path.hpp"

namespace stringnet {

std::vector<Vec2> gathering_slots(const Vec2& center, const Vec2& direction, double rho_df_s, int defenders) {
  const double theta = std::atan2(direction.y(), direction.x()) - M_PI / 2;  // theta_df^{g*}
  std::vector<Vec2> out;
  for (int k = 0; k < defenders; ++k) {
    const double a = theta + M_PI * k / std::max(defenders - 1, 1);
    out.emplace_back(center + rho_df_s * Vec2(std::cos(a), std::sin(a)));
  }
  return out;
}

GatheringChoice choose_gathering(const std::vector<Vec2>& path, const std::vector<Rectangle>& obstacles,
                                 const Points& defenders, const GatheringRules& rules) {
  GatheringChoice out;
  if (path.size() < 2) return out;
  // Arc length from P back toward the ACoM: to_p[k] is vertex k's distance from P along the path.
  std::vector<double> to_p(path.size(), 0.0);
  for (std::size_t k = path.size() - 1; k > 0; --k) to_p[k - 1] = to_p[k] + (path[k] - path[k - 1]).norm();
  const double total = to_p.front();
  auto point_at = [&](double from_p, Vec2* point, Vec2* direction) {
    std::size_t k = 0;
    while (k + 2 < path.size() && to_p[k + 1] >= from_p) ++k;  // segment [k, k+1] holds from_p
    const double length = to_p[k] - to_p[k + 1];
    const double t = length > 0.0 ? (to_p[k] - from_p) / length : 0.0;
    *point = path[k] + std::clamp(t, 0.0, 1.0) * (path[k + 1] - path[k]);
    *direction = length > 0.0 ? Vec2((path[k + 1] - path[k]) / length) : Vec2::UnitX();
  };
  const double room = rules.rho_sn + rules.b_d + rules.rho_d + rules.string_margin;
  GatheringChoice best_short;  // the fitting formation with the most lead below `lead`
  for (double from_p = std::min(total - rules.rho_df_s, rules.farthest); from_p >= rules.rho_df_g; from_p -= rules.step) {
    Vec2 center, direction;
    point_at(from_p, &center, &direction);
    const std::vector<Vec2> slots = gathering_slots(center, direction, rules.rho_df_s, rules.defenders);
    bool fits = true;
    // (c) round the centre and the path's points every `step` up to epsilon before it.
    // No farther than the path goes: a huge epsilon adds nothing past its start.
    std::vector<Vec2> net_centers{center};
    const double reach = std::min(rules.epsilon, total - from_p);
    for (double back = rules.step; back < reach + rules.step; back += rules.step) {
      Vec2 point, unused;
      point_at(std::min(from_p + std::min(back, reach), total), &point, &unused);
      net_centers.push_back(point);
    }
    for (const Rectangle& r : obstacles) {
      for (const Vec2& point : net_centers) fits = fits && rectangle_distance(r, point) >= room;  // (c)
      for (std::size_t k = 0; fits && k < slots.size(); ++k) {
        fits = rectangle_distance(r, slots[k]) >= rules.slot_margin;  // (a)
        if (fits && k + 1 < slots.size()) fits = segment_rectangle_distance(slots[k], slots[k + 1], r) >= rules.string_margin;
      }
      if (!fits) break;
    }
    if (!fits) continue;
    // (b): the attackers' time to the formation against the last defender's, each going
    // straight to the slot the least-total-distance assignment gives it (as the slots
    // are assigned, distance standing in for travel time).
    const double t_attackers = std::max(total - from_p - rules.rho_df_s, 0.0) / rules.v_ma;
    const Eigen::Index n = std::min<Eigen::Index>(defenders.rows(), static_cast<Eigen::Index>(slots.size()));
    Eigen::MatrixXd distance(n, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index k = 0; k < n; ++k) distance(j, k) = (defenders.row(j).transpose() - slots[static_cast<std::size_t>(k)]).norm();
    double t_defenders = 0.0;
    const std::vector<int> slot_of = min_cost_assignment(distance);
    for (Eigen::Index j = 0; j < n; ++j)
      t_defenders = std::max(t_defenders, distance(j, slot_of[static_cast<std::size_t>(j)]) / rules.defender_speed);
    const double lead = t_attackers - t_defenders;
    if (lead < rules.lead) {
      // Short of the asked lead: remembered if the defenders still get there first.
      if (lead >= 0.0 && (!best_short.found || lead > best_short.lead)) best_short = {true, center, direction, from_p, lead};
      continue;
    }
    out.found = true;
    out.center = center;
    out.direction = direction;
    out.from_p = from_p;
    out.lead = lead;
    return out;
  }
  return best_short;
}

GatheringRules gathering_rules(const Scenario& s, const Derived& d) {
  const StringNetParams& p = s.params;
  GatheringRules g;
  g.rho_df_s = d.rho_df_s;
  g.rho_df_g = d.rho_df_g;
  g.rho_sn = d.rho_sn;
  g.b_d = d.b_d;
  g.rho_d = p.defenders.radius;
  g.epsilon = d.epsilon;
  g.v_ma = d.v_ma;
  // The planned routes' top speed: their references ask path_input u_md.
  g.defender_speed = s.params.environment.top_speed(s.strategy.path_input * s.params.defenders.max_accel);
  // The defenders' contour offset from each rectangle (its widest), then R_hat: strings
  // keep that; slots also the routes' clearance, so that a defender there is at ease.
  double widest = 0.0;
  for (const Rectangle& r : s.obstacles) {
    const Vec2 half = Superellipse::around(r, p.defenders.obstacle.clearance).half_extent();
    widest = std::max({widest, half.x() - r.width / 2, half.y() - r.height / 2});
  }
  g.string_margin = widest + p.defenders.obstacle.potential.R_hat;
  g.slot_margin = g.string_margin + s.strategy.path_clearance;
  g.lead = s.strategy.gathering_lead;
  g.step = s.strategy.gathering_step;
  g.defenders = static_cast<int>(s.defender_positions.rows());
  return g;
}

}  // namespace stringnet
