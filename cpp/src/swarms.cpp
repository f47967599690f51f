#include "stringnet/swarms.hpp"

#include <algorithm>
#include <cmath>

#include "stringnet/validate.hpp"

namespace stringnet {
namespace {

void require_min_points(const std::string& field, int value) {
  if (value < 1)
    throw ParameterError(field + " = " + std::to_string(value) + ": must be at least 1 (the attackers a swarm holds at least)");
}

}  // namespace

void ClusterRule::validate(std::string_view name) const {
  check::positive(check::join(name, "eps"), eps);
  require_min_points(check::join(name, "min_points"), min_points);
  check::non_negative(check::join(name, "velocity_horizon"), velocity_horizon);
}

void SwarmsParams::validate(std::string_view name) const {
  if (eps) check::positive(check::join(name, "eps"), *eps);
  require_min_points(check::join(name, "min_points"), min_points);
  check::non_negative(check::join(name, "velocity_horizon"), velocity_horizon);
  check::positive(check::join(name, "period"), period);
  check::positive(check::join(name, "check_period"), check_period);
  check::less_equal(check::join(name, "check_period"), check_period, check::join(name, "period"), period);
}

std::vector<int> cluster_attackers(const Points& r, const Points& v, const ClusterRule& rule, NeighborGrid& grid) {
  rule.validate();
  return cluster_validated(r, v, rule, grid);
}

std::vector<int> cluster_validated(const Points& r, const Points& v, const ClusterRule& rule, NeighborGrid& grid) {
  ClusterScratch scratch;
  std::vector<int> label;
  cluster_into(r, v, rule, grid, scratch, label);
  return label;
}

void cluster_into(const Points& r, const Points& v, const ClusterRule& rule, NeighborGrid& grid,
                  ClusterScratch& sc, std::vector<int>& label) {
  const Eigen::Index n = r.rows();
  if (v.rows() != n) throw ParameterError("cluster_attackers: r and v must have the same number of rows");
  if (!r.allFinite() || !v.allFinite()) throw ParameterError("cluster_attackers: r and v must be finite");
  label.assign(static_cast<std::size_t>(n), -2);  // -2 unvisited
  if (n == 0) return;
  grid.build(r, rule.eps);
  const double eps2 = rule.eps * rule.eps, phi = rule.velocity_horizon * rule.velocity_horizon;
  sc.near_start.assign(static_cast<std::size_t>(n) + 1, 0);
  sc.near.clear();
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.near_start[static_cast<std::size_t>(i)] = static_cast<int>(sc.near.size());
    const Vec2 ri = r.row(i).transpose(), vi = v.row(i).transpose();
    grid.for_each_within(r, ri, rule.eps, [&](Eigen::Index j) {
      const double d2 = (r.row(j).transpose() - ri).squaredNorm() + phi * (v.row(j).transpose() - vi).squaredNorm();
      if (d2 < eps2) sc.near.push_back(static_cast<int>(j));
    });
  }
  sc.near_start[static_cast<std::size_t>(n)] = static_cast<int>(sc.near.size());
  auto count = [&](int i) { return sc.near_start[static_cast<std::size_t>(i) + 1] - sc.near_start[static_cast<std::size_t>(i)]; };
  auto core = [&](int i) { return count(i) >= rule.min_points; };
  int clusters = 0;
  for (int i = 0; i < n; ++i) {
    if (label[static_cast<std::size_t>(i)] != -2 || !core(i)) continue;
    const int c = clusters++;
    label[static_cast<std::size_t>(i)] = c;
    sc.queue.assign(1, i);  // breadth first: the queue's head moves, nothing is popped
    for (std::size_t head = 0; head < sc.queue.size(); ++head) {
      const int p = sc.queue[head];
      if (!core(p)) continue;  // a border point joins, but does not reach further
      for (int k = sc.near_start[static_cast<std::size_t>(p)]; k < sc.near_start[static_cast<std::size_t>(p) + 1]; ++k) {
        const int q = sc.near[static_cast<std::size_t>(k)];
        int& lq = label[static_cast<std::size_t>(q)];
        if (lq >= 0) continue;  // already in this cluster or claimed by an earlier one
        lq = c;
        sc.queue.push_back(q);
      }
    }
  }
  // Clusters below min_points (their border points taken by earlier clusters) are
  // unclustered; the rest numbered by their lowest member.
  sc.size.assign(static_cast<std::size_t>(clusters), 0);
  sc.first.assign(static_cast<std::size_t>(clusters), -1);
  for (int i = 0; i < n; ++i) {
    const int c = label[static_cast<std::size_t>(i)];
    if (c < 0) continue;
    ++sc.size[static_cast<std::size_t>(c)];
    if (sc.first[static_cast<std::size_t>(c)] < 0) sc.first[static_cast<std::size_t>(c)] = i;
  }
  sc.order.clear();
  for (int c = 0; c < clusters; ++c)
    if (sc.size[static_cast<std::size_t>(c)] >= rule.min_points) sc.order.push_back(c);
  std::sort(sc.order.begin(), sc.order.end(),
            [&](int a, int b) { return sc.first[static_cast<std::size_t>(a)] < sc.first[static_cast<std::size_t>(b)]; });
  sc.renumber.assign(static_cast<std::size_t>(clusters), -1);
  for (std::size_t k = 0; k < sc.order.size(); ++k) sc.renumber[static_cast<std::size_t>(sc.order[k])] = static_cast<int>(k);
  for (int& l : label) l = l >= 0 ? sc.renumber[static_cast<std::size_t>(l)] : -1;
}

double holdable_radius(int defenders, double b_d, double rho_sn_max) {
  if (defenders < 3) return 0.0;  // two strings cannot close round anything
  return (rho_sn_max - b_d) * std::cos(M_PI / defenders) - b_d;
}

double guaranteed_eps(double rho_bar, int n_attackers) {
  check::positive("rho_bar", rho_bar);
  return n_attackers <= 1 ? INFINITY : 2.0 * rho_bar / (n_attackers - 1);
}

SwarmTracker::SwarmTracker(ClusterRule rule, double period, double check_period)
    : rule_(rule), period_(period), check_period_(check_period) {
  rule_.validate();
  check::positive("period", period_);
  check::positive("check_period", check_period_);
}

void SwarmTracker::measure(Swarm& s, const Points& r, const Points& v) const {
  s.center.setZero();
  s.velocity.setZero();
  for (int i : s.members) s.center += r.row(i).transpose(), s.velocity += v.row(i).transpose();
  const double n = static_cast<double>(s.members.size());
  s.center /= n;
  s.velocity /= n;
  s.radius = 0.0;
  for (int i : s.members) s.radius = std::max(s.radius, (r.row(i).transpose() - s.center).norm());
}

bool SwarmTracker::update(double t, const Points& r, const Points& v) {
  if (t - last_check_ < check_period_ - 1e-9) return false;
  last_check_ = t;
  bool due = t - last_run_ >= period_ - 1e-9;
  for (Swarm& s : swarms_) {
    measure(s, r, v);
    due = due || s.radius > s.radius_limit;
  }
  if (due) recluster(t, r, v);
  return due;
}

void SwarmTracker::recluster(double t, const Points& r, const Points& v) {
  last_run_ = t;
  cluster_into(r, v, rule_, grid_, scratch_, label_);
  const std::vector<int>& label = label_;
  const int found = label.empty() ? 0 : *std::max_element(label.begin(), label.end()) + 1;
  if (members_.size() < static_cast<std::size_t>(found)) members_.resize(static_cast<std::size_t>(found));
  for (int m = 0; m < found; ++m) members_[static_cast<std::size_t>(m)].clear();
  unclustered_.clear();
  for (int i = 0; i < static_cast<int>(label.size()); ++i)
    (label[static_cast<std::size_t>(i)] >= 0 ? members_[static_cast<std::size_t>(label[static_cast<std::size_t>(i)])] : unclustered_).push_back(i);
  // Who was where: each attacker's last swarm, kept while it is unclustered (a swarm that
  // dispersed and comes together again keeps its id: "regrouped").
  // A straggler of a swarm still alive joins as a newcomer wherever it goes.
  if (last_of_.size() != label.size()) last_of_.assign(label.size(), -1);
  const int ids_before = next_id_;
  alive_.assign(static_cast<std::size_t>(ids_before), 0);
  for (const Swarm& s : swarms_) alive_[static_cast<std::size_t>(s.id)] = 1;
  old_of_.assign(label.size(), -1);
  for (std::size_t i = 0; i < label.size(); ++i)
    if (last_of_[i] >= 0 && !alive_[static_cast<std::size_t>(last_of_[i])]) old_of_[i] = last_of_[i];
  for (const Swarm& s : swarms_)
    for (int i : s.members) old_of_[static_cast<std::size_t>(i)] = s.id;
  // (old id, new cluster) -> shared members, in that order (one entry per member, then
  // the runs counted).
  overlap_.clear();
  for (int m = 0; m < found; ++m)
    for (int i : members_[static_cast<std::size_t>(m)])
      if (old_of_[static_cast<std::size_t>(i)] >= 0) overlap_.push_back({old_of_[static_cast<std::size_t>(i)], m, 0});
  std::sort(overlap_.begin(), overlap_.end());
  std::size_t kinds = 0;
  for (std::size_t k = 0; k < overlap_.size(); ++k) {
    if (kinds > 0 && overlap_[kinds - 1][0] == overlap_[k][0] && overlap_[kinds - 1][1] == overlap_[k][1]) {
      ++overlap_[kinds - 1][2];
    } else {
      overlap_[kinds] = {overlap_[k][0], overlap_[k][1], 1};
      ++kinds;
    }
  }
  overlap_.resize(kinds);
  // Ids: the largest overlaps first, each old id to at most one new cluster.
  pairs_.clear();
  for (const auto& [old, m, shared] : overlap_) pairs_.push_back({-shared, old, m});
  std::sort(pairs_.begin(), pairs_.end());
  id_of_.assign(static_cast<std::size_t>(found), -1);
  kept_.assign(static_cast<std::size_t>(ids_before), 0);
  for (const auto& [neg, old, m] : pairs_)
    if (id_of_[static_cast<std::size_t>(m)] < 0 && !kept_[static_cast<std::size_t>(old)])
      id_of_[static_cast<std::size_t>(m)] = old, kept_[static_cast<std::size_t>(old)] = 1;
  for (int m = 0; m < found; ++m)
    if (id_of_[static_cast<std::size_t>(m)] < 0) id_of_[static_cast<std::size_t>(m)] = next_id_++;
  // Events, from the overlaps: an old id whose members are in two new swarms or more split
  // (by old id)...
  for (std::size_t k = 0; k < overlap_.size();) {
    const int old = overlap_[k][0];
    list_.clear();
    for (; k < overlap_.size() && overlap_[k][0] == old; ++k) list_.push_back(id_of_[static_cast<std::size_t>(overlap_[k][1])]);
    if (list_.size() < 2) continue;
    std::sort(list_.begin(), list_.end());
    if (kept_[static_cast<std::size_t>(old)]) {  // the parent's own id first
      const auto own = std::find(list_.begin(), list_.end(), old);
      std::rotate(list_.begin(), own, own + 1);
    }
    events_.push_back({t, "split", {old}, list_});
  }
  // ... a new swarm that holds members of two old ones or more is a merge (by new id).
  seen_.assign(static_cast<std::size_t>(found), 0);
  pairs_.clear();
  for (const auto& [old, m, shared] : overlap_) {
    pairs_.push_back({id_of_[static_cast<std::size_t>(m)], old, 0});
    seen_[static_cast<std::size_t>(m)] = 1;
  }
  std::sort(pairs_.begin(), pairs_.end());
  for (std::size_t k = 0; k < pairs_.size();) {
    const int now = pairs_[k][0];
    list_.clear();
    for (; k < pairs_.size() && pairs_[k][0] == now; ++k) list_.push_back(pairs_[k][1]);
    if (list_.size() >= 2) events_.push_back({t, "merge", list_, {now}});
  }
  for (int m = 0; m < found; ++m) {
    const int id = id_of_[static_cast<std::size_t>(m)];
    if (!seen_[static_cast<std::size_t>(m)]) events_.push_back({t, "formed", {}, {id}});
    else if (id < ids_before && kept_[static_cast<std::size_t>(id)] && !alive_[static_cast<std::size_t>(id)])
      events_.push_back({t, "regrouped", {id}, {id}});
  }
  for (const Swarm& s : swarms_) {
    bool any = false;
    for (int m = 0; m < found && !any; ++m)
      for (int i : members_[static_cast<std::size_t>(m)]) any = any || old_of_[static_cast<std::size_t>(i)] == s.id;
    if (!any) events_.push_back({t, "dispersed", {s.id}, {}});
  }
  // The new swarms, by id, in the buffers of the swarms before last (their member lists
  // keep their room).
  next_.resize(static_cast<std::size_t>(found));
  for (int m = 0; m < found; ++m) {
    Swarm& s = next_[static_cast<std::size_t>(m)];
    s.id = id_of_[static_cast<std::size_t>(m)];
    s.members.assign(members_[static_cast<std::size_t>(m)].begin(), members_[static_cast<std::size_t>(m)].end());
    measure(s, r, v);
    s.radius_limit = std::max(s.radius, rule_.eps * (static_cast<double>(s.members.size()) - 1.0) / 2.0);
  }
  std::sort(next_.begin(), next_.end(), [](const Swarm& a, const Swarm& b) { return a.id < b.id; });
  for (const Swarm& s : next_)
    for (int i : s.members) last_of_[static_cast<std::size_t>(i)] = s.id;
  std::swap(swarms_, next_);
  largest_count_ = std::max(largest_count_, static_cast<int>(swarms_.size()));
}

}  // namespace stringnet
