// Teams (issue 21, part 2): which defenders take which sub-swarm.
//
// Two problems from the authors' multi-swarm papers (CDC 2020, T-RO 2023), solved without
// a MIP solver:
//
// assign_teams: at the start (or when swarms appear), defenders anywhere. Swarm k needs at
// least needed[k] defenders (N_d^min of its own radius) and takes at most its share of
// the spare ones, in proportion to its need, rounded up (spare_seats); every defender
// joins one served swarm; the total travel (any cost the caller measures: time to the
// swarm's gathering place, say) is least. With the team sizes' bounds this is a
// transportation problem, and a linear assignment over one column per seat solves it
// exactly (the Hungarian method, O(n^3) in the columns): exact at every size, so no
// heuristic is needed there. The shares: least travel alone gave the spare defenders to
// the swarm they were nearest (multi_swarm: 15 defenders round 4 attackers, 4 and 5 for
// the others), a net of far-flung defenders whose strings swept attackers into others.
//
// split_line: a team still in its open line (gathering, seeking) whose swarm splits. The
// papers keep each child's team an unbroken piece of the line (their contiguity
// constraint), so a split only chooses the children's order along the line and how many
// defenders each piece has. For a given order a dynamic programme over (child, defenders
// used) finds the best sizes exactly; trying every order is exact (up to
// kExactSplitChildren children); past it the children are taken in the order of their
// centres' projections on the line, the order a split of a line naturally keeps.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "stringnet/types.hpp"

namespace stringnet {

struct TeamPlan {
  std::vector<int> team_of;  // per defender: the swarm (index into the demand) it joins; -1 none
  std::vector<int> served;   // swarms given a team, in priority order
  std::vector<int> left;     // swarms left for want of defenders, in priority order
  std::vector<std::string> left_why;  // one line per left swarm: what it needed, what was left
  double cost = 0.0;         // total travel of the chosen teams
};

// travel(j, k): defender j's cost to swarm k (finite, >= 0); needed[k] >= 1; priority:
// every swarm index once, first served first. Swarms are taken in priority order while
// their needs fit the defenders left (one that does not fit is left, the later ones are
// still tried); every defender then joins one served swarm, each served swarm k gets at
// least needed[k] and at most needed[k] + spare_seats(...), and the total travel is least (among equal totals, whichever the
// Hungarian method reaches first: deterministic, no other rule).
TeamPlan assign_teams(const Eigen::MatrixXd& travel, const std::vector<int>& needed,
                      const std::vector<int>& priority);

// The most spare seats a swarm of need `needed` takes when `spare` defenders are spare
// and the served swarms need `total_need`: ceil(spare needed / total_need).
int spare_seats(int spare, int needed, int total_need);

inline constexpr int kExactSplitChildren = 6;  // 6! = 720 orders, each a small DP

struct LineSplit {
  std::vector<int> team_of;  // per defender in line order: the child it joins
  std::vector<int> order;    // the children along the line, first to last
  double cost = 0.0;         // sum of each defender's distance to its child's centre
  bool exact = true;         // every order tried (children <= kExactSplitChildren)
};

// line: the team's defenders in line order (end to end); centres: the children's centres;
// needed[c] >= 1 defenders for child c, their sum at most the line's size. Every
// defender joins a child, each child's defenders are consecutive along the line, child c
// gets at least needed[c], and the sum of distances from each defender to its child's
// centre is least (exactly, up to kExactSplitChildren children; `exact_limit` lowers that
// limit, to measure the ordered rule's gap).
LineSplit split_line(const Points& line, const Points& centres, const std::vector<int>& needed,
                     int exact_limit = kExactSplitChildren);

}  // namespace stringnet
