#include "stringnet/multi_defense.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "stringnet/bounds.hpp"
#include "stringnet/integrator.hpp"
#include "stringnet/teams.hpp"
#include "stringnet/validate.hpp"
#include "stringnet/vector_ops.hpp"

namespace stringnet {

struct MultiDefense::Team {
  int id = 0, swarm = -1, safe_area = 0;
  double formed = 0.0;
  std::vector<int> defenders, attackers;
  // Its Defense keeps references to these: each has its own place on the heap.
  std::unique_ptr<Scenario> scenario;
  std::unique_ptr<Derived> derived;
  std::unique_ptr<World> world;
  std::unique_ptr<Defense> defense;
  Vec2 herd_r = Vec2::Zero(), herd_v = Vec2::Zero(), u_herd = Vec2::Zero();
  bool holds_net = true;
  // Its view of the run's state: row r is the run's agent order_*[r], its own first.
  std::vector<int> order_defenders, order_attackers;
  std::vector<int> view_row;  // of each run's defender
  std::vector<StringEdge> foreign;  // the other teams' strings, as view rows (refreshed each step)
  SwarmState view;
  Points u;
  FilterStep filtered;

  void refresh(const SwarmState& s) {
    for (std::size_t r = 0; r < order_defenders.size(); ++r) {
      view.defender_r.row(static_cast<Eigen::Index>(r)) = s.defender_r.row(order_defenders[r]);
      view.defender_v.row(static_cast<Eigen::Index>(r)) = s.defender_v.row(order_defenders[r]);
    }
    for (std::size_t r = 0; r < order_attackers.size(); ++r) {
      view.attacker_r.row(static_cast<Eigen::Index>(r)) = s.attacker_r.row(order_attackers[r]);
      view.attacker_v.row(static_cast<Eigen::Index>(r)) = s.attacker_v.row(order_attackers[r]);
    }
  }
  std::vector<int> global_roles() const {
    std::vector<int> out;
    global_roles(out);
    return out;
  }
  void global_roles(std::vector<int>& out) const {
    out.clear();
    for (int local : defense->roles()) out.push_back(defenders[static_cast<std::size_t>(local)]);
  }
};

namespace {

// `own` first (in its order), then every other index below n, ascending.
std::vector<int> own_first(const std::vector<int>& own, Eigen::Index n) {
  std::vector<int> out = own;
  std::vector<char> mine(static_cast<std::size_t>(n), 0);
  for (int i : own) mine[static_cast<std::size_t>(i)] = 1;
  for (int i = 0; i < n; ++i)
    if (!mine[static_cast<std::size_t>(i)]) out.push_back(i);
  return out;
}

Points rows(const Points& m, const std::vector<int>& index) {
  Points out(static_cast<Eigen::Index>(index.size()), 2);
  for (std::size_t r = 0; r < index.size(); ++r) out.row(static_cast<Eigen::Index>(r)) = m.row(index[r]);
  return out;
}

Vec2 centre(const Points& r, const std::vector<int>& members) {
  Vec2 c = Vec2::Zero();
  for (int i : members) c += r.row(i).transpose();
  return c / static_cast<double>(members.size());
}

std::string list(const std::vector<int>& xs) {
  std::string out;
  for (std::size_t k = 0; k < xs.size(); ++k) out += (k ? ", " : "") + std::to_string(xs[k]);
  return out;
}

// The tracker's events since `seen`, in words (the start's swarms are the world's).
std::string swarm_news(const std::vector<SwarmEvent>& events, std::size_t seen) {
  std::string out;
  for (std::size_t k = seen; k < events.size(); ++k) {
    const SwarmEvent& e = events[k];
    if (e.t <= 0.0) continue;
    std::string line;
    if (e.kind == "split") line = "swarm " + std::to_string(e.from[0]) + " split into swarms " + list(e.into);
    else if (e.kind == "merge") line = "swarms " + list(e.from) + " merged into swarm " + std::to_string(e.into[0]);
    else if (e.kind == "formed") line = "swarm " + std::to_string(e.into[0]) + " formed";
    else if (e.kind == "dispersed") line = "swarm " + std::to_string(e.from[0]) + " dispersed";
    else line = "swarm " + std::to_string(e.into[0]) + " together again";
    out += (out.empty() ? "" : "; ") + line;
  }
  return out;
}

}  // namespace

MultiDefense::MultiDefense(const Scenario& s) : run_(s), areas_(safe_areas(s)) {}
MultiDefense::~MultiDefense() = default;

std::unique_ptr<MultiDefense::Team> MultiDefense::make_team(double t, const SwarmState& s, int swarm,
                                                            std::vector<int> defenders, std::vector<int> attackers,
                                                            const std::vector<int>& areas_taken) {
  std::sort(defenders.begin(), defenders.end());
  std::sort(attackers.begin(), attackers.end());
  auto team = std::make_unique<Team>();
  team->id = next_id_;
  team->swarm = swarm;
  team->formed = t;
  team->defenders = defenders;
  team->attackers = attackers;
  // The nearest safe area no other team takes its net to; all taken, the nearest.
  team->safe_area = nearest_area(centre(s.attacker_r, attackers), areas_taken);
  team->scenario = std::make_unique<Scenario>(team_scenario(s, defenders, attackers, team->safe_area, team->id));
  team->derived = std::make_unique<Derived>(derive(*team->scenario));  // ParameterError: the caller leaves the swarm
  team->world = std::make_unique<World>(World::build(*team->scenario, *team->derived));
  team->holds_net = safe_area_holds_net(*team->scenario, *team->derived);
  team->defense = std::make_unique<Defense>(*team->scenario, *team->derived, *team->world);
  ++next_id_;

  team->order_defenders = own_first(defenders, s.defender_r.rows());
  team->order_attackers = own_first(attackers, s.attacker_r.rows());
  team->defense->name_agents(&team->order_defenders, &team->order_attackers);
  team->view_row.assign(team->order_defenders.size(), 0);
  for (std::size_t r = 0; r < team->order_defenders.size(); ++r)
    team->view_row[static_cast<std::size_t>(team->order_defenders[r])] = static_cast<int>(r);
  team->defense->avoid_strings(&team->foreign);
  team->view.defender_r.setZero(s.defender_r.rows(), 2);
  team->view.defender_v.setZero(s.defender_r.rows(), 2);
  team->view.attacker_r.setZero(s.attacker_r.rows(), 2);
  team->view.attacker_v.setZero(s.attacker_r.rows(), 2);
  team->u.setZero(static_cast<Eigen::Index>(defenders.size()), 2);
  team->refresh(s);
  return team;
}

namespace {

// A team as regroup() sees it: the one net too, before any team formed.
struct Current {
  std::vector<int> defenders, attackers, roles;  // scenario indices
  bool closed = false;
  Phase phase = Phase::Idle;
};

}  // namespace

Scenario MultiDefense::team_scenario(const SwarmState& s, const std::vector<int>& defenders,
                                     const std::vector<int>& attackers, int safe_area, int id) const {
  Scenario sub = run_;
  sub.defender_positions = rows(s.defender_r, defenders);
  sub.defender_velocities = rows(s.defender_v, defenders);
  sub.attacker_positions = rows(s.attacker_r, attackers);
  sub.attacker_velocities = rows(s.attacker_v, attackers);
  sub.safe_area = areas_[static_cast<std::size_t>(safe_area)];
  sub.extra_safe_areas.clear();
  for (std::optional<double>* whole : {&sub.strategy.rho_ac, &sub.strategy.rho_sn, &sub.strategy.rho_df_s,
                                       &sub.strategy.rho_df_g, &sub.strategy.d_ac_max, &sub.strategy.epsilon})
    whole->reset();
  sub.sensing.seed = run_.sensing.seed ^ (0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(id));
  return sub;
}

int MultiDefense::nearest_area(const Vec2& c, const std::vector<int>& taken) const {
  int best = -1, nearest = 0;
  for (int a = 0; a < static_cast<int>(areas_.size()); ++a) {
    const double d = (areas_[static_cast<std::size_t>(a)].center - c).norm();
    if (d < (areas_[static_cast<std::size_t>(nearest)].center - c).norm()) nearest = a;
    if (std::find(taken.begin(), taken.end(), a) != taken.end()) continue;
    if (best < 0 || d < (areas_[static_cast<std::size_t>(best)].center - c).norm()) best = a;
  }
  return best < 0 ? nearest : best;
}

int MultiDefense::needed(const SwarmState& s, const std::vector<int>& attackers) const {
  // The net this swarm's team would close (its derived rho_sn, not the widest net
  // rho_sn_max - b_d allows): the fewest sides whose polygon's inscribed circle holds
  // rho_ac + b_d. Three at least: a closed net.
  std::vector<int> all(static_cast<std::size_t>(s.defender_r.rows()));
  for (std::size_t j = 0; j < all.size(); ++j) all[j] = static_cast<int>(j);
  try {
    const Scenario trial = team_scenario(s, all, attackers, nearest_area(centre(s.attacker_r, attackers), {}), 0);
    return defenders_needed(derive(trial));
  } catch (const ParameterError&) {
    return 3;
  }
}

bool MultiDefense::regroup(double t, const SwarmState& s, const SwarmTracker& swarms, const Defense& single) {
  if (run_.strategy.teams == Teams::One) return false;
  const bool first = !active();  // the one net still runs
  // The one net with one swarm (or none) has nothing to share out: every step of a
  // single-swarm run stops here.
  if (first && (single.phase() == Phase::Idle || single.net_closed())) return false;
  if (first && swarms.swarms().size() < 2) {
    pending_.clear();
    return false;
  }
  // Nothing that decides a settled partition has changed since it was found settled.
  key_.clear();
  key_.push_back(first);
  for (const Swarm& w : swarms.swarms()) {
    key_.push_back(w.id);
    key_.push_back(static_cast<int>(w.members.size()));
    key_.insert(key_.end(), w.members.begin(), w.members.end());
  }
  for (const auto& team : teams_) key_.push_back(team->id), key_.push_back(team->defense->net_closed());
  if (key_ == settled_key_) return false;
  settled_key_.clear();
  const auto na = static_cast<std::size_t>(s.attacker_r.rows());
  const auto nd = static_cast<std::size_t>(s.defender_r.rows());

  std::vector<Current> cur;
  if (first) {
    Current one;
    for (std::size_t j = 0; j < nd; ++j) one.defenders.push_back(static_cast<int>(j));
    for (std::size_t a = 0; a < na; ++a) one.attackers.push_back(static_cast<int>(a));
    one.roles = single.roles();
    one.phase = single.phase();
    cur.push_back(one);
  } else {
    for (const auto& team : teams_)
      cur.push_back({team->defenders, team->attackers, team->global_roles(), team->defense->net_closed(),
                     team->defense->phase()});
  }
  const int K = static_cast<int>(cur.size());
  // Who holds whom: a closed net the attackers inside it (whatever the clustering says).
  std::vector<char> held(na, 0);
  std::vector<int> team_of_attacker(na, -1);  // -1: no team
  for (int k = 0; k < K; ++k)
    for (int a : cur[static_cast<std::size_t>(k)].attackers) {
      team_of_attacker[static_cast<std::size_t>(a)] = k;
      if (cur[static_cast<std::size_t>(k)].closed) held[static_cast<std::size_t>(a)] = 1;
    }

  // The swarms the open attackers form, nearest to P first.
  std::vector<std::vector<int>> groups;
  std::vector<int> group_swarm;
  for (const Swarm& w : swarms.swarms()) {
    std::vector<int> open;
    for (int a : w.members)
      if (!held[static_cast<std::size_t>(a)]) open.push_back(a);
    if (static_cast<int>(open.size()) >= swarms.rule().min_points) groups.push_back(open), group_swarm.push_back(w.id);
  }
  const Vec2 r_p = run_.protected_area.center;
  {
    std::vector<std::size_t> order(groups.size());
    for (std::size_t g = 0; g < order.size(); ++g) order[g] = g;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return (centre(s.attacker_r, groups[x]) - r_p).norm() < (centre(s.attacker_r, groups[y]) - r_p).norm();
    });
    std::vector<std::vector<int>> sorted;
    std::vector<int> ids;
    for (std::size_t g : order) sorted.push_back(groups[g]), ids.push_back(group_swarm[g]);
    groups.swap(sorted);
    group_swarm.swap(ids);
  }
  const int G = static_cast<int>(groups.size());

  // A team is settled when its attackers make one swarm that has no other team's; a
  // swarm when its team is settled, or when no team has it (left before: it stays left).
  std::vector<std::vector<int>> teams_of_group(static_cast<std::size_t>(G)), groups_of_team(static_cast<std::size_t>(K));
  auto add = [](std::vector<int>& v, int x) {
    if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
  };
  for (int g = 0; g < G; ++g)
    for (int a : groups[static_cast<std::size_t>(g)]) {
      const int k = team_of_attacker[static_cast<std::size_t>(a)];
      add(teams_of_group[static_cast<std::size_t>(g)], k);
      if (k >= 0) add(groups_of_team[static_cast<std::size_t>(k)], g);
    }
  // A team whose attackers still lie within the radius of a compact flock of as many
  // (rho_ac's lattice rule) keeps them, however the clustering parts them: a flock
  // brushing past an obstacle parts and closes up again, and one net holds it.
  std::vector<char> holds(static_cast<std::size_t>(K), 0);
  for (int k = 0; k < K; ++k) {
    const Current& c = cur[static_cast<std::size_t>(k)];
    if (c.attackers.empty()) continue;
    const Vec2 middle = centre(s.attacker_r, c.attackers);
    double spread = 0.0;
    for (int a : c.attackers) spread = std::max(spread, (s.attacker_r.row(a).transpose() - middle).norm());
    const auto n = static_cast<Eigen::Index>(c.attackers.size());
    holds[static_cast<std::size_t>(k)] = spread <= compact_radius(run_.params, n);
  }
  // Nor does a team cut its swarm while no two parts are far enough apart for a net each
  // side by side: each part's net is the one derive() gives a compact swarm of its size
  // (rho_ac + b_d + the connectivity band), with b_d to spare; nearer, two nets would
  // crowd each other (obstacle_fields: two nets round parts 85-110 m apart, and two
  // attackers pressed together between them).
  if (!b_d_) b_d_ = derive(run_).b_d;
  const StringNetParams& P = run_.params;
  auto footprint = [&](const std::vector<int>& part) {
    return compact_radius(P, static_cast<Eigen::Index>(part.size())) + P.attackers.neighbor.potential.R_hat +
           2.0 * *b_d_ + P.formation.connectivity.blend.hi;
  };
  auto room_for_two = [&](int k) {
    const std::vector<int>& mine = groups_of_team[static_cast<std::size_t>(k)];
    for (std::size_t x = 0; x < mine.size(); ++x)
      for (std::size_t y = 0; y < x; ++y) {
        const std::vector<int>& a = groups[static_cast<std::size_t>(mine[x])];
        const std::vector<int>& b = groups[static_cast<std::size_t>(mine[y])];
        if ((centre(s.attacker_r, a) - centre(s.attacker_r, b)).norm() >= footprint(a) + footprint(b)) return true;
      }
    return false;
  };
  auto team_settled = [&](int k) {
    const std::vector<int>& mine = groups_of_team[static_cast<std::size_t>(k)];
    if (mine.size() > 1) return holds[static_cast<std::size_t>(k)] || !room_for_two(k);
    return mine.empty() || teams_of_group[static_cast<std::size_t>(mine[0])] == std::vector<int>{k};
  };
  std::vector<int> affected, todo;
  for (int k = 0; k < K; ++k)
    if (!cur[static_cast<std::size_t>(k)].closed && !team_settled(k)) affected.push_back(k);
  for (int g = 0; g < G; ++g) {
    const std::vector<int>& owners = teams_of_group[static_cast<std::size_t>(g)];
    const bool left = owners == std::vector<int>{-1};
    if (!left && !(owners.size() == 1 && team_settled(owners[0]))) todo.push_back(g);
  }
  if (todo.empty() && affected.empty()) {
    pending_.clear();
    bool discrete = true;  // settled by who has which swarm alone, not by where the attackers are
    for (const std::vector<int>& mine : groups_of_team) discrete = discrete && mine.size() <= 1;
    if (discrete) settled_key_ = key_;
    return false;
  }
  // The change must stand for team_hold (a swarm the clustering splits for a moment keeps
  // its team): the same teams unsettled and as many swarms to serve, whichever attacker
  // the clustering counts in which swarm meanwhile (a loose swarm's members flicker).
  std::vector<int> partition;
  for (int k : affected) partition.push_back(first ? 0 : teams_[static_cast<std::size_t>(k)]->id);
  partition.push_back(-1);
  partition.push_back(static_cast<int>(todo.size()));
  if (partition != pending_) {
    pending_ = partition;
    pending_since_ = t;
  }
  if (t - pending_since_ < run_.strategy.team_hold - 1e-9) return false;
  // Parts of one team that close on each other wait while they are within 3 eps, or
  // would be within eps inside 4 team_hold at the speed they close: a flock that parted
  // round an obstacle closes up on the far side (obstacle_fields had one 80-110 m apart
  // for 38 s, closing at 0-3 m/s), while a swarm that splits on purpose draws apart, and
  // two flocks far apart that merely head for the same P close too slowly to count.
  const double eps = swarms.rule().eps, look = 4.0 * run_.strategy.team_hold;
  for (int k : affected) {
    const std::vector<int>& mine = groups_of_team[static_cast<std::size_t>(k)];
    for (std::size_t x = 0; x < mine.size(); ++x)
      for (std::size_t y = 0; y < x; ++y) {
        const std::vector<int>& a = groups[static_cast<std::size_t>(mine[x])];
        const std::vector<int>& b = groups[static_cast<std::size_t>(mine[y])];
        const Vec2 gap = centre(s.attacker_r, a) - centre(s.attacker_r, b);
        const double closing = -gap.dot(centre(s.attacker_v, a) - centre(s.attacker_v, b)) / std::max(gap.norm(), 1e-9);
        if (closing > 0.0 && (gap.norm() < 3.0 * eps || gap.norm() - eps < closing * look)) return false;
      }
  }
  const double stood = t - pending_since_;
  pending_.clear();

  // The defenders to share out: the affected teams' (only the parent team's, as the
  // papers do), or every open team's when those are too few for the swarms to serve.
  std::vector<int> need(static_cast<std::size_t>(G), 0);
  for (int g = 0; g < G; ++g) need[static_cast<std::size_t>(g)] = needed(s, groups[static_cast<std::size_t>(g)]);
  auto pool_of = [&](const std::vector<int>& teams) {
    std::vector<int> pool;
    for (int k : teams)
      for (int j : cur[static_cast<std::size_t>(k)].defenders) pool.push_back(j);
    std::sort(pool.begin(), pool.end());
    return pool;
  };
  std::vector<int> pool = pool_of(affected);
  int wanted = 0;
  for (int g : todo) wanted += need[static_cast<std::size_t>(g)];
  if (wanted > static_cast<int>(pool.size())) {
    affected.clear();
    todo.clear();
    for (int k = 0; k < K; ++k)
      if (!cur[static_cast<std::size_t>(k)].closed) affected.push_back(k);
    for (int g = 0; g < G; ++g) todo.push_back(g);
    pool = pool_of(affected);
    wanted = 0;
    for (int g : todo) wanted += need[static_cast<std::size_t>(g)];
  }
  if (wanted > static_cast<int>(pool.size())) {
    // Too few defenders for a net round each: the teams keep their swarms (a team may
    // still take its parts when they close up again), and the timeline says so once.
    if (partition != refused_) {
      refused_ = partition;
      std::string needs;
      for (int g : todo)
        needs += (needs.empty() ? "" : " + ") + std::to_string(need[static_cast<std::size_t>(g)]) + " (swarm " +
                 std::to_string(group_swarm[static_cast<std::size_t>(g)]) + ")";
      std::string why = swarm_news(swarms.events(), events_seen_);
      events_seen_ = swarms.events().size();
      events_.push_back({t, why.empty() ? "the open swarms changed" : why,
                         "the teams keep their swarms: their nets need " + needs + " defenders, the open teams have " +
                             std::to_string(pool.size())});
    }
    return false;
  }
  refused_.clear();
  std::vector<char> is_affected(static_cast<std::size_t>(K), 0);
  for (int k : affected) is_affected[static_cast<std::size_t>(k)] = 1;

  Points centres(static_cast<Eigen::Index>(todo.size()), 2);
  std::vector<int> todo_need;
  for (std::size_t i = 0; i < todo.size(); ++i) {
    centres.row(static_cast<Eigen::Index>(i)) = centre(s.attacker_r, groups[static_cast<std::size_t>(todo[i])]).transpose();
    todo_need.push_back(need[static_cast<std::size_t>(todo[i])]);
  }
  std::vector<int> team_of(nd, -1);  // defender -> index into todo
  std::vector<char> served(todo.size(), 0);
  std::vector<std::string> left_why;
  std::string how;
  // One team's gathering line cut into consecutive pieces (the papers' contiguity).
  const Current* line_team = affected.size() == 1 ? &cur[static_cast<std::size_t>(affected[0])] : nullptr;
  if (line_team && line_team->phase == Phase::Gathering) {
    const std::vector<int>& line = line_team->roles;
    const LineSplit cut = split_line(rows(s.defender_r, line), centres, todo_need);
    for (std::size_t k = 0; k < line.size(); ++k) team_of[static_cast<std::size_t>(line[k])] = cut.team_of[k];
    std::fill(served.begin(), served.end(), 1);
    how = "the gathering line cut into consecutive teams";
  } else if (!pool.empty()) {
    const StringNetParams& p = run_.params;
    const double v_md = p.environment.top_speed(p.defenders.max_accel);
    Eigen::MatrixXd travel(static_cast<Eigen::Index>(pool.size()), static_cast<Eigen::Index>(todo.size()));
    for (std::size_t j = 0; j < pool.size(); ++j)
      for (std::size_t g = 0; g < todo.size(); ++g)
        travel(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(g)) =
            (s.defender_r.row(pool[j]) - centres.row(static_cast<Eigen::Index>(g))).norm() / v_md;
    std::vector<int> priority(todo.size());
    for (std::size_t g = 0; g < todo.size(); ++g) priority[g] = static_cast<int>(g);
    const TeamPlan plan = assign_teams(travel, todo_need, priority);
    for (std::size_t j = 0; j < pool.size(); ++j) team_of[static_cast<std::size_t>(pool[j])] = plan.team_of[j];
    // Every swarm fits (the refusal above): none is left.
    for (int g : plan.served) served[static_cast<std::size_t>(g)] = 1;
    how = "defenders assigned by least travel";
  }

  // Each served swarm's attackers, and the affected teams' unclustered open attackers
  // (and any no team had) by the nearest served swarm.
  std::vector<std::vector<int>> members(todo.size());
  std::vector<char> grouped(na, 0);
  for (std::size_t i = 0; i < todo.size(); ++i)
    for (int a : groups[static_cast<std::size_t>(todo[i])]) grouped[static_cast<std::size_t>(a)] = 1, members[i].push_back(a);
  for (int g = 0; g < G; ++g)
    for (int a : groups[static_cast<std::size_t>(g)]) grouped[static_cast<std::size_t>(a)] = 1;
  for (std::size_t a = 0; a < na; ++a) {
    const int k = team_of_attacker[a];
    if (held[a] || grouped[a] || (k >= 0 && !is_affected[static_cast<std::size_t>(k)])) continue;
    int best = -1;
    double best_d = 0.0;
    for (std::size_t i = 0; i < todo.size(); ++i) {
      if (!served[i]) continue;
      const double d = (s.attacker_r.row(static_cast<Eigen::Index>(a)) - centres.row(static_cast<Eigen::Index>(i))).norm();
      if (best < 0 || d < best_d) best = static_cast<int>(i), best_d = d;
    }
    if (best >= 0) members[static_cast<std::size_t>(best)].push_back(static_cast<int>(a));
  }

  if (first) {  // the one net the run started with, as team 0
    TeamReport one;
    one.defenders = cur[0].defenders;
    one.attackers = cur[0].attackers;
    one.dissolved = t;
    one.roles = single.roles();
    one.times = single.times();
    one.phase = single.phase();
    one.net_closed = single.net_closed();
    const Derived whole = derive(run_);
    one.rho_ac = whole.rho_ac;
    one.rho_sn = whole.rho_sn;
    history_.push_back(one);
    next_id_ = 1;
  }

  // The teams from now on: the unaffected ones as they are, then one per served swarm.
  std::vector<std::unique_ptr<Team>> next, dropped;
  std::vector<int> areas_taken;
  for (int k = 0; k < K && !first; ++k) {
    auto& team = teams_[static_cast<std::size_t>(k)];
    if (is_affected[static_cast<std::size_t>(k)]) {
      dropped.push_back(std::move(team));
    } else {
      areas_taken.push_back(team->safe_area);
      next.push_back(std::move(team));
    }
  }
  std::ostringstream what;
  what << how;
  for (std::size_t i = 0; i < todo.size(); ++i) {
    const int swarm = group_swarm[static_cast<std::size_t>(todo[i])];
    std::vector<int> defenders;
    for (std::size_t j = 0; j < nd; ++j)
      if (team_of[j] == static_cast<int>(i)) defenders.push_back(static_cast<int>(j));
    std::vector<int> attackers = members[i];
    std::sort(attackers.begin(), attackers.end());
    if (!served[i] || defenders.empty()) continue;
    // An affected team left with these very defenders and attackers keeps its plan.
    auto same = std::find_if(dropped.begin(), dropped.end(), [&](const std::unique_ptr<Team>& team) {
      return team && team->defenders == defenders && team->attackers == attackers;
    });
    if (same != dropped.end()) {
      areas_taken.push_back((*same)->safe_area);
      what << "; team " << (*same)->id << " keeps swarm " << swarm;
      next.push_back(std::move(*same));
      continue;
    }
    std::unique_ptr<Team> made;
    try {
      made = make_team(t, s, swarm, defenders, attackers, areas_taken);
    } catch (const ParameterError& e) {
      left_why.push_back("swarm " + std::to_string(swarm) + " left: no plan for its team (" + e.what() + ")");
      continue;
    }
    areas_taken.push_back(made->safe_area);
    what << "; team " << made->id << " (defenders " << list(made->defenders) << ") takes swarm " << swarm << " ("
         << made->attackers.size() << " attackers) to safe area " << made->safe_area;
    next.push_back(std::move(made));
  }
  for (const std::string& why : left_why) what << "; " << why;
  for (auto& team : dropped)
    if (team) {
      TeamReport r = report(*team);
      r.dissolved = t;
      history_.push_back(r);
    }
  teams_.swap(next);
  std::vector<char> taken(na, 0);
  for (const auto& team : teams_)
    for (int a : team->attackers) taken[static_cast<std::size_t>(a)] = 1;
  untaken_.clear();
  for (std::size_t a = 0; a < na; ++a)
    if (!taken[a]) untaken_.push_back(static_cast<int>(a));

  std::string why = swarm_news(swarms.events(), events_seen_);
  events_seen_ = swarms.events().size();
  if (why.empty()) why = "the open swarms changed";
  std::ostringstream held_for;
  held_for.precision(3);
  held_for << " (for " << stood << " s)";
  events_.push_back({t, why + held_for.str(), what.str()});
  return true;
}

void MultiDefense::update(double t, const SwarmState& s) {
  for (auto& team : teams_) {
    team->refresh(s);
    bool started = false;
    team->defense->update(t, team->view, team->herd_r, team->herd_v, &started);
    if (started) {
      team->herd_r = team->defense->formation_center();
      team->herd_v = team->defense->formation_velocity();
    }
  }
}

void MultiDefense::controls(const SwarmState& s, Points& u_def, FilterStep* filtered) {
  const auto nd = static_cast<std::size_t>(s.defender_r.rows());
  u_def.setZero(s.defender_r.rows(), 2);
  if (filtered) {
    filtered->changed.assign(nd, 0);
    filtered->infeasible.assign(nd, 0);
    filtered->given_up.clear();
  }
  // Each team's list of the others' strings, as its view's rows (no allocation once the
  // lists have grown: strings() would build a vector per team per step).
  for (auto& team : teams_) {
    team->foreign.clear();
    for (const auto& other : teams_) {
      if (other == team) continue;
      const std::vector<bool>& edges = other->defense->edges();
      const std::vector<int>& roles = other->defense->roles();
      auto row = [&](std::size_t role) {
        return team->view_row[static_cast<std::size_t>(other->defenders[static_cast<std::size_t>(roles[role])])];
      };
      for (std::size_t k = 0; k < edges.size(); ++k)
        if (edges[k]) team->foreign.emplace_back(row(k), row((k + 1) % edges.size()));
    }
  }
  for (auto& team : teams_) {
    team->refresh(s);
    team->defense->controls(team->view, team->herd_r, team->herd_v, team->u, team->u_herd,
                            filtered ? &team->filtered : nullptr);
    for (std::size_t r = 0; r < team->defenders.size(); ++r) {
      const int j = team->defenders[r];
      u_def.row(j) = team->u.row(static_cast<Eigen::Index>(r));
      if (!filtered) continue;
      filtered->changed[static_cast<std::size_t>(j)] = team->filtered.changed[r];
      filtered->infeasible[static_cast<std::size_t>(j)] = team->filtered.infeasible[r];
    }
    if (filtered && filtered->given_up.empty() && !team->filtered.given_up.empty())
      filtered->given_up = "team " + std::to_string(team->id) + ": " + team->filtered.given_up;
  }
  keep_nets_apart();
}

void MultiDefense::keep_nets_apart() {
  // A herding net's virtual agent is pushed off every other net that has formed (or is
  // closing): a spring on the overlap of their footprints (each rho_sn + b_d, and the
  // attackers' safety distance from a defender between them), with the route tracker's
  // gain, and a damper on their closing speed; then held to u_md^h again. Without it two
  // nets herding to different safe areas met, and a defender of one was driven into an
  // attacker pinned on the other's string.
  const HerdingParams& h = run_.params.herding;
  const double margin = run_.params.attackers.defender.potential.R_hat + run_.safety.attacker_margin;
  for (auto& team : teams_) {
    if (team->defense->phase() != Phase::Herding) continue;
    Vec2 push = Vec2::Zero();
    for (const auto& other : teams_) {
      if (other == team || other->defense->phase() < Phase::Formation) continue;
      const bool herding = other->defense->phase() == Phase::Herding;
      const Vec2 at = herding ? other->herd_r : other->defense->formation_center();
      const Vec2 moving = herding ? other->herd_v : other->defense->formation_velocity();
      const double reach = team->derived->rho_sn + team->derived->b_d + other->derived->rho_sn + other->derived->b_d + margin;
      const Vec2 apart = team->herd_r - at;
      const double d = apart.norm();
      if (d >= reach || d <= 0.0) continue;
      const Vec2 n = apart / d;
      push += h.k_route_position * (reach - d) * n - std::min(0.0, n.dot(team->herd_v - moving)) * n;
    }
    if (push.squaredNorm() > 0.0) team->u_herd = saturate(team->u_herd + push, team->derived->u_md_h);
  }
}

void MultiDefense::integrate_herds(Integrator method, const EnvironmentParams& env, double dt) {
  for (auto& team : teams_)
    if (team->defense->phase() == Phase::Herding) integrate(method, env, dt, team->herd_r, team->herd_v, team->u_herd);
}

std::vector<StringEdge> MultiDefense::strings() const {
  std::vector<StringEdge> out;
  strings(out);
  return out;
}

void MultiDefense::strings(std::vector<StringEdge>& out) const {
  out.clear();
  for (const auto& team : teams_) {
    team->defense->strings(team_strings_);
    for (const auto& [a, b] : team_strings_)
      out.emplace_back(team->defenders[static_cast<std::size_t>(a)], team->defenders[static_cast<std::size_t>(b)]);
  }
}

std::vector<BarrierString> MultiDefense::barrier_strings() const {
  std::vector<BarrierString> out;
  barrier_strings(out);
  return out;
}

void MultiDefense::barrier_strings(std::vector<BarrierString>& out) const {
  strings(all_strings_);
  out.clear();
  for (const auto& [a, b] : all_strings_) out.push_back({a, a, b});
}

const std::vector<MultiDefense::Member>& MultiDefense::members() const {
  members_.resize(teams_.size());
  for (std::size_t k = 0; k < teams_.size(); ++k) {
    const Team& team = *teams_[k];
    Member& m = members_[k];
    m.id = team.id;
    m.defenders.assign(team.defenders.begin(), team.defenders.end());
    m.attackers.assign(team.attackers.begin(), team.attackers.end());
    team.global_roles(m.roles);
    m.defense = team.defense.get();
    m.scenario = team.scenario.get();
    m.derived = team.derived.get();
    m.herd_r = team.herd_r;
    m.holds_net = team.holds_net;
  }
  return members_;
}

Phase MultiDefense::phase() const {
  Phase least = Phase::Herding;
  for (const auto& team : teams_) least = std::min(least, team->defense->phase());
  return teams_.empty() ? Phase::Idle : least;
}

TeamReport MultiDefense::report(const Team& team) const {
  TeamReport r;
  r.id = team.id;
  r.swarm = team.swarm;
  r.safe_area = team.safe_area;
  r.formed = team.formed;
  r.defenders = team.defenders;
  r.attackers = team.attackers;
  r.roles = team.global_roles();
  r.times = team.defense->times();
  r.phase = team.defense->phase();
  r.net_closed = team.defense->net_closed();
  r.holds_net = team.holds_net;
  r.rho_ac = team.derived->rho_ac;
  r.rho_sn = team.derived->rho_sn;
  return r;
}

std::vector<TeamReport> MultiDefense::reports() const {
  std::vector<TeamReport> out = history_;
  for (const auto& team : teams_) out.push_back(report(*team));
  std::stable_sort(out.begin(), out.end(), [](const TeamReport& a, const TeamReport& b) { return a.id < b.id; });
  return out;
}

}  // namespace stringnet
