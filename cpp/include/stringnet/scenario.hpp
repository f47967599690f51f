// A defence scenario: the world (protected area P, safe area S, rectangular
// obstacles), the agents' initial states, every controller's parameters, and the
// defenders' plan (the StringNet geometry), with the rules that derive the plan's
// quantities when a scenario does not give them.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stringnet/params.hpp"
#include "stringnet/safety.hpp"
#include "stringnet/swarms.hpp"
#include "stringnet/superellipse.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

struct Disc {
  Vec2 center = Vec2::Zero();
  double radius = 1.0;
};

enum class Integrator { RK4 = 0, Euler = 1, Exact = 2 };

// What a recording does when keeping every record_every-th step would outgrow
// record_budget: keep every other recorded step and double the stride, as often as it
// takes (a run that ends early keeps its full resolution), or refuse before the run.
enum class RecordOverflow { Decimate = 0, Refuse = 1 };

// Time stepping: controls are computed at the start of each step and held over it.
struct SimulationParams {
  double dt = 0.01;           // [s]
  double duration = 600.0;    // [s]
  Integrator integrator = Integrator::RK4;  // rk4 (default), euler, or exact (zero-order hold)
  int record_every = 1;       // keep every k-th step in the result (the last step always)
  double record_budget = 512.0;  // [MiB] the most a recording may hold
  RecordOverflow record_overflow = RecordOverflow::Decimate;

  void validate(std::string_view name = "simulation") const;
};

// How a defender goes to its gathering slot: along a planned path (the shortest path
// around the obstacles, grown by the defenders' safety distance and a margin, tracked as
// a moving reference with a bounded-input speed profile), or straight at the slot with
// only the potential-field avoidance (the paper's gathering).
// Which b_d sizes the net when strategy.tracking_bound is not given: the worst case of
// the formation's linear error dynamics under the attackers' largest ACoM acceleration
// (peak_tracking_error, bounds.hpp), or Theorem 1's Lyapunov bound.
enum class TrackingRule { Peak = 0, Theorem = 1 };
enum class GatheringRoute { Planned = 0, Direct = 1 };

// How the defenders go from the semicircle to their places on the StringNet: along arcs
// around the ACoM (each role's angle and radius about r_ac move to the paper's values
// along a bounded-input reference, so no defender cuts a chord through the swarm and the
// roles keep their order around it), or straight at the places with the connectivity
// region's delta-agent alone pushing them round (the paper's eq. def_control2 as written).
enum class FormationRoute { Arcs = 0, Direct = 1 };

// Which way the semicircle closes into the polygon. The paper keeps theta_df^{s*} =
// theta_df^{g*}: D_1 moves pi / N_d and D_N almost half a turn, round one side of the
// swarm. Both ends: the same ring turned by about -pi / 2, so that D_1 and D_N go round
// opposite sides of the swarm and the closing string forms behind it; the longest arc
// is a quarter turn, and with it d_ac_max and the formation's time about halve. The turn
// is the one nearest -pi / 2 that puts a string's middle, not a defender, ahead of the
// swarm (on theta_ac*, where the attackers press; a defender there met them in the
// reference attackers' runs): -pi / 2 for even N_d (D_1 and D_N a quarter turn each),
// -pi / 2 + pi / N_d for odd (D_N a quarter turn, D_1 pi / 2 - 2 pi / N_d the other way).
enum class FormationSplit { Paper = 0, BothEnds = 1 };

// theta_df^{s*} - theta_df^{g*} for a split and N_d defenders: edge midpoints lie at
// theta_df^{s*} + 2 pi k / N_d, and theta_ac* = theta_df^{g*} + pi / 2.
inline double polygon_offset(FormationSplit split, int defenders) {
  if (split != FormationSplit::BothEnds || defenders < 1) return 0.0;
  return M_PI / 2 - 2.0 * M_PI * (defenders / 2) / defenders;
}

// How the virtual agent takes the closed net to S: along the herding route planned when
// herding starts (herd_route.hpp), or by the paper's eq. def_des_control3 alone (goal
// r_s, the obstacles' potentials pushing it round).
enum class HerdingRoute { Planned = 0, Direct = 1 };

// How many nets (multi_defense.hpp): one per sub-swarm of the attackers, each taken by
// its own team of defenders, or the paper's one net round every attacker.
enum class Teams { PerSwarm = 0, One = 1 };

// The defenders' plan. Unset quantities are derived (derive() documents each rule);
// given ones are checked against the paper's inequalities.
struct StrategyParams {
  std::optional<double> rho_ac;          // attackers' connectivity radius [m]
  std::optional<double> tracking_bound;  // b_d [m]; unset: by tracking_rule
  TrackingRule tracking_rule = TrackingRule::Peak;
  std::optional<double> rho_sn;          // StringNet radius [m]
  std::optional<double> rho_sn_max;      // largest formation footprint that passes [m]
  std::optional<double> rho_df_s;        // gathering semicircle radius [m]
  std::optional<double> rho_df_g;        // distance of the gathering center from r_p [m]
  std::optional<double> d_ac_max;        // ACoM travel during StringNet formation [m]
  std::optional<double> epsilon;         // ||r_df^g - r_ac|| < epsilon starts the formation [m]
  double b_close = 5.0;  // a defender within b_close of its place counts as there (strings, phases) [m]
  // While gathering, the expected path is re-planned from the current ACoM every
  // replan_period until the attackers reach the semicircle (||r_ac - r_df^g|| <=
  // rho_df_s + rho_ac): the flock need not take the path first predicted [s].
  double replan_period = 1.0;
  GatheringRoute gathering_route = GatheringRoute::Planned;
  // The planned paths: obstacles grown by the defenders' contour, their obstacle
  // potential's R_hat and this clearance [m] (plus path_corner_cut, which the corner
  // arcs may take back); the reference asks at most path_input u_md of its follower
  // (T-RO 2021 plans with 0.8 u_md, leaving the rest for tracking and avoidance).
  double path_clearance = 10.0;    // [m]
  double path_input = 0.8;         // of u_md [-]
  double path_fillet = 20.0;       // largest corner arc [m]
  double path_corner_cut = 5.0;    // largest distance of a corner arc from its corner [m]
  // Where to gather (gathering.hpp): the farthest formation along the expected path that
  // clears the obstacles, leaves room to close the net and that the defenders reach
  // gathering_lead before the attackers; candidates gathering_step apart.
  double gathering_lead = 10.0;    // [s]
  double gathering_step = 10.0;    // [m]
  // From the semicircle to the net (FormationRoute): the arcs' reference moves relative
  // to the ACoM at most at u_md / (2 C_d), the speed d_ac_max assumes.
  FormationRoute formation_route = FormationRoute::Arcs;
  FormationSplit formation_split = FormationSplit::BothEnds;
  HerdingRoute herding_route = HerdingRoute::Planned;
  // The supervisor (supervision.hpp): off, the paper's phases run as planned whatever
  // happens. A defender late for its slot by late_margin (or a quarter of its travel,
  // whichever is more) and a closing net late by it (or half its duration); a swarm, or
  // the herded net, that comes no nearer by stall_distance in stall_time.
  bool supervise = true;
  double late_margin = 15.0;    // [s]
  double stall_time = 30.0;     // [s]
  double stall_distance = 10.0; // [m]
  // While herding the polygon turns so that a string's middle, not a defender, faces P
  // (attackers pulled toward P slide along the strings to the net's point nearest P), its
  // places moving round the centre at no more than this share of v_md; 0: it keeps the
  // orientation it closed with (the paper's rigid formation).
  double face_p_share = 0.05;   // [-]
  // The closed net's polygon shifted and turned (net_fit.hpp) when one of its places is
  // within the slots' margin of an obstacle: at the formation's start and at each closing
  // re-plan. Off: the polygon round the (held) ACoM, as the paper has it.
  bool net_fit = true;
  // Teams (multi_defense.hpp): per_swarm, a swarm that splits while no net holds it is
  // taken by one team per part, once the new swarms have stood for team_hold. A flock
  // that parts round an obstacle closes up again: in every_world such partings lasted
  // 8-13 s, and answering them (2 s) cost 8 of 240 runs their net.
  Teams teams = Teams::PerSwarm;
  double team_hold = 15.0;      // [s]

  // Each given quantity positive and finite (the paper's inequalities: Scenario::validate).
  void validate(std::string_view name = "strategy") const;
};

// What the defenders' sensors add to the attacker states they sense inside Z_d^s:
// independent zero-mean Gaussian errors per axis, drawn from a generator seeded with
// `seed` (the same seed, the same run). Zero standard deviations: exact sensing.
struct SensingParams {
  double position_noise = 0.0;  // standard deviation [m]
  double velocity_noise = 0.0;  // standard deviation [m/s]
  std::uint64_t seed = 0;

  void validate(std::string_view name = "sensing") const;
};

// What a closed string is to the attackers. The paper: "a barrier through which the
// attackers cannot escape". Either way the strings never restrict the defenders (the
// paper's assumption), and an attacker that leaves through a gap where no string is
// (an open side of the semicircle, the net before it closes) is free to, but once the
// net is closed every attacker must be inside it.
enum class StringModel {
  Barrier = 0,  // physical: an attacker that reaches a string stops there (inelastic contact)
  Sensed = 1,   // a boundary sensed through its potential only: crossing it is an escape
};

struct StringsParams {
  StringModel model = StringModel::Barrier;

  void validate(std::string_view /*name*/ = "strings") const {}  // an enum: nothing else to check
};

struct Scenario {
  SimulationParams simulation;
  StringNetParams params;
  Disc protected_area;  // P
  Disc safe_area;       // S
  // More safe areas ([[safe_areas]] after the first): each team herds its net to the
  // nearest one no other team is taking its net to (the one net of Teams::One, to S).
  std::vector<Disc> extra_safe_areas;
  std::vector<Rectangle> obstacles;
  Points attacker_positions, attacker_velocities;
  Points defender_positions, defender_velocities;
  double sensing_radius = 1.0;  // rho_d^s of Z_d^s around r_p [m]
  SensingParams sensing;
  StrategyParams strategy;
  StringsParams strings;
  SafetyParams safety;  // the filter on the defenders' inputs (safety.hpp)
  SwarmsParams swarms;  // how sub-swarms are found and tracked (swarms.hpp)

  // Numeric rules and geometry, naming the scenario key: ParameterError. A start state
  // in collision (agents within a safety distance of each other or of an obstacle) is
  // not an input error: the run ends at t = 0 as a collision, and broken_assumptions()
  // says so before it starts.
  void validate() const;
};

// The plan's quantities in use, given or derived.
struct Derived {
  double v_ma = 0, v_md = 0;    // top speeds u/C_d [m/s]
  double rho_ac = 0;
  double b_d_theorem = 0;       // Theorem 1's bound
  double b_d_peak = 0;          // the worst case of the formation's error dynamics (bounds.hpp)
  double b_d = 0;               // in use
  double rho_sn = 0, rho_sn_max = 0, rho_df_s = 0, rho_df_g = 0, d_ac_max = 0, epsilon = 0, b_close = 0;
  double u_md_h = 0;            // the virtual agent's input bound u_md^h
  double rho_bar = 0;           // Theorem 2
  double herd_clearance = 0;    // virtual agent's contour clearance: rho_sn + rho_d + rho_bar + margin
  int n_d_min = 0;              // 0: no StringNet fits (rho_sn_max <= rho_ac + 2 b_d)
};

// Rules (v_ma = u_ma/C_d, v_md = u_md/C_d, N_a attackers, N_d defenders):
//   rho_ac     = max(initial spread about the ACoM, (R^_aa + R~_aa) sqrt(N_a) / 2) + R^_aa
//   b_d        = by strategy.tracking_rule: peak_tracking_error (default) or Theorem 1, with
//                the formation gains (c0 for Theorem 1) and disturbance bound
//   rho_sn     = rho_ac + b_d + formation.connectivity.blend.hi, or rho_sn_max - b_d if
//                that is smaller and still above rho_ac + b_d (rho_sn_max derived again);
//                where no rho_sn fits the paper's interval, rho_ac + b_d + b_close, the
//                tightest net that holds the swarm
//   rho_sn_max = min(rho_s, the widest disc that passes from the expected gathering
//                center to r_s around the obstacles and P - rho_bar - herding.obstacle.clearance)
//                - rho_d (the widest net any herding route carries, herd_route.hpp)
//   rho_df_s   = rho_sn
//   d_ac_max   = 2 v_ma (largest arc a defender travels from its slot to its polygon place,
//                with the formation_split's polygon) / v_md
//   rho_df_g   = rho_p + d_ac_max + rho_sn + rho_d + rho_bar + herding.protected_area.blend.hi
//   u_md_h     = herding.max_accel_herd, or herding.herd_fraction u_ma
//   epsilon    = rho_df_s - R^_ad: the ACoM inside the semicircle's circle (attackers pressed
//                against the semicircle keep their center short of r_df^g)
Derived derive(const Scenario& s);

// The defenders a swarm's net needs (a team's size, multi_defense.hpp): the paper's
// N_d^min where a net fits (rho_sn_max > rho_ac + 2 b_d), three at least; where none
// does, the fewest sides of the tightest net (the derived rho_sn) whose inscribed circle
// holds rho_ac itself (net_defenders with b_d = 0: that rule gives up Theorem 2's
// margins already).
int defenders_needed(const Derived& d);

// rho_ac's rule above for a swarm at `positions` (at least one row), and its lattice
// term alone for n attackers: the radius of a compact flock of that many.
double connectivity_radius(const StringNetParams& p, const Points& positions);
double compact_radius(const StringNetParams& p, Eigen::Index n);

// S, then the extra safe areas.
std::vector<Disc> safe_areas(const Scenario& s);

// The attackers' expected path from `from` to r_p, as the defence predicts it: the
// shortest path round the obstacles grown by the attackers' clearance plus their
// beta-potential's safety distance R_hat.
std::vector<Vec2> expected_path(const Scenario& s, const Vec2& from);

// Every assumption of the paper that the scenario breaks, one sentence each.
std::vector<std::string> broken_assumptions(const Scenario& s, const Derived& d);

// Can S hold the closed net with b_d to spare (rho_s >= rho_sn + b_d + rho_d)? Else the
// run's goal is `contained`: every attacker inside S with the net closed round them.
bool safe_area_holds_net(const Scenario& s, const Derived& d);

// Which guarantee of the paper each rule that stands in for a broken inequality gives up,
// one sentence each (the summary's `given_up`, `stringnet params`).
std::vector<std::string> given_up(const Scenario& s, const Derived& d);

}  // namespace stringnet
