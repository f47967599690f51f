// Where to gather: the semicircular formation of the Gathering section placed along the
// attackers' expected path, as far from P as it fits.
//
// Candidates are points of the expected path (from the ACoM toward P), every `step`
// metres of arc length, from the ACoM side inward to the paper's rho_df^g from P
// (rho_df^g > rho_p + d_ac_max is the least the formation phase needs). The first that
// fits wins:
//  (a) every slot keeps the slot margin from every obstacle rectangle, and every string
//      between neighbouring slots the string margin (Assumption 1a, made geometric);
//  (b) the defenders get there first: the attackers need (their distance along the path
//      to the formation's centre, less rho_df^s) / v_ma; each defender, going straight
//      at the planning speed to the slot the least-total-distance assignment gives it,
//      needs its distance over that speed, and the whole formation must be in place
//      `lead` seconds before the attackers;
//  (c) there is room to close the net: the disc of radius rho_sn + b_d + rho_d keeps the
//      string margin from every obstacle round the centre and round every point of the
//      path up to epsilon before it (the net closes round the ACoM, which starts the
//      formation anywhere within epsilon of the centre, coming along the path).
// With none, the fitting formation that the defenders reach first with the most lead
// short of `lead` (its lead reported). With none either, the formation whose worst
// condition is least broken (degraded): each condition's slack in metres (a: the slots'
// and strings' distance from the obstacles beyond their margins; b: the lead beyond
// `lead` times v_ma, how much farther the swarm is when the defenders are in place; c:
// the room round the centres beyond the room asked; and the distance from P beyond the
// paper's rho_df^g), the candidates running on inward to where the semicircle would
// reach P; the least slack is the candidate's score, the highest score wins (ties: the
// farther from P), and `broken` names the conditions it breaks. found = false only where
// the path gives no candidate at all (the ACoM already that close to P).
#pragma once

#include <string>
#include <vector>

#include "stringnet/scenario.hpp"
#include "stringnet/superellipse.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

struct GatheringRules {
  double rho_df_s = 1.0, rho_df_g = 1.0, rho_sn = 1.0, b_d = 0.0, rho_d = 0.5;
  double epsilon = 0.0;        // the formation starts with the ACoM this close to the centre [m]
  double v_ma = 1.0;           // attackers' top speed [m/s]
  double defender_speed = 1.0; // the defenders' planning speed [m/s]
  double slot_margin = 0.0, string_margin = 0.0;  // [m]
  double lead = 10.0;          // [s]
  double step = 10.0;          // [m] between candidates
  double farthest = 1e300;     // no candidate farther from P along the path [m]
  double nearest = 0.0;        // no degraded candidate nearer P along the path [m] (the semicircle clear of P)
  int defenders = 2;
};

struct GatheringChoice {
  bool found = false;
  bool degraded = false;           // no candidate meets (a)-(c) with some lead: the least broken
  Vec2 center = Vec2::Zero();
  Vec2 direction = Vec2::UnitX();  // the path's direction of travel there (theta_ac*)
  double from_p = 0.0;             // its distance from P along the path [m]
  double lead = 0.0;               // how long before the attackers the defenders are in place [s]
  std::string broken;              // degraded: the conditions it breaks, in words
};

// The slot angles of the semicircle for a path direction: theta_df^{g*} + pi k / (N_d - 1).
std::vector<Vec2> gathering_slots(const Vec2& center, const Vec2& direction, double rho_df_s, int defenders);

// `path` runs from the ACoM to P (its last point).
GatheringChoice choose_gathering(const std::vector<Vec2>& path, const std::vector<Rectangle>& obstacles,
                                 const Points& defenders, const GatheringRules& rules);

// The rules for a scenario and its plan (the margins as the defenders' routes use them).
GatheringRules gathering_rules(const Scenario& s, const Derived& d);

}  // namespace stringnet
