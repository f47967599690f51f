// The defence's supervisor: every phase is watched against its own prediction, and a
// plan that is failing is replaced, each time said in the run's timeline
// ("replanned at t = ... s: why: what was done"). The paper's phases assume that the
// defenders reach their slots, that the swarm comes to the semicircle and that the net
// closes; in a cluttered world any of these may not happen, and without a supervisor
// the defenders hover in front of a stalled swarm until the run times out.
//
// Gathering (Defense::supervise):
//  - a defender not within b_close of its slot by its route's predicted arrival plus
//    late_margin (at least a quarter of its travel time) is late: the gathering moves
//    to another place along the expected path (the candidates start a step inward of
//    the late one), the slots are assigned again if no string has formed yet, and the
//    routes are planned again from where the defenders are;
//  - the swarm pressing on the open net (its centre within rho_df^s + rho_ac of the
//    semicircle's) for stall_time without the formation starting: the net closes round
//    the swarm from where the defenders are;
//  - the swarm past the semicircle (nearer P along its path than the semicircle's centre
//    by rho_df^s) before the formation: the same;
//  - the swarm coming no nearer P along its path by stall_distance in stall_time while
//    the semicircle waits for it (held behind an obstacle): the gathering moves to meet
//    it, outward as well as inward.
// Formation: the net not closed (or not every defender in place) by the closing arcs'
// predicted end plus late_margin (at least half their duration): the closing is planned
// again from where the defenders are, the same places (a polygon turned to other places
// moves every defender at once: the swarm went through the gaps, see docs/design.md).
// Herding: the net's centre coming no nearer S by stall_distance in stall_time: the
// herding route is planned again from where the centre is.
#pragma once

#include <string>

namespace stringnet {

// A change of plan, for the timeline: when, why and what was done.
struct PlanEvent {
  double t = 0.0;
  std::string why, what;
};

}  // namespace stringnet
