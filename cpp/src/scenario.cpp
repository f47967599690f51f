#include "stringnet/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "stringnet/bounds.hpp"
#include "stringnet/gathering.hpp"
#include "stringnet/herd_route.hpp"
#include "stringnet/metrics.hpp"
#include "stringnet/path.hpp"
#include "stringnet/validate.hpp"
#include "stringnet/world.hpp"

namespace stringnet {
namespace {

std::string indexed(const std::string& key, Eigen::Index i) { return key + "[" + std::to_string(i) + "]"; }

// A planar world in metres: coordinates and sizes beyond the Earth's (1e7 m) are input
// errors; far beyond it distances and their squares overflow into infinities downstream.
constexpr double kWorldExtent = 1e7;  // [m]

void check_coordinate(const std::string& key, double x) {
  check::within(key, x, "the world's extent", kWorldExtent);
}

void check_points(const std::string& key, const Points& p) {
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    check_coordinate(indexed(key, i) + "[0]", p(i, 0));
    check_coordinate(indexed(key, i) + "[1]", p(i, 1));
  }
}

void check_disc(const std::string& key, const Disc& d) {
  check_coordinate(key + ".center[0]", d.center.x());
  check_coordinate(key + ".center[1]", d.center.y());
  check::positive(key + ".radius", d.radius);
  check_coordinate(key + ".radius", d.radius);
}

[[noreturn]] void geometry_error(const std::string& key, const std::string& rule) {
  throw ParameterError(key + ": " + rule);
}

// The attackers' expected path as the defence first plans it: from their initial centre.
std::vector<Vec2> initial_expected_path(const Scenario& s) {
  return expected_path(s, s.attacker_positions.colwise().mean().transpose());
}

}  // namespace

void SimulationParams::validate(std::string_view name) const {
  check::positive(check::join(name, "dt"), dt);
  check::positive(check::join(name, "duration"), duration);
  check::greater_equal(check::join(name, "duration"), duration, check::join(name, "dt"), dt);
  check::less_equal(check::join(name, "duration") + " / dt", duration / dt, "1e9 steps", 1e9);
  if (record_every < 1) throw ParameterError(check::join(name, "record_every") + ": must be at least 1");
  check::positive(check::join(name, "record_budget"), record_budget);
  check::less_equal(check::join(name, "record_budget"), record_budget, "2^40 MiB", 1099511627776.0);
}

void StrategyParams::validate(std::string_view name) const {
  for (const auto& [key, v] : {std::pair{"rho_ac", rho_ac}, {"tracking_bound", tracking_bound}, {"rho_sn", rho_sn},
                               {"rho_sn_max", rho_sn_max}, {"rho_df_s", rho_df_s}, {"rho_df_g", rho_df_g},
                               {"d_ac_max", d_ac_max}, {"epsilon", epsilon}})
    if (v) check::positive(check::join(name, key), *v);
  check::positive(check::join(name, "b_close"), b_close);
  check::positive(check::join(name, "replan_period"), replan_period);
  check::non_negative(check::join(name, "path_clearance"), path_clearance);
  check::positive(check::join(name, "path_input"), path_input);
  check::less_equal(check::join(name, "path_input"), path_input, "1 (all of u_md)", 1.0);
  check::positive(check::join(name, "path_fillet"), path_fillet);
  check::positive(check::join(name, "path_corner_cut"), path_corner_cut);
  check::non_negative(check::join(name, "gathering_lead"), gathering_lead);
  check::positive(check::join(name, "gathering_step"), gathering_step);
  check::positive(check::join(name, "late_margin"), late_margin);
  check::positive(check::join(name, "stall_time"), stall_time);
  check::positive(check::join(name, "stall_distance"), stall_distance);
  check::non_negative(check::join(name, "face_p_share"), face_p_share);
  check::less_equal(check::join(name, "face_p_share"), face_p_share, "1 (all of v_md)", 1.0);
  check::non_negative(check::join(name, "team_hold"), team_hold);
  // Each step is a candidate formation checked against every obstacle: finer than 0.1 m
  // changes nothing but the time it takes (1e-9 m would never finish).
  check::greater_equal(check::join(name, "gathering_step"), gathering_step, "0.1 m", 0.1);
}

void SensingParams::validate(std::string_view name) const {
  check::non_negative(check::join(name, "position_noise"), position_noise);
  check::non_negative(check::join(name, "velocity_noise"), velocity_noise);
}

void Scenario::validate() const {
  simulation.validate("simulation");
  sensing.validate("sensing");
  strategy.validate("strategy");
  safety.validate("safety");
  swarms.validate("swarms");
  params.validate("");
  // The drag term v' = -C_d v is stable under the explicit integrators only for C_d dt
  // within their real stability interval: |1 - z| < 1 for Euler (z < 2); for RK4
  // |1 - z + z^2/2 - z^3/6 + z^4/24| < 1 up to the real root of z^3 - 4 z^2 + 12 z = 24,
  // z = 2.7853. Beyond it a run blows up into a false collision. The exact integrator
  // has no limit.
  // With the quadratic drag the rate is that of its linearisation at the top speed,
  // 2 C_d v = 2 sqrt(C_d u) for the larger input bound u; the exact integrator is the
  // linear model's only.
  const double drag = params.environment.drag;
  if (params.environment.drag_model == DragModel::Linear) {
    if (simulation.integrator == Integrator::Euler)
      check::less("simulation.dt", simulation.dt, "2 / environment.drag (euler's stability limit for the drag)", 2.0 / drag);
    if (simulation.integrator == Integrator::RK4)
      check::less("simulation.dt", simulation.dt, "2.7853 / environment.drag (rk4's stability limit for the drag)",
                  2.785293563405282 / drag);
  } else {
    if (simulation.integrator == Integrator::Exact)
      throw ParameterError("simulation.integrator = exact: only with environment.drag_model = linear (use rk4 or euler)");
    const double rate = 2.0 * std::sqrt(drag * std::max(params.attackers.max_accel, params.defenders.max_accel));
    const std::string why = "/ (2 sqrt(environment.drag max_accel)) (the stability limit for the quadratic drag at the top speed)";
    if (simulation.integrator == Integrator::Euler) check::less("simulation.dt", simulation.dt, "2 " + why, 2.0 / rate);
    if (simulation.integrator == Integrator::RK4)
      check::less("simulation.dt", simulation.dt, "2.7853 " + why, 2.785293563405282 / rate);
  }
  check_disc("protected_area", protected_area);
  check_disc("safe_area", safe_area);
  // [[safe_areas]]: the first is S, the others extra_safe_areas.
  auto extra_key = [](std::size_t k) { return "safe_areas[" + std::to_string(k + 1) + "]"; };
  for (std::size_t k = 0; k < extra_safe_areas.size(); ++k) check_disc(extra_key(k), extra_safe_areas[k]);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const std::string key = "obstacles[" + std::to_string(k) + "]";
    check_coordinate(key + ".center[0]", obstacles[k].center.x());
    check_coordinate(key + ".center[1]", obstacles[k].center.y());
    check::positive(key + ".size[0]", obstacles[k].width);
    check::positive(key + ".size[1]", obstacles[k].height);
    check_coordinate(key + ".size[0]", obstacles[k].width);
    check_coordinate(key + ".size[1]", obstacles[k].height);
  }
  if (attacker_positions.rows() < 1) throw ParameterError("attackers.positions: must list at least one attacker");
  if (defender_positions.rows() < 2) throw ParameterError("defenders.positions: must list at least two defenders");
  if (attacker_velocities.rows() != attacker_positions.rows())
    throw ParameterError("attackers.velocities: must have one row per attacker");
  if (defender_velocities.rows() != defender_positions.rows())
    throw ParameterError("defenders.velocities: must have one row per defender");
  check_points("attackers.positions", attacker_positions);
  check_points("attackers.velocities", attacker_velocities);
  check_points("defenders.positions", defender_positions);
  check_points("defenders.velocities", defender_velocities);
  check::positive("defenders.sensing_radius", sensing_radius);
  check::greater("defenders.sensing_radius", sensing_radius, "protected_area.radius", protected_area.radius);


  // Geometry: P and S clear of the obstacles, agents clear of obstacles and each other.
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const std::string key = "obstacles[" + std::to_string(k) + "]";
    if (rectangle_distance(obstacles[k], protected_area.center) <= protected_area.radius)
      geometry_error(key, "must not overlap the protected area");
    if (rectangle_distance(obstacles[k], safe_area.center) <= safe_area.radius)
      geometry_error(key, "must not overlap the safe area");
    for (std::size_t a = 0; a < extra_safe_areas.size(); ++a)
      if (rectangle_distance(obstacles[k], extra_safe_areas[a].center) <= extra_safe_areas[a].radius)
        geometry_error(key, "must not overlap the safe area " + extra_key(a));
  }
  if ((protected_area.center - safe_area.center).norm() <= protected_area.radius + safe_area.radius)
    geometry_error("safe_area", "must not overlap the protected area");
  for (std::size_t a = 0; a < extra_safe_areas.size(); ++a)
    if ((protected_area.center - extra_safe_areas[a].center).norm() <= protected_area.radius + extra_safe_areas[a].radius)
      geometry_error(extra_key(a), "must not overlap the protected area");
  for (Eigen::Index i = 0; i < attacker_positions.rows(); ++i)
    if ((attacker_positions.row(i).transpose() - protected_area.center).norm() <= protected_area.radius)
      geometry_error(indexed("attackers.positions", i), "must start outside the protected area");

  // Given plan quantities against the paper's inequalities.
  const Derived d = derive(*this);
  auto given = [](const std::optional<double>& v) { return v.has_value(); };
  if (given(strategy.rho_sn) || given(strategy.rho_ac) || given(strategy.tracking_bound))
    check::greater("strategy.rho_sn", d.rho_sn, "rho_ac + b_d", d.rho_ac + d.b_d);
  // A derived rho_sn_max is what the obstacles leave: a net wider than it with b_d to
  // spare is a guarantee given up (given_up), not an input error; both given, they must agree.
  if (given(strategy.rho_sn) && given(strategy.rho_sn_max))
    check::less_equal("strategy.rho_sn", d.rho_sn, "rho_sn_max - b_d", d.rho_sn_max - d.b_d);
  if (given(strategy.rho_ac) && given(strategy.rho_sn_max))
    check::less("strategy.rho_ac", d.rho_ac, "strategy.rho_sn_max", d.rho_sn_max);
  if (given(strategy.rho_df_g) || given(strategy.d_ac_max))
    check::greater("strategy.rho_df_g", d.rho_df_g, "protected_area.radius + d_ac_max", protected_area.radius + d.d_ac_max);
  if (given(strategy.rho_df_s)) {
    const int nd = static_cast<int>(defender_positions.rows());
    check::greater("strategy.rho_df_s", d.rho_df_s * std::sqrt(2 - 2 * std::cos(M_PI / (nd - 1))) ,
                   "defenders.defender.blend.hi (as the semicircle's chord)", params.defenders.defender.blend.hi);
    check::greater("strategy.rho_df_s", d.rho_df_s, "rho_ac + formation.connectivity.blend.hi",
                   d.rho_ac + params.formation.connectivity.blend.hi);
  }
  if (given(strategy.rho_sn_max))
    check::less("strategy.rho_sn_max", d.rho_sn_max, "safe_area.radius", safe_area.radius);
  if (given(strategy.epsilon)) check::positive("strategy.epsilon", d.epsilon);
}

std::vector<Vec2> expected_path(const Scenario& s, const Vec2& from) {
  const ObstacleAvoidance& o = s.params.attackers.obstacle;
  return shortest_path(from, s.protected_area.center, s.obstacles, o.clearance + o.potential.R_hat);
}

namespace {

// Everything that follows from the net's radius: the semicircle, d_ac_max, rho_df^g,
// rho_sn^max (from the gathering center that rho_df^g gives), epsilon.
void size_net(const Scenario& s, Derived& d, double rho_sn) {
  const StringNetParams& p = s.params;
  const int nd = static_cast<int>(s.defender_positions.rows());
  d.rho_sn = rho_sn;
  d.rho_df_s = s.strategy.rho_df_s.value_or(d.rho_sn);
  d.herd_clearance = d.rho_sn + p.defenders.radius + d.rho_bar + p.herding.obstacle.clearance;
  if (s.strategy.d_ac_max) {
    d.d_ac_max = *s.strategy.d_ac_max;
  } else {
    // Largest arc between a role's semicircle angle and its polygon angle.
    double arc = 0.0;
    for (int k = 0; k < nd; ++k) {
      const double from = M_PI * k / std::max(nd - 1, 1);
      const double to = polygon_offset(s.strategy.formation_split, nd) + M_PI * (2.0 * k + 1.0) / nd;
      arc = std::max(arc, std::abs(to - from) * std::max(d.rho_sn, d.rho_df_s) + std::abs(d.rho_sn - d.rho_df_s));
    }
    d.d_ac_max = 2.0 * d.v_ma * arc / d.v_md;
  }
  d.rho_df_g = s.strategy.rho_df_g.value_or(s.protected_area.radius + d.d_ac_max + d.rho_sn + p.defenders.radius +
                                            d.rho_bar + p.herding.protected_area.blend.hi);
  if (s.strategy.rho_sn_max) {
    d.rho_sn_max = *s.strategy.rho_sn_max;
  } else {
    // The widest formation that fits in S and passes along some herding route from the
    // expected gathering center to r_s (herd_route.hpp): the widest disc that gets there,
    // less the net's own margins (rho_d, Theorem 2's rho_bar, the herding clearance).
    const PathPoint entry = last_entry(initial_expected_path(s), s.protected_area.center, d.rho_df_g);
    const double beyond = p.defenders.radius + d.rho_bar + p.herding.obstacle.clearance;
    const double in_s = s.safe_area.radius - p.defenders.radius;
    const double passage = widest_passage(entry.point, s.protected_area, s.safe_area, s.obstacles, in_s + beyond);
    d.rho_sn_max = std::min(in_s, passage - beyond);
    d.rho_sn_max = std::max(d.rho_sn_max, 0.0);
  }
  d.epsilon = s.strategy.epsilon.value_or(d.rho_df_s - p.attackers.defender.potential.R_hat);
}

}  // namespace

int defenders_needed(const Derived& d) {
  if (d.n_d_min > 0) return std::max(3, d.n_d_min);
  return net_defenders(d.rho_sn, d.rho_ac, 0.0);
}

double compact_radius(const StringNetParams& p, Eigen::Index n) {
  const Potential& aa = p.attackers.neighbor.potential;
  return 0.5 * (aa.R_hat + aa.R_tilde) * std::sqrt(double(n));
}

double connectivity_radius(const StringNetParams& p, const Points& positions) {
  const Eigen::Index na = positions.rows();
  const Vec2 acom = positions.colwise().mean().transpose();
  double spread = 0.0;
  for (Eigen::Index i = 0; i < na; ++i) spread = std::max(spread, (positions.row(i).transpose() - acom).norm());
  const double lattice = compact_radius(p, na);
  return std::max(spread, lattice) + p.attackers.neighbor.potential.R_hat;
}

std::vector<Disc> safe_areas(const Scenario& s) {
  std::vector<Disc> out{s.safe_area};
  out.insert(out.end(), s.extra_safe_areas.begin(), s.extra_safe_areas.end());
  return out;
}

Derived derive(const Scenario& s) {
  const StringNetParams& p = s.params;
  Derived d;
  d.v_ma = p.environment.top_speed(p.attackers.max_accel);
  d.v_md = p.environment.top_speed(p.defenders.max_accel);

  d.rho_ac = s.strategy.rho_ac ? *s.strategy.rho_ac : connectivity_radius(p, s.attacker_positions);
  d.b_d_theorem = tracking_error_bound(p.formation.k_sn_position, p.formation.k_sn_velocity,
                                       p.formation.disturbance(p.attackers.max_accel), p.formation.c0)
                      .bound;
  d.b_d_peak = peak_tracking_error(p.formation.k_sn_position, p.formation.k_sn_velocity,
                                   p.formation.disturbance(p.attackers.max_accel));
  d.b_d = s.strategy.tracking_bound.value_or(s.strategy.tracking_rule == TrackingRule::Peak ? d.b_d_peak : d.b_d_theorem);
  d.u_md_h = p.herding.accel(p.attackers.max_accel);
  d.rho_bar = herding_overshoot(d.u_md_h, p.environment);
  size_net(s, d, s.strategy.rho_sn.value_or(d.rho_ac + d.b_d + p.formation.connectivity.blend.hi));
  // A derived net wider than the paper's rho_sn <= rho_sn_max - b_d shrinks to it while
  // that still clears rho_ac + b_d. The smaller net gathers nearer P, from where
  // rho_sn_max is derived again (broken_assumptions says if it no longer holds).
  if (!s.strategy.rho_sn && d.rho_sn > d.rho_sn_max - d.b_d && d.rho_sn_max - d.b_d > d.rho_ac + d.b_d)
    size_net(s, d, d.rho_sn_max - d.b_d);
  // No net in the paper's interval rho_ac + b_d < rho_sn <= rho_sn_max - b_d: the tightest
  // that holds the swarm, rho_ac + b_d + b_close (a defender within b_close of its place
  // counts as there), which leaves the obstacles the most room (given_up says what it costs).
  else if (!s.strategy.rho_sn && d.rho_sn > d.rho_sn_max - d.b_d)
    size_net(s, d, d.rho_ac + d.b_d + s.strategy.b_close);
  d.b_close = s.strategy.b_close;
  d.n_d_min = d.rho_sn_max > d.rho_ac + 2 * d.b_d && d.rho_ac > 0 ? minimum_defenders(d.rho_ac, d.b_d, d.rho_sn_max) : 0;
  return d;
}

std::vector<std::string> broken_assumptions(const Scenario& s, const Derived& d) {
  std::vector<std::string> out;
  const StringNetParams& p = s.params;
  const int nd = static_cast<int>(s.defender_positions.rows());
  auto say = [&](const std::string& w) { out.push_back(w); };
  auto num = [](double x) {
    std::ostringstream o;
    o.precision(4);
    o << x;
    return o.str();
  };
  {
    // The start state, judged as the simulator judges every state.
    const World world = World::build(s, d);
    const SwarmState start{s.attacker_positions, s.attacker_velocities, s.defender_positions, s.defender_velocities};
    NeighborGrid grid;
    const Safety safety = assess(p, world, start, {}, s.strings.model, grid);
    if (safety.collision) say("the start state is a collision: " + safety.reason);
  }
  if (d.n_d_min == 0)
    say("no StringNet fits: rho_sn_max = " + num(d.rho_sn_max) + " m is not above rho_ac + 2 b_d = " +
        num(d.rho_ac + 2 * d.b_d) + " m (StringNet formation section)");
  else if (nd < d.n_d_min)
    say("fewer defenders (" + std::to_string(nd) + ") than N_d^min = " + std::to_string(d.n_d_min) +
        " (StringNet formation section)");
  if (p.defenders.max_accel <= p.attackers.max_accel)
    say("defenders are not faster than the attackers: u_md = " + num(p.defenders.max_accel) + " <= u_ma = " +
        num(p.attackers.max_accel) + " m/s^2");
  if (!(d.rho_sn > d.rho_ac + d.b_d)) say("rho_sn = " + num(d.rho_sn) + " m is not above rho_ac + b_d (StringNet formation section)");
  if (!(d.rho_sn <= d.rho_sn_max - d.b_d))
    say("rho_sn = " + num(d.rho_sn) + " m exceeds rho_sn_max - b_d = " + num(d.rho_sn_max - d.b_d) +
        " m: no herding route carries the net from the expected gathering center to S with b_d to spare "
        "(StringNet formation section)");
  // herded needs the whole net in S: its places within b_d, the bodies' radius beyond.
  const double net_footprint = d.rho_sn + d.b_d + p.defenders.radius;
  if (!(s.safe_area.radius >= net_footprint))
    say("the safe area (radius " + num(s.safe_area.radius) + " m) cannot hold the net with b_d to spare (rho_sn + b_d + rho_d = " +
        num(net_footprint) + " m): Theorem 2 asks rho_s > rho_sn_max >= rho_sn + b_d");
  if (d.b_d < d.b_d_peak)
    say("the tracking bound b_d = " + num(d.b_d) + " m is below the formation's worst-case tracking error " +
        num(d.b_d_peak) + " m (Theorem 1's bound: " + num(d.b_d_theorem) + " m)");
  if (nd >= 2 && !(d.rho_df_s * std::sqrt(2 - 2 * std::cos(M_PI / (nd - 1))) > p.defenders.defender.blend.hi))
    say("adjacent gathering slots are closer than the defenders' blending distance (Assumption 1b)");
  if (!(d.rho_df_s > d.rho_ac + p.formation.connectivity.blend.hi))
    say("the gathering semicircle does not clear the attackers' connectivity region (Assumption 1b)");
  if (s.sensing_radius < d.rho_df_g + d.rho_sn)
    say("the sensing zone (radius " + num(s.sensing_radius) + " m) does not reach beyond the gathering formation (rho_df_g + rho_sn = " +
        num(d.rho_df_g + d.rho_sn) + " m)");
  // Remark 1: the defenders should be in place before the attackers come within rho_df^g + rho_sn of P.
  const std::vector<Vec2> path = initial_expected_path(s);
  const PathPoint entry = last_entry(path, s.protected_area.center, d.rho_df_g);
  // The herding route as the defence will plan it, from the expected gathering center.
  if (s.strategy.herding_route == HerdingRoute::Planned) {
    const HerdRoute route = herd_route(entry.point, s, d);
    if (!route.found)
      say("no herding route from the expected gathering center to S, not even narrower than the net: the virtual "
          "agent will follow the paper's law alone");
    else if (route.share < 1.0)
      say("no herding route for the net from the expected gathering center to S (the obstacles and P grown by the "
          "net's footprint close every way): the widest keeps " + num(100.0 * route.share) +
          " % of that growth, and the net's footprint will meet the obstacles on it");
  }
  if (s.strategy.gathering_route == GatheringRoute::Planned && path.size() > 1) {
    // The formation the defenders will look for at detection (the attackers at the edge of
    // Z_d^s, or where they start if that is inside it).
    std::vector<Vec2> seen = path;
    const PathPoint edge = last_entry(path, s.protected_area.center, s.sensing_radius);
    if (edge.found) {
      seen.clear();
      seen.push_back(edge.point);
      for (const Vec2& v : path)
        if ((v - s.protected_area.center).norm() < s.sensing_radius) seen.push_back(v);
    }
    const GatheringChoice c = choose_gathering(seen, s.obstacles, s.defender_positions, gathering_rules(s, d));
    if (!c.found)
      say("no gathering formation along the attackers' expected path: the defenders gather where the paper's rule "
          "puts them");
    else if (c.degraded)
      say("no gathering formation fits along the attackers' expected path (clear of the obstacles, room to close "
          "the net, the defenders there before the attackers): the defenders gather at the least broken one, " +
          num(c.from_p) + " m from P, where " + c.broken);
    else if (c.lead < s.strategy.gathering_lead)
      say("the gathering formation that fits gives the defenders only " + num(c.lead) + " s of the " +
          num(s.strategy.gathering_lead) + " s lead asked (strategy.gathering_lead)");
  }
  if (entry.found) {
    const double theta = std::atan2(entry.direction.y(), entry.direction.x()) - M_PI / 2;
    double worst = 0.0;
    bool slot_blocked = false;
    for (int k = 0; k < nd; ++k) {
      const Vec2 slot = entry.point + d.rho_df_s * Vec2(std::cos(theta + M_PI * k / (nd - 1)), std::sin(theta + M_PI * k / (nd - 1)));
      double nearest = INFINITY;
      for (Eigen::Index j = 0; j < s.defender_positions.rows(); ++j)
        nearest = std::min(nearest, (s.defender_positions.row(j).transpose() - slot).norm());
      worst = std::max(worst, nearest);
      for (const auto& rect : s.obstacles) {
        const Superellipse c = Superellipse::around(rect, p.defenders.obstacle.clearance);
        if (c.distance(slot) <= c.level + p.defenders.obstacle.level_offsets.hi) slot_blocked = true;
      }
    }
    if (slot_blocked) say("a gathering slot lies within an obstacle's blending zone (Assumption 1a)");
    // Both clocks start at detection, with the attackers at the edge of Z_d^s.
    const double attacker_time = std::max(0.0, s.sensing_radius - d.rho_df_g - d.rho_sn) / d.v_ma;
    const double defender_time = worst / d.v_md;
    if (defender_time > attacker_time)
      say("the defenders may not gather before the attackers come within rho_df_g + rho_sn of P: about " +
          num(defender_time) + " s needed, " + num(attacker_time) + " s available (Remark 1)");
  }
  return out;
}

bool safe_area_holds_net(const Scenario& s, const Derived& d) {
  return s.safe_area.radius >= d.rho_sn + d.b_d + s.params.defenders.radius;
}

std::vector<std::string> given_up(const Scenario& s, const Derived& d) {
  std::vector<std::string> out;
  auto num = [](double x) {
    std::ostringstream o;
    o.precision(4);
    o << x;
    return o.str();
  };
  if (!(d.rho_sn <= d.rho_sn_max - d.b_d)) {
    const bool tightest = !s.strategy.rho_sn && std::abs(d.rho_sn - (d.rho_ac + d.b_d + s.strategy.b_close)) < 1e-9;
    out.push_back(std::string(tightest ? "no rho_sn fits rho_ac + b_d < rho_sn <= rho_sn_max - b_d: the net is the "
                                         "tightest that holds the swarm, rho_ac + b_d + b_close = "
                                       : "the net (rho_sn = ") +
                  num(d.rho_sn) + (tightest ? " m" : " m) is wider than rho_sn_max - b_d = " + num(d.rho_sn_max - d.b_d) + " m") +
                  "; this gives up Theorem 2's clear passage (the net's footprint may meet the narrowest gap on the way "
                  "to S, where the safety filter keeps the defenders off the obstacles and the net gives way)");
  }
  if (!safe_area_holds_net(s, d))
    out.push_back("the safe area (radius " + num(s.safe_area.radius) + " m) cannot hold the net (rho_sn + b_d + rho_d = " +
                  num(d.rho_sn + d.b_d + s.params.defenders.radius) +
                  " m): the run ends contained once every attacker is inside S with the net closed round them; this gives "
                  "up Theorem 2's whole formation inside S");
  return out;
}

}  // namespace stringnet
