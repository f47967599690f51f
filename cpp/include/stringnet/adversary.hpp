// The adversary that splits on purpose ([attackers] strategy = "split", issue 21): the
// flock of the paper until its trigger (SplitParams), then `groups` groups, each flying
// at its own aim point on P's boundary and flocking only with its own group.
//
// At the split, the attackers are ordered across their way to P (the signed distance
// of each from the line through their centre toward P's centre) and cut into
// contiguous groups whose sizes differ by at most one; the aim points are spread
// evenly over +-aim_spread about the swarm's bearing from P, on P's boundary, and given
// to the groups in the same order across the way (no two groups' courses cross). With
// split.flank, each group's first aim is its flank point (halfway to P, beside the way
// in the same order), its aim on P's boundary once its centre is within a quarter of
// flank of it. All of it follows from the state at the split: the same run splits the
// same way.
#pragma once

#include <optional>
#include <vector>

#include "stringnet/flocking.hpp"
#include "stringnet/params.hpp"
#include "stringnet/scenario.hpp"

namespace stringnet {

class SplitAdversary {
 public:
  SplitAdversary(const FlockingParams& p, const Disc& protected_area) : params_(p), protected_area_(protected_area) {}

  // Between steps, with the state at time t: split once the trigger holds (`detected`:
  // the defence has detected the swarm). True on the update that splits.
  bool update(double t, const SwarmState& s, const std::vector<StringEdge>& strings, bool detected);

  bool split() const { return split_time_.has_value(); }
  const std::optional<double>& split_time() const { return split_time_; }
  // After the split: each attacker's group, and each group's aim point now.
  const std::vector<int>& groups() const { return groups_; }
  const std::vector<Vec2>& aims() const { return aims_; }

 private:
  bool triggered(const SwarmState& s, const std::vector<StringEdge>& strings, bool detected) const;
  void part(const SwarmState& s);

  FlockingParams params_;  // a copy: small, and no reference to outlive
  Disc protected_area_;
  std::optional<double> split_time_;
  std::vector<int> groups_;
  std::vector<Vec2> aims_;
  std::vector<Vec2> finals_;  // each group's aim on P's boundary (aims_ holds its flank point until it is there)
  std::vector<Vec2> sum_;     // advance()'s per-group sums and counts, kept between steps
  std::vector<int> count_;
  void advance(const SwarmState& s);
};

}  // namespace stringnet
