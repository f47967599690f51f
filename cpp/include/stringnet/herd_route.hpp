// The herding route: where the closed net's centre goes from where herding starts to
// r_s (Theorem 2 made a plan). The net sweeps a disc of radius rho_sn + rho_d + rho_bar
// around the virtual agent, so the route is the shortest path for a point around the
// obstacles, and around P, grown by that footprint plus a margin; where two grown
// obstacles overlap the gap between them is narrower than the net and the route goes
// round. The virtual agent tracks the route with a bounded-input speed profile
// (reference.hpp) and then settles in S under the paper's law.
#pragma once

#include <vector>

#include "stringnet/scenario.hpp"
#include "stringnet/superellipse.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

struct HerdRoute {
  std::vector<Vec2> path;  // from the start to r_s
  bool found = false;      // false: no route; `path` is the straight segment
  double share = 1.0;      // the share of the growths the route keeps (below 1: the widest, narrower than the net)
};

// The route for a net centre that keeps growths[k] from obstacle k and `p_growth` from
// P (taken as the square around its disc). A start within P's grown square first goes
// straight out of it along P's bearing (the net clears P by the whole growth from
// there on). An obstacle whose grown box would hold the start or r_s grows only to 0.999
// of that box distance: the planner would drop it.
HerdRoute herd_route(const Vec2& start, const Disc& protected_area, const Disc& safe_area,
                     const std::vector<Rectangle>& obstacles, const std::vector<double>& growths, double p_growth);

// The largest growth with which a route exists from start to r_s with every obstacle and
// P grown fully (none within it of either end), up to `cap`; 0 if none. Bisection to 1 cm.
double widest_passage(const Vec2& start, const Disc& protected_area, const Disc& safe_area,
                      const std::vector<Rectangle>& obstacles, double cap);

// The growth a scenario's herding route keeps from each obstacle: the widest extent of
// the herding virtual agent's contour (world.hpp's herd_contour) beyond the rectangle
// plus its potential's R_hat; and from P: Theorem 2's footprint
// rho_sn + rho_d + rho_bar plus the P term's R_hat.
std::vector<double> herd_route_growths(const Scenario& s, const Derived& d);
double herd_route_p_growth(const Scenario& s, const Derived& d);

// A scenario's herding route from `start`: those growths plus path_corner_cut (what the
// reference's corner arcs may cut back). None keeps them (a gap on the way narrower
// than the net, where no rho_sn fits): the widest, every growth scaled by the largest
// share that leaves a way (bisection to 0.1 %): the route of most clearance, which
// the net's footprint overlaps (the rule the summary's given_up names: the filter keeps
// the defenders off the obstacles and the net gives way).
HerdRoute herd_route(const Vec2& start, const Scenario& s, const Derived& d);

}  // namespace stringnet
