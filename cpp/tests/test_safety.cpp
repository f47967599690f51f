#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stringnet/integrator.hpp"
#include "stringnet/safety.hpp"
#include "stringnet/superellipse.hpp"

using namespace stringnet;

namespace {

bool holds(const Vec2& u, double u_max, const std::vector<Barrier>& bs, double tol = 1e-7) {
  if (u.norm() > u_max + tol) return false;
  for (const Barrier& b : bs)
    if (b.normal.dot(u) < b.bound - tol) return false;
  return true;
}

Barrier half_plane(double angle, double bound, HazardKind kind = HazardKind::Obstacle, int index = 0) {
  Barrier b;
  b.normal = Vec2(std::cos(angle), std::sin(angle));
  b.bound = bound;
  b.kind = kind;
  b.index = index;
  return b;
}

}  // namespace

TEST(SafeInput, IsTheNearestAdmissibleInputAgainstADenseSearch) {
  // Random desired inputs and 1-4 random half-planes inside |u| <= 10: the closed-form
  // projection is admissible and no point of a fine polar grid that is admissible is
  // nearer; where the grid finds none and the projection does, the set is a sliver.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), unit(0.0, 1.0);
  const double u_max = 10.0;
  int compared = 0, empty = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Barrier> bs;
    const int m = 1 + trial % 4;
    for (int k = 0; k < m; ++k) bs.push_back(half_plane(angle(rng), -8.0 + 14.0 * unit(rng)));
    const Vec2 desired = 14.0 * unit(rng) * Vec2(std::cos(angle(rng)), std::sin(angle(rng)));
    double grid_best = INFINITY;
    for (int i = 0; i <= 400; ++i)
      for (int j = 0; j < 720; ++j) {
        const Vec2 u = (u_max * i / 400.0) * Vec2(std::cos(j * M_PI / 360.0), std::sin(j * M_PI / 360.0));
        if (holds(u, u_max, bs, 0.0)) grid_best = std::min(grid_best, (u - desired).norm());
      }
    const FilteredInput f = safe_input(desired, u_max, bs);
    if (std::isinf(grid_best) && !f.feasible) {
      ++empty;
      continue;
    }
    ASSERT_TRUE(f.feasible) << "trial " << trial << ": the grid found an admissible input";
    ASSERT_TRUE(holds(f.u, u_max, bs)) << "trial " << trial;
    // The grid's spacing is at most 10 * pi / 360 = 0.087: the exact answer is no farther.
    EXPECT_LE((f.u - desired).norm(), grid_best + 1e-9) << "trial " << trial;
    EXPECT_EQ(f.changed, (f.u - desired).norm() > 1e-9);
    ++compared;
  }
  EXPECT_GT(compared, 300);
  EXPECT_GT(empty, 5);  // some draws conflict: the relaxation is exercised below
}

TEST(SafeInput, RelaxesClearancesBeforeTheAttackersBeforeTheDefendersBeforeTheObstacles) {
  const double u_max = 18.4;
  // An obstacle asks u_x >= 10, an attacker u_x <= -10: the obstacle holds, the attacker's
  // violation is least (u_x = 10), and the step names the attacker.
  const FilteredInput a = safe_input(Vec2(0, 3), u_max,
                                     {half_plane(0.0, 10.0), half_plane(M_PI, 10.0, HazardKind::Attacker, 4)});
  EXPECT_FALSE(a.feasible);
  EXPECT_NEAR(a.u.x(), 10.0, 1e-6);
  EXPECT_NEAR(a.u.y(), 3.0, 1e-6);  // and otherwise as near the law's input as it can be
  EXPECT_EQ(a.given_up, "attacker 4");
  // A defender against an obstacle: the defender gives way.
  const FilteredInput d = safe_input(Vec2(0, 0), u_max,
                                     {half_plane(M_PI, 12.0, HazardKind::Defender, 2), half_plane(0.0, 12.0, HazardKind::Obstacle, 1)});
  EXPECT_FALSE(d.feasible);
  EXPECT_GE(d.u.x(), 12.0 - 1e-6);
  EXPECT_EQ(d.given_up, "defender 2");
  // Two obstacles that cannot both hold: the largest violation is least, shared equally.
  const FilteredInput o = safe_input(Vec2(5, 0), u_max, {half_plane(0.0, 12.0, HazardKind::Obstacle, 0),
                                                         half_plane(M_PI, 12.0, HazardKind::Obstacle, 3)});
  EXPECT_FALSE(o.feasible);
  EXPECT_NEAR(o.u.x(), 0.0, 1e-4);  // within the back-off of the least shift
  EXPECT_EQ(o.given_up, "obstacle 0, obstacle 3");
  // Another team's attacker kept at its clearance (soft) against this team's own attacker
  // at contact: the clearance gives way, contact holds (multi_swarm's two attacker-
  // defender collisions: a defender squeezed between another team's attacker and its own).
  Barrier clearance = half_plane(0.0, 10.0, HazardKind::Attacker, 2);
  clearance.soft = true;
  const FilteredInput s = safe_input(Vec2(0, 0), u_max, {clearance, half_plane(M_PI, 10.0, HazardKind::Attacker, 3)});
  EXPECT_FALSE(s.feasible);
  EXPECT_LE(s.u.x(), -10.0 + 1e-6);
  EXPECT_EQ(s.given_up, "attacker 2");
  // ... and before a defender's barrier too.
  Barrier string = half_plane(0.0, 12.0, HazardKind::String, 5);
  string.soft = true;
  const FilteredInput t = safe_input(Vec2(0, 0), u_max, {string, half_plane(M_PI, 12.0, HazardKind::Defender, 1)});
  EXPECT_LE(t.u.x(), -12.0 + 1e-6);
  EXPECT_EQ(t.given_up, "the string at defender 5");
  // Feasible: untouched.
  const FilteredInput free = safe_input(Vec2(1, 2), u_max, {half_plane(0.0, -5.0)});
  EXPECT_TRUE(free.feasible);
  EXPECT_FALSE(free.changed);
  EXPECT_EQ(free.u, Vec2(1, 2));
}

TEST(ClosingBarrier, TheLeastDecelerationMeetsItsTargetAfterTheStepExactly) {
  // Random gaps, closing speeds, decelerations, steps and targets: held over the step,
  // the deceleration returned leaves h exactly at the target (both branches: the step
  // ending still closing, and ending at rest or opening).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto h_after = [](double d, double s, double b, double dt, double A) {
    const double s1 = s - A * dt, d1 = d - s * dt + 0.5 * A * dt * dt;
    return d1 - (s1 > 0.0 ? s1 * s1 / (2.0 * b) : 0.0);
  };
  for (int trial = 0; trial < 2000; ++trial) {
    const double d = -2.0 + 60.0 * unit(rng), s = -10.0 + 30.0 * unit(rng), b = 1.0 + 25.0 * unit(rng);
    const double dt = 0.001 + 0.2 * unit(rng);
    const double h0 = d - (s > 0 ? s * s / (2 * b) : 0.0), target = h0 * (0.5 + unit(rng));
    const double A = least_deceleration(d, s, b, dt, target);
    EXPECT_NEAR(h_after(d, s, b, dt, A), target, 1e-7 * (1.0 + std::abs(target)) + 1e-9 * std::abs(A)) << trial;
    EXPECT_LT(h_after(d, s, b, dt, A - 1e-3 * (1.0 + std::abs(A))), target) << trial;  // and no less would do
  }
  // Braking at b keeps h as it is: from h0 = 0 the least deceleration is b.
  EXPECT_NEAR(least_deceleration(25.0 / 20.0, 5.0, 10.0, 0.01, 0.0), 10.0, 1e-9);
}

TEST(ClosingBarrier, AsksNothingFarAwayOrOfAnOpeningPairAndWinsTheMarginBack) {
  Barrier b;
  const Vec2 n(1, 0);
  EXPECT_FALSE(closing_barrier(500.0, n, 5.0, 10.0, 1.0, 2.0, 0.01, 0.0, 18.4, true, b));  // far
  EXPECT_FALSE(closing_barrier(1.0, n, -3.0, 10.0, 1.0, 2.0, 0.01, 0.0, 18.4, true, b));   // opening
  // On the braking curve (h = 0): brake at b, plus what the drag adds to the input needed.
  ASSERT_TRUE(closing_barrier(25.0 / 20.0, n, 5.0, 10.0, 1.0, 2.0, 0.01, -3.0, 18.4, true, b));
  EXPECT_NEAR(b.bound, 10.0 - 3.0, 1e-9);
  EXPECT_EQ(b.normal, n);
  // Inside the margin and at rest: a restoring barrier pushes out, an attacker's does not
  // (it only keeps the pair from closing in).
  ASSERT_TRUE(closing_barrier(-0.5, n, 0.0, 10.0, 1.0, 2.0, 0.01, 0.0, 18.4, true, b));
  EXPECT_GT(b.bound, 0.0);
  ASSERT_TRUE(closing_barrier(-0.5, n, 0.0, 10.0, 1.0, 2.0, 0.01, 0.0, 18.4, false, b));
  EXPECT_NEAR(b.bound, 0.0, 1e-9);
  EXPECT_FALSE(closing_barrier(-0.5, n, -1.0, 10.0, 1.0, 2.0, 0.01, 0.0, 18.4, false, b));
}

namespace {

// A defender flown by `law` toward a hazard, its input through the filter, RK4 at
// dt = 0.01 with the drag: the least gap to the hazard's safety distance over `seconds`.
struct Flight {
  EnvironmentParams env;
  SafetyParams safety;
  double u_md = 18.4;
};

}  // namespace

class DriveAtAnObstacle : public ::testing::TestWithParam<DragModel> {};

TEST_P(DriveAtAnObstacle, TheFilterKeepsADefenderOutAtEveryAngleAndSpeed) {
  // A 100 m x 40 m rectangle, the defenders' contour (clearance 1 m) and R_hat 5 m. The
  // law asks u_md straight at the rectangle's centre the whole time, from 80 m off the
  // contour at every approach angle (every 5 degrees) and a random speed up to the top
  // speed, aimed at the centre or a random point of the rectangle: the defender never
  // comes within R_hat of the contour, nor inside it. Without the filter it does.
  Flight f;
  f.env = GetParam() == DragModel::Linear ? EnvironmentParams{1.5, DragModel::Linear}
                                          : EnvironmentParams{0.2, DragModel::Quadratic};
  const double v_top = f.env.top_speed(f.u_md), R_hat = 5.0, dt = 0.01;
  const Superellipse contour = Superellipse::around(Rectangle{Vec2(0, 0), 100.0, 40.0}, 1.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double least_filtered = INFINITY, least_unfiltered = INFINITY;
  for (int deg = 0; deg < 360; deg += 5) {
    const Vec2 dir(std::cos(deg * M_PI / 180.0), std::sin(deg * M_PI / 180.0));
    // Start 80 m beyond the contour along dir.
    double t_lo = 0.0, t_hi = 1000.0;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (t_lo + t_hi);
      (contour.distance(mid * dir) < contour.level ? t_lo : t_hi) = mid;
    }
    const Vec2 start = (t_hi + 80.0) * dir;
    const Vec2 aim = unit(rng) < 0.5 ? Vec2::Zero() : Vec2(100.0 * (unit(rng) - 0.5), 40.0 * (unit(rng) - 0.5));
    const double speed = v_top * unit(rng);
    for (bool filter : {true, false}) {
      Eigen::Matrix<double, 1, 2> r = start.transpose(), v = (speed * (aim - start).normalized()).transpose(), u;
      for (int step = 0; step < 3000; ++step) {
        const Vec2 rr = r.transpose(), vv = v.transpose();
        const ContourPoint q = contour.project(rr);
        const double gap = q.inside ? -INFINITY : (rr - q.point).norm() - R_hat;
        (filter ? least_filtered : least_unfiltered) = std::min(filter ? least_filtered : least_unfiltered, gap);
        if (gap < -R_hat) break;  // well inside: the unfiltered flight has crashed
        Vec2 law = f.u_md * (aim - rr).normalized();
        if (filter) {
          HazardBarriers hazards(f.safety, f.env, f.u_md, 0.01, {rr, vv});
          hazards.obstacle(q, R_hat, 0);
          const FilteredInput out = safe_input(law, f.u_md, hazards.barriers());
          ASSERT_TRUE(out.feasible) << deg << " deg, step " << step;
          law = out.u;
        }
        u = law.transpose();
        integrate(Integrator::RK4, f.env, dt, r, v, u);
      }
    }
  }
  EXPECT_GT(least_filtered, 0.0);
  EXPECT_LT(least_unfiltered, 0.0);
}

INSTANTIATE_TEST_SUITE_P(DragModels, DriveAtAnObstacle, ::testing::Values(DragModel::Linear, DragModel::Quadratic));

TEST(HazardBarriers, TwoDefendersDrivenHeadOnNeverMeet) {
  // Two defenders at top speed straight at each other, each law asking u_md at the other
  // (also offset sideways and at an angle): each filtered alike, they stop apart.
  Flight f;
  f.env = {1.5, DragModel::Linear};
  const double R_hat = 5.0, v_top = f.env.top_speed(f.u_md), dt = 0.01;
  for (double offset : {0.0, 3.0, 20.0})
    for (double speed_share : {1.0, 0.5, 0.0}) {
      Points r(2, 2), v(2, 2), u(2, 2);
      r << -100.0, 0.0, 100.0, offset;
      v << speed_share * v_top, 0.0, -speed_share * v_top, 0.0;
      double least = INFINITY;
      for (int step = 0; step < 3000; ++step) {
        least = std::min(least, (r.row(0) - r.row(1)).norm() - R_hat);
        for (int j = 0; j < 2; ++j) {
          const int k = 1 - j;
          const MovingPoint self{r.row(j).transpose(), v.row(j).transpose()}, other{r.row(k).transpose(), v.row(k).transpose()};
          HazardBarriers hazards(f.safety, f.env, f.u_md, 0.01, self);
          hazards.defender(other, R_hat, k);
          const FilteredInput out =
              safe_input(f.u_md * (other.position - self.position).normalized(), f.u_md, hazards.barriers());
          ASSERT_TRUE(out.feasible);
          u.row(j) = out.u.transpose();
        }
        integrate(Integrator::RK4, f.env, dt, r, v, u);
      }
      EXPECT_GT(least, 0.0) << "offset " << offset << ", speed share " << speed_share;
    }
}

namespace {

// A defender whose law asks u_md at an attacker that flies `attacker_law`; the least gap
// to R_hat = 8.4 m over 20 s, filtered or not.
template <class Law>
double defender_at_an_attacker(const Flight& f, const Vec2& defender_r, const Vec2& defender_v, const Vec2& attacker_v,
                               bool filter, Law attacker_law) {
  const double R_hat = 8.4, dt = 0.01;
  Points r(2, 2), v(2, 2), u(2, 2);  // row 0 the defender, row 1 the attacker
  r.row(0) = defender_r.transpose();
  r.row(1).setZero();
  v.row(0) = defender_v.transpose();
  v.row(1) = attacker_v.transpose();
  double least = INFINITY;
  for (int step = 0; step < 2000; ++step) {
    const Vec2 d = r.row(0).transpose(), a = r.row(1).transpose(), va = v.row(1).transpose();
    least = std::min(least, (d - a).norm() - R_hat);
    Vec2 law = f.u_md * (a - d).normalized();
    if (filter) {
      HazardBarriers hazards(f.safety, f.env, f.u_md, 0.01, {d, v.row(0).transpose()});
      hazards.attacker({a, va}, R_hat, 0);
      law = safe_input(law, f.u_md, hazards.barriers()).u;
    }
    u.row(0) = law.transpose();
    u.row(1) = attacker_law(step * dt, va).transpose();
    integrate(Integrator::RK4, f.env, dt, r, v, u);
  }
  return least;
}

}  // namespace

TEST(HazardBarriers, ADefenderNeverClosesOnAnAttackerThatHoldsItsCourse) {
  // Attackers that hover, cruise at the defender at 5 m/s, or cruise away at 5 m/s with
  // the defender chasing at 10 m/s (its law aimed at the attacker with u_md, from every
  // side): the defender keeps R_hat; unfiltered it does not.
  Flight f;
  f.env = {1.5, DragModel::Linear};
  for (int deg = 0; deg < 360; deg += 30) {
    const Vec2 dir(std::cos(deg * M_PI / 180.0), std::sin(deg * M_PI / 180.0));
    auto hover = [&](double, const Vec2&) { return Vec2(Vec2::Zero()); };  // from rest: it stays
    auto cruise = [&](double, const Vec2& v) { return f.env.accel(v); };    // its input holds its velocity
    for (bool filter : {true, false}) {
      const double hovering = defender_at_an_attacker(f, 60.0 * dir, -8.0 * dir, Vec2::Zero(), filter, hover);
      const double oncoming = defender_at_an_attacker(f, 80.0 * dir, -6.0 * dir, 5.0 * dir, filter, cruise);
      const double chased = defender_at_an_attacker(f, 40.0 * dir, -10.0 * dir, -5.0 * dir, filter, cruise);
      if (filter) {
        EXPECT_GT(hovering, 0.0) << deg << " deg";
        EXPECT_GT(oncoming, 0.0) << deg << " deg";
        EXPECT_GT(chased, 0.0) << deg << " deg";
      } else {
        EXPECT_LT(std::max({hovering, oncoming, chased}), 0.0) << deg << " deg";
      }
    }
  }
}

TEST(HazardBarriers, ADefenderMayPressSlowlyOnAnAttackerThatMovesWithIt) {
  // Both moving at 3 m/s a few centimetres beyond R_hat and the herding margin (a net's
  // corner pushing a herded attacker): the pair does not close, and the defender may
  // close in a little more (so that the attacker's potential moves it off) but not fast.
  Flight f;
  f.env = {1.5, DragModel::Linear};
  const Vec2 v(0, 3);
  HazardBarriers pushing(f.safety, f.env, f.u_md, 0.01, {Vec2(0, -(8.45 + f.safety.herding_margin)), v});
  pushing.attacker({Vec2::Zero(), v}, 8.4, 3, /*herding=*/true);
  ASSERT_EQ(pushing.barriers().size(), 1u);
  const Barrier& b = pushing.barriers()[0];
  EXPECT_EQ(b.name(), "attacker 3");
  // n points from the attacker to the defender: (0, -1). The bound is on n . u: a closing
  // acceleration above the drag's compensation is allowed, but bounded.
  EXPECT_NEAR(b.normal.y(), -1.0, 1e-12);
  const double drag_along = b.normal.dot(f.env.accel(v));  // -4.5: the input that only holds the speed
  EXPECT_LT(b.bound, drag_along);                          // some closing allowed
  EXPECT_GT(b.bound, drag_along - f.u_md);                 // not all of u_md
  // Outside herding the attacker may also brake where it is: the defender, closing at
  // 3 m/s inside the attacker's margin, has to brake (more than its drag does).
  HazardBarriers closing_in(f.safety, f.env, f.u_md, 0.01, {Vec2(0, -8.45), v});
  closing_in.attacker({Vec2::Zero(), v}, 8.4, 3);
  ASSERT_EQ(closing_in.barriers().size(), 1u);
  EXPECT_GT(closing_in.barriers()[0].bound, drag_along);
  // Opening at 1 m/s, half a metre out: nothing asked.
  HazardBarriers opening(f.safety, f.env, f.u_md, 0.01, {Vec2(0, -8.9), Vec2(0, -1)});
  opening.attacker({Vec2::Zero(), Vec2::Zero()}, 8.4, 3);
  EXPECT_TRUE(opening.barriers().empty());
}

namespace {

// A herding net's corner pressing on an attacker just ahead of it (both at `speed`, the
// defender's law asking u_md at it, the barrier with `margin` and, if `measured`, the
// attacker's acceleration over the last step): the least gap to R_hat over 3 s while the
// attacker, from t = 1 s, slows at `decel` beyond what holds its speed (pulses: at its
// hardest, u_ma against its velocity, one step in 50).
double corner_behind_a_slowing_attacker(Flight f, double speed, double margin, bool measured, double decel,
                                        bool pulses) {
  const double R_hat = 8.4, dt = 0.01, u_ma = 9.0;
  f.safety.herding_margin = margin;
  Points r(2, 2), v(2, 2), u(2, 2);  // row 0 the defender, row 1 the attacker
  r << 0.0, -(R_hat + margin + 0.02), 0.0, 0.0;
  v << 0.0, speed, 0.0, speed;
  Vec2 last_va = v.row(1).transpose();
  double least = INFINITY;
  for (int step = 0; step < 300; ++step) {
    const Vec2 d = r.row(0).transpose(), a = r.row(1).transpose(), va = v.row(1).transpose();
    least = std::min(least, (d - a).norm() - R_hat);
    HazardBarriers hazards(f.safety, f.env, f.u_md, dt, {d, v.row(0).transpose()});
    hazards.attacker({a, va}, R_hat, 0, /*herding=*/true, measured ? Vec2((va - last_va) / dt) : Vec2::Zero());
    last_va = va;
    u.row(0) = safe_input(f.u_md * (a - d).normalized(), f.u_md, hazards.barriers()).u.transpose();
    Vec2 ua = f.env.accel(va);
    if (va.norm() > 0.0 && step >= 100) {
      if (!pulses) ua -= decel * va.normalized();
      else if (step % 50 == 49) ua = -u_ma * va.normalized();
    }
    u.row(1) = ua.transpose();
    integrate(Integrator::RK4, f.env, dt, r, v, u);
  }
  return least;
}

}  // namespace

TEST(HazardBarriers, AHerdingCornerMeetsAnAttackerSlowingAheadBeyondRHat) {
  // Held to its course (its velocity kept), an attacker that slows ahead of a corner is
  // seen a step late each time and the corner creeps within R_hat; kept to its measured
  // acceleration, with herding_margin, it stays out: slowing gently (an attacker
  // pressed in a herded net), hard (2 m/s^2 beyond its drag), or braking at its hardest
  // for a step now and then. (Braking at its hardest step after step it could still be
  // met within R_hat: the corner holds the attacker's course, as herding asks.)
  Flight f;
  f.env = {1.5, DragModel::Linear};
  const double margin = SafetyParams{}.herding_margin;
  for (double speed : {2.0, 4.0, 6.0}) {
    for (double decel : {0.35, 2.0}) {
      EXPECT_GE(corner_behind_a_slowing_attacker(f, speed, margin, true, decel, false), 0.0) << speed << ", " << decel;
      EXPECT_LT(corner_behind_a_slowing_attacker(f, speed, 0.0, false, decel, false), 0.0) << speed << ", " << decel;
    }
    EXPECT_GE(corner_behind_a_slowing_attacker(f, speed, margin, true, 0.0, true), 0.0) << speed << " m/s, pulses";
    EXPECT_LT(corner_behind_a_slowing_attacker(f, speed, 0.0, false, 0.0, true), 0.0) << speed << " m/s, pulses";
  }
}

TEST(HazardBarriers, ADefenderDoesNotSweepAnAttackerOntoAnObstacle) {
  // An attacker g beyond its safety distance from a wall (outward normal +x), a defender
  // beside it whose law drives it at the wall with all of u_md, from any angle and any
  // start speed up to its top speed, under linear and quadratic drag: once filtered, its
  // speed toward the wall comes down to push_rate g (h = push_rate g + n . v won back at
  // the barrier's rate where it starts negative) and stays there; the attacker is held
  // where it is.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (DragModel model : {DragModel::Linear, DragModel::Quadratic}) {
    Flight f;
    f.env = {model == DragModel::Linear ? 1.5 : 0.2, model};
    const double top = f.env.top_speed(f.u_md), dt = 0.01;
    const Vec2 n(1.0, 0.0);
    for (int trial = 0; trial < 60; ++trial) {
      const double g = 1.0 + 30.0 * unit(rng);  // [m]
      const double heading = M_PI / 2 + M_PI * unit(rng);  // any direction with a part toward the wall
      Vec2 v = top * unit(rng) * Vec2(std::cos(heading), std::sin(heading));
      Vec2 r(20.0, 0.0);
      const Vec2 drive = -f.u_md * n;
      const MovingPoint attacker{Vec2(g, 0.0), Vec2::Zero()};
      double worst_late = -INFINITY;
      for (int k = 0; k < 600; ++k) {
        HazardBarriers hazards(f.safety, f.env, f.u_md, dt, {r, v});
        hazards.pinned_attacker(attacker, n, g, 0);
        const FilteredInput out = safe_input(drive, f.u_md, hazards.barriers());
        ASSERT_TRUE(out.feasible) << "trial " << trial;
        integrate(Integrator::RK4, f.env, dt, r, v, out.u);
        // h < 0 at the start (already too fast) is won back as exp(-alpha t): from any
        // speed up to the top one, 9 / alpha on.
        if (k * dt > 9.0 / f.safety.rate) worst_late = std::max(worst_late, -n.dot(v) - f.safety.push_rate * g);
      }
      EXPECT_LE(worst_late, 1e-3 + 1e-3 * top) << "trial " << trial << ": toward the wall at " << -n.dot(v) << " m/s";
      // Not stopped either: it still closes at about push_rate g.
      EXPECT_GT(-n.dot(v), 0.5 * f.safety.push_rate * g) << "trial " << trial;
    }
  }
  // push_rate = 0 switches it off: no barrier.
  Flight f;
  f.env = {1.5, DragModel::Linear};
  f.safety.push_rate = 0.0;
  HazardBarriers none(f.safety, f.env, f.u_md, 0.01, {Vec2(20, 0), Vec2(-10, 0)});
  none.pinned_attacker({Vec2(5, 0), Vec2::Zero()}, Vec2(1, 0), 5.0, 0);
  EXPECT_TRUE(none.barriers().empty());
}

TEST(HazardBarriers, AStringKeepsItsClearanceFromAnotherNetsDefenderFlyingAtIt) {
  // Defender D's string to a mate held at rest 40 m away; another net's defender F flies
  // straight at the near half of that string (holding its course, 0-6 m/s) while D's law
  // asks u_md toward F, which would swing the string into it. Filtered, the string's
  // point nearest F (1 - t of D's input moves it) and D itself stay `clearance` from F
  // throughout; unfiltered the string passes through F.
  Flight f;
  f.env = {1.5, DragModel::Linear};
  const double clearance = 9.9, dt = 0.01;
  const Vec2 mate(40.0, 0.0);
  auto nearest = [&](const Vec2& d, const Vec2& p) {
    const Vec2 ab = mate - d;
    return std::clamp((p - d).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  };
  for (double x : {4.0, 10.0, 16.0})
    for (double speed : {0.0, 3.0, 6.0})
      for (bool filter : {true, false}) {
        Eigen::Matrix<double, 1, 2> r(0.0, 0.0), v(0.0, 0.0), u;
        Vec2 end(x, 30.0);
        const Vec2 end_v(0.0, -speed);
        double least = INFINITY;
        for (int step = 0; step < 1500; ++step) {
          const Vec2 d = r.transpose(), vd = v.transpose();
          const double t = nearest(d, end);
          const Vec2 p = d + t * (mate - d), vp = (1.0 - t) * vd;  // the mate at rest
          least = std::min(least, (end - p).norm() - clearance);
          Vec2 law = f.u_md * (end - d).normalized();
          if (filter) {
            HazardBarriers hazards(f.safety, f.env, f.u_md, dt, {d, vd});
            hazards.string_point({d, vd}, 1.0, {end, end_v}, clearance, 7);
            if (t > 0.0 && t <= 0.5) hazards.string_point({p, vp}, 1.0 - t, {end, end_v}, clearance, 7);
            for (const Barrier& b : hazards.barriers()) EXPECT_EQ(b.name(), "the string at defender 7");
            const FilteredInput out = safe_input(law, f.u_md, hazards.barriers());
            ASSERT_TRUE(out.feasible) << "x " << x << ", speed " << speed << ", step " << step;
            law = out.u;
          }
          u = law.transpose();
          integrate(Integrator::RK4, f.env, dt, r, v, u);
          end += dt * end_v;
        }
        if (filter)
          EXPECT_GT(least, -1e-6) << "x " << x << ", speed " << speed;
        else
          EXPECT_LT(least, -clearance + 1.0) << "x " << x << ", speed " << speed;  // through it
      }
}
