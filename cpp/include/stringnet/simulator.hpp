// The closed loop: attackers flocking toward P, defenders gathering, closing the
// StringNet and herding it to S, stepped at a fixed dt.
//
// Each step: the controls are computed from the state at its start and held; the
// dynamics are integrated; barrier strings stop the attackers that reach them; then
// the events are judged on the new state and on the sweep of the step, in this order:
// collision, escaped, breached, herded; and only then may phases and strings change.
// A collision is judged before any potential is evaluated (the start state and every
// state set from outside included), so no run produces NaN or infinity and no state
// makes step() throw.
//
// escaped: with sensed strings, an attacker's centre crossed a string during the step;
// with either model, once the net is closed an attacker is outside its polygon.
// herded: the net is closed and every attacker and every defender is wholly inside S
// (Theorem 2 brings the whole formation into S, rho_s > rho_sn^max).
// contained: where S cannot hold the net (safe_area_holds_net), the net is closed and
// every attacker is wholly inside S: Theorem 2's stronger claim is given up.
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "stringnet/adversary.hpp"
#include "stringnet/barrier.hpp"
#include "stringnet/defense.hpp"
#include "stringnet/metrics.hpp"
#include "stringnet/multi_defense.hpp"
#include "stringnet/scenario.hpp"
#include "stringnet/swarms.hpp"
#include "stringnet/world.hpp"

namespace stringnet {

enum class Outcome { Running = -1, Collision = 0, Escaped = 1, Breached = 2, Herded = 3, Timeout = 4, Contained = 5 };

const char* outcome_name(Outcome o);

// What a run keeps: every `every`-th step (and the first and last), flattened
// row-major: positions are [step][agent][xy]. `every` starts at record_every and
// doubles each time the recording would outgrow simulation.record_budget.
struct Recording {
  int n_attackers = 0, n_defenders = 0;
  long every = 1;
  std::vector<double> time;
  std::vector<double> attacker_r, attacker_v, attacker_u;
  std::vector<double> defender_r, defender_v, defender_u;
  std::vector<double> acom, herd;    // [step][xy]: ACoM estimate, virtual agent
  std::vector<double> ratios;        // [step][kRatioCount]
  std::vector<std::uint8_t> phase;   // Phase per step
  std::vector<std::uint8_t> strings; // [step][N_d]: edge k joins roles k and k + 1 (the one net's)
  // [step][N_d], every net: the defender each defender's string leads to (-1: none), and
  // the team each defender is in (-1: none; 0 while the one net runs).
  std::vector<std::int16_t> links, team;
  std::size_t steps() const { return time.size(); }
  // Keep recorded steps 0, 2, 4, ... and double `every`.
  void keep_every_other();
};

// How much one recorded step holds, and how a run's recording is laid out before it
// starts: `every` the stride it starts with, `capacity` the most steps the budget holds,
// `planned` the steps the full duration would record at that stride, `bytes` their size.
std::size_t recording_step_bytes(int n_attackers, int n_defenders);
struct RecordingPlan {
  long every = 1, capacity = 0, planned = 0;
  double bytes = 0.0;
  bool fits() const { return planned <= capacity; }
};
// ParameterError naming simulation.record_budget when it cannot hold the first and last
// steps, or (record_overflow = refuse) the planned recording.
RecordingPlan plan_recording(const Scenario& s);

// Steps at which each agent's input was at its bound, per phase (Phase order). The
// proofs of Theorems 1 and 2 assume unsaturated defenders.
// `filtered`: steps at which the safety filter changed each defender's input.
struct SaturationCounts {
  std::array<long, 4> steps{};
  std::array<std::vector<long>, 4> defenders, attackers, filtered;
};

// Where the safety filter found no input that held every barrier (safety.hpp): how
// many defender-steps, the first time, and that step's defender and hazards in words.
struct FilterReport {
  bool on = false;
  long infeasible = 0;
  std::optional<double> first_time;
  std::string first;
};

struct RunSummary {
  Outcome outcome = Outcome::Running;
  std::string reason;
  double t_final = 0.0;
  long steps = 0;  // steps integrated
  PhaseTimes phase_times;
  Ratios max_ratios{};
  int attackers_in_safe_area = 0;
  std::vector<int> roles;  // roles[k]: defender playing D_{k+1}
  Vec2 gathering_center = Vec2::Zero();
  GatheringChoice gathering;  // the formation chosen along the expected path (found = false: the paper's rule)
  double path_heading = 0.0;
  std::vector<Vec2> expected_path;
  TrackingErrors tracking_errors;  // measured: compare with b_d
  std::vector<std::vector<Vec2>> defender_routes;  // planned routes to the slots, role order (the first plan)
  // The herding route (herd_route.hpp), planned when herding started: planned = false
  // before that or with strategy.herding_route = direct; found = false: none existed.
  struct HerdingRoute {
    bool planned = false, found = false;
    double length = 0.0, duration = 0.0;  // of the tracked reference [m], [s]
    double share = 1.0;                   // of the net's clearance the route keeps (below 1: the widest)
    std::vector<Vec2> path;               // the reference, sampled
  } herding_route;
  double wall_seconds = 0.0;
  int defenders_in_safe_area = 0;
  ContactStats contacts;
  double closest_string = INFINITY;  // the closest an attacker's centre came to a string [m]
  // The defence's robustness margin: the closest any attacker's centre came to P's
  // boundary over the run's steps, which attacker and when (negative: inside P, which
  // ends the run as a breach; attacker -1: no step judged). What `stringnet attack` minimises.
  struct ProtectedMargin {
    double distance = INFINITY;  // [m]
    int attacker = -1;
    double t = 0.0;  // [s]
  } protected_margin;
  SaturationCounts saturation;
  FilterReport safety_filter;
  std::vector<PlanEvent> replans;  // the supervisor's changes of plan, in time order
  // [attackers] strategy = "split": when the swarm split (unset: it has not) and into how many groups.
  std::optional<double> attackers_split;
  int attacker_groups = 1;
  // The attackers' sub-swarms as the referee sees them (true states, swarms.hpp): the
  // eps in use and the net geometry's guaranteed one, every split, merge, formation and
  // dispersal, and the swarms at the last clustering.
  struct SwarmReport {
    double eps = 0.0, eps_guaranteed = 0.0;
    int largest_count = 0;
    double last_clustered = 0.0;
    std::vector<SwarmEvent> events;
    std::vector<Swarm> swarms;
    std::vector<int> unclustered;
  } swarms;
  // The teams (multi_defense.hpp): every team formed, dissolved ones too (empty while
  // the one net ran throughout), and the attackers no team takes.
  std::vector<TeamReport> teams;
  std::vector<int> untaken;
  // The recording's final stride (record_every doubled `decimations` times to stay
  // within simulation.record_budget) and its steps; zeros when nothing was recorded.
  struct RecordingStats {
    long every = 0, steps = 0, decimations = 0;
  } recording;
};

class Simulator {
 public:
  // Validates the scenario (ParameterError naming the key) and sets up t = 0.
  explicit Simulator(Scenario scenario);

  // One step; returns false once the run has ended (an event or the duration).
  bool step();
  // Steps until the end, recording if `record` is set.
  RunSummary run(Recording* record);

  // Replace the defenders' (or attackers') states with measured ones before the next
  // step: the MAVLink bridge steps the loop on vehicles' telemetry. Rows must match and
  // values be finite (ParameterError). The next step() judges the new state first: a
  // collision in it ends the run.
  void set_defenders(const Points& r, const Points& v);
  void set_attackers(const Points& r, const Points& v);
  // The inputs applied over the last step (computed from the state at its start).
  const Points& defender_controls() const { return u_def_; }
  const Points& attacker_controls() const { return u_att_; }
  // The one net the run starts with (teams_active(): the teams took over from it).
  const Defense& defense() const { return defense_; }
  const MultiDefense& teams() const { return teams_; }
  bool teams_active() const { return teams_.active(); }
  const Ratios& ratios() const { return ratios_; }

  const Scenario& scenario() const { return scenario_; }
  const Derived& derived() const { return derived_; }
  double time() const { return t_; }
  const SwarmState& state() const { return state_; }
  Phase phase() const { return teams_.active() ? teams_.phase() : defense_.phase(); }
  Outcome outcome() const { return summary_.outcome; }
  const RunSummary& summary() const { return summary_; }
  // The defence's plan (roles, gathering, routes) copied into a summary.
  void plan_into(RunSummary& out) const;
  // The phase times: the one net's, or with teams, each phase when the last team reached it.
  PhaseTimes phase_times() const;

 private:
  void judge(const SwarmState& before, const std::vector<StringEdge>& strings);
  bool judge_collision(const std::vector<StringEdge>& strings, const char* when);
  void resolve_contacts(const SwarmState& before);
  bool escaped_through(const SwarmState& before, const std::vector<StringEdge>& strings);
  bool outside_net();
  bool outside_team_nets();
  std::vector<StringEdge> strings() const { return teams_.active() ? teams_.strings() : defense_.strings(); }
  // The same into `out`, whose capacity a step reuses (one net: no allocation).
  void strings(std::vector<StringEdge>& out) const;
  // Inside any safe area, wholly.
  bool in_safe_area(const Vec2& r, double body) const;
  void count_saturation();
  void record_into(Recording& rec) const;

  Scenario scenario_;
  Derived derived_;
  World world_;
  Defense defense_;
  MultiDefense teams_;
  SwarmState state_;
  // Buffers a step reuses, so that the one net's steps allocate nothing once running:
  // the state at the step's start, the strings (at its start, then after the update),
  // the barrier strings, a closed net's polygon.
  SwarmState before_;
  std::vector<StringEdge> strings_;
  std::vector<BarrierString> barrier_strings_;
  std::vector<Vec2> polygon_;
  Vec2 herd_r_ = Vec2::Zero(), herd_v_ = Vec2::Zero();
  Points u_att_, u_def_;
  FilterStep filtered_;  // what the safety filter did in the last step
  Vec2 u_herd_ = Vec2::Zero();
  NeighborGrid grid_;
  SwarmTracker swarm_tracker_;
  SplitAdversary adversary_;
  void track_swarms();
  Ratios ratios_{};
  BarrierContacts contacts_;
  bool holds_net_ = true;  // S can hold the net: herded is the goal, else contained
  bool net_was_closed_ = false, state_set_ = false;
  std::vector<Vec2> team_polygon_;  // outside_team_nets()' polygon, its buffer kept
  double t_ = 0.0;
  long step_index_ = 0, total_steps_ = 0;
  RunSummary summary_;
};

}  // namespace stringnet
