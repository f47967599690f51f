// Sub-swarms of the attackers (issue 21, part 1): DBSCAN over the attackers' positions and
// velocities, and a tracker that keeps each swarm's id over time and says when swarms
// split, merge, form or disperse. The clustering follows the authors' multi-swarm papers
// (CDC 2020, T-RO 2023): a weighted state distance d^2 = |dr|^2 + phi |dv|^2 with
// phi = velocity_horizon^2, min_points = 3, noise and groups below min_points "unclustered".
//
// The eps question (CDC 2020's Lemma 1 prints rho_bar / (N_a - 1), T-RO 2023 uses
// 2 rho_bar / (N_a - 1)): a DBSCAN cluster is connected by links of length <= eps, so from
// any member i the BFS layers of that graph hold at least one member each and the hop
// counts from i sum to at most 0 + 1 + ... + (n - 1). Hence |r_i - r_c| <= (1/n) sum_j
// |r_i - r_j| <= eps (n - 1) / 2 about the cluster's centre r_c, tight for n members
// evenly spaced on a line. A cluster of n <= N_a attackers therefore fits a net holding
// radius rho_bar whenever eps <= 2 rho_bar / (N_a - 1): T-RO 2023's form is the exact
// sufficient condition, CDC 2020's is twice as strict as it needs to be.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stringnet/grid.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

struct ClusterRule {
  double eps = 60.0;              // DBSCAN's neighbourhood in the weighted state distance [m]
  int min_points = 3;             // a core point has this many members within eps, itself included
  double velocity_horizon = 0.5;  // sqrt(phi) [s]: a velocity difference counts as the gap it opens in this time
  void validate(std::string_view name = "ClusterRule") const;
};

// The scenario's [swarms] table: how the referee (and, later, the defence) finds the
// sub-swarms. eps defaults to the attackers' neighbour radius G_a (their flocking's
// proximity net: attackers farther apart do not flock together). The net-geometry eps
// above (guaranteed_eps) is reported beside it: for the paper-scale swarms it is below
// the flock's own lattice spacing (cdc2019: 33 m against neighbours 36-40 m apart), so
// that DBSCAN with it would call a compact flock noise.
struct SwarmsParams {
  std::optional<double> eps;      // [m]; not given: attackers.neighbor_radius
  int min_points = 3;             // fewer attackers are unclustered (a net holds a group, not a pair)
  double velocity_horizon = 0.5;  // sqrt(phi) [s]
  double period = 1.0;            // DBSCAN runs at least this often [s]
  double check_period = 0.1;      // each swarm's radius is measured this often [s]
  void validate(std::string_view name = "SwarmsParams") const;
};

// DBSCAN labels: 0, 1, ... by the lowest member index of each cluster; -1 for attackers
// left unclustered (noise, or a cluster with fewer than min_points members). The grid
// is rebuilt over r with cells of eps (a weighted distance <= eps needs |dr| <= eps).
std::vector<int> cluster_attackers(const Points& r, const Points& v, const ClusterRule& rule, NeighborGrid& grid);
// The same for a rule already validated (the tracker's, checked once when it is made):
// its checks name their fields, which costs a string each time.
std::vector<int> cluster_validated(const Points& r, const Points& v, const ClusterRule& rule, NeighborGrid& grid);

// What one clustering needs besides its labels, kept by the caller from run to run so
// that a run allocates nothing once its buffers have grown (the tracker runs each second).
struct ClusterScratch {
  std::vector<int> near_start, near;  // each attacker's neighbours: near[near_start[i] .. near_start[i + 1])
  std::vector<int> queue, size, first, order, renumber;
};
// cluster_validated into `label`, with `scratch`'s buffers.
void cluster_into(const Points& r, const Points& v, const ClusterRule& rule, NeighborGrid& grid,
                  ClusterScratch& scratch, std::vector<int>& label);

// The largest swarm radius that n defenders' net can hold: the regular n-gon of radius
// rho_sn_max - b_d whose inscribed circle holds the swarm with b_d to spare (the rule of
// minimum_defenders, solved for the radius); <= 0 when no such net exists.
double holdable_radius(int defenders, double b_d, double rho_sn_max);

// The eps that guarantees every cluster of at most n_attackers fits radius rho_bar
// (the bound above): 2 rho_bar / (n_attackers - 1); infinite for a single attacker.
double guaranteed_eps(double rho_bar, int n_attackers);

struct Swarm {
  int id = 0;
  std::vector<int> members;  // attacker indices, ascending
  Vec2 center = Vec2::Zero(), velocity = Vec2::Zero();
  double radius = 0.0;  // largest member distance from the centre [m]
  // A re-clustering is due once the radius passes this: the bound eps (n - 1) / 2 that
  // its own n members met when it was found.
  double radius_limit = 0.0;
};

struct SwarmEvent {
  double t = 0.0;
  // "split": `from` = {parent}, `into` = the children (the parent's id first: the child
  // with most of its members keeps it); "merge": `from` = the swarms joined, `into` =
  // {survivor} (the one that brought most members keeps its id); "formed": `from` empty,
  // a new swarm of attackers never in one; "dispersed": `into` empty, a swarm whose
  // members are all unclustered now; "regrouped": `from` = `into` = {id}, a dispersed
  // swarm whose attackers (most of the new one's) are together again.
  std::string kind;
  std::vector<int> from, into;
};

// Keeps the swarms over time. update() is cheap between re-clusterings: every
// `check_period` it measures each swarm's radius; DBSCAN runs again on every attacker
// when a radius passes its limit or `period` has passed since the last run, and the new
// clusters are matched to the old swarms by the members they share.
class SwarmTracker {
 public:
  SwarmTracker(ClusterRule rule, double period, double check_period);
  // Returns true when the attackers were clustered again at this call.
  bool update(double t, const Points& r, const Points& v);

  const std::vector<Swarm>& swarms() const { return swarms_; }
  const std::vector<int>& unclustered() const { return unclustered_; }
  const std::vector<SwarmEvent>& events() const { return events_; }
  int largest_count() const { return largest_count_; }  // most swarms at once so far
  const ClusterRule& rule() const { return rule_; }

 private:
  void recluster(double t, const Points& r, const Points& v);
  void measure(Swarm& s, const Points& r, const Points& v) const;

  ClusterRule rule_;
  double period_, check_period_;
  double last_run_ = -1e300, last_check_ = -1e300;
  int next_id_ = 0;
  int largest_count_ = 0;
  NeighborGrid grid_;
  std::vector<Swarm> swarms_;
  std::vector<int> unclustered_;
  std::vector<int> last_of_;  // each attacker's last swarm id (-1: never in one)
  std::vector<SwarmEvent> events_;
  // recluster()'s working buffers, kept so that a re-clustering allocates only for the
  // events it records (and when the swarms outgrow them).
  ClusterScratch scratch_;
  std::vector<int> label_, old_of_, id_of_, list_;
  std::vector<std::vector<int>> members_;
  std::vector<char> alive_, kept_, seen_;
  std::vector<std::array<int, 3>> overlap_;  // (old id, new cluster, shared members), by (old id, new cluster)
  std::vector<std::array<int, 3>> pairs_;    // (-shared, old id, new cluster)
  std::vector<Swarm> next_;
};

}  // namespace stringnet
