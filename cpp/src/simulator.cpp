#include "stringnet/simulator.hpp"

#include <chrono>
#include <cmath>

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
      defense_(scenario_, derived_, world_) {
  state_.attacker_r = scenario_.attacker_positions;
  state_.attacker_v = scenario_.attacker_velocities;
  state_.defender_r = scenario_.defender_positions;
  state_.defender_v = scenario_.defender_velocities;
  total_steps_ = std::lround(std::ceil(scenario_.simulation.duration / scenario_.simulation.dt - 1e-9));
  u_att_.setZero(state_.attacker_r.rows(), 2);
  u_def_.setZero(state_.defender_r.rows(), 2);
  // The start state is judged like any other (validate() already excludes collisions).
  const Safety safety = assess(scenario_.params, world_, state_, grid_);
  ratios_ = safety.ratios;
  summary_.max_ratios = ratios_;
  bool started = false;
  defense_.update(0.0, state_, herd_r_, herd_v_, &started);
}

void Simulator::set_defenders(const Points& r, const Points& v) {
  if (r.rows() != state_.defender_r.rows() || v.rows() != r.rows())
    throw ParameterError("set_defenders: one row per defender");
  state_.defender_r = r;
  state_.defender_v = v;
}

void Simulator::set_attackers(const Points& r, const Points& v) {
  if (r.rows() != state_.attacker_r.rows() || v.rows() != r.rows())
    throw ParameterError("set_attackers: one row per attacker");
  state_.attacker_r = r;
  state_.attacker_v = v;
}

void Simulator::judge(const SwarmState& before, const std::vector<StringEdge>& strings) {
  const Safety safety = assess(scenario_.params, world_, state_, grid_);
  ratios_ = safety.ratios;
  for (int k = 0; k < 5; ++k) summary_.max_ratios[k] = std::max(summary_.max_ratios[k], ratios_[k]);
  if (safety.collision) {
    summary_.outcome = Outcome::Collision;
    summary_.reason = safety.reason;
    return;
  }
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
        return;
      }
    }
  }
  for (Eigen::Index i = 0; i < na; ++i)
    if ((state_.attacker_r.row(i).transpose() - world_.protected_area.center).norm() <= world_.protected_area.radius) {
      summary_.outcome = Outcome::Breached;
      summary_.reason = "attacker " + std::to_string(i) + " entered the protected area";
      return;
    }
  int inside = 0;
  for (Eigen::Index i = 0; i < na; ++i)
    inside += (state_.attacker_r.row(i).transpose() - world_.safe_area.center).norm() <= world_.safe_area.radius;
  summary_.attackers_in_safe_area = inside;
  if (inside == na && defense_.net_closed()) {
    summary_.outcome = Outcome::Herded;
    summary_.reason = "every attacker is inside the safe area, the net closed";
  }
}

bool Simulator::step() {
  if (summary_.outcome != Outcome::Running) return false;
  const StringNetParams& p = scenario_.params;
  const double dt = scenario_.simulation.dt, drag = p.environment.drag;
  const std::vector<StringEdge> strings = defense_.strings();
  stringnet::attacker_controls(p.attackers, drag, world_, state_, strings, grid_, u_att_);
  defense_.controls(state_, herd_r_, herd_v_, u_def_, u_herd_);

  const SwarmState before = state_;
  const Integrator method = scenario_.simulation.integrator;
  integrate(method, drag, dt, state_.attacker_r, state_.attacker_v, u_att_);
  integrate(method, drag, dt, state_.defender_r, state_.defender_v, u_def_);
  if (defense_.phase() == Phase::Herding) integrate(method, drag, dt, herd_r_, herd_v_, u_herd_);
  ++step_index_;
  t_ = step_index_ * dt;

  judge(before, strings);
  if (summary_.outcome == Outcome::Running) {
    bool herd_started = false;
    defense_.update(t_, state_, herd_r_, herd_v_, &herd_started);
    if (herd_started) {
      herd_r_ = defense_.acom();
      herd_v_ = defense_.acom_velocity();
    }
    if (step_index_ >= total_steps_) {
      summary_.outcome = Outcome::Timeout;
      summary_.reason = "the duration ran out";
    }
  }
  if (summary_.outcome == Outcome::Herded) summary_.phase_times = defense_.times(), summary_.phase_times.herded = t_;
  return summary_.outcome == Outcome::Running;
}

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
  rec.phase.push_back(static_cast<std::uint8_t>(defense_.phase()));
  for (bool e : defense_.edges()) rec.strings.push_back(e ? 1 : 0);
}

RunSummary Simulator::run(Recording* rec) {
  const auto start = std::chrono::steady_clock::now();
  const int every = scenario_.simulation.record_every;
  if (rec) {
    *rec = Recording{};
    rec->n_attackers = static_cast<int>(state_.attacker_r.rows());
    rec->n_defenders = static_cast<int>(state_.defender_r.rows());
    record_into(*rec);  // t = 0: controls not yet computed (zeros)
  }
  long recorded = 0;
  while (step()) {
    if (rec && step_index_ % every == 0) record_into(*rec), recorded = step_index_;
  }
  if (rec && recorded != step_index_) record_into(*rec);  // the final step, always
  summary_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary_.t_final = t_;
  summary_.steps = step_index_;
  if (summary_.outcome != Outcome::Herded) summary_.phase_times = defense_.times();
  summary_.roles = defense_.roles();
  summary_.gathering_center = defense_.gathering_center();
  summary_.path_heading = defense_.path_heading();
  summary_.expected_path = defense_.expected_path();
  return summary_;
}

}  // namespace stringnet
