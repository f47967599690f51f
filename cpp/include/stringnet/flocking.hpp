// The attackers' flocking controller, eq. (att_flock_control): the gamma-agent term
// toward r_p, the neighbour terms over G_a, the beta-agent obstacle terms, defender
// avoidance and string avoidance, saturated at u_ma. The attackers know nothing of
// the defenders' plan: only the defenders and strings they sense.
//
// G_a (left open by the paper): attackers closer than neighbor_radius are neighbours,
// one edge class with the blended term `neighbor` (R^_aa, R~_aa and the reference's
// doublet). The gamma-agent term is k_a^r (r_p - r_ai) - k_v v_ai.
#pragma once

#include <utility>
#include <vector>

#include "stringnet/grid.hpp"
#include "stringnet/params.hpp"
#include "stringnet/world.hpp"

namespace stringnet {

// A string between two defenders (indices into the defenders' arrays).
using StringEdge = std::pair<int, int>;

struct SwarmState {
  Points attacker_r, attacker_v, defender_r, defender_v;
};

// A split swarm (adversary.hpp): each attacker's group and each group's aim point.
struct SplitGroups {
  const std::vector<int>* group = nullptr;
  const std::vector<Vec2>* aim = nullptr;
};

// Writes each attacker's input into u (N_a x 2). `grid` is rebuilt here. With `split`,
// each attacker's gamma-agent is its group's aim point instead of r_p, and its
// neighbours those of its group, and another group's attackers only while nearer than
// the lattice's spacing R^ + R~ (there the potential only repels: no attacker flies
// through another).
// Precondition (checked by the simulator before every step): no attacker is at or
// inside a safety distance of another attacker, a defender or an obstacle contour.
void attacker_controls(const FlockingParams& p, const EnvironmentParams& env, const World& world, const SwarmState& s,
                       const std::vector<StringEdge>& strings, NeighborGrid& grid, Points& u,
                       const SplitGroups& split = {});

}  // namespace stringnet
