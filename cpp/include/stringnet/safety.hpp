// A safety filter on the defenders' inputs: control barrier functions (Ames et al.,
// "Control Barrier Functions: Theory and Applications", ECC 2019) that keep every
// defender clear of the obstacles' contours, of the other defenders and of the
// attackers, applied after the StringNet law. The paper's potentials stay: the filter
// changes an input only where they are not enough.
//
// For each hazard, with gap d (the distance beyond its safety distance R_hat, plus
// `margin` for obstacles and defenders), unit normal n pointing from the hazard to the
// defender and closing speed s = -n . v_rel, the barrier is
//     h = d - s^2 / (2 b)   (s > 0),    h = d   (s <= 0),
// the room left once the pair has braked to rest at the relative deceleration b.
// Inputs are held over a step of dt, so the condition is the discrete one,
//     h(after the step) >= (1 - alpha dt) h(now),
// with the closing deceleration A = n . (a_self - a_other) held over the step (the
// curvature of a convex contour or of the line between two points only turns the pair
// apart). h after the step grows with A, so the condition is A >= A_min: a half-plane
// in the defender's input u (a_self = u - F(v), F the drag). Braking at b leaves h as it
// is, so wherever h >= 0 the barrier is met within |u| <= u_md and h >= 0 stays true.
// The hazards:
//   - an obstacle: its contour for the defenders, at rest. While s > 0 the defender
//     moves toward it and its drag helps (n . F(v) <= 0 for the linear and the
//     quadratic model): b = braking u_md.
//   - another defender: both are filtered alike, so each takes half of the pair's
//     relative deceleration b = 2 braking u_md and half of their drags' difference
//     (reciprocal avoidance; the linear drags' difference only ever helps: -C_d s).
//   - an attacker: the filter answers for what the defender does, not for what an
//     adversary may do. The attacker is taken to hold its course (its velocity, its input
//     balancing its drag) and also to stand where it is (the defender's own closing
//     speed), the stricter of the two, with b = braking u_md and a margin of its own,
//     attacker_margin (small: R_hat = 8.4 m is already 7.4 m beyond the bodies' contact).
//     A defender never closes on an attacker that holds its course, hovering or cruising,
//     from any side, stops short of one that brakes ahead of it, and gives way to one that
//     flies at it. An attacker that turns or accelerates into a defender is the one that
//     collides (the referee says which of the two was closing). While herding, the net's
//     corners press on the swarm they hold, slowly, as the paper's herding does (the
//     attackers' own potential moves them off): there the attacker is taken to keep its
//     velocity and its acceleration as last measured (the change of its velocity over
//     the last step, at most 2 u_ma), with a small margin of its own (herding_margin):
//     an attacker that slows ahead of a corner is met beyond R_hat (held to its velocity
//     alone, it was seen a step late each time and the corner crept within R_hat);
//     standing still as well, a swarm pinned on a string at a defender would hold the
//     whole net back.
//
// Where h < 0 already (a step overshot, or a state set from outside), an obstacle's and
// a defender's barrier win the room back at (1 - alpha dt) per step; an attacker's only
// keeps h from shrinking (the attackers' own potential holds them a few centimetres
// beyond R_hat when they press on a string at a defender, and a defender that backed
// off them would only be followed).
//
// Each defender's input is the exact projection of the law's input on the set of
// inputs that satisfy every half-plane within |u| <= u_md: a quadratic program in two
// unknowns, solved in closed form (safe_input). Where that set is empty, barriers are
// relaxed by rank, the attackers' first, then the other defenders' (each also
// filtered), the obstacles' last: the input whose largest violation of the relaxed
// ones is least, the others held. The step is then counted as infeasible and the
// barriers it breaks are named.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "stringnet/params.hpp"
#include "stringnet/superellipse.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

struct SafetyParams {
  bool filter = true;    // off: the paper's law alone (for comparison)
  double rate = 2.0;     // alpha of h(t + dt) >= (1 - alpha dt) h(t) [1/s]
  double margin = 1.0;   // beyond the obstacles' and defenders' R_hat (sensing, the drag's change over a step) [m]
  // Beyond the attackers' R_hat (8.4 m, already 7.4 m beyond the bodies' contact): what
  // a step may overshoot (that barrier wins no room back) [m].
  double attacker_margin = 0.25;
  // The same while herding, where the barrier holds the attacker to its velocity and
  // measured acceleration: what the acceleration's change over a step may overshoot.
  // Small: the corners press on the swarm they hold (0.25 m stalled 19 of boldness's
  // herds, 0.05 m four) [m].
  double herding_margin = 0.01;
  // The share of u_md the barriers count on for braking. Below 1 so that two hazards at
  // right angles can be braked from at once (0.7 < 1 / sqrt 2).
  double braking = 0.7;  // [-]
  // Each defender's own sensing of the attackers near it, for its barriers (exact states:
  // the defence's zone Z_d^s round P and its noise are for the plan) [m].
  double sensing_radius = 150.0;
  // An attacker within an obstacle's term (its blending zone), gap g beyond its safety
  // distance from the contour: a defender whose velocity that attacker matches (within
  // the attackers' defender doublet) moves toward the obstacle along its normal no
  // faster than push_rate g (the attackers' velocity terms would carry them onto it);
  // 0 turns the barrier off [1/s].
  double push_rate = 0.25;
  // With several teams: a defender keeps this far (centre to centre) from the attackers
  // of another team (from its own, the attackers' R_hat). 66 m is where the reference
  // attackers start to flee a defender (their R~): a gathering line passing beside
  // another team's herding net pushed its swarm onto that net's corners. Measured on
  // multi_swarm with the string barriers: 66 m left 2 runs with a defender collision,
  // 25 m four, 0 (R_hat) four; the herded counts within 3 runs of each other [m].
  double foreign_clearance = 66.0;

  void validate(std::string_view name = "safety") const;
};

enum class HazardKind { Obstacle = 0, Defender = 1, Attacker = 2, String = 3 };

// The constraint n . u >= bound on one defender's input, from one hazard.
struct Barrier {
  Vec2 normal = Vec2::UnitX();
  double bound = 0.0;
  HazardKind kind = HazardKind::Obstacle;
  int index = 0;  // the obstacle's, defender's or attacker's index
  // A clearance kept beyond contact (another team's string, or another team's attacker at
  // foreign_clearance): relaxed before any barrier that stands for a collision.
  bool soft = false;
  std::string name() const;  // "obstacle 3", "defender 1", "attacker 7", "the string at defender 4"
};

// The least closing deceleration A, held over a step of dt, after which the closing
// barrier is at least `target`, for gap d, closing speed s and relative deceleration b.
double least_deceleration(double gap, double closing, double braking, double dt, double target);

// The closing-speed barrier's half-plane n . u >= share A_min + drag; false where every
// |u| <= u_max satisfies it. gap: d [m]; normal: n; closing: s = -n . v_rel [m/s];
// braking: b, the pair's relative deceleration [m/s^2]; share: this defender's part of
// A_min (1, or 1/2 between two filtered defenders); rate: alpha [1/s]; dt: the step
// [s]; drag: what the drags add to the input it needs (n . F(v_self), or half of
// n . (F(v_self) - F(v_other)) between defenders); restoring: where h < 0, win it back
// (else only keep it from shrinking).
bool closing_barrier(double gap, const Vec2& normal, double closing, double braking, double share, double rate,
                     double dt, double drag, double u_max, bool restoring, Barrier& out);

// One defender's barriers at one state, hazard by hazard. A hazard too far away to
// ask anything of an input within |u| <= u_md adds none: beyond reach(), twice the gap
// at which the continuous-time form of the barrier, b (1 - alpha h / s), falls below
// -(u_md + the drag term's bound) / share for the fastest closing s_max the pair can
// have (d >= s_max (1 + K / b) / alpha + s_max^2 / (2 b), s_max counting what the input
// may add within the step), so callers may skip it.
class HazardBarriers {
 public:
  // dt: the step over which the input is held [s]. out: where the barriers go (cleared
  // first; a caller's vector keeps its storage from step to step), else its own.
  HazardBarriers(const SafetyParams& safety, const EnvironmentParams& env, double u_md, double dt,
                 const MovingPoint& self, std::vector<Barrier>* out = nullptr);
  HazardBarriers(const HazardBarriers&) = delete;
  HazardBarriers& operator=(const HazardBarriers&) = delete;

  // An obstacle, by the nearest point of its contour; R_hat: the defender's safety
  // distance from that contour.
  void obstacle(const ContourPoint& nearest, double R_hat, int index);
  // The distance from the contour beyond which an obstacle adds no barrier [m].
  double obstacle_reach(double R_hat) const;
  void defender(const MovingPoint& other, double R_hat, int index);
  // herding: the defender holds a closed net round the swarm (see above).
  // `acceleration`: the attacker's, as last measured (herding keeps it over the step).
  void attacker(const MovingPoint& attacker, double R_hat, int index, bool herding = false,
                const Vec2& acceleration = Vec2::Zero(), bool soft = false);
  // An attacker `gap` beyond its safety distance from an obstacle's contour (outward
  // normal n there): this defender's speed toward the obstacle along n stays within
  // push_rate gap (the attackers match the velocity of the defenders near them).
  void pinned_attacker(const MovingPoint& attacker, const Vec2& n, double gap, int index);
  // Another team's string and this defender's net (several teams): a point `mine` that
  // moves with a share `weight` in (0, 1] of this defender's input (the defender itself,
  // weight 1, or the point of its own string nearest a foreign string's end, 1 - t of the
  // way from it) kept `clearance` from a point `other` of the other net (that string's
  // nearest point, or its end), which holds its course. Two nets' strings closer than an
  // attacker's safety distance pinch the attackers between them (multi_swarm: squeezed
  // out at twice their top speed into a defender). Soft: relaxed first, before the attackers'.
  void string_point(const MovingPoint& mine, double weight, const MovingPoint& other, double clearance, int index);

  std::vector<Barrier>& barriers() { return *out_; }

 private:
  // inv_b: 1 / the pair's relative deceleration; inv_share: 1 / this defender's share.
  double reach(double closing_max, double inv_b, double inv_share, double drag_max) const;
  void add(double gap, const Vec2& n, double closing, double b, double share, double drag, HazardKind kind, int index,
           bool soft = false);

  const SafetyParams& safety_;
  const EnvironmentParams& env_;
  double u_md_, dt_, braking_;
  MovingPoint self_;
  Vec2 drag_self_;
  double inv_braking_, inv_rate_;  // reach() runs for every pair near each other, every step
  std::vector<Barrier> own_;
  std::vector<Barrier>* out_;
};

struct FilteredInput {
  Vec2 u = Vec2::Zero();
  bool changed = false;
  bool feasible = true;
  std::string given_up;  // infeasible: the hazards whose barriers could not all hold
};

// The input nearest to `desired` with |u| <= u_max and every barrier held (exact: the
// projection on a convex set of the plane is the desired input itself, or the
// projection on one boundary, or a vertex of two). Where none exists, the ranked
// relaxation above.
FilteredInput safe_input(const Vec2& desired, double u_max, const std::vector<Barrier>& barriers);

}  // namespace stringnet
