// Safety of a state: the five critical ratios of the Simulations section, a sixth for
// the attackers and the strings, and the collision test ("a distance at or below its
// safety distance").
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "stringnet/flocking.hpp"
#include "stringnet/grid.hpp"
#include "stringnet/params.hpp"
#include "stringnet/scenario.hpp"
#include "stringnet/world.hpp"

namespace stringnet {

// Ratios in the paper's order: dd (R^_dd / R), ad, aa, ao (xi^m / E over the obstacles
// whose avoidance term is active, the paper's N^o), do; then as, for the attackers and
// the strings: with sensed strings R^ of the attackers' string potential over an
// attacker's distance to the nearest string (the potential is all that holds it), with
// barrier strings rho_a over that distance (1: its body touches the string, which
// holds it there). 0 where no pair is in range. E <= 0 (at the rectangle itself) is reported as kRatioCap, never
// infinity.
enum RatioIndex { kDD = 0, kAD = 1, kAA = 2, kAO = 3, kDO = 4, kAS = 5 };
constexpr int kRatioCount = 6;
constexpr double kRatioCap = 1e6;
using Ratios = std::array<double, kRatioCount>;

struct Safety {
  Ratios ratios{};
  double string_distance = INFINITY;  // the closest any attacker came to a string [m]
  bool collision = false;
  std::string reason;  // the first collision found, in words
};

// An attacker-defender collision says how fast each was closing on the other along the
// line between them (negative: moving apart), for telling which one caused it.
// A collision is any of the paper's five ratios >= 1, or an agent within its obstacle
// potential's R^ of its beta/delta-agent (where that potential is active): the
// potentials are only ever evaluated on states that pass this test. `as` >= 1 is not a
// collision: a string is no vehicle (a barrier stops the attacker, a sensed string is
// an escape once crossed), and the string term is clamped inside R^.
Safety assess(const StringNetParams& p, const World& world, const SwarmState& s,
              const std::vector<StringEdge>& strings, StringModel model, NeighborGrid& grid);

}  // namespace stringnet
