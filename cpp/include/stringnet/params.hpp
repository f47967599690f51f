// Parameter structs: one per controller, plain public fields with documented
// defaults and units, each with a validate() that throws ParameterError naming the
// field and the violated rule.
//
// Defaults are calibrated against REFERENCE_VALUES.md (the authors' later work, linear
// drag C_d = 1.5): agents of radius 0.5 m, attackers u_ma = 9 m/s^2 (top speed
// u_ma / C_d = 6 m/s), defenders u_md = 18.4 m/s^2 (12.27 m/s). The paper reuses k1, k2
// for three controllers; here each controller's gains carry its own name.
#pragma once

#include <cmath>
#include <optional>
#include <string_view>

#include "stringnet/blend.hpp"
#include "stringnet/potential.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

// The environment's drag F(v) in v' = u - F(v): linear, F = C_d v, as eqs. (attackDyn1),
// (defendDyn1); or quadratic, F = C_d |v| v, as the authors' later work (T-RO 2021 and
// their MATLAB code). The top speed under an input bound u is where F balances it:
// u / C_d, or sqrt(u / C_d).
enum class DragModel { Linear = 0, Quadratic = 1 };

struct EnvironmentParams {
  double drag = 1.5;  // C_d [1/s] (linear) or [1/m] (quadratic)
  DragModel drag_model = DragModel::Linear;

  Vec2 accel(const Vec2& v) const { return drag_model == DragModel::Linear ? Vec2(drag * v) : Vec2(drag * v.norm() * v); }
  // |F| at speed s.
  double along(double speed) const { return drag_model == DragModel::Linear ? drag * speed : drag * speed * speed; }
  double top_speed(double max_accel) const {
    return drag_model == DragModel::Linear ? max_accel / drag : std::sqrt(max_accel / drag);
  }

  void validate(std::string_view name = "EnvironmentParams") const;
};

// An avoidance term between an agent and another agent or virtual agent, blended
// over their Euclidean distance: sigma(R; blend) u_p with `potential`.
struct PairAvoidance {
  Potential potential;
  Doublet blend;  // [m]

  // Also requires R^ + R~ > blend.hi (the paper's "R~ > R-bar" with R~ measured from
  // R^ as here): where the term is active it only repels, never attracts.
  void validate(std::string_view name = "PairAvoidance") const;
};

// An avoidance term toward a beta/delta-agent on an obstacle's superelliptic contour.
// The contour clears the rectangle by `clearance` (Superellipse::around). The term is
// blended either over the superelliptic distance E (the paper), from E = xi^m +
// level_offsets.lo (sigma = 1) to E = xi^m + level_offsets.hi (sigma = 0), the default
// offsets 2 and 16 being the published rule's blending levels; or over the Euclidean
// distance from the contour, by `distance_blend` [m], as the reference's doublets are
// given. Levels make a band whose width in metres grows with the obstacle and differs
// between its sides (10-40 m for 20-250 m obstacles); distance makes the same band
// around every obstacle.
enum class ObstacleBlend { Levels = 0, Distance = 1 };

struct ObstacleAvoidance {
  Potential potential;
  double clearance = 1.0;            // [m] contour's clearance around the rectangle
  Doublet level_offsets{2.0, 16.0};  // superelliptic levels above xi^m [-]
  ObstacleBlend blend_over = ObstacleBlend::Levels;
  Doublet distance_blend{30.0, 40.0};  // [m] from the contour, with blend_over = distance

  // With blend_over = distance, also distance_blend.lo >= potential.R_hat: the term is
  // whole (sigma = 1) wherever the safety distance can be reached.
  void validate(std::string_view name = "ObstacleAvoidance") const;
};

// The attackers' flocking controller, eqs. (att_flock_control1-3, att_flock_control).
//
// The defaults are the reference adversary (REFERENCE_VALUES.md, attacker rows): every
// potential, doublet and gain as the authors used them, the goal gain at the low end
// of their range 0.003-0.03 and their velocity feedback on the goal term. These
// attackers fear defenders and strings little (mu = 0.5: pulled with a force F they
// settle mu / F, some centimetres, beyond R_hat), so that only barrier strings
// (`[strings] model = "barrier"`) are sure to hold them.
// The attackers' plan: the paper's flock, or an adversary that splits on purpose
// (adversary.hpp): once it senses the defenders it parts into `groups` groups, each
// flying at its own aim point on P's boundary and flocking only with its own.
enum class AttackerStrategy { Flock = 0, Split = 1 };
// When it splits: a defender within `distance` of some attacker; the defence's
// detection of the swarm (scripted, as the papers' splits are); the first string within
// the attackers' string sensing radius (the net starting to form round them).
enum class SplitTrigger { Distance = 0, Detection = 1, Net = 2 };

struct SplitParams {
  int groups = 3;                            // [-]
  SplitTrigger trigger = SplitTrigger::Distance;
  double distance = 300.0;                   // the Distance trigger [m]
  // The aim points on P's boundary: spread evenly over this either side of the swarm's
  // bearing from P at the split [rad].
  double aim_spread = 1.0;
  // Flanking: each group first flies to a point halfway to P, this far to the side of
  // the swarm's line toward P (the groups spread evenly over +-flank in their order
  // across the way), then to its aim point; 0: straight to the aim points [m].
  double flank = 0.0;

  // groups in [2, 64]; distance positive; aim_spread in [0, pi].
  void validate(std::string_view name = "SplitParams") const;
};

struct FlockingParams {
  double radius = 0.5;                     // rho_a [m]
  double max_accel = 9.0;                  // u_ma [m/s^2]
  double k_goal = 0.003;                   // k_a^r, gamma-agent gain toward r_p [1/s^2]
  // The gamma-agent's velocity feedback (Olfati-Saber's navigational term -c2 v_ai,
  // r_p being at rest), the reference's "velocity gain of about 0.1" [1/s].
  double k_goal_velocity = 0.1;
  double neighbor_radius = 60.0;           // G_a: attackers closer than this are neighbours [m]
  double defender_sensing_radius = 150.0;  // rho_a^s for defenders [m]
  double string_sensing_radius = 300.0;    // sensing radius for strings [m]
  PairAvoidance neighbor{{6.0, 30.0, 10.0, 0.1}, {19.0, 22.5}};  // V_ai^ai' over G_a
  PairAvoidance defender{{8.4, 66.0, 0.5, 0.5}, {61.0, 66.0}};   // eq. att_flock_control2
  PairAvoidance string{{8.4, 76.0, 0.5, 0.5}, {61.0, 66.0}};     // eq. att_flock_control3
  // beta-agents, blended over the distance from the contour as the reference's doublet
  ObstacleAvoidance obstacle{{6.0, 38.0, 1.5, 2.0}, 1.0, {2.0, 16.0}, ObstacleBlend::Distance, {30.0, 40.0}};
  AttackerStrategy strategy = AttackerStrategy::Flock;
  SplitParams split;  // strategy = split

  // Besides each field's own rule: neighbor.potential.R_hat >= 2 radius,
  // neighbor.blend.hi <= neighbor_radius, obstacle.clearance >= radius, and each
  // blended term's upper blending distance within its sensing radius.
  void validate(std::string_view name = "FlockingParams") const;
};

// The defenders' bodies and their collision avoidance u_col
// (eq. def_collision_avoid_control1), shared by every phase.
struct DefenderParams {
  double radius = 0.5;      // rho_d <= rho_a [m]
  double max_accel = 18.4;  // u_md [m/s^2]
  PairAvoidance defender{{5.0, 20.0, 0.5, 0.3}, {12.0, 19.0}};            // V_dj^dj'
  // delta-agents; blended over the reference's 30-40 m from the contour, as the attackers'
  ObstacleAvoidance obstacle{{5.0, 38.0, 50.0, 0.5}, 1.0, {2.0, 16.0}, ObstacleBlend::Distance, {30.0, 40.0}};

  // Besides each field's own rule: defender.R_hat >= 2 radius, obstacle.clearance >= radius.
  void validate(std::string_view name = "DefenderParams") const;
};

// The finite-time tracker of eq. (def_control1): gathering, and herding with the
// formation's (xi^h, eta^h, eta^h') in place of (xi^g, eta^g, eta^g').
struct FiniteTimeParams {
  double k_ft_position = 2.2;   // k1 of eq. def_control1 [m^(1-alpha1)/s^2]
  double k_ft_velocity = 2.2;   // k2 of eq. def_control1 [(m/s)^(1-alpha2)/s]
  double alpha_velocity = 0.9;  // alpha2 in (0, 1)

  // alpha1 = alpha2 / (2 - alpha2): the exponent pairing that makes the origin of
  // eq. (def_control4) finite-time stable.
  double alpha_position() const { return alpha_velocity / (2.0 - alpha_velocity); }

  void validate(std::string_view name = "FiniteTimeParams") const;
};

// The linear StringNet formation tracker of eq. (def_control2) and Theorem 1.
struct FormationParams {
  double k_sn_position = 1.5;  // k1 of eq. def_control2 [1/s^2]
  double k_sn_velocity = 1.0;  // k2 of eq. def_control2 [1/s]
  // delta-agent on the boundary of the attackers' connectivity region
  // The tracker pulls a closing defender straight at its place, through the swarm if
  // that is shorter: the repulsion must beat k_sn_position times a net diameter, so mu
  // is in the thousands (tested on nets down to rho_sn = 65 m).
  PairAvoidance connectivity{{2.0, 20.0, 1500.0, 2.0}, {5.0, 20.0}};
  // Theorem 1 (Khalil's Lemma 9.2) with Q = I: 0 < c0 < 1 trades the bound b_d
  // against the convergence rate (1 - c0) c3 / (2 c2).
  double c0 = 0.9;
  // Bound on ||g|| = ||v_ac'|| [m/s^2]. Unset: 2 u_ma, because v_ac' is the mean of
  // u_ai - C_d v_ai with ||u_ai|| <= u_ma and ||C_d v_ai|| < C_d v_ma = u_ma. The
  // paper's u_ma ignores the drag part.
  std::optional<double> disturbance_bound;

  double disturbance(double attacker_max_accel) const {
    return disturbance_bound.value_or(2.0 * attacker_max_accel);
  }

  void validate(std::string_view name = "FormationParams") const;
};

// The herding virtual agent of eq. (def_des_control3) and Theorem 2. Its obstacles
// and the protected area are grown by the formation's footprint rho_sn + rho_d plus
// Theorem 2's overshoot rho_bar, so Theorem 2's safety condition holds by construction.
struct HerdingParams {
  double k_herd_position = 0.02;  // k1 of eq. def_des_control3 [1/s^2]
  // A velocity feedback -k v_df added to the goal term [1/s]. The paper has none: the
  // linear drag damps the virtual agent (Theorem 2's V' = -C_d |v|^2). The quadratic
  // drag hardly damps it near rest (V' = -C_d |v|^3), so the authors' later code adds
  // 0.1 near S.
  double k_herd_velocity = 0.0;
  // u_md^h < u_ma [m/s^2]. Unset: herd_fraction u_ma (the reference's 0.7 u_ma), so
  // that it follows the attackers given.
  std::optional<double> max_accel_herd;
  double herd_fraction = 0.7;  // of u_ma, when max_accel_herd is unset [-]

  double accel(double attacker_max_accel) const { return max_accel_herd.value_or(herd_fraction * attacker_max_accel); }
  // Along a planned herding route (herd_route.hpp; strategy.herding_route) the goal term
  // -k1 (r_df - r_s) becomes a tracker of the route's moving point (xi, eta, eta'):
  //   C_d eta + eta' - k_route_position (r_df - xi) - k_route_velocity (v_df - eta),
  // whose error obeys e'' = -(C_d + k_route_velocity) e' - k_route_position e: with the
  // drag C_d = 1.5 and the defaults, poles at -0.5 and -1 1/s. The route's speed profile
  // asks route_input u_md^h. At the route's end (xi = r_s, at rest) the paper's law takes over.
  double k_route_position = 0.5;  // [1/s^2]
  double k_route_velocity = 0.0;  // [1/s]
  double route_input = 0.8;        // of u_md^h [-]
  // The route's deceleration bound [m/s^2]. The herded attackers lean on the rear strings
  // with their pull toward P (k_goal times the distance, growing as the net nears S) and
  // their velocity feedback (growing with the net's speed); a long gentle stop (190 m
  // from 3.4 m/s) lowers the speed where the pull is greatest. With the sensed strings
  // of the paper scenario 0.3 let the attackers inside the strings' R_hat, 0.03 does not.
  double route_braking = 0.03;
  // delta-agents on the obstacles' contours; `clearance` is the margin added to the
  // footprint rho_sn + rho_d + rho_bar [m].
  ObstacleAvoidance obstacle{{5.0, 40.0, 2.0, 1.0}, 2.0, {2.0, 16.0}};
  // delta-agent on the circle around r_p of radius rho_p + rho_sn + rho_d + rho_bar,
  // blended over the distance to that circle [m].
  PairAvoidance protected_area{{5.0, 40.0, 2.0, 1.0}, {10.0, 30.0}};

  void validate(std::string_view name = "HerdingParams") const;
};

}  // namespace stringnet

namespace stringnet {

// Every controller's parameters together, with the rules that tie them:
// rho_d <= rho_a, u_md^h < u_ma, the attacker-defender safety distance at least
// rho_a + rho_d and the attacker-string one at least rho_a.
struct StringNetParams {
  EnvironmentParams environment;
  FlockingParams attackers;
  DefenderParams defenders;
  FiniteTimeParams finite_time;
  FormationParams formation;
  HerdingParams herding;

  void validate(std::string_view name = "StringNetParams") const;
};

}  // namespace stringnet
