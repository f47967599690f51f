#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "eigen_testing.hpp"
#include "stringnet/gathering.hpp"
#include "stringnet/path.hpp"
#include "stringnet/reference.hpp"

using namespace stringnet;

namespace {

// A straight expected path from (1000, 0) to P at the origin; three defenders near P.
GatheringRules rules() {
  GatheringRules g;
  g.rho_df_s = 50.0;
  g.rho_df_g = 200.0;
  g.rho_sn = 40.0;
  g.b_d = 10.0;
  g.rho_d = 0.5;
  g.v_ma = 6.0;
  g.defender_speed = 100.0;
  g.slot_margin = 15.0;
  g.string_margin = 10.0;
  g.lead = 10.0;
  g.step = 10.0;
  g.defenders = 3;
  return g;
}

Points defenders() {
  Points d(3, 2);
  d << 50, 20, 40, 0, 50, -20;
  return d;
}

const std::vector<Vec2> kPath{{1000, 0}, {0, 0}};

}  // namespace

TEST(GatheringSlots, TheSemicircleFacesAlongThePath) {
  // Travelling in -x: theta_df^{g*} = pi - pi/2, slots at pi/2, pi, 3 pi/2 around the centre.
  const std::vector<Vec2> slots = gathering_slots({500, 0}, {-1, 0}, 50.0, 3);
  ASSERT_EQ(slots.size(), 3u);
  EXPECT_EIGEN_NEAR(slots[0], Vec2(500, 50), 1e-9);
  EXPECT_EIGEN_NEAR(slots[1], Vec2(450, 0), 1e-9);
  EXPECT_EIGEN_NEAR(slots[2], Vec2(500, -50), 1e-9);
}

TEST(ChooseGathering, TheFarthestFormationTheDefendersReachInTime) {
  // No obstacle: timing alone. A candidate at distance x from P has the attackers there in
  // (1000 - x - 50) / 6 s and its farthest slot, (x, +-50), 30 m off a defender's line:
  // sqrt((x - 50)^2 + 30^2) / 100 s. With the 10 s lead, x = 850 fails (18.0 > 16.7 s) and
  // x = 840 holds (17.9 <= 18.3 s).
  const GatheringChoice c = choose_gathering(kPath, {}, defenders(), rules());
  ASSERT_TRUE(c.found);
  EXPECT_NEAR(c.from_p, 840.0, 1e-9);
  EXPECT_EIGEN_NEAR(c.center, Vec2(840, 0), 1e-9);
  EXPECT_EIGEN_NEAR(c.direction, Vec2(-1, 0), 1e-12);
  EXPECT_NEAR(c.lead, (1000.0 - 840 - 50) / 6 - std::hypot(790.0, 30.0) / 100.0, 1e-9);
}

TEST(ChooseGathering, RoomToCloseHoldsWhereTheACoMMayStartTheFormation) {
  // A 40 m block at x = 920-960 on the path, 80 m beyond the candidate that timing allows
  // (840): room (60.5 m) round the centre holds there. The ACoM starts the formation
  // anywhere up to epsilon before the centre; with epsilon = 50 m room must hold round
  // x + 50 as well: x + 50 <= 920 - 60.5, so the candidates 840, 830, ... first fit at 800.
  const std::vector<Rectangle> block{{{940, 0}, 40, 40}};
  GatheringRules g = rules();
  g.epsilon = 0.0;
  const GatheringChoice at_centre = choose_gathering(kPath, block, defenders(), g);
  ASSERT_TRUE(at_centre.found);
  EXPECT_NEAR(at_centre.from_p, 840.0, 1e-9);
  g.epsilon = 50.0;
  const GatheringChoice before = choose_gathering(kPath, block, defenders(), g);
  ASSERT_TRUE(before.found);
  EXPECT_NEAR(before.from_p, 800.0, 1e-9);
}

TEST(ChooseGathering, AnObstacleOnThePathPushesTheFormationToItsNearSide) {
  // A 40 m block at x = 800-840 on the path. Room to close the net needs the centre
  // 40 + 10 + 0.5 + 10 = 60.5 m clear of it: x <= 739.5 (beyond it, x >= 905 would be
  // needed and the defenders could not be there in time). The candidates run 950, 940,
  // ...: the first that fits is 730.
  const std::vector<Rectangle> block{{{820, 0}, 40, 40}};
  const GatheringChoice c = choose_gathering(kPath, block, defenders(), rules());
  ASSERT_TRUE(c.found);
  EXPECT_NEAR(c.from_p, 730.0, 1e-9);
  // A slot inside the margin also rules a candidate out: a block beside the path at the
  // slot (730, 50), 10 m off it, moves the choice closer still.
  const std::vector<Rectangle> beside{{{820, 0}, 40, 40}, {{730, 70}, 20, 20}};
  const GatheringChoice d = choose_gathering(kPath, beside, defenders(), rules());
  ASSERT_TRUE(d.found);
  EXPECT_LT(d.from_p, 730.0);
  for (const Vec2& slot : gathering_slots(d.center, d.direction, 50.0, 3))
    EXPECT_GE(std::hypot(std::max(std::abs(slot.x() - 730) - 10, 0.0), std::max(std::abs(slot.y() - 70) - 10, 0.0)), 15.0);
}

TEST(ChooseGathering, NoneFitsWhenTheDefendersAreTooSlow) {
  // Too slow for any lead: the least broken formation stands in, saying what it breaks.
  GatheringRules slow = rules();
  slow.defender_speed = 1.0;
  const GatheringChoice late = choose_gathering(kPath, {}, defenders(), slow);
  ASSERT_TRUE(late.found);
  EXPECT_TRUE(late.degraded);
  EXPECT_LT(late.lead, slow.lead);
  EXPECT_NE(late.broken.find("(b)"), std::string::npos) << late.broken;
  // Nor does a formation ever start beyond `farthest`.
  GatheringRules capped = rules();
  capped.farthest = 600.0;
  EXPECT_NEAR(choose_gathering(kPath, {}, defenders(), capped).from_p, 600.0, 1e-9);
}

TEST(ChooseGathering, ShortOfTheLeadTheFormationWithTheMostLeadTheDefendersReachFirst) {
  // Asking 200 s of lead: no candidate gives it (the most, 123.5 s, is at the nearest
  // candidate x = 200: (1000 - 200 - 50) / 6 - hypot(150, 30) / 100). The formation with
  // the most lead is returned, its lead said; a 40 m block there moves it out to the
  // nearest candidate that clears the block.
  GatheringRules greedy = rules();
  greedy.lead = 200.0;
  const GatheringChoice c = choose_gathering(kPath, {}, defenders(), greedy);
  ASSERT_TRUE(c.found);
  EXPECT_NEAR(c.from_p, 200.0, 1e-9);
  EXPECT_NEAR(c.lead, (1000.0 - 200 - 50) / 6 - std::hypot(150.0, 30.0) / 100.0, 1e-9);
  const std::vector<Rectangle> block{{{180, 0}, 40, 40}};  // x in 160-200: the centre needs x >= 260.5
  const GatheringChoice d = choose_gathering(kPath, block, defenders(), greedy);
  ASSERT_TRUE(d.found);
  EXPECT_NEAR(d.from_p, 270.0, 1e-9);
  EXPECT_LT(d.lead, greedy.lead);
}

TEST(ChooseGathering, EveryDefenderCountsNotOnlyEachSlotsNearest) {
  // Two defenders near P and one 2 km behind it: every slot's nearest defender is near,
  // but the slots are assigned one to each, so the far one must come too. The least total
  // distance gives it a corner slot (x, +-50) (the near two then take the centre and the
  // other corner): hypot(2000 + x, 50) / 100 s + the 10 s lead <= (950 - x) / 6 s holds up
  // to x = 726.4 m, so the farthest candidate is 720 (nearest-per-slot would give 840).
  Points d(3, 2);
  d << 0, 60, 0, 40, -2000, 0;
  const GatheringChoice c = choose_gathering(kPath, {}, d, rules());
  ASSERT_TRUE(c.found);
  EXPECT_NEAR(c.from_p, 720.0, 1e-9);
  EXPECT_NEAR(c.lead, (1000.0 - 720 - 50) / 6 - std::hypot(2000.0 + 720, 50.0) / 100, 1e-9);
}

TEST(ChooseGathering, AStringBetweenSlotsKeepsItsMarginFromAnObstacle) {
  // A small net (room round the centre 1 + 0.5 + 10 = 11.5 m) and a 2 m square just
  // outside the string between the slots (840, 50) and (790, 0) of the candidate that
  // timing allows (840): its nearest corner 5 m from the string, within the 10 m string
  // margin, while every slot keeps its 15 m and the centre its room. That candidate is
  // out; the one chosen keeps every string 10 m from the square.
  GatheringRules g = rules();
  g.rho_sn = 1.0;
  g.b_d = 0.0;
  const Vec2 a(840, 50), b(790, 0), out = Vec2(-1, 1).normalized();
  const Rectangle square{Vec2(0.5 * (a + b) + (5.0 + std::sqrt(2.0)) * out), 2.0, 2.0};
  const std::vector<Rectangle> obstacles{square};
  const std::vector<Vec2> at_840 = gathering_slots({840, 0}, {-1, 0}, g.rho_df_s, 3);
  ASSERT_NEAR(segment_rectangle_distance(at_840[0], at_840[1], square), 5.0, 1e-9);
  for (const Vec2& slot : at_840) ASSERT_GT(rectangle_distance(square, slot), g.slot_margin);
  ASSERT_GT(rectangle_distance(square, {840, 0}), g.rho_sn + g.b_d + g.rho_d + g.string_margin);
  ASSERT_NEAR(choose_gathering(kPath, {}, defenders(), g).from_p, 840.0, 1e-9);  // timing alone

  const GatheringChoice c = choose_gathering(kPath, obstacles, defenders(), g);
  ASSERT_TRUE(c.found);
  EXPECT_FALSE(c.degraded);
  EXPECT_LT(c.from_p, 840.0);
  const std::vector<Vec2> slots = gathering_slots(c.center, c.direction, g.rho_df_s, 3);
  for (std::size_t k = 0; k + 1 < slots.size(); ++k)
    EXPECT_GE(segment_rectangle_distance(slots[k], slots[k + 1], square), g.string_margin) << "string " << k;
}

TEST(ChooseGathering, TheDefendersOrderDoesNotMatter) {
  // The formation is in place when the slowest defender is: the same choice and lead for
  // every order of the defenders (the far one first, last, in the middle).
  Points d(3, 2);
  d << 0, 60, 0, 40, -2000, 0;
  const GatheringChoice reference = choose_gathering(kPath, {}, d, rules());
  ASSERT_TRUE(reference.found);
  EXPECT_NEAR(reference.from_p, 720.0, 1e-9);  // as in EveryDefenderCountsNotOnlyEachSlotsNearest
  std::vector<int> order{0, 1, 2};
  do {
    Points shuffled(3, 2);
    for (int k = 0; k < 3; ++k) shuffled.row(k) = d.row(order[static_cast<std::size_t>(k)]);
    const GatheringChoice c = choose_gathering(kPath, {}, shuffled, rules());
    EXPECT_NEAR(c.from_p, reference.from_p, 1e-9) << order[0] << order[1] << order[2];
    EXPECT_NEAR(c.lead, reference.lead, 1e-9) << order[0] << order[1] << order[2];
  } while (std::next_permutation(order.begin(), order.end()));
}

namespace {

// A scenario with one obstacle and three defenders, as gathering_rules reads it.
Scenario rules_scenario() {
  Scenario s;
  s.obstacles = {{{300, 0}, 40, 80}};
  s.defender_positions = Points::Zero(3, 2);
  s.defender_velocities = Points::Zero(3, 2);
  return s;
}

Derived rules_derived(const Scenario& s) {
  Derived d;
  d.v_ma = s.params.environment.top_speed(s.params.attackers.max_accel);
  d.v_md = s.params.environment.top_speed(s.params.defenders.max_accel);
  return d;
}

}  // namespace

TEST(GatheringRules, ThePlanningSpeedIsTheTopSpeedOfTheRoutesReferences) {
  // The defenders follow references that ask path_input u_md of them (Defense::route):
  // on a long straight route the reference tops out at the speed the timing assumes, not
  // at the defenders' own top speed v_md.
  for (const DragModel model : {DragModel::Linear, DragModel::Quadratic}) {
    Scenario s = rules_scenario();
    s.params.environment.drag_model = model;
    if (model == DragModel::Quadratic) s.params.environment.drag = 0.2;
    s.strategy.path_input = 0.6;
    const Derived d = rules_derived(s);
    const GatheringRules g = gathering_rules(s, d);
    PathProfile profile;
    profile.input = s.strategy.path_input * s.params.defenders.max_accel;
    profile.drag = s.params.environment.drag;
    profile.drag_model = model;
    const PathReference route({{0, 0}, {3000, 0}}, profile, 0.0);
    double top = 0.0;
    for (double t = 0.0; t < route.duration(); t += 0.05) top = std::max(top, route.at(t).velocity.norm());
    EXPECT_NEAR(g.defender_speed, top, 1e-3 * top) << static_cast<int>(model);
    EXPECT_LT(g.defender_speed, d.v_md);
  }
}

TEST(GatheringRules, SlotsKeepTheRoutesClearanceBeyondTheStringMargin) {
  // A slot is where a route ends: it keeps the string margin plus the routes' clearance
  // (path_clearance), so that a defender in it is as clear as along its route. The string
  // margin does not depend on the clearance.
  Scenario s = rules_scenario();
  s.strategy.path_clearance = 10.0;
  const GatheringRules ten = gathering_rules(s, rules_derived(s));
  s.strategy.path_clearance = 25.0;
  const GatheringRules twenty_five = gathering_rules(s, rules_derived(s));
  EXPECT_NEAR(ten.slot_margin - ten.string_margin, 10.0, 1e-12);
  EXPECT_NEAR(twenty_five.slot_margin - twenty_five.string_margin, 25.0, 1e-12);
  EXPECT_DOUBLE_EQ(ten.string_margin, twenty_five.string_margin);
  // The string margin: at least the defenders' obstacle R_hat beyond the rectangle.
  EXPECT_GE(ten.string_margin, s.params.defenders.obstacle.potential.R_hat);
}
