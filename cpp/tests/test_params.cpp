#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "stringnet/params.hpp"
#include "stringnet/validate.hpp"

using namespace stringnet;

namespace {

// The message of the ParameterError that validate() throws after `mutate`, or "".
std::string error_after(const std::function<void(StringNetParams&)>& mutate) {
  StringNetParams p;
  mutate(p);
  try {
    p.validate();
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(Params, DefaultsAreValid) {
  EXPECT_NO_THROW(StringNetParams{}.validate());
  EXPECT_NEAR(FiniteTimeParams{}.alpha_position(), 0.9 / 1.1, 1e-15);
  EXPECT_EQ(FormationParams{}.disturbance(9.0), 18.0);
}

TEST(Params, EveryControllerNamesItsGainsDistinctly) {
  const std::string ft = error_after([](auto& p) { p.finite_time.k_ft_position = 0; });
  const std::string sn = error_after([](auto& p) { p.formation.k_sn_position = 0; });
  const std::string herd = error_after([](auto& p) { p.herding.k_herd_position = 0; });
  EXPECT_TRUE(contains(ft, "StringNetParams.finite_time.k_ft_position = 0: must be positive")) << ft;
  EXPECT_TRUE(contains(sn, "formation.k_sn_position")) << sn;
  EXPECT_TRUE(contains(herd, "herding.k_herd_position")) << herd;
}

TEST(Params, BadValuesNameTheFieldAndTheRule) {
  EXPECT_TRUE(contains(error_after([](auto& p) { p.environment.drag = -1; }), "environment.drag = -1: must be positive"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.attackers.radius = NAN; }), "attackers.radius = nan: must be a finite number"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.attackers.max_accel = INFINITY; }), "attackers.max_accel"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.defenders.defender.blend = {19, 12}; }),
                       "defenders.defender.blend.hi = 12: must be greater than"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.attackers.neighbor.potential.R_tilde = 5; }), "attackers.neighbor.potential.R_tilde"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.finite_time.alpha_velocity = 1.0; }),
                       "finite_time.alpha_velocity = 1: must be in the open interval (0, 1)"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.formation.c0 = 1.2; }), "formation.c0"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.formation.disturbance_bound = -1; }), "formation.disturbance_bound"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.attackers.obstacle.clearance = 0.1; }),
                       "attackers.obstacle.clearance = 0.1: must be at least"));
}

TEST(Params, CrossControllerOrderings) {
  EXPECT_TRUE(contains(error_after([](auto& p) { p.defenders.radius = 0.6; }),
                       "defenders.radius = 0.6: must be at most StringNetParams.attackers.radius (0.5)"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.herding.max_accel_herd = 9.0; }),
                       "herding.max_accel_herd = 9: must be less than"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.attackers.defender.potential.R_hat = 0.9; }),
                       "attackers.defender.potential.R_hat"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.attackers.defender.potential.R_tilde = 50; }),
                       "attackers.defender.potential.R_hat + R_tilde"));
  EXPECT_TRUE(contains(error_after([](auto& p) {
                         p.attackers.defender.blend.hi = 200;
                         p.attackers.defender.potential.R_tilde = 300;
                       }),
                       "attackers.defender.blend.hi = 200: must be at most"));
}

TEST(Params, HerdingInputBoundFollowsTheAttackers) {
  HerdingParams h;
  EXPECT_FALSE(h.max_accel_herd.has_value());
  EXPECT_DOUBLE_EQ(h.accel(9.0), 0.7 * 9.0);
  EXPECT_DOUBLE_EQ(h.accel(5.0), 3.5);
  h.max_accel_herd = 2.0;
  EXPECT_DOUBLE_EQ(h.accel(5.0), 2.0);
  StringNetParams p;
  p.attackers.max_accel = 5.0;  // slower attackers: the derived u_md^h = 3.5 stays below u_ma
  EXPECT_NO_THROW(p.validate());
}

TEST(Params, TopSpeedsAreBounded) {
  EXPECT_TRUE(contains(error_after([](auto& p) { p.environment.drag = 1e-3; }),
                       "attackers.max_accel / environment.drag (the top speed) = 9000: must be at most 1000 m/s"));
  EXPECT_TRUE(contains(error_after([](auto& p) { p.environment.drag = 0.0125; }),
                       "defenders.max_accel / environment.drag (the top speed) = 1472: must be at most 1000 m/s"));
}
