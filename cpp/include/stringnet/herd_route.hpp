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
};

// The route for a net centre whose every obstacle keeps `growth` (and P, taken as the
// square around its disc, too). An obstacle, or P, nearer the start or r_s than
// `growth` grows only to 0.999 of that distance: the planner would otherwise drop it.
HerdRoute herd_route(const Vec2& start, const Disc& protected_area, const Disc& safe_area,
                     const std::vector<Rectangle>& obstacles, double growth);

// The largest growth with which a route exists from start to r_s with every obstacle and
// P grown fully (none within it of either end), up to `cap`; 0 if none. Bisection to 1 cm.
double widest_passage(const Vec2& start, const Disc& protected_area, const Disc& safe_area,
                      const std::vector<Rectangle>& obstacles, double cap);

// The growth a scenario's herding route keeps: the widest extent of the herding virtual
// agent's contour beyond each rectangle (herd_clearance and the superellipse's bulge)
// plus its potential's R_hat, so that a net on the route leaves that potential at rest.
double herd_route_growth(const Scenario& s, const Derived& d);

}  // namespace stringnet
