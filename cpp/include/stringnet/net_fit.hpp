// Where the closed StringNet can stand: the regular polygon of the formation phase
// (radius rho_sn, N_d places) shifted and turned off its nominal centre when some place
// of the nominal one cannot be reached (issue 20: a swarm stopped beside an obstacle,
// the places behind the obstacle's wall, the net never closes).
//
// A polygon fits when, with margins in metres (each condition's slack, the least of
// them its score):
//  (a) every place keeps `place_margin` from every obstacle rectangle (the defenders'
//      safety zone: a place inside it cannot be reached);
//  (b) no string (polygon side) comes within `p_clearance` of P's centre (the net never
//      takes part of P in: an attacker inside it would be in P);
//  (c) every sensed attacker is inside the polygon at least `attacker_margin` from every
//      side, and every place that margin outside the swarm's region (the disc the
//      formation's delta-agent keeps the defenders out of: a place inside it cannot be
//      reached either).
// Strings may pass over an obstacle: they are taut lines above it (the model has no
// string-obstacle contact), only the defenders at their ends must stay clear.
//
// The nominal polygon is kept whenever its places keep their margin (a): the kind
// worlds fly as before. Else the candidates are the shifts on rings `step` apart out to
// `search_radius` (directions `step` apart along each ring) and `turns` turns evenly
// over one side's angle (2 pi / N_d; a whole side would hand every role its
// neighbour's place); among those that fit, the one whose farthest defender has the
// least way to its place wins (ties: the smaller shift). None fits: of those that keep
// (b) and (c), the one whose places come nearest their margin, if nearer than the
// nominal's; else the nominal (a net that takes P in, or leaves an attacker out, is
// worse than one that does not close).
#pragma once

#include <string>
#include <vector>

#include "stringnet/scenario.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

struct NetFitRules {
  double rho_sn = 1.0;
  int defenders = 3;
  double place_margin = 0.0;     // (a) [m]
  double p_clearance = 0.0;      // (b): from P's centre [m]
  double attacker_margin = 0.0;  // (c) [m]
  double search_radius = 0.0;    // largest shift tried [m]
  double step = 5.0;             // between rings and along them [m]
  int turns = 6;
};

struct NetFit {
  bool moved = false;   // not the nominal polygon
  bool fits = false;    // (a)-(c) all hold
  Vec2 shift = Vec2::Zero();
  double turn = 0.0;    // [rad], added to the polygon's base angle
  double score = 0.0;   // the least slack of (a)-(c) [m]
  std::string broken;   // the conditions the chosen polygon breaks, in words ("" if it fits)
};

// Place k of the polygon round `center`: center + rho_sn (cos, sin)(base + pi (2k + 1) / N).
Vec2 net_place(const Vec2& center, double base, double rho_sn, int defenders, int k);

// The slack of (a)-(c) for one polygon, each in metres; `broken` (when given) names the
// conditions below zero.
struct NetSlack {
  double places = 0.0, protected_area = 0.0, attackers = 0.0;
  double score() const;
};
NetSlack net_slack(const Vec2& center, double base, const NetFitRules& rules, const std::vector<Vec2>& attackers,
                   const Disc& swarm, const std::vector<Rectangle>& obstacles, const Disc& protected_area);

// `defenders[k]`: where role k's defender is now.
NetFit fit_net(const Vec2& center, double base, const NetFitRules& rules, const std::vector<Vec2>& defenders,
               const std::vector<Vec2>& attackers, const Disc& swarm, const std::vector<Rectangle>& obstacles,
               const Disc& protected_area);

}  // namespace stringnet
