#include "stringnet/params.hpp"

#include <cmath>
#include <string>

#include "stringnet/validate.hpp"

namespace stringnet {

using check::join;

void EnvironmentParams::validate(std::string_view name) const {
  check::positive(join(name, "drag"), drag);
}

void PairAvoidance::validate(std::string_view name) const {
  const std::string pot = join(name, "potential");
  potential.validate(pot);
  blend.validate(join(name, "blend"));
  check::greater(join(pot, "R_hat") + " + R_tilde", potential.R_hat + potential.R_tilde,
                 join(name, "blend.hi"), blend.hi);
}

void ObstacleAvoidance::validate(std::string_view name) const {
  potential.validate(join(name, "potential"));
  check::positive(join(name, "clearance"), clearance);
  level_offsets.validate(join(name, "level_offsets"));
  distance_blend.validate(join(name, "distance_blend"));
  if (blend_over == ObstacleBlend::Distance)
    check::greater_equal(join(name, "distance_blend.lo"), distance_blend.lo, join(name, "potential.R_hat"),
                         potential.R_hat);
}

void SplitParams::validate(std::string_view name) const {
  check::greater_equal(join(name, "groups"), groups, "2", 2.0);
  check::less_equal(join(name, "groups"), groups, "64", 64.0);
  check::positive(join(name, "distance"), distance);
  check::non_negative(join(name, "aim_spread"), aim_spread);
  check::less_equal(join(name, "aim_spread"), aim_spread, "pi", M_PI);
  check::non_negative(join(name, "flank"), flank);
}

void FlockingParams::validate(std::string_view name) const {
  split.validate(join(name, "split"));
  check::positive(join(name, "radius"), radius);
  check::positive(join(name, "max_accel"), max_accel);
  check::positive(join(name, "k_goal"), k_goal);
  check::non_negative(join(name, "k_goal_velocity"), k_goal_velocity);
  check::positive(join(name, "defender_sensing_radius"), defender_sensing_radius);
  check::positive(join(name, "string_sensing_radius"), string_sensing_radius);
  neighbor.validate(join(name, "neighbor"));
  defender.validate(join(name, "defender"));
  string.validate(join(name, "string"));
  obstacle.validate(join(name, "obstacle"));
  check::greater_equal(join(name, "neighbor_radius"), neighbor_radius, join(name, "neighbor.blend.hi"),
                       neighbor.blend.hi);
  check::greater_equal(join(name, "neighbor.potential.R_hat"), neighbor.potential.R_hat, "2 radius", 2.0 * radius);
  check::greater_equal(join(name, "obstacle.clearance"), obstacle.clearance, join(name, "radius"),
                       radius);
  check::less_equal(join(name, "defender.blend.hi"), defender.blend.hi,
                    join(name, "defender_sensing_radius"), defender_sensing_radius);
  check::less_equal(join(name, "string.blend.hi"), string.blend.hi,
                    join(name, "string_sensing_radius"), string_sensing_radius);
}

void DefenderParams::validate(std::string_view name) const {
  check::positive(join(name, "radius"), radius);
  check::positive(join(name, "max_accel"), max_accel);
  defender.validate(join(name, "defender"));
  obstacle.validate(join(name, "obstacle"));
  check::greater_equal(join(name, "defender.potential.R_hat"), defender.potential.R_hat,
                       "2 radius", 2.0 * radius);
  check::greater_equal(join(name, "obstacle.clearance"), obstacle.clearance, join(name, "radius"),
                       radius);
}

void FiniteTimeParams::validate(std::string_view name) const {
  check::positive(join(name, "k_ft_position"), k_ft_position);
  check::positive(join(name, "k_ft_velocity"), k_ft_velocity);
  check::open_interval(join(name, "alpha_velocity"), alpha_velocity, 0.0, 1.0);
}

void FormationParams::validate(std::string_view name) const {
  check::positive(join(name, "k_sn_position"), k_sn_position);
  check::positive(join(name, "k_sn_velocity"), k_sn_velocity);
  connectivity.validate(join(name, "connectivity"));
  check::open_interval(join(name, "c0"), c0, 0.0, 1.0);
  if (disturbance_bound) check::non_negative(join(name, "disturbance_bound"), *disturbance_bound);
}

void HerdingParams::validate(std::string_view name) const {
  check::positive(join(name, "k_herd_position"), k_herd_position);
  check::non_negative(join(name, "k_herd_velocity"), k_herd_velocity);
  if (max_accel_herd) check::positive(join(name, "max_accel_herd"), *max_accel_herd);
  check::open_interval(join(name, "herd_fraction"), herd_fraction, 0.0, 1.0);
  check::positive(join(name, "k_route_position"), k_route_position);
  check::non_negative(join(name, "k_route_velocity"), k_route_velocity);
  check::positive(join(name, "route_input"), route_input);
  check::less_equal(join(name, "route_input"), route_input, "1 (all of u_md^h)", 1.0);
  check::positive(join(name, "route_braking"), route_braking);
  obstacle.validate(join(name, "obstacle"));
  protected_area.validate(join(name, "protected_area"));
}

}  // namespace stringnet

namespace stringnet {

void StringNetParams::validate(std::string_view name) const {
  environment.validate(check::join(name, "environment"));
  attackers.validate(check::join(name, "attackers"));
  defenders.validate(check::join(name, "defenders"));
  finite_time.validate(check::join(name, "finite_time"));
  formation.validate(check::join(name, "formation"));
  herding.validate(check::join(name, "herding"));
  // The drag sets the top speed (u / C_d, or sqrt(u / C_d)): beyond 1,000 m/s the plan's
  // distances (and the loops that sample them) grow without bound, below 1 mm/s its
  // travel times do; no drone flies at either.
  const bool linear = environment.drag_model == DragModel::Linear;
  for (const auto& [who, accel] : {std::pair{"attackers", attackers.max_accel}, {"defenders", defenders.max_accel}}) {
    const std::string key = linear ? check::join(name, who) + ".max_accel / environment.drag (the top speed)"
                                   : "sqrt(" + check::join(name, who) + ".max_accel / environment.drag) (the top speed)";
    check::less_equal(key, environment.top_speed(accel), "1000 m/s", 1000.0);
    check::greater_equal(key, environment.top_speed(accel), "0.001 m/s", 0.001);
  }
  check::less_equal(check::join(name, "defenders.radius"), defenders.radius,
                    check::join(name, "attackers.radius"), attackers.radius);
  if (herding.max_accel_herd)
    check::less(check::join(name, "herding.max_accel_herd"), *herding.max_accel_herd,
                check::join(name, "attackers.max_accel"), attackers.max_accel);
  check::greater_equal(check::join(name, "attackers.defender.potential.R_hat"),
                       attackers.defender.potential.R_hat, "attackers.radius + defenders.radius",
                       attackers.radius + defenders.radius);
  check::greater_equal(check::join(name, "attackers.string.potential.R_hat"),
                       attackers.string.potential.R_hat, check::join(name, "attackers.radius"),
                       attackers.radius);
}

}  // namespace stringnet
