#include "stringnet/defense.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "stringnet/assignment.hpp"
#include "stringnet/path.hpp"
#include "stringnet/vector_ops.hpp"
#include "stringnet/virtual_agent.hpp"

namespace stringnet {
namespace {

Vec2 unit(double theta) { return {std::cos(theta), std::sin(theta)}; }

// A route's end near an obstacle: the obstacle grows to this share of the end's distance,
// and the corner arcs then cut at least kLeastCut [m] (tiny arcs: slow corners).
constexpr double kEndShare = 0.999;
constexpr double kLeastCut = 0.01;

// Finite-time tracker of eq. (def_control1) without u_col: tracks (xi, eta, eta').
Vec2 finite_time(const FiniteTimeParams& p, const EnvironmentParams& env, const Vec2& r, const Vec2& v, const Vec2& xi,
                 const Vec2& eta, const Vec2& eta_dot) {
  return env.accel(v) - p.k_ft_velocity * sig(v - eta, p.alpha_velocity) -
         p.k_ft_position * sig(r - xi, p.alpha_position()) + eta_dot;
}

}  // namespace

Defense::Defense(const Scenario& s, const Derived& d, const World& w)
    : scenario_(s), derived_(d), world_(w), nd_(static_cast<int>(s.defender_positions.rows())), noise_(s.sensing.seed) {
  edges_.assign(static_cast<std::size_t>(nd_), false);
  roles_.resize(static_cast<std::size_t>(nd_));
  for (int k = 0; k < nd_; ++k) roles_[static_cast<std::size_t>(k)] = k;
  // Routes keep the slots' margin (the defenders' widest contour offset, R_hat and the
  // clearance) from every obstacle, plus what a corner arc may cut.
  const StrategyParams& st = s.strategy;
  gathering_rules_ = gathering_rules(s, d);
  route_margin_ = gathering_rules_.slot_margin + st.path_corner_cut;
  route_profile_.input = st.path_input * s.params.defenders.max_accel;
  route_profile_.drag = s.params.environment.drag;
  route_profile_.drag_model = s.params.environment.drag_model;
  route_profile_.fillet_radius = st.path_fillet;
  route_profile_.corner_cut = st.path_corner_cut;
  // The closed net's places: outside the defenders' safety zones (their contour offset
  // and R_hat: a place within it cannot be reached); its strings clear of
  // P's body by a defender and b_close; the attackers b_close inside it. Shifts up to a
  // whole radius, every 5 m, six turns over a side.
  net_rules_.rho_sn = d.rho_sn;
  net_rules_.defenders = nd_;
  net_rules_.place_margin = gathering_rules_.string_margin;
  net_rules_.p_clearance = s.protected_area.radius + s.params.defenders.radius + d.b_close;
  net_rules_.attacker_margin = d.b_close;
  net_rules_.search_radius = d.rho_sn;
  net_rules_.step = 5.0;
  net_rules_.turns = 6;
}

PathReference Defense::route(const Vec2& from, const Vec2& velocity, int role, double t) const {
  // Around the obstacles, grown by the route margin, and around the other roles' slots by
  // the defenders' blending distance: once a defender is in place, the others' routes
  // must not run through it (nor wait to, as start offsets would).
  // An end closer to an obstacle than the margin shrinks that obstacle's growth to it
  // (the planner would drop a grown obstacle that holds an end, and cut close by it).
  const Vec2 slot = place(role, Vec2::Zero());
  PathProfile profile = route_profile_;
  std::vector<Rectangle> keep_out;
  for (const Rectangle& r : world_.obstacles) {
    const double m = std::min(route_margin_, kEndShare * std::min(box_distance(r, from), box_distance(r, slot)));
    keep_out.push_back({r.center, r.width + 2 * m, r.height + 2 * m});
    // What a corner arc may cut is what the margin has beyond its safe part.
    profile.corner_cut = std::clamp(m - gathering_rules_.slot_margin, kLeastCut, profile.corner_cut);
  }
  const double keep = scenario_.params.defenders.defender.blend.hi;
  for (int k = 0; k < nd_; ++k)
    if (k != role) keep_out.push_back({place(k, Vec2::Zero()), 2 * keep, 2 * keep});
  const std::vector<Vec2> path = shortest_path(from, slot, keep_out, 0.0);
  const Vec2 first = path.size() > 1 ? Vec2(path[1] - path[0]) : Vec2::Zero();
  const double along = first.norm() > 0.0 ? velocity.dot(first.normalized()) : 0.0;
  return PathReference(path, profile, t, std::max(along, 0.0));
}

void Defense::plan_routes(const SwarmState& s, double t) {
  routes_.clear();
  if (scenario_.strategy.gathering_route != GatheringRoute::Planned) return;
  for (int k = 0; k < nd_; ++k) {
    const int j = roles_[static_cast<std::size_t>(k)];
    routes_.push_back(route(s.defender_r.row(j).transpose(), s.defender_v.row(j).transpose(), k, t));
  }
  // De-confliction by start offsets: the longest route goes first; each next one waits
  // (starting from rest), in steps of kDelayStep, until its reference keeps the defenders'
  // blending distance from every reference already fixed (the shortest paths of several defenders share
  // the same obstacle corners, and the defenders' own potential is weak: mu = 0.5).
  constexpr double kDelayStep = 2.0, kMaxDelay = 60.0, kSampleStep = 0.25;  // [s]: two defenders close 5 m in it
  const double keep = scenario_.params.defenders.defender.blend.hi;
  // Routes whose boxes stay apart by `keep` cannot meet: most pairs need no sampling.
  // (Sampled every s of arc length, a route lies within s / 2 of its samples: each box
  // is grown by that.)
  std::vector<Eigen::AlignedBox2d> boxes;
  for (const PathReference& r : routes_) {
    Eigen::AlignedBox2d box;
    for (const Vec2& p : r.sampled(keep / 2)) box.extend(p);
    const double grow = r.sample_spacing(keep / 2) / 2;
    box.extend(box.min() - Vec2(grow, grow)).extend(box.max() + Vec2(grow, grow));
    boxes.push_back(box);
  }
  std::vector<int> order(static_cast<std::size_t>(nd_));
  for (int k = 0; k < nd_; ++k) order[static_cast<std::size_t>(k)] = k;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return routes_[static_cast<std::size_t>(a)].duration() > routes_[static_cast<std::size_t>(b)].duration();
  });
  std::vector<int> fixed;
  for (int k : order) {
    PathReference& mine = routes_[static_cast<std::size_t>(k)];
    const PathReference original = mine;
    bool cleared = false;
    for (double delay = 0.0; delay <= kMaxDelay && !cleared; delay += kDelayStep) {
      mine = original.delayed(delay);
      const double end = mine.start_time() + mine.duration();
      bool clear = true;
      for (int other : fixed) {
        if (boxes[static_cast<std::size_t>(k)].exteriorDistance(boxes[static_cast<std::size_t>(other)]) > keep) continue;
        // Until both have arrived: one in place must not be passed too close either
        // (on routes of hours, coarser than kSampleStep: a bounded count of samples).
        const PathReference& theirs = routes_[static_cast<std::size_t>(other)];
        const double until = std::max(end, theirs.start_time() + theirs.duration());
        const double step = std::max(kSampleStep, (until - t) / PathReference::kMaxSamples);
        for (double tau = t; tau <= until && clear; tau += step)
          clear = (mine.at(tau).position - routes_[static_cast<std::size_t>(other)].at(tau).position).norm() >= keep;
        if (!clear) break;
      }
      cleared = clear;
    }
    // No delay clears it: start at once and leave the parting to the potentials (waiting
    // a minute would only lose the gathering).
    if (!cleared) mine = original;
    fixed.push_back(k);
  }
}

void Defense::plan_closing(const SwarmState& s, double t) {
  closing_.clear();
  if (scenario_.strategy.formation_route != FormationRoute::Arcs) return;
  // Each role turns the way its semicircle angle goes to its polygon angle (the paper's
  // split: every role the same way, pi / N_d .. pi - pi / N_d; both ends: D_1 and D_N a
  // quarter turn each, opposite ways), the measured difference read within half a turn
  // of that; the turns grow with the role, so neighbours never swap places.
  constexpr double kArcStep = 5.0 * M_PI / 180.0;  // polyline vertices along the arc [rad]
  PathProfile profile;
  profile.drag = scenario_.params.environment.drag;
  profile.drag_model = scenario_.params.environment.drag_model;
  profile.input = 0.5 * scenario_.params.defenders.max_accel;  // top relative speed v_md / 2
  profile.fillet_radius = derived_.rho_sn;
  profile.corner_cut = 0.1;  // [m]: the vertices are on the arc already
  for (int k = 0; k < nd_; ++k) {
    const Vec2 from = s.defender_r.row(roles_[static_cast<std::size_t>(k)]).transpose() - formation_center();
    const double a0 = std::atan2(from.y(), from.x()), r0 = from.norm();
    const double nominal = angle(k) - (theta_ac_ - M_PI / 2 + M_PI * k / (nd_ - 1));
    const double turn = nominal + std::remainder(angle(k) - a0 - nominal, 2.0 * M_PI);
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(turn) / kArcStep)));
    std::vector<Vec2> arc;
    for (int i = 0; i <= n; ++i) {
      const double f = static_cast<double>(i) / n;
      arc.push_back((r0 + f * (derived_.rho_sn - r0)) * unit(a0 + f * turn));
    }
    closing_.emplace_back(arc, profile, t, 0.0);
  }
}

void Defense::plan_herding(double t, const Vec2& from, const Vec2& velocity) {
  herd_reference_.reset();
  herd_share_ = 1.0;
  if (scenario_.strategy.herding_route != HerdingRoute::Planned) return;
  const HerdRoute plan = stringnet::herd_route(from, scenario_, derived_);
  if (!plan.found) return;  // the paper's law alone (the summary's herding_route: found = false)
  herd_share_ = plan.share;
  const StrategyParams& st = scenario_.strategy;
  const HerdingParams& h = scenario_.params.herding;
  PathProfile profile;
  profile.input = h.route_input * derived_.u_md_h;
  profile.drag = scenario_.params.environment.drag;
  profile.drag_model = scenario_.params.environment.drag_model;
  profile.fillet_radius = st.path_fillet;
  profile.corner_cut = st.path_corner_cut;
  profile.braking = h.route_braking;
  const Vec2 first = plan.path.size() > 1 ? Vec2(plan.path[1] - plan.path[0]) : Vec2::Zero();
  const double along = first.norm() > 0.0 ? velocity.dot(first.normalized()) : 0.0;
  herd_reference_ = PathReference(plan.path, profile, t, std::clamp(along, 0.0, profile.environment().top_speed(profile.input)));
}

std::vector<Vec2> Defense::herd_route_sampled() const {
  constexpr double kDrawSpacing = 5.0;  // [m]
  return herd_reference_ ? herd_reference_->sampled(kDrawSpacing) : std::vector<Vec2>{};
}

std::vector<std::vector<Vec2>> Defense::planned_routes() const {
  constexpr double kDrawSpacing = 5.0;  // [m]
  std::vector<std::vector<Vec2>> out;
  for (const PathReference& r : routes_) out.push_back(r.sampled(kDrawSpacing));
  return out;
}

double Defense::gaussian() {
  // 53-bit uniforms in (0, 1]; std::normal_distribution's draws differ between libraries.
  const double u1 = (static_cast<double>(noise_() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(noise_() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

void Defense::sense(const SwarmState& s) {
  const SensingParams& noise = scenario_.sensing;
  const bool noisy = noise.position_noise > 0.0 || noise.velocity_noise > 0.0;
  sensed_r_.clear();
  Vec2 sum_r = Vec2::Zero(), sum_v = Vec2::Zero();
  // Its own swarm only: a team's state lists its scenario's attackers first
  // (multi_defense.hpp); the rows after them are other swarms, hazards only.
  const Eigen::Index own = std::min(s.attacker_r.rows(), scenario_.attacker_positions.rows());
  for (Eigen::Index i = 0; i < own; ++i) {
    Vec2 r = s.attacker_r.row(i).transpose(), v = s.attacker_v.row(i).transpose();
    if ((r - world_.protected_area.center).norm() > scenario_.sensing_radius) continue;
    if (noisy) {
      r += noise.position_noise * Vec2(gaussian(), gaussian());
      v += noise.velocity_noise * Vec2(gaussian(), gaussian());
    }
    sensed_r_.push_back(r);
    sum_r += r;
    sum_v += v;
  }
  if (sensed_r_.empty()) return;  // hold the last estimate
  const double count = static_cast<double>(sensed_r_.size());
  r_ac_ = sum_r / count;
  v_ac_ = sum_v / count;
  sensed_ever_ = true;
  spread_ = 0.0;
  for (const Vec2& r : sensed_r_) spread_ = std::max(spread_, (r - r_ac_).norm());
}

void Defense::plan_path(const SwarmState& s) {
  const Vec2 r_p = world_.protected_area.center;
  path_ = stringnet::expected_path(scenario_, r_ac_);
  if (scenario_.strategy.gathering_route == GatheringRoute::Planned) {
    // Once chosen, the formation stays at its distance from P while it fits with the
    // defenders still ahead of the attackers (the lead was for planning: defenders in
    // place wait for the attackers to come); else the search goes on inward from there,
    // never outward (no chasing as the defenders close in).
    GatheringRules rules = gathering_rules_;
    rules.farthest = gathering_farthest_;
    GatheringChoice c;
    if (choice_.found) {
      GatheringRules keep = rules;
      keep.lead = 0.0;
      c = choose_gathering(path_, world_.obstacles, s.defender_r, keep);
      if (!c.found || c.from_p < choice_.from_p - 1e-6) c = choose_gathering(path_, world_.obstacles, s.defender_r, rules);
    } else {
      c = choose_gathering(path_, world_.obstacles, s.defender_r, rules);
    }
    if (c.found) {
      gathering_farthest_ = c.from_p;
      choice_ = c;
      r_df_g_ = c.center;
      theta_ac_ = std::atan2(c.direction.y(), c.direction.x());
      return;
    }
    // Nothing fits along the new path: a formation already chosen stays (the defenders
    // are on their way, and the swarm may still come); else the paper's place.
    if (choice_.found) return;
    gathering_farthest_ = std::min(gathering_farthest_, derived_.rho_df_g);  // the paper's place from now on, never back out
  }
  // The paper's place, rho_df^g from P; nearer once the supervisor has moved it inward
  // (never so near that the semicircle reaches P).
  const double at = std::max(std::min(derived_.rho_df_g, gathering_farthest_), gathering_rules_.nearest);
  const PathPoint entry = last_entry(path_, r_p, at);
  if (entry.found) {
    r_df_g_ = entry.point;
    theta_ac_ = std::atan2(entry.direction.y(), entry.direction.x());
  } else {  // the ACoM is already within that: gather on the line toward it
    const Vec2 away = (r_ac_ - r_p).norm() > 0 ? Vec2((r_ac_ - r_p).normalized()) : Vec2(Vec2::UnitX());
    r_df_g_ = r_p + at * away;
    theta_ac_ = std::atan2(-away.y(), -away.x());
  }
  choice_.center = r_df_g_;
  choice_.from_p = at;
}

void Defense::assign_slots(const SwarmState& s) {
  // Slots by least total travel (Hungarian), not by index: the travel time along each
  // planned path, or the straight distance when the defenders go straight.
  const bool planned = scenario_.strategy.gathering_route == GatheringRoute::Planned;
  Eigen::MatrixXd cost(nd_, nd_);
  for (int j = 0; j < nd_; ++j)
    for (int k = 0; k < nd_; ++k) {
      const Vec2 from = s.defender_r.row(j).transpose(), slot = place(k, Vec2::Zero());
      cost(j, k) = planned ? route(from, s.defender_v.row(j).transpose(), k, 0.0).duration() : (from - slot).norm();
    }
  const std::vector<int> slot_of = min_cost_assignment(cost);
  for (int j = 0; j < nd_; ++j) roles_[static_cast<std::size_t>(slot_of[static_cast<std::size_t>(j)])] = j;
}

double Defense::angle(int role) const {
  const double theta_g = theta_ac_ - M_PI / 2;  // theta_df^{g*}; theta_df^{s*} = theta_df^{g*}
  if (phase_ == Phase::Gathering || phase_ == Phase::Idle) return theta_g + M_PI * role / (nd_ - 1);
  const double face = phase_ == Phase::Herding ? face_turn_ : 0.0;
  return polygon_base() + face + M_PI * (2.0 * role + 1.0) / nd_;
}

double Defense::polygon_base() const {
  return (theta_ac_ - M_PI / 2) + polygon_offset(scenario_.strategy.formation_split, nd_) + net_turn_;
}

void Defense::face_p(double t, const Vec2& herd_r, bool start) {
  const Vec2 to_p = world_.protected_area.center - herd_r;
  if (to_p.norm() == 0.0) return;
  const double bearing = std::atan2(to_p.y(), to_p.x());
  const double base = polygon_base();
  if (start) {
    // String middles at base + 2 pi m / N: the least turn that puts one on P's bearing.
    face_turn_ = 0.0;
    face_target_ = std::remainder(bearing - base, 2.0 * M_PI / nd_);
    face_bearing_ = bearing;
    face_time_ = t;
    face_rate_ = 0.0;
    return;
  }
  face_target_ += std::remainder(bearing - face_bearing_, 2.0 * M_PI);
  face_bearing_ = bearing;
  // The places move round the centre no faster than a share of the defenders' top speed.
  const double face_speed = scenario_.strategy.face_p_share * derived_.v_md;
  const double step = face_speed / derived_.rho_sn * (t - face_time_);
  const double dt = t - face_time_;
  face_time_ = t;
  const double turn = std::clamp(face_target_ - face_turn_, -step, step);
  face_turn_ += turn;
  face_rate_ = dt > 0.0 ? turn / dt : 0.0;
}

MovingPoint Defense::formation_state() const {
  const Vec2 r_p = world_.protected_area.center, out = r_ac_ - r_p;
  const double hold = world_.protected_area.radius + derived_.rho_sn + scenario_.params.defenders.radius + derived_.b_d;
  const double d = out.norm();
  if (d >= hold || d == 0.0) return {r_ac_ + net_shift_, v_ac_};
  const Vec2 n = out / d;
  return {r_p + hold * out / d + net_shift_, v_ac_ - std::min(0.0, v_ac_.dot(n)) * n};  // held: no nearer P, free round it
}

Vec2 Defense::formation_center() const { return formation_state().position; }

Vec2 Defense::formation_velocity() const { return formation_state().velocity; }

Vec2 Defense::place(int role, const Vec2& herd_r) const {
  switch (phase_) {
    case Phase::Formation: return formation_center() + derived_.rho_sn * unit(angle(role));
    case Phase::Herding: return herd_r + derived_.rho_sn * unit(angle(role));
    default: return r_df_g_ + derived_.rho_df_s * unit(angle(role));
  }
}

std::vector<StringEdge> Defense::strings() const {
  std::vector<StringEdge> out;
  strings(out);
  return out;
}

void Defense::strings(std::vector<StringEdge>& out) const {
  out.clear();
  for (int k = 0; k < nd_; ++k)
    if (edges_[static_cast<std::size_t>(k)])
      out.emplace_back(roles_[static_cast<std::size_t>(k)], roles_[static_cast<std::size_t>((k + 1) % nd_)]);
}

bool Defense::net_closed() const {
  for (bool e : edges_)
    if (!e) return false;
  return nd_ > 0;
}

void Defense::measure_attackers(double t, const SwarmState& s) {
  const Eigen::Index m = s.attacker_v.rows();
  if (attacker_a_.rows() != m) attacker_a_.setZero(m, 2);
  if (attacker_v_last_.rows() == m && t > attacker_v_time_) {
    const double most = 2.0 * scenario_.params.attackers.max_accel;  // u_ma + F(v_ma)
    attacker_a_ = (s.attacker_v - attacker_v_last_) / (t - attacker_v_time_);
    for (Eigen::Index i = 0; i < m; ++i) {
      const double a = attacker_a_.row(i).norm();
      if (a > most) attacker_a_.row(i) *= most / a;
    }
  } else {
    attacker_a_.setZero();
  }
  attacker_v_last_ = s.attacker_v;
  attacker_v_time_ = t;
}

void Defense::update(double t, const SwarmState& s, const Vec2& herd_r, const Vec2& herd_v, bool* herd_started) {
  *herd_started = false;
  now_ = t;
  measure_attackers(t, s);
  herd_v_ = herd_v;
  sense(s);
  if (phase_ == Phase::Idle && sensed_ever_) {
    times_.detected = t;
    phase_ = Phase::Gathering;
    plan_path(s);
    assign_slots(s);
    plan_routes(s, t);
    set_dues(s, t);
    first_routes_ = planned_routes();
    last_plan_ = t;
    watch_since_ = t;
  } else if (phase_ == Phase::Gathering && t - last_plan_ >= scenario_.strategy.replan_period - 1e-9 &&
             (r_ac_ - r_df_g_).norm() > derived_.rho_df_s + derived_.rho_ac) {
    plan_path(s);  // roles stay: strings may already join them
    // New routes from where the defenders are once a slot has moved off its route's end
    // by more than 2 b_close; less, the end of the route hands over to the slot itself
    // (tracked straight, so the hand-over must stay short).
    bool moved = false;
    for (std::size_t k = 0; k < routes_.size(); ++k) {
      const double off = (routes_[k].at(INFINITY).position - place(static_cast<int>(k), Vec2::Zero())).norm();
      moved = moved || off > 2.0 * derived_.b_close;
    }
    if (moved) plan_routes(s, t), set_dues(s, t);
    last_plan_ = t;
  }
  if (scenario_.strategy.supervise && phase_ != Phase::Idle) supervise(t, s, herd_r);
  if (phase_ == Phase::Herding) face_p(t, herd_r, false);
  if (phase_ == Phase::Herding)
    for (int k = 0; k < nd_; ++k) {
      const Vec2 r = s.defender_r.row(roles_[static_cast<std::size_t>(k)]).transpose();
      tracking_errors_.herding = std::max(tracking_errors_.herding, (r - place(k, herd_r)).norm());
    }
  if (phase_ == Phase::Idle || phase_ == Phase::Herding) return;

  std::vector<bool>& close = close_;
  close.assign(static_cast<std::size_t>(nd_), false);
  bool all_close = true;
  for (int k = 0; k < nd_; ++k) {
    const int j = roles_[static_cast<std::size_t>(k)];
    close[static_cast<std::size_t>(k)] = (s.defender_r.row(j).transpose() - place(k, herd_r)).norm() <= derived_.b_close;
    all_close = all_close && close[static_cast<std::size_t>(k)];
  }
  if (phase_ == Phase::Gathering) {
    if (all_close && !times_.in_place) times_.in_place = t;
    for (int k = 0; k + 1 < nd_; ++k)
      if (close[static_cast<std::size_t>(k)] && close[static_cast<std::size_t>(k + 1)]) edges_[static_cast<std::size_t>(k)] = true;
    // The paper's trigger, plus its standing assumption made a condition: every sensed
    // attacker within the connectivity region (a straggler would be left outside the net).
    if (all_close && (r_df_g_ - r_ac_).norm() < derived_.epsilon && spread_ <= derived_.rho_ac) start_formation(s, t);
    return;
  }
  // Formation: the closing string, then herding once every defender is in place.
  for (int k = 0; k < nd_; ++k) {
    const Vec2 r = s.defender_r.row(roles_[static_cast<std::size_t>(k)]).transpose();
    tracking_errors_.formation = std::max(tracking_errors_.formation, (r - formation_reference(k, herd_r).position).norm());
  }
  // The closing string, and any open-net string that did not form while gathering (a
  // formation the supervisor started early): each once both its ends are in place.
  // An open-net string also once its two ends stand to each other as their places do
  // (their offset within b_close of the polygon's side): a net that lags its places as a
  // whole, circling P, may never have both ends in place at once.
  for (int k = 0; k < nd_; ++k) {
    if (edges_[static_cast<std::size_t>(k)]) continue;
    bool form = close[static_cast<std::size_t>(k)] && close[static_cast<std::size_t>((k + 1) % nd_)];
    if (!form && k + 1 < nd_) {
      const Vec2 a = s.defender_r.row(roles_[static_cast<std::size_t>(k)]).transpose();
      const Vec2 b = s.defender_r.row(roles_[static_cast<std::size_t>(k + 1)]).transpose();
      form = ((b - a) - (place(k + 1, herd_r) - place(k, herd_r))).norm() <= derived_.b_close;
    }
    if (form) {
      edges_[static_cast<std::size_t>(k)] = true;
      if (net_closed()) times_.net_closed = t;
    }
  }
  if (net_closed() && (all_close || herd_unsettled(t, close))) {
    face_p(t, formation_center(), true);
    phase_ = Phase::Herding;
    plan_herding(t, formation_center(), formation_velocity());
    watch_since_ = t;
    watch_best_ = INFINITY;
    *herd_started = true;  // the caller sets r_df, v_df to the formation centre's (r_ac, v_ac unless held)
  }
}

PathReference::Sample Defense::formation_reference(int role, const Vec2& herd_r) const {
  PathReference::Sample ref{place(role, herd_r), formation_velocity(), Vec2::Zero()};
  if (!closing_.empty()) {
    const PathReference::Sample a = closing_[static_cast<std::size_t>(role)].at(now_);
    ref.position = formation_center() + a.position;
    ref.velocity += a.velocity;
    ref.acceleration = a.acceleration;
  }
  return ref;
}

void Defense::find_pinned(const SwarmState& s) const {
  pinned_.clear();
  if (!scenario_.safety.filter || !(scenario_.safety.push_rate > 0.0)) return;
  const double R_ao = scenario_.params.attackers.obstacle.potential.R_hat;
  const double felt = scenario_.params.attackers.defender.blend.hi;
  for (Eigen::Index i = 0; i < s.attacker_r.rows(); ++i) {
    const Vec2 r = s.attacker_r.row(i).transpose();
    bool near = false;  // only an attacker some defender's velocity term reaches matters
    for (Eigen::Index j = 0; j < s.defender_r.rows() && !near; ++j)
      near = (s.defender_r.row(j).transpose() - r).squaredNorm() < felt * felt;
    if (!near) continue;
    for (const ObstacleZone& zone : world_.attacker_zones) {
      double E, sigma;
      ContourPoint q;
      if (!zone.active(r, &E, &sigma, &q)) continue;
      const double from = (r - q.point).norm();
      pinned_.push_back({{r, s.attacker_v.row(i).transpose()}, q.normal, (q.inside ? -from : from) - R_ao, static_cast<int>(i)});
    }
  }
}

Vec2 Defense::collision_avoidance(int j, const SwarmState& s, std::vector<Barrier>* barriers) const {
  const DefenderParams& p = scenario_.params.defenders;
  const MovingPoint self{s.defender_r.row(j).transpose(), s.defender_v.row(j).transpose()};
  HazardBarriers hazards(scenario_.safety, scenario_.params.environment, p.max_accel, scenario_.simulation.dt, self,
                         barriers);
  Vec2 u = Vec2::Zero();
  for (Eigen::Index k = 0; k < s.defender_r.rows(); ++k) {
    if (k == j) continue;
    const MovingPoint other{s.defender_r.row(k).transpose(), s.defender_v.row(k).transpose()};
    u += blended_avoidance(p.defender.potential, p.defender.blend, (self.position - other.position).norm(), self, other);
    if (barriers) hazards.defender(other, p.defender.potential.R_hat, defender_id(k));
  }
  const double R_do = p.obstacle.potential.R_hat;
  const double reach = barriers ? hazards.obstacle_reach(R_do) : 0.0;
  for (std::size_t k = 0; k < world_.defender_zones.size(); ++k) {
    const ObstacleZone& zone = world_.defender_zones[k];
    double E, sigma;
    ContourPoint q;
    const bool active = zone.active(self.position, &E, &sigma, &q);
    if (active) u += sigma * potential_control(p.obstacle.potential, self, contour_agent(q, self));
    if (!barriers || zone.box_distance(self.position) > reach) continue;
    hazards.obstacle(active ? q : zone.contour.project(self.position), R_do, static_cast<int>(k));
  }
  if (barriers) {
    const double R_ad = scenario_.params.attackers.defender.potential.R_hat;
    // The defender's own sensing, not the defence's zone Z_d^s round P: a defender chasing
    // a straggler out of the zone must still see it.
    const double seen = scenario_.safety.sensing_radius;
    // A team's view lists its own attackers first; the rest are other teams'.
    const Eigen::Index own = std::min(s.attacker_r.rows(), scenario_.attacker_positions.rows());
    const double R_foreign = std::max(R_ad, scenario_.safety.foreign_clearance);
    for (Eigen::Index i = 0; i < s.attacker_r.rows(); ++i) {
      const Vec2 r = s.attacker_r.row(i).transpose();
      if ((r - self.position).squaredNorm() > seen * seen) continue;
      if (i < own)
        hazards.attacker({r, s.attacker_v.row(i).transpose()}, R_ad, attacker_id(i), phase_ == Phase::Herding,
                         attacker_a_.rows() > i ? Vec2(attacker_a_.row(i).transpose()) : Vec2::Zero());
      else {  // the clearance kept from another team's attacker, and contact itself
        hazards.attacker({r, s.attacker_v.row(i).transpose()}, R_foreign, attacker_id(i), false, Vec2::Zero(), true);
        if (R_foreign > R_ad) hazards.attacker({r, s.attacker_v.row(i).transpose()}, R_ad, attacker_id(i));
      }
    }
    // Attackers near an obstacle whose velocity term toward this defender is felt.
    const double felt = scenario_.params.attackers.defender.blend.hi;
    for (const PinnedAttacker& a : pinned_)
      if ((a.state.position - self.position).squaredNorm() < felt * felt)
        hazards.pinned_attacker(a.state, a.normal, a.gap, attacker_id(a.index));
    if (foreign_strings_ && !foreign_strings_->empty()) foreign_string_barriers(j, s, hazards);
  }
  return u;
}

void Defense::foreign_string_barriers(int j, const SwarmState& s, HazardBarriers& hazards) const {
  // The clearance that leaves an attacker on either string outside its safety distance
  // from the other side's defender: R_hat (attacker-defender) + its radius + the margin.
  const double clearance = scenario_.params.attackers.defender.potential.R_hat + scenario_.params.attackers.radius +
                           scenario_.safety.margin;
  auto at = [&](int row) { return MovingPoint{s.defender_r.row(row).transpose(), s.defender_v.row(row).transpose()}; };
  const MovingPoint self = at(j);
  // Along segment a-b, the point nearest p: its parameter from a.
  auto along = [](const Vec2& a, const Vec2& b, const Vec2& p) {
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    return len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  };
  // The defenders this one's own strings join it to (two at most).
  int mates[2], n_mates = 0;
  for (int k = 0; k < nd_ && n_mates < 2; ++k) {
    if (!edges_[static_cast<std::size_t>(k)]) continue;
    const int r0 = roles_[static_cast<std::size_t>(k)], r1 = roles_[static_cast<std::size_t>((k + 1) % nd_)];
    if (r0 == j || r1 == j) mates[n_mates++] = r0 == j ? r1 : r0;
  }
  for (const auto& [fa, fb] : *foreign_strings_) {
    const MovingPoint a = at(fa), b = at(fb);
    // This defender and that string's nearest point.
    const double tq = along(a.position, b.position, self.position);
    hazards.string_point(self, 1.0, {a.position + tq * (b.position - a.position), (1.0 - tq) * a.velocity + tq * b.velocity},
                         clearance, defender_id(fa));
    // That string's ends and this defender's own strings, on the half nearer it (the
    // defender at the other end answers for the other half).
    for (int m = 0; m < n_mates; ++m) {
      const MovingPoint mate = at(mates[m]);
      for (const MovingPoint& end : {a, b}) {
        const double t = along(self.position, mate.position, end.position);
        if (t <= 0.0 || t > 0.5) continue;  // at this defender itself: the barrier above
        hazards.string_point({self.position + t * (mate.position - self.position), (1.0 - t) * self.velocity + t * mate.velocity},
                             1.0 - t, end, clearance, defender_id(fa));
      }
    }
  }
}

void Defense::controls(const SwarmState& s, const Vec2& herd_r, const Vec2& herd_v, Points& u_def, Vec2& u_herd,
                       FilterStep* filtered) const {
  const StringNetParams& P = scenario_.params;
  const EnvironmentParams& env = P.environment;
  u_def.setZero(nd_, 2);
  u_herd.setZero();
  if (filtered) {
    filtered->changed.assign(static_cast<std::size_t>(nd_), 0);
    filtered->infeasible.assign(static_cast<std::size_t>(nd_), 0);
    filtered->given_up.clear();
  }
  if (phase_ == Phase::Herding) {
    // Virtual agent, eq. (def_des_control3): toward r_s, around grown obstacles and P.
    const HerdingParams& h = P.herding;
    const MovingPoint self{herd_r, herd_v};
    // The goal term: the route's moving point while there is one, then r_s (the paper).
    Vec2 u = -h.k_herd_position * (herd_r - world_.safe_area.center) - h.k_herd_velocity * herd_v;
    if (herd_reference_ && now_ < herd_reference_->start_time() + herd_reference_->duration()) {
      const PathReference::Sample ref = herd_reference_->at(now_);
      u = env.accel(ref.velocity) + ref.acceleration - h.k_route_position * (herd_r - ref.position) -
          h.k_route_velocity * (herd_v - ref.velocity);
    }
    // Along the widest route, narrower than the net, the route is the clearance: the
    // virtual agent's obstacle terms would hold it at the first gap.
    const bool narrow = herd_reference_ && herd_share_ < 1.0 && now_ < herd_reference_->start_time() + herd_reference_->duration();
    for (const auto& zone : world_.herd_zones) {
      if (narrow) break;
      double E, sigma;
      ContourPoint q;
      if (!zone.active(herd_r, &E, &sigma, &q)) continue;
      const double dist = (herd_r - q.point).norm();
      const double signed_distance = q.inside ? -dist : dist;
      const Vec2 v_q = herd_v.dot(q.tangent) * q.tangent;
      u += clamped_avoidance(h.obstacle.potential, sigma, signed_distance, q.normal, herd_v, v_q);
    }
    const Circle footprint{world_.protected_area.center,
                           world_.protected_area.radius + derived_.rho_sn + P.defenders.radius + derived_.rho_bar,
                           Vec2::Zero()};
    const double s_p = (herd_r - footprint.center).norm() - footprint.radius;
    const double sigma_p = blend(h.protected_area.blend, s_p);
    if (sigma_p > 0.0) {
      const MovingPoint delta = circle_agent(footprint, self);
      const Vec2 n = (herd_r - footprint.center).norm() > 0 ? Vec2((herd_r - footprint.center).normalized()) : Vec2(Vec2::UnitX());
      u += clamped_avoidance(h.protected_area.potential, sigma_p, s_p, n, herd_v, delta.velocity);
    }
    u_herd = saturate(u, derived_.u_md_h);
  }
  find_pinned(s);
  for (int k = 0; k < nd_; ++k) {
    const int j = roles_[static_cast<std::size_t>(k)];
    const Vec2 r = s.defender_r.row(j).transpose(), v = s.defender_v.row(j).transpose();
    Vec2 u = Vec2::Zero();
    switch (phase_) {
      case Phase::Idle:
        u = env.accel(v) - P.finite_time.k_ft_velocity * sig(v, P.finite_time.alpha_velocity);  // hold still
        break;
      case Phase::Gathering:
        if (routes_.empty()) {
          u = finite_time(P.finite_time, env, r, v, place(k, herd_r), Vec2::Zero(), Vec2::Zero());
        } else {  // the route's moving reference: (xi, eta, eta') of eq. def_control1
          const PathReference& route = routes_[static_cast<std::size_t>(k)];
          if (now_ >= route.start_time() + route.duration()) {  // arrived: the slot itself, which may have moved
            u = finite_time(P.finite_time, env, r, v, place(k, herd_r), Vec2::Zero(), Vec2::Zero());
          } else {
            const PathReference::Sample ref = route.at(now_);
            u = finite_time(P.finite_time, env, r, v, ref.position, ref.velocity, ref.acceleration);
          }
        }
        break;
      case Phase::Formation: {
        // eq. (def_control2): linear tracking of the polygon around the ACoM, plus the
        // delta-agent on the boundary of the attackers' connectivity region.
        // Along arcs, the place moves round the ACoM first (xi^s, eta^s = v_ac + the
        // arc's velocity, and its acceleration fed forward); once there, the paper's law.
        const FormationParams& f = P.formation;
        const PathReference::Sample ref = formation_reference(k, herd_r);
        const Vec2 &xi = ref.position, &eta = ref.velocity, &eta_dot = ref.acceleration;
        u = env.accel(v) - f.k_sn_velocity * (v - eta) - f.k_sn_position * (r - xi) + eta_dot;
        // The connectivity region: rho_ac, or the sensed swarm's actual extent if it is
        // larger, so that a defender closing the net never sweeps into an attacker.
        const double region_radius = std::max(derived_.rho_ac, spread_);
        const Circle region{r_ac_, region_radius, v_ac_};
        const double s_c = (r - r_ac_).norm() - region_radius;
        const double sigma_c = blend(f.connectivity.blend, s_c);
        if (sigma_c > 0.0) {
          const MovingPoint delta = circle_agent(region, {r, v});
          const Vec2 n = (r - r_ac_).norm() > 0 ? Vec2((r - r_ac_).normalized()) : Vec2(Vec2::UnitX());
          u += clamped_avoidance(f.connectivity.potential, sigma_c, s_c, n, v, delta.velocity);
        }
        break;
      }
      case Phase::Herding: {
        // The place turns round the virtual agent at face_rate_ while the net turns to
        // face P: its velocity and centripetal acceleration fed forward too.
        const Vec2 arm = place(k, herd_r) - herd_r;
        const Vec2 v_place = herd_v + face_rate_ * Vec2(-arm.y(), arm.x());
        const Vec2 a_place = u_herd - env.accel(herd_v) - face_rate_ * face_rate_ * arm;
        u = finite_time(P.finite_time, env, r, v, herd_r + arm, v_place, a_place);
        break;
      }
    }
    const bool filter = scenario_.safety.filter;
    std::vector<Barrier>& barriers = barrier_buffer_;
    if (phase_ != Phase::Idle || filter) {
      const Vec2 u_col = collision_avoidance(j, s, filter ? &barriers : nullptr);
      if (phase_ != Phase::Idle) u += u_col;
    }
    u = saturate(u, P.defenders.max_accel);
    if (filter) {
      const FilteredInput f = safe_input(u, P.defenders.max_accel, barriers);
      u = f.u;
      if (filtered) {
        filtered->changed[static_cast<std::size_t>(j)] = f.changed;
        filtered->infeasible[static_cast<std::size_t>(j)] = !f.feasible;
        if (!f.feasible && filtered->given_up.empty())
          filtered->given_up = "defender " + std::to_string(defender_id(j)) + ": " + f.given_up;
      }
    }
    u_def.row(j) = u.transpose();
  }
}

}  // namespace stringnet
