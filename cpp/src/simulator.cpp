#include "stringnet/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "stringnet/barrier.hpp"
#include "stringnet/flocking.hpp"
#include "stringnet/integrator.hpp"
#include "stringnet/validate.hpp"

namespace stringnet {

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::Collision: return "collision";
    case Outcome::Escaped: return "escaped";
    case Outcome::Breached: return "breached";
    case Outcome::Herded: return "herded";
    case Outcome::Timeout: return "timeout";
    case Outcome::Contained: return "contained";
    default: return "running";
  }
}

namespace {

Scenario validated(Scenario s) {
  s.validate();
  return s;
}

}  // namespace

Simulator::Simulator(Scenario scenario)
    : scenario_(validated(std::move(scenario))),
      derived_(derive(scenario_)),
      world_(World::build(scenario_, derived_)),
      defense_(scenario_, derived_, world_),
      teams_(scenario_),
      swarm_tracker_(ClusterRule{scenario_.swarms.eps.value_or(scenario_.params.attackers.neighbor_radius),
                                 scenario_.swarms.min_points, scenario_.swarms.velocity_horizon},
                     scenario_.swarms.period, scenario_.swarms.check_period),
      adversary_(scenario_.params.attackers, scenario_.protected_area),
      holds_net_(safe_area_holds_net(scenario_, derived_)) {
  state_.attacker_r = scenario_.attacker_positions;
  state_.attacker_v = scenario_.attacker_velocities;
  state_.defender_r = scenario_.defender_positions;
  state_.defender_v = scenario_.defender_velocities;
  total_steps_ = std::lround(std::ceil(scenario_.simulation.duration / scenario_.simulation.dt - 1e-9));
  const Eigen::Index na = state_.attacker_r.rows(), nd = state_.defender_r.rows();
  u_att_.setZero(na, 2);
  u_def_.setZero(nd, 2);
  // A net has at most N_d strings and places: the step's buffers never grow.
  strings_.reserve(static_cast<std::size_t>(nd));
  barrier_strings_.reserve(static_cast<std::size_t>(nd));
  polygon_.reserve(static_cast<std::size_t>(nd));
  contacts_ = BarrierContacts(na, static_cast<int>(nd));
  summary_.contacts = contacts_.stats;
  for (auto& v : summary_.saturation.defenders) v.assign(static_cast<std::size_t>(nd), 0);
  for (auto& v : summary_.saturation.filtered) v.assign(static_cast<std::size_t>(nd), 0);
  summary_.safety_filter.on = scenario_.safety.filter;
  for (auto& v : summary_.saturation.attackers) v.assign(static_cast<std::size_t>(na), 0);
  summary_.swarms.eps = swarm_tracker_.rule().eps;
  const double holdable = holdable_radius(static_cast<int>(nd), derived_.b_d, derived_.rho_sn_max);
  summary_.swarms.eps_guaranteed = holdable > 0.0 ? guaranteed_eps(holdable, static_cast<int>(na)) : 0.0;
  track_swarms();
  // The start state is judged like any other: a start in collision ends the run at t = 0.
  if (judge_collision({}, "at the start")) return;
  bool started = false;
  defense_.update(0.0, state_, herd_r_, herd_v_, &started);
}

namespace {

void require_finite(const char* what, const Points& m) {
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (int c = 0; c < 2; ++c)
      if (!std::isfinite(m(i, c)))
        throw ParameterError(std::string(what) + "[" + std::to_string(i) + "][" + std::to_string(c) + "]: must be finite");
}

}  // namespace

void Simulator::set_defenders(const Points& r, const Points& v) {
  if (r.rows() != state_.defender_r.rows() || v.rows() != r.rows())
    throw ParameterError("set_defenders: one row per defender");
  require_finite("set_defenders: r", r);
  require_finite("set_defenders: v", v);
  state_.defender_r = r;
  state_.defender_v = v;
  state_set_ = true;
}

void Simulator::set_attackers(const Points& r, const Points& v) {
  if (r.rows() != state_.attacker_r.rows() || v.rows() != r.rows())
    throw ParameterError("set_attackers: one row per attacker");
  require_finite("set_attackers: r", r);
  require_finite("set_attackers: v", v);
  state_.attacker_r = r;
  state_.attacker_v = v;
  state_set_ = true;
}

bool Simulator::judge_collision(const std::vector<StringEdge>& strings, const char* when) {
  const Safety safety = assess(scenario_.params, world_, state_, strings, scenario_.strings.model, grid_);
  ratios_ = safety.ratios;
  summary_.closest_string = std::min(summary_.closest_string, safety.string_distance);
  for (int k = 0; k < kRatioCount; ++k) summary_.max_ratios[k] = std::max(summary_.max_ratios[k], ratios_[k]);
  if (!safety.collision) return false;
  summary_.outcome = Outcome::Collision;
  summary_.reason = safety.reason + (when ? std::string(" ") + when : std::string());
  return true;
}

void Simulator::track_swarms() {
  if (!swarm_tracker_.update(t_, state_.attacker_r, state_.attacker_v)) return;
  RunSummary::SwarmReport& r = summary_.swarms;
  r.largest_count = swarm_tracker_.largest_count();
  r.last_clustered = t_;
  r.events = swarm_tracker_.events();
  r.swarms = swarm_tracker_.swarms();
  r.unclustered = swarm_tracker_.unclustered();
}

void Simulator::strings(std::vector<StringEdge>& out) const {
  if (teams_.active()) teams_.strings(out);
  else defense_.strings(out);
}

void Simulator::resolve_contacts(const SwarmState& before) {
  std::vector<BarrierString>& strings = barrier_strings_;
  strings.clear();
  if (teams_.active()) {
    teams_.barrier_strings(strings);
  } else {
    const std::vector<bool>& edges = defense_.edges();
    const std::vector<int>& roles = defense_.roles();
    const int nd = static_cast<int>(edges.size());
    for (int k = 0; k < nd; ++k)
      if (edges[static_cast<std::size_t>(k)])
        strings.push_back({k, roles[static_cast<std::size_t>(k)], roles[static_cast<std::size_t>((k + 1) % nd)]});
  }
  stop_at_strings(strings, before.defender_r, state_.defender_r, state_.defender_v, before.attacker_r, state_.attacker_r,
                  state_.attacker_v, scenario_.params.attackers.radius, contacts_);
  summary_.contacts = contacts_.stats;
}

bool Simulator::escaped_through(const SwarmState& before, const std::vector<StringEdge>& strings) {
  const Eigen::Index na = state_.attacker_r.rows();
  for (const auto& [a, b] : strings) {
    const Vec2 p0 = before.defender_r.row(a).transpose(), p1 = state_.defender_r.row(a).transpose();
    const Vec2 q0 = before.defender_r.row(b).transpose(), q1 = state_.defender_r.row(b).transpose();
    const double reach = (p1 - p0).norm() + (q1 - q0).norm();
    for (Eigen::Index i = 0; i < na; ++i) {
      const Vec2 a0 = before.attacker_r.row(i).transpose(), a1 = state_.attacker_r.row(i).transpose();
      // Prefilter: a crossing needs the attacker within the step's motion of the string.
      const Vec2 span = q0 - p0;
      const double t = span.squaredNorm() > 0 ? std::clamp((a0 - p0).dot(span) / span.squaredNorm(), 0.0, 1.0) : 0.0;
      if ((a0 - (p0 + t * span)).norm() > reach + (a1 - a0).norm()) continue;
      if (crosses_string(a0, a1, p0, p1, q0, q1)) {
        summary_.outcome = Outcome::Escaped;
        summary_.reason = "attacker " + std::to_string(i) + " crossed the string between defenders " +
                          std::to_string(a) + " and " + std::to_string(b);
        return true;
      }
    }
  }
  return false;
}

// Each team's attackers inside its own closed net: an attacker in another team's net is
// out of its own (the referee's invariant holds net by net).
bool Simulator::outside_team_nets() {
  for (const MultiDefense::Member& m : teams_.members()) {
    if (!m.defense->net_closed()) continue;
    std::vector<Vec2>& polygon = team_polygon_;
    polygon.clear();
    for (int j : m.roles) polygon.push_back(state_.defender_r.row(j).transpose());
    for (int i : m.attackers) {
      if (inside_polygon(polygon, state_.attacker_r.row(i).transpose())) continue;
      summary_.outcome = Outcome::Escaped;
      summary_.reason = "attacker " + std::to_string(i) + " is outside team " + std::to_string(m.id) + "'s closed net";
      return true;
    }
  }
  return false;
}

bool Simulator::in_safe_area(const Vec2& r, double body) const {
  if ((r - world_.safe_area.center).norm() + body <= world_.safe_area.radius) return true;
  for (const Disc& S : scenario_.extra_safe_areas)
    if ((r - S.center).norm() + body <= S.radius) return true;
  return false;
}

bool Simulator::outside_net() {
  if (teams_.active()) return outside_team_nets();
  if (!defense_.net_closed()) return false;
  const bool just_closed = !net_was_closed_;
  net_was_closed_ = true;
  std::vector<Vec2>& polygon = polygon_;
  polygon.clear();
  for (int j : defense_.roles()) polygon.push_back(state_.defender_r.row(j).transpose());
  for (Eigen::Index i = 0; i < state_.attacker_r.rows(); ++i) {
    if (inside_polygon(polygon, state_.attacker_r.row(i).transpose())) continue;
    summary_.outcome = Outcome::Escaped;
    summary_.reason = "attacker " + std::to_string(i) +
                      (just_closed ? " was outside the net when it closed"
                                   : " is outside the closed net");
    return true;
  }
  return false;
}

void Simulator::judge(const SwarmState& before, const std::vector<StringEdge>& strings) {
  // The margin first: a step that ends the run otherwise still counts.
  const Eigen::Index na = state_.attacker_r.rows(), nd = state_.defender_r.rows();
  Eigen::Index breacher = -1;
  for (Eigen::Index i = 0; i < na; ++i) {
    const double d = (state_.attacker_r.row(i).transpose() - world_.protected_area.center).norm() - world_.protected_area.radius;
    if (d < summary_.protected_margin.distance) summary_.protected_margin = {d, static_cast<int>(i), t_};
    if (d <= 0.0 && breacher < 0) breacher = i;
  }
  if (judge_collision(strings, nullptr)) return;
  if (scenario_.strings.model == StringModel::Sensed && escaped_through(before, strings)) return;
  if (outside_net()) return;
  if (breacher >= 0) {
    summary_.outcome = Outcome::Breached;
    summary_.reason = "attacker " + std::to_string(breacher) + " entered the protected area";
    return;
  }
  // Wholly inside a safe area: the centre within its radius minus the body's.
  auto count_inside = [&](const Points& r, double body) {
    int inside = 0;
    for (Eigen::Index i = 0; i < r.rows(); ++i) inside += in_safe_area(r.row(i).transpose(), body);
    return inside;
  };
  summary_.attackers_in_safe_area = count_inside(state_.attacker_r, scenario_.params.attackers.radius);
  summary_.defenders_in_safe_area = count_inside(state_.defender_r, scenario_.params.defenders.radius);
  bool closed = defense_.net_closed(), holds = holds_net_;
  if (teams_.active()) {
    // Every attacker is some team's (none left untaken) and every team's net is closed;
    // each team's own safe area holds its own net (or its goal is contained).
    closed = teams_.untaken().empty();
    holds = true;
    for (const MultiDefense::Member& m : teams_.members()) closed = closed && m.defense->net_closed(), holds = holds && m.holds_net;
  }
  const char* nets = teams_.active() ? "every team's net is closed" : "the net is closed";
  if (summary_.attackers_in_safe_area == na && summary_.defenders_in_safe_area == nd && closed) {
    summary_.outcome = Outcome::Herded;
    summary_.reason = std::string(nets) + " and every attacker and defender is inside " + (teams_.active() ? "a" : "the") + " safe area";
  } else if (!holds && summary_.attackers_in_safe_area == na && closed) {
    summary_.outcome = Outcome::Contained;
    summary_.reason = teams_.active() ? "every team's net is closed and every attacker is inside a safe area, which cannot hold its team's net"
                                      : "the net is closed and every attacker is inside the safe area, which cannot hold the net";
  }
}

void Simulator::count_saturation() {
  // Inputs within a part in 1e9 of their bound count as at it (saturate() scales to it exactly).
  constexpr double kAtBound = 1.0 - 1e-9;
  const auto phase = static_cast<std::size_t>(this->phase());
  SaturationCounts& c = summary_.saturation;
  ++c.steps[phase];
  const double u_md = scenario_.params.defenders.max_accel * kAtBound, u_ma = scenario_.params.attackers.max_accel * kAtBound;
  for (Eigen::Index j = 0; j < u_def_.rows(); ++j) c.defenders[phase][static_cast<std::size_t>(j)] += u_def_.row(j).norm() >= u_md;
  for (Eigen::Index i = 0; i < u_att_.rows(); ++i) c.attackers[phase][static_cast<std::size_t>(i)] += u_att_.row(i).norm() >= u_ma;
  if (!scenario_.safety.filter) return;
  FilterReport& f = summary_.safety_filter;
  for (std::size_t j = 0; j < filtered_.changed.size(); ++j) {
    c.filtered[phase][j] += filtered_.changed[j];
    f.infeasible += filtered_.infeasible[j];
  }
  if (!filtered_.given_up.empty() && !f.first_time) f.first_time = t_, f.first = filtered_.given_up;
}

bool Simulator::step() {
  if (summary_.outcome != Outcome::Running) return false;
  const StringNetParams& p = scenario_.params;
  const double dt = scenario_.simulation.dt;
  const EnvironmentParams& env = p.environment;
  this->strings(strings_);
  const std::vector<StringEdge>& strings = strings_;
  // A state set from outside (measured telemetry) is judged before any potential sees it.
  if (state_set_) {
    state_set_ = false;
    if (judge_collision(strings, "in the state set from outside")) {
      summary_.t_final = t_;
      return false;
    }
  }
  SplitGroups split;
  if (adversary_.split()) split = {&adversary_.groups(), &adversary_.aims()};
  stringnet::attacker_controls(p.attackers, env, world_, state_, strings, grid_, u_att_, split);
  if (teams_.active())
    teams_.controls(state_, u_def_, &filtered_);
  else
    defense_.controls(state_, herd_r_, herd_v_, u_def_, u_herd_, &filtered_);
  count_saturation();

  before_ = state_;  // same sizes after the first step: no allocation
  const SwarmState& before = before_;
  const Integrator method = scenario_.simulation.integrator;
  integrate(method, env, dt, state_.attacker_r, state_.attacker_v, u_att_);
  integrate(method, env, dt, state_.defender_r, state_.defender_v, u_def_);
  if (teams_.active())
    teams_.integrate_herds(method, env, dt);
  else if (defense_.phase() == Phase::Herding)
    integrate(method, env, dt, herd_r_, herd_v_, u_herd_);
  if (scenario_.strings.model == StringModel::Barrier) resolve_contacts(before);
  ++step_index_;
  t_ = step_index_ * dt;

  judge(before, strings);
  track_swarms();
  if (summary_.outcome == Outcome::Running) {
    teams_.regroup(t_, state_, swarm_tracker_, defense_);
    if (teams_.active()) {
      teams_.update(t_, state_);
    } else {
      bool herd_started = false;
      defense_.update(t_, state_, herd_r_, herd_v_, &herd_started);
      if (herd_started) {
        herd_r_ = defense_.formation_center();
        herd_v_ = defense_.formation_velocity();
      }
    }
    this->strings(strings_);  // after the update (the step's own list is judged and done with)
    if (adversary_.update(t_, state_, strings_, defense_.times().detected.has_value())) {
      summary_.attackers_split = t_;
      summary_.attacker_groups = static_cast<int>(adversary_.aims().size());
    }
    if (step_index_ >= total_steps_) {
      summary_.outcome = Outcome::Timeout;
      summary_.reason = "the duration ran out";
    }
  }
  if (summary_.outcome == Outcome::Herded || summary_.outcome == Outcome::Contained)
    summary_.phase_times = phase_times(), summary_.phase_times.herded = t_;
  return summary_.outcome == Outcome::Running;
}

namespace {

void reserve(Recording& rec, long steps) {
  const auto n = static_cast<std::size_t>(steps);
  const auto na = 2 * static_cast<std::size_t>(rec.n_attackers), nd = 2 * static_cast<std::size_t>(rec.n_defenders);
  rec.time.reserve(n);
  for (auto* v : {&rec.attacker_r, &rec.attacker_v, &rec.attacker_u}) v->reserve(n * na);
  for (auto* v : {&rec.defender_r, &rec.defender_v, &rec.defender_u}) v->reserve(n * nd);
  rec.acom.reserve(2 * n);
  rec.herd.reserve(2 * n);
  rec.ratios.reserve(n * kRatioCount);
  rec.phase.reserve(n);
  rec.strings.reserve(n * nd / 2);
  rec.links.reserve(n * nd / 2);
  rec.team.reserve(n * nd / 2);
}

}  // namespace

void Simulator::record_into(Recording& rec) const {
  auto push_points = [](std::vector<double>& out, const Points& m) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) out.push_back(m(i, 0)), out.push_back(m(i, 1));
  };
  rec.time.push_back(t_);
  push_points(rec.attacker_r, state_.attacker_r);
  push_points(rec.attacker_v, state_.attacker_v);
  push_points(rec.attacker_u, u_att_);
  push_points(rec.defender_r, state_.defender_r);
  push_points(rec.defender_v, state_.defender_v);
  push_points(rec.defender_u, u_def_);
  rec.acom.push_back(defense_.acom().x()), rec.acom.push_back(defense_.acom().y());
  rec.herd.push_back(herd_r_.x()), rec.herd.push_back(herd_r_.y());
  for (double r : ratios_) rec.ratios.push_back(r);
  rec.phase.push_back(static_cast<std::uint8_t>(phase()));
  for (bool e : defense_.edges()) rec.strings.push_back(e && !teams_.active() ? 1 : 0);
  const std::size_t row = rec.links.size(), nd = static_cast<std::size_t>(rec.n_defenders);
  rec.links.resize(row + nd, -1);
  rec.team.resize(row + nd, teams_.active() ? -1 : 0);
  for (const auto& [a, b] : strings()) rec.links[row + static_cast<std::size_t>(a)] = static_cast<std::int16_t>(b);
  for (const MultiDefense::Member& m : teams_.members())
    for (int j : m.defenders) rec.team[row + static_cast<std::size_t>(j)] = static_cast<std::int16_t>(m.id);
}

namespace {

// Rows of a flattened [step][...] array: keep rows 0, 2, 4, ...
template <class T>
void keep_even_rows(std::vector<T>& v, std::size_t width, std::size_t rows) {
  const std::size_t kept = (rows + 1) / 2;
  for (std::size_t r = 1; r < kept; ++r)
    std::copy_n(v.begin() + static_cast<std::ptrdiff_t>(2 * r * width), width, v.begin() + static_cast<std::ptrdiff_t>(r * width));
  v.resize(kept * width);
}

}  // namespace

void Recording::keep_every_other() {
  const std::size_t rows = steps();
  const std::size_t na = 2 * static_cast<std::size_t>(n_attackers), nd = 2 * static_cast<std::size_t>(n_defenders);
  keep_even_rows(time, 1, rows);
  for (auto* v : {&attacker_r, &attacker_v, &attacker_u}) keep_even_rows(*v, na, rows);
  for (auto* v : {&defender_r, &defender_v, &defender_u}) keep_even_rows(*v, nd, rows);
  keep_even_rows(acom, 2, rows);
  keep_even_rows(herd, 2, rows);
  keep_even_rows(ratios, kRatioCount, rows);
  keep_even_rows(phase, 1, rows);
  keep_even_rows(strings, nd / 2, rows);
  keep_even_rows(links, nd / 2, rows);
  keep_even_rows(team, nd / 2, rows);
  every *= 2;
}

std::size_t recording_step_bytes(int n_attackers, int n_defenders) {
  const auto na = static_cast<std::size_t>(n_attackers), nd = static_cast<std::size_t>(n_defenders);
  // time, 3 x [agent][xy] per side, acom and herd [xy], the ratios; phase and strings
  // bytes; links and teams
  return sizeof(double) * (1 + 6 * (na + nd) + 4 + kRatioCount) + 1 + nd + 2 * sizeof(std::int16_t) * nd;
}

RecordingPlan plan_recording(const Scenario& s) {
  RecordingPlan plan;
  const double step_bytes = static_cast<double>(recording_step_bytes(static_cast<int>(s.attacker_positions.rows()),
                                                                     static_cast<int>(s.defender_positions.rows())));
  const double budget = s.simulation.record_budget * 1048576.0;
  const long total = std::lround(std::ceil(s.simulation.duration / s.simulation.dt - 1e-9));
  plan.every = s.simulation.record_every;
  plan.planned = total / plan.every + 1 + (total % plan.every != 0);  // the first and the last step too
  plan.capacity = static_cast<long>(std::min(budget / step_bytes, 4e18));
  plan.bytes = static_cast<double>(plan.planned) * step_bytes;
  auto mib = [](double bytes) { return std::to_string(static_cast<long long>(std::ceil(bytes / 1048576.0))); };
  // Halving keeps the first step and needs a free row for the last: three rows at least.
  if (plan.capacity < std::min(plan.planned, 3L))
    throw ParameterError("simulation.record_budget = " + mib(budget) + " MiB: cannot hold the first and last steps (" +
                         mib(std::min(plan.planned, 3L) * step_bytes) + " MiB)");
  if (!plan.fits() && s.simulation.record_overflow == RecordOverflow::Refuse)
    throw ParameterError("simulation.record_budget = " + mib(budget) + " MiB: the recording of " +
                         std::to_string(plan.planned) + " steps needs " + mib(plan.bytes) +
                         " MiB (record_overflow = refuse; raise record_every or the budget, or decimate)");
  return plan;
}

RunSummary Simulator::run(Recording* rec) {
  const auto start = std::chrono::steady_clock::now();
  long capacity = 0;
  if (rec) {
    const RecordingPlan plan = plan_recording(scenario_);
    capacity = plan.capacity;
    *rec = Recording{};
    rec->n_attackers = static_cast<int>(state_.attacker_r.rows());
    rec->n_defenders = static_cast<int>(state_.defender_r.rows());
    rec->every = plan.every;
    reserve(*rec, std::min(plan.planned, plan.capacity));
    record_into(*rec);  // t = 0: controls not yet computed (zeros)
  }
  long recorded = 0;
  while (step()) {
    if (!rec || step_index_ % rec->every != 0) continue;
    // Keep a row free for the final step; halve when this one would take it.
    if (static_cast<long>(rec->steps()) + 1 >= capacity) rec->keep_every_other(), ++summary_.recording.decimations;
    if (step_index_ % rec->every == 0) record_into(*rec), recorded = step_index_;
  }
  if (rec && recorded != step_index_) record_into(*rec);  // the final step, always
  if (rec) summary_.recording.every = rec->every, summary_.recording.steps = static_cast<long>(rec->steps());
  summary_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary_.t_final = t_;
  summary_.steps = step_index_;
  if (summary_.outcome != Outcome::Herded && summary_.outcome != Outcome::Contained) summary_.phase_times = phase_times();
  plan_into(summary_);
  return summary_;
}

void Simulator::plan_into(RunSummary& out) const {
  out.roles = defense_.roles();
  out.gathering_center = defense_.gathering_center();
  out.gathering = defense_.gathering_choice();
  out.path_heading = defense_.path_heading();
  out.expected_path = defense_.expected_path();
  out.defender_routes = defense_.first_routes();
  out.tracking_errors = defense_.tracking_errors();
  out.replans = defense_.events();
  const std::optional<PathReference>& herd = defense_.herd_reference();
  out.herding_route.planned = defense_.phase() == Phase::Herding && scenario_.strategy.herding_route == HerdingRoute::Planned;
  out.herding_route.found = herd.has_value();
  out.herding_route.length = herd ? herd->length() : 0.0;
  out.herding_route.duration = herd ? herd->duration() : 0.0;
  out.herding_route.share = herd ? defense_.herd_share() : 1.0;
  out.herding_route.path = defense_.herd_route_sampled();
  // The teams' changes (and the splits too few defenders could answer) and each team's
  // own re-plans (its supervisor's), in time order.
  for (const PlanEvent& e : teams_.events()) out.replans.push_back(e);
  for (const MultiDefense::Member& m : teams_.members())
    for (const PlanEvent& e : m.defense->events())
      out.replans.push_back({e.t, "team " + std::to_string(m.id) + ": " + e.why, e.what});
  std::stable_sort(out.replans.begin(), out.replans.end(), [](const PlanEvent& a, const PlanEvent& b) { return a.t < b.t; });
  if (!teams_.active()) return;
  out.teams = teams_.reports();
  out.untaken = teams_.untaken();
}

PhaseTimes Simulator::phase_times() const {
  if (!teams_.active()) return defense_.times();
  // Detection is the one net's; every later phase when the last team reached it.
  PhaseTimes out;
  out.detected = defense_.times().detected;
  auto last = [&](std::optional<double> PhaseTimes::*when) {
    std::optional<double> latest;
    for (const MultiDefense::Member& m : teams_.members()) {
      const std::optional<double> at = m.defense->times().*when;
      if (!at) return std::optional<double>();
      latest = std::max(latest.value_or(at.value()), at.value());
    }
    return latest;
  };
  out.in_place = last(&PhaseTimes::in_place);
  out.gathered = last(&PhaseTimes::gathered);
  out.net_closed = last(&PhaseTimes::net_closed);
  return out;
}

}  // namespace stringnet
