// Safety of a state: the five critical ratios of the Simulations section and the
// collision test ("a distance at or below its safety distance"), and the exact
// test for an attacker crossing a string during a step.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "stringnet/flocking.hpp"
#include "stringnet/grid.hpp"
#include "stringnet/params.hpp"
#include "stringnet/world.hpp"

namespace stringnet {

// Ratios in the paper's order: dd (R^_dd / R), ad, aa, ao (xi^m / E over the obstacles
// whose avoidance term is active, the paper's N^o), do; 0 where no pair is in range.
// E <= 0 (at the rectangle itself) is reported as kRatioCap, never infinity.
enum RatioIndex { kDD = 0, kAD = 1, kAA = 2, kAO = 3, kDO = 4 };
constexpr double kRatioCap = 1e6;

struct Safety {
  std::array<double, 5> ratios{};
  bool collision = false;
  std::string reason;  // the first collision found, in words
};

// A collision is any ratio >= 1, or an agent within its obstacle potential's R^ of its
// beta/delta-agent (where that potential is active): the potentials are only ever
// evaluated on states that pass this test.
Safety assess(const StringNetParams& p, const World& world, const SwarmState& s, NeighborGrid& grid);

// Did the attacker's center cross the string during the step? Every point moves
// linearly from its start to its end position; the crossing is a sign change of the
// (quadratic in time) cross product between the string and the attacker, at a time
// when the attacker's projection falls within the string.
bool crosses_string(const Vec2& a0, const Vec2& a1, const Vec2& p0, const Vec2& p0_end, const Vec2& q0,
                    const Vec2& q0_end);

}  // namespace stringnet
