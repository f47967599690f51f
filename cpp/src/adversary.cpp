#include "stringnet/adversary.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "stringnet/barrier.hpp"

namespace stringnet {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

bool SplitAdversary::update(double t, const SwarmState& s, const std::vector<StringEdge>& strings, bool detected) {
  if (params_.strategy != AttackerStrategy::Split || s.attacker_r.rows() == 0) return false;
  if (split()) {
    advance(s);
    return false;
  }
  if (!triggered(s, strings, detected)) return false;
  part(s);
  split_time_ = t;
  return true;
}

bool SplitAdversary::triggered(const SwarmState& s, const std::vector<StringEdge>& strings, bool detected) const {
  const SplitParams& p = params_.split;
  switch (p.trigger) {
    case SplitTrigger::Detection: return detected;
    case SplitTrigger::Distance:
      for (Eigen::Index i = 0; i < s.attacker_r.rows(); ++i)
        for (Eigen::Index j = 0; j < s.defender_r.rows(); ++j)
          if ((s.attacker_r.row(i) - s.defender_r.row(j)).norm() <= p.distance) return true;
      return false;
    case SplitTrigger::Net:
      for (const auto& [a, b] : strings) {
        const MovingPoint e0{s.defender_r.row(a).transpose(), s.defender_v.row(a).transpose()};
        const MovingPoint e1{s.defender_r.row(b).transpose(), s.defender_v.row(b).transpose()};
        for (Eigen::Index i = 0; i < s.attacker_r.rows(); ++i) {
          const Vec2 r = s.attacker_r.row(i).transpose();
          if ((r - string_agent(e0, e1, r).point.position).norm() < params_.string_sensing_radius) return true;
        }
      }
      return false;
  }
  return false;
}

void SplitAdversary::part(const SwarmState& s) {
  const Eigen::Index n = s.attacker_r.rows();
  const int k = static_cast<int>(std::min<Eigen::Index>(params_.split.groups, n));
  const Vec2 center = s.attacker_r.colwise().mean().transpose();
  const Vec2 to_p = protected_area_.center - center;
  const Vec2 way = to_p.norm() > 0.0 ? Vec2(to_p.normalized()) : Vec2(Vec2::UnitX());
  // Across the way: the signed distance from the line toward P (ties by index).
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> across(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) across[static_cast<std::size_t>(i)] = cross(way, s.attacker_r.row(i).transpose() - center);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return across[a] < across[b]; });
  groups_.assign(static_cast<std::size_t>(n), 0);
  for (Eigen::Index rank = 0; rank < n; ++rank)
    groups_[static_cast<std::size_t>(order[static_cast<std::size_t>(rank)])] = static_cast<int>(rank * k / n);
  // Aim points on P's boundary, in the same order across the way.
  const double bearing = std::atan2(-way.y(), -way.x());  // of the swarm, seen from P
  std::vector<Vec2> aims;
  for (int g = 0; g < k; ++g) {
    const double f = k == 1 ? 0.0 : 2.0 * g / (k - 1) - 1.0;
    const double a = bearing + f * params_.split.aim_spread;
    aims.push_back(protected_area_.center + protected_area_.radius * Vec2(std::cos(a), std::sin(a)));
  }
  std::stable_sort(aims.begin(), aims.end(),
                   [&](const Vec2& a, const Vec2& b) { return cross(way, a - center) < cross(way, b - center); });
  finals_ = aims;
  aims_ = aims;
  const double flank = params_.split.flank;
  if (flank <= 0.0) return;
  // Group 0 has the lowest cross(way, r - centre): the right-hand side of the way, and
  // cross(way, left) = 1, so f = -1 puts its flank point to the right too.
  const Vec2 left(-way.y(), way.x());
  for (int g = 0; g < k; ++g) {
    const double f = k == 1 ? 0.0 : 2.0 * g / (k - 1) - 1.0;
    aims_[static_cast<std::size_t>(g)] = center + 0.5 * to_p + f * flank * left;
  }
}

void SplitAdversary::advance(const SwarmState& s) {
  const double reach = 0.25 * params_.split.flank;
  std::vector<Vec2>& sum = sum_;
  std::vector<int>& count = count_;
  sum.assign(aims_.size(), Vec2::Zero());
  count.assign(aims_.size(), 0);
  for (std::size_t i = 0; i < groups_.size(); ++i) {
    sum[static_cast<std::size_t>(groups_[i])] += s.attacker_r.row(static_cast<Eigen::Index>(i)).transpose();
    ++count[static_cast<std::size_t>(groups_[i])];
  }
  for (std::size_t g = 0; g < aims_.size(); ++g)
    if (count[g] > 0 && (sum[g] / count[g] - aims_[g]).norm() <= reach) aims_[g] = finals_[g];
}

}  // namespace stringnet
