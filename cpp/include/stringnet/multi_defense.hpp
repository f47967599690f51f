// Several StringNets at once (issue 21, part 3): one team of defenders per sub-swarm of
// the attackers, each team running the whole strategy (a Defense: gathering on its
// swarm's path, formation, closing, herding) with its own plan, to its own safe area.
//
// The run starts as the paper's one net (the Simulator's Defense). Once the attackers
// are detected, the referee's swarms (swarms.hpp) are watched. A team is settled while
// its attackers make one swarm that has no other team's attackers, or while they lie
// within the radius of a compact flock of as many (compact_radius, however the
// clustering parts them), or while no two of its parts are far enough apart for a net
// each side by side; a closed net holds the attackers inside it whatever the
// clustering says. When some open team is not
// settled and that partition has stood for strategy.team_hold, the unsettled teams'
// defenders (the parent team's only, as the papers have it; every open team's when
// those are too few) are shared out among the unsettled swarms:
// - one team still in its gathering line: the line is cut into consecutive pieces, one
//   per swarm (split_line, the papers' contiguity);
// - otherwise: assign_teams (each swarm the defenders its net needs, the total
//   straight-line travel least), nearest swarm to P first.
// When those defenders are too few for a net round every such swarm, the teams keep
// their swarms (a team may still take its parts when they close up: in every_world,
// leaving the part that did not fit lost 3 runs that the one net herded), and the
// timeline says so once.
// Swarms that merge are thereby taken by one team. A team whose defenders and attackers
// are unchanged keeps its plan; any other starts afresh from where its defenders are (a
// new Defense: it senses its swarm, gathers, closes, herds). The defenders a swarm needs:
// defenders_needed (scenario.hpp) of the plan derived for it alone.
//
// A team's scenario is the run's with its own defenders and attackers as they are when
// it forms, its safe area, and the plan's quantities that describe the whole swarm
// (rho_ac, rho_sn, rho_df_s, rho_df_g, d_ac_max, epsilon) left to derive() for its own;
// its sensing noise has its own seed (the run's, mixed with the team's id). Its Defense
// sees its own agents in the first rows of its state and every other agent after them
// (defense.hpp): the other teams' defenders and the other swarms are hazards to it.
//
// Nets keep apart: a herding net's virtual agent is pushed off every other formed net
// (keep_nets_apart). What it does not do (yet): the clustering reads the attackers'
// true states (each team's Defense then senses its own swarm inside Z_d^s with noise);
// a defender is kept off another team's defenders and attackers, and its net off the
// other nets, but not off another team's strings as such; a herding route is planned
// round the obstacles, not round the other nets.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stringnet/barrier.hpp"
#include "stringnet/defense.hpp"
#include "stringnet/scenario.hpp"
#include "stringnet/swarms.hpp"
#include "stringnet/world.hpp"

namespace stringnet {

// One team as the summary reports it.
struct TeamReport {
  int id = 0;
  int swarm = -1;      // the referee's swarm it took when it formed
  int safe_area = 0;   // index into safe_areas(): 0 is S
  double formed = 0.0;
  std::optional<double> dissolved;      // when its defenders were shared out again
  std::vector<int> defenders, attackers;  // scenario indices, ascending
  std::vector<int> roles;                 // its defenders in role order (its net's strings join neighbours)
  PhaseTimes times;
  Phase phase = Phase::Idle;
  bool net_closed = false;
  bool holds_net = true;  // its safe area holds its net (else its goal is contained)
  double rho_ac = 0.0, rho_sn = 0.0;  // its swarm's connectivity radius and its net's, derived when it formed [m]
};

class MultiDefense {
 public:
  explicit MultiDefense(const Scenario& s);
  ~MultiDefense();
  MultiDefense(const MultiDefense&) = delete;
  MultiDefense& operator=(const MultiDefense&) = delete;

  // After each step's referee, before the phases change: form or re-form the teams when
  // the swarms call for it. `single` is the one net the run started with (its state is
  // handed over when the first teams form). True when the teams changed at t.
  bool regroup(double t, const SwarmState& s, const SwarmTracker& swarms, const Defense& single);

  bool active() const { return !teams_.empty(); }
  // Each team's update (defense.hpp), on its own view of s; its virtual agent starts
  // where its net's centre is when it starts herding.
  void update(double t, const SwarmState& s);
  // Every defender's input (rows of s.defender_r: zero for a defender in no team) and
  // what the safety filters did.
  void controls(const SwarmState& s, Points& u_def, FilterStep* filtered);
  // Each herding team's virtual agent over one step.
  void integrate_herds(Integrator method, const EnvironmentParams& env, double dt);

  // Every team's strings, between scenario indices of defenders; for the barrier physics,
  // each string numbered by the defender at its first end.
  std::vector<StringEdge> strings() const;
  void strings(std::vector<StringEdge>& out) const;  // the same into `out` (its buffer kept)
  std::vector<BarrierString> barrier_strings() const;
  void barrier_strings(std::vector<BarrierString>& out) const;

  struct Member {
    int id = 0;
    std::vector<int> defenders, attackers;  // scenario indices, ascending
    std::vector<int> roles;                 // scenario indices, role order
    const Defense* defense = nullptr;
    const Scenario* scenario = nullptr;
    const Derived* derived = nullptr;
    Vec2 herd_r = Vec2::Zero();
    bool holds_net = true;
  };
  // Refreshed in place at each call (called several times a step: no allocation once
  // the teams have been seen).
  const std::vector<Member>& members() const;
  // The least advanced phase of the teams.
  Phase phase() const;
  // Every team formed so far (dissolved ones too), in order of formation.
  std::vector<TeamReport> reports() const;
  // What changed and why (the timeline's "replanned" lines).
  const std::vector<PlanEvent>& events() const { return events_; }
  // The attackers no team takes (their swarm left for want of defenders).
  const std::vector<int>& untaken() const { return untaken_; }

 private:
  struct Team;
  const Scenario& run_;
  std::vector<Disc> areas_;
  std::vector<std::unique_ptr<Team>> teams_;  // active
  mutable std::vector<Member> members_;       // members()' answer, its buffers kept
  mutable std::vector<StringEdge> team_strings_;  // one team's, while strings() gathers them
  mutable std::vector<StringEdge> all_strings_;   // every team's, for barrier_strings()
  std::vector<TeamReport> history_;           // dissolved
  std::vector<PlanEvent> events_;
  std::vector<int> untaken_;
  int next_id_ = 0;
  // The change waiting to stand for team_hold: the unsettled teams' ids, -1, the number
  // of swarms to serve.
  std::vector<int> pending_;
  double pending_since_ = 0.0;
  std::vector<int> refused_;  // the last change too few defenders could take
  std::size_t events_seen_ = 0;  // the tracker's events already told
  std::optional<double> b_d_;    // the run's b_d (derived once, when first asked)
  // What regroup() last found settled without looking at where the attackers are (every
  // team's attackers in at most one swarm, no swarm shared): the swarms' ids and members
  // and each team's id and closed net. While they are the same it is settled still, and
  // the step skips the tables that would say so (about 30 allocations a step).
  std::vector<int> settled_key_, key_;

  // A team's scenario (see above) for these defenders and attackers of s.
  Scenario team_scenario(const SwarmState& s, const std::vector<int>& defenders, const std::vector<int>& attackers,
                         int safe_area, int id) const;
  // The safe area nearest c that is not taken (all taken: the nearest).
  int nearest_area(const Vec2& c, const std::vector<int>& taken) const;
  // The defenders a team needs for these attackers.
  int needed(const SwarmState& s, const std::vector<int>& attackers) const;
  std::unique_ptr<Team> make_team(double t, const SwarmState& s, int swarm, std::vector<int> defenders,
                                  std::vector<int> attackers, const std::vector<int>& areas_taken);
  TeamReport report(const Team& team) const;
  // Each herding team's virtual agent pushed off the other nets (controls()).
  void keep_nets_apart();
};

}  // namespace stringnet
