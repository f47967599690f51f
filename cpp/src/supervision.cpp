// The defence's supervisor (supervision.hpp): Defense's watch over its own plan.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "stringnet/defense.hpp"

namespace stringnet {
namespace {

std::string num(double x, int digits = 1) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << x;
  return o.str();
}

double path_length(const std::vector<Vec2>& path) {
  double L = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) L += (path[k] - path[k - 1]).norm();
  return L;
}

}  // namespace

void Defense::record(double t, const std::string& why, const std::string& what) { events_.push_back({t, why, what}); }

bool Defense::herd_unsettled(double t, const std::vector<bool>& close) {
  // A closed net whose defenders do not all settle in their places (a swarm pushing on a
  // net held off P, an obstacle beside a place) herds from where they are once it has
  // been closed stall_time: the places then follow the virtual agent.
  if (!scenario_.strategy.supervise || !times_.net_closed || t - *times_.net_closed < scenario_.strategy.stall_time - 1e-9)
    return false;
  const auto off = std::count(close.begin(), close.end(), false);
  record(t, "the net closed at t = " + num(*times_.net_closed) + " s but " + std::to_string(off) +
                (off == 1 ? " defender is" : " defenders are") + " still off their places",
         "herding starts with the defenders where they are");
  return true;
}

void Defense::set_dues(const SwarmState& s, double t) {
  const StrategyParams& st = scenario_.strategy;
  due_.assign(static_cast<std::size_t>(nd_), INFINITY);
  for (int k = 0; k < nd_; ++k) {
    double arrival;
    if (!routes_.empty()) {
      const PathReference& r = routes_[static_cast<std::size_t>(k)];
      arrival = r.start_time() + r.duration();
    } else {  // straight at the slot, at the planning speed
      const Vec2 from = s.defender_r.row(roles_[static_cast<std::size_t>(k)]).transpose();
      arrival = t + (from - place(k, Vec2::Zero())).norm() / gathering_rules_.defender_speed;
    }
    due_[static_cast<std::size_t>(k)] = arrival + std::max(st.late_margin, 0.25 * (arrival - t));
  }
}

void Defense::start_formation(const SwarmState& s, double t) {
  // The open net's strings: between neighbours both in their slots (the paper's trigger
  // has them all); the rest form once both ends are in their places round the swarm.
  for (int k = 0; k + 1 < nd_; ++k) {
    const Vec2 a = s.defender_r.row(roles_[static_cast<std::size_t>(k)]).transpose();
    const Vec2 b = s.defender_r.row(roles_[static_cast<std::size_t>(k + 1)]).transpose();
    if ((a - place(k, Vec2::Zero())).norm() <= derived_.b_close && (b - place(k + 1, Vec2::Zero())).norm() <= derived_.b_close)
      edges_[static_cast<std::size_t>(k)] = true;
  }
  times_.gathered = t;
  phase_ = Phase::Formation;
  fit_polygon(s, t);
  plan_closing(s, t);
  // The closing's predicted end: its arcs, or the time the paper budgets (d_ac_max at v_ma).
  double duration = derived_.d_ac_max / std::max(derived_.v_ma, 1e-9);
  if (!closing_.empty()) {
    duration = 0.0;
    for (const PathReference& r : closing_) duration = std::max(duration, r.duration());
  }
  formation_due_ = t + duration + std::max(scenario_.strategy.late_margin, 0.5 * duration);
}

bool Defense::fit_polygon(const SwarmState& s, double t) {
  if (!scenario_.strategy.net_fit) return false;
  std::vector<Vec2> by_role;
  for (int k = 0; k < nd_; ++k) by_role.push_back(s.defender_r.row(roles_[static_cast<std::size_t>(k)]).transpose());
  // The swarm's region as the formation's delta-agent has it (defense.cpp, controls).
  const Disc region{r_ac_, std::max(derived_.rho_ac, spread_)};
  // From the nominal polygon each time: a shift made for an obstacle the swarm has since
  // left behind is not kept.
  const Vec2 shift = net_shift_;
  const double turn = net_turn_;
  net_shift_ = Vec2::Zero();
  net_turn_ = 0.0;
  const NetFit f = fit_net(formation_center(), polygon_base(), net_rules_, by_role, sensed_r_, region, world_.obstacles,
                           world_.protected_area);
  net_shift_ = f.shift;
  net_turn_ = f.turn;
  if ((f.shift - shift).norm() < 1e-9 && std::abs(f.turn - turn) < 1e-12) return false;
  if (!f.moved) {
    // Back to the nominal: its places clear again, or no shift nor turn that keeps P out
    // and the swarm in comes nearer clearing them.
    const bool clear = f.broken.find("(a)") == std::string::npos;
    record(t, clear ? "the net's nominal places are clear again" : "no shifted or turned net keeps P out and the swarm in",
           "the net stands round the ACoM again");
    return true;
  }
  std::string what = "the net stands " + num(f.shift.norm()) + " m off and turned " + num(f.turn * 180.0 / M_PI) + " deg";
  what += f.fits ? " (every place clear)" : " (the least broken there: " + f.broken + ")";
  record(t, "a place of the net is within its margin of an obstacle", what);
  return true;
}

std::string Defense::regather(const SwarmState& s, double t, double farthest) {
  const Vec2 before = r_df_g_;
  gathering_farthest_ = farthest;
  choice_ = GatheringChoice{};
  plan_path(s);
  // Roles stay once a string joins two of them.
  if (std::none_of(edges_.begin(), edges_.end(), [](bool e) { return e; })) assign_slots(s);
  plan_routes(s, t);
  set_dues(s, t);
  last_plan_ = t;
  std::string what = "the gathering moved " + num((r_df_g_ - before).norm()) + " m, to " +
                     num((r_df_g_ - world_.protected_area.center).norm()) + " m from P";
  if (choice_.degraded) what += " (the least broken formation there: " + choice_.broken + ")";
  else if (!choice_.found) what += " (the paper's place)";
  return what;
}

void Defense::supervise(double t, const SwarmState& s, const Vec2& herd_r) {
  const StrategyParams& st = scenario_.strategy;
  const Vec2 r_p = world_.protected_area.center;
  // Stalled: d has not come stall_distance below its value at the watch's start (or at
  // the last time it did) for stall_time.
  auto stalled = [&](double d) {
    if (d < watch_best_ - st.stall_distance) {
      watch_best_ = d;
      watch_since_ = t;
      return false;
    }
    return t - watch_since_ >= st.stall_time;
  };
  auto rewatch = [&](double d) {
    watch_since_ = t;
    watch_best_ = d;
  };
  if (phase_ == Phase::Gathering) {
    for (int k = 0; k < nd_; ++k) {
      const int j = roles_[static_cast<std::size_t>(k)];
      const double off = (s.defender_r.row(j).transpose() - place(k, Vec2::Zero())).norm();
      if (k < static_cast<int>(due_.size()) && t > due_[static_cast<std::size_t>(k)] && off > derived_.b_close) {
        const std::string why = "defender " + std::to_string(j) + " is late for its slot (due by t = " +
                                num(due_[static_cast<std::size_t>(k)]) + " s, still " + num(off) + " m from it)";
        record(t, why, regather(s, t, choice_.from_p - st.gathering_step));
        return;
      }
    }
    if ((r_ac_ - r_p).norm() < (r_df_g_ - r_p).norm() - derived_.rho_df_s) {
      record(t, "the swarm got past the semicircle", "the net closes round it from where the defenders are");
      start_formation(s, t);
      return;
    }
    // Watched: the swarm's way to P while it is on its way, its distance from the
    // semicircle once it presses on it (the two are not compared).
    const double from_centre = (r_ac_ - r_df_g_).norm();
    const bool pressing = from_centre <= derived_.rho_df_s + derived_.rho_ac;
    const double d = pressing ? from_centre : path_length(path_);
    if (pressing != watch_pressing_) {
      watch_pressing_ = pressing;
      rewatch(d);
      return;
    }
    if (!stalled(d)) return;
    if (pressing) {
      record(t, "the swarm stalled at the semicircle (its centre " + num(from_centre) + " m from the semicircle's for " +
                    num(t - watch_since_) + " s)",
             "the net closes round it from where the defenders are");
      start_formation(s, t);
    } else {
      const std::string why = "the swarm came no nearer P for " + num(t - watch_since_) + " s (" + num(d) +
                              " m from it along its path)";
      record(t, why, regather(s, t, INFINITY) + ", to meet it");
    }
    rewatch(d);
    return;
  }
  if (phase_ == Phase::Formation) {
    if (t <= formation_due_) return;
    int worst = 0;
    double off = 0.0;
    for (int k = 0; k < nd_; ++k) {
      const double e = (s.defender_r.row(roles_[static_cast<std::size_t>(k)]).transpose() - place(k, herd_r)).norm();
      if (e > off) off = e, worst = roles_[static_cast<std::size_t>(k)];
    }
    // The same places, new arcs from where the defenders are. Not the polygon turned to
    // other places: every defender then moves at once, and on every_world the swarm went
    // through the gaps that opened (167 herded against 186).
    const std::string what = "the closing planned again from where the defenders are";
    const std::string why = "the net did not close by t = " + num(formation_due_) + " s (defender " +
                            std::to_string(worst) + " still " + num(off) + " m from its place)";
    record(t, why, what);
    fit_polygon(s, t);
    plan_closing(s, t);
    double duration = derived_.d_ac_max / std::max(derived_.v_ma, 1e-9);
    if (!closing_.empty()) {
      duration = 0.0;
      for (const PathReference& r : closing_) duration = std::max(duration, r.duration());
    }
    formation_due_ = t + duration + std::max(st.late_margin, 0.5 * duration);
    return;
  }
  if (phase_ == Phase::Herding) {
    const double to_s = (herd_r - world_.safe_area.center).norm();
    // The way left: along the route while it lasts (a detour round an obstacle first
    // leads away from S), the net's lag behind the route's point counted in.
    auto way_left = [&]() {
      if (herd_reference_ && t < herd_reference_->start_time() + herd_reference_->duration())
        return herd_reference_->remaining(t) + (herd_r - herd_reference_->at(t).position).norm();
      return to_s;
    };
    const double d = way_left();
    // Settled on S already: what holds the outcome back is not the route.
    if (to_s <= derived_.b_close || !stalled(d)) return;
    plan_herding(t, herd_r, herd_v_);
    std::string what = herd_reference_ ? "the herding route planned again from there" : "no herding route from there: the paper's law";
    if (herd_reference_ && herd_share_ < 1.0)
      what += " (the widest, " + num(100.0 * herd_share_) + " % of the net's clearance: no gap on the way lets the net through)";
    record(t, "herding stalled (the net's centre " + num(d) + " m from S along its way for " + num(t - watch_since_) + " s)", what);
    rewatch(way_left());  // along the new route
  }
}

}  // namespace stringnet
