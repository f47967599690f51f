// Heap allocations during Simulator::step (issue 24): the steady part of a step (the
// controllers, the safety filter, the integrator, the referee's judging, the swarms'
// re-clustering) reuses its buffers, so that a step allocates only when the plan or the
// swarms change. Counted here by replacing malloc and operator new in this test binary
// (Eigen allocates through malloc, the standard containers through operator new).
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "stringnet/simulator.hpp"

extern "C" void* __libc_malloc(std::size_t size);

namespace {
bool g_counting = false;
long g_allocations = 0;
}  // namespace

extern "C" void* malloc(std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(size);
}

void* operator new(std::size_t size) {
  void* p = std::malloc(size ? size : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace stringnet;

namespace {

// scenarios/cdc2019.toml, the paper's world, written out (the C++ core reads no TOML).
Scenario paper() {
  Scenario s;
  s.simulation.dt = 0.01;
  s.simulation.duration = 900.0;
  s.params.environment.drag = 1.5;
  s.protected_area = {{0, 0}, 45.0};
  s.safe_area = {{-500, 1000}, 95.0};
  s.obstacles = {{{1150, 520}, 140, 90}, {{1180, 250}, 100, 120}, {{900, -120}, 160, 70}};
  s.attacker_positions.resize(4, 2);
  s.attacker_positions << 1500, 420, 1530, 440, 1510, 385, 1545, 405;
  s.attacker_velocities.resize(4, 2);
  for (int i = 0; i < 4; ++i) s.attacker_velocities.row(i) << -5.5, -1.5;
  s.params.attackers.radius = 0.5;
  s.params.attackers.max_accel = 9.0;
  s.defender_positions.resize(5, 2);
  s.defender_positions << 60, -40, 80, 0, 60, 40, 20, 70, 20, -70;
  s.defender_velocities = Points::Zero(5, 2);
  s.params.defenders.radius = 0.5;
  s.params.defenders.max_accel = 18.4;
  s.sensing_radius = 1300.0;
  s.strategy.tracking_bound = 15.0;
  return s;
}

}  // namespace

TEST(Allocations, AStepAllocatesOnlyWhenThePlanOrTheSwarmsChange) {
  Simulator sim(paper());
  sim.step();  // the first step sizes every buffer
  long quiet_steps = 0, allocating = 0, herding_steps = 0, reclustering_steps = 0;
  bool clustered = false;
  while (true) {
    const Phase phase = sim.phase();
    const double last_clustered = sim.summary().swarms.last_clustered;
    const std::size_t events = sim.defense().events().size(), swarm_events = sim.summary().swarms.events.size();
    g_allocations = 0;
    g_counting = true;
    const bool running = sim.step();
    g_counting = false;
    const bool reclustered = sim.summary().swarms.last_clustered != last_clustered;
    const bool first_clustering = reclustered && !clustered;  // sizes the tracker's buffers
    clustered = clustered || reclustered;
    const bool changed = sim.phase() != phase || sim.defense().events().size() != events ||
                         sim.summary().swarms.events.size() != swarm_events;
    // Every phase but the gathering, which plans its path again every replan_period; the
    // once-a-second re-clustering of the swarm included.
    if (phase != Phase::Gathering && !first_clustering && !changed && running) {
      ++quiet_steps;
      herding_steps += phase == Phase::Herding;
      reclustering_steps += reclustered;
      allocating += g_allocations > 0;
    }
    if (!running) break;
  }
  // The replica is the bundled paper scenario: herded at the same time step.
  EXPECT_EQ(sim.outcome(), Outcome::Herded);
  EXPECT_NEAR(sim.time(), 600.94, 1e-9);
  EXPECT_GT(herding_steps, 40000);  // the check is not vacuous
  EXPECT_GT(quiet_steps, herding_steps);  // idle and formation steps too
  EXPECT_GT(reclustering_steps, 400);     // and about one a second of them re-clustered
  EXPECT_EQ(allocating, 0);
}

namespace {

// scenarios/split.toml written out: the paper's world, 12 attackers splitting in three on
// detection, 15 defenders, three safe areas.
Scenario split() {
  Scenario s = paper();
  s.safe_area = {{-500, 1000}, 130.0};
  s.extra_safe_areas = {{{-1000, 200}, 130.0}, {{400, 1200}, 130.0}};
  s.attacker_positions.resize(12, 2);
  s.attacker_positions << 1500, 420, 1530, 440, 1510, 385, 1545, 405, 1500, 460, 1530, 480, 1560, 440, 1575, 405, 1480,
      385, 1540, 365, 1570, 470, 1590, 440;
  s.attacker_velocities.resize(12, 2);
  for (int i = 0; i < 12; ++i) s.attacker_velocities.row(i) << -5.5, -1.5;
  s.params.attackers.strategy = AttackerStrategy::Split;
  s.params.attackers.split.groups = 3;
  s.params.attackers.split.trigger = SplitTrigger::Detection;
  s.params.attackers.split.aim_spread = 1.0;
  s.params.attackers.split.flank = 350.0;
  s.defender_positions.resize(15, 2);
  s.defender_positions << 60, -40, 80, 0, 60, 40, 20, 70, 20, -70, 100, -60, 110, 20, 90, 70, -20, 90, -20, -90, 130, -100,
      140, 60, 150, -20, -40, 40, -40, -40;
  s.defender_velocities = Points::Zero(15, 2);
  return s;
}

// What a several-teams step may allocate for: a plan event of the teams or of a team, a
// team's phase or its net closing, the swarms' events or members (the teams follow them).
std::vector<long> team_signature(const Simulator& sim) {
  std::vector<long> sig{static_cast<long>(sim.teams().events().size()), static_cast<long>(sim.summary().swarms.events.size()),
                        sim.teams_active()};
  if (sim.teams_active())
    for (const MultiDefense::Member& m : sim.teams().members())
      sig.insert(sig.end(), {static_cast<long>(m.defense->events().size()), static_cast<long>(m.defense->phase()),
                             m.defense->net_closed()});
  return sig;
}

}  // namespace

TEST(Allocations, SeveralTeamsStepAllocateOnlyWhenTheirPlansOrSwarmsChange) {
  Simulator sim(split());
  sim.step();
  long quiet_steps = 0, herding_steps = 0, allocating = 0;
  std::vector<std::vector<int>> members;
  bool was_unchanged = false;
  auto same_members = [&]() {
    std::vector<std::vector<int>> now;
    for (const Swarm& w : sim.summary().swarms.swarms) now.push_back(w.members);
    const bool same = now == members;
    members.swap(now);
    return same;
  };
  while (true) {
    const std::vector<long> before = team_signature(sim);
    bool gathering = !sim.teams_active(), all_herding = sim.teams_active();
    if (sim.teams_active())
      for (const MultiDefense::Member& m : sim.teams().members()) {
        gathering = gathering || m.defense->phase() == Phase::Gathering;  // plans its path again each second
        all_herding = all_herding && m.defense->phase() == Phase::Herding;
      }
    g_allocations = 0;
    g_counting = true;
    const bool running = sim.step();
    g_counting = false;
    // Unchanged over this step and the one before: a change late in a step (a net closing
    // after the teams were regrouped) is answered at the next step's regrouping.
    const bool unchanged = team_signature(sim) == before && same_members();
    const bool steady = unchanged && was_unchanged;
    was_unchanged = unchanged;
    if (!gathering && steady && running) {
      ++quiet_steps;
      herding_steps += all_herding;
      allocating += g_allocations > 0;
    }
    if (!running) break;
  }
  EXPECT_EQ(sim.outcome(), Outcome::Herded);  // as the bundled split scenario
  EXPECT_GT(herding_steps, 40000);            // every team herding: the check is not vacuous
  EXPECT_GT(quiet_steps, herding_steps);
  EXPECT_EQ(allocating, 0);
}
