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
  GatheringChoice least_broken;
  double best_score = -INFINITY;
  const double from = std::min(total - rules.rho_df_s, rules.farthest);
  const double inward_to = std::min(rules.rho_df_g, std::max(rules.nearest, 0.0));
  for (double from_p = from; from_p >= inward_to; from_p -= rules.step) {
    Vec2 center, direction;
    point_at(from_p, &center, &direction);
    const std::vector<Vec2> slots = gathering_slots(center, direction, rules.rho_df_s, rules.defenders);
    // (c) round the centre and the path's points every `step` up to epsilon before it.
    // No farther than the path goes: a huge epsilon adds nothing past its start.
    std::vector<Vec2> net_centers{center};
    const double reach = std::min(rules.epsilon, total - from_p);
    for (double back = rules.step; back < reach + rules.step; back += rules.step) {
      Vec2 point, unused;
      point_at(std::min(from_p + std::min(back, reach), total), &point, &unused);
      net_centers.push_back(point);
    }
    // Each condition's slack in metres (>= 0: met).
    double slot_slack = INFINITY, room_slack = INFINITY;
    for (const Rectangle& r : obstacles) {
      for (const Vec2& point : net_centers) room_slack = std::min(room_slack, rectangle_distance(r, point) - room);
      for (std::size_t k = 0; k < slots.size(); ++k) {
        slot_slack = std::min(slot_slack, rectangle_distance(r, slots[k]) - rules.slot_margin);
        if (k + 1 < slots.size())
          slot_slack = std::min(slot_slack, segment_rectangle_distance(slots[k], slots[k + 1], r) - rules.string_margin);
      }
    }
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
    const bool fits = slot_slack >= 0.0 && room_slack >= 0.0 && from_p >= rules.rho_df_g;
    if (fits && lead >= rules.lead) return {true, false, center, direction, from_p, lead, ""};
    // Short of the asked lead: remembered if the defenders still get there first.
    if (fits && lead >= 0.0 && (!best_short.found || lead > best_short.lead))
      best_short = {true, false, center, direction, from_p, lead, ""};
    if (best_short.found) continue;
    // The lead in metres: how far the swarm still is when the defenders are in place.
    const double lead_slack = (lead - rules.lead) * rules.v_ma;
    const double score = std::min({slot_slack, room_slack, lead_slack, from_p - rules.rho_df_g});
    if (score > best_score) {
      best_score = score;
      std::string broken;
      auto add = [&](bool bad, const char* what) {
        if (bad) broken += (broken.empty() ? "" : ", ") + std::string(what);
      };
      add(slot_slack < 0.0, "slots or strings within their margin of an obstacle (a)");
      add(lead < rules.lead, lead < 0.0 ? "the attackers there before the defenders (b)" : "less lead than asked (b)");
      add(room_slack < 0.0, "no room to close the net round it (c)");
      add(from_p < rules.rho_df_g, "nearer P than rho_df^g");
      least_broken = {true, true, center, direction, from_p, lead, broken};
    }
  }
  return best_short.found ? best_short : least_broken;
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
  // A degraded semicircle may come no nearer P than where it would reach P's body.
  g.nearest = s.protected_area.radius + d.rho_df_s + p.defenders.radius + p.defenders.defender.potential.R_hat;
  g.step = s.strategy.gathering_step;
  g.defenders = static_cast<int>(s.defender_positions.rows());
  return g;
}

}  // namespace stringnet
