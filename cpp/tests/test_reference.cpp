#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "eigen_testing.hpp"
#include "stringnet/path.hpp"
#include "stringnet/reference.hpp"

using namespace stringnet;

namespace {

// The input a follower needs for the reference at time t (drag compensated, as the
// tracker does): ||C_d v + a||, with a the reference's acceleration (tangential and
// centripetal), since the reference's velocity is along its tangent.
double input_needed(const PathReference::Sample& s, double drag) { return (drag * s.velocity + s.acceleration).norm(); }

double rect_distance(const Rectangle& r, const Vec2& p) {
  const double dx = std::max(std::abs(p.x() - r.center.x()) - r.width / 2, 0.0);
  const double dy = std::max(std::abs(p.y() - r.center.y()) - r.height / 2, 0.0);
  return std::hypot(dx, dy);
}

}  // namespace

TEST(PathReference, AStraightPathStartsAndEndsAtRestWithinItsInput) {
  PathProfile profile;
  profile.input = 0.8 * 18.4;
  profile.drag = 1.5;
  const PathReference ref({{0, 0}, {300, 0}}, profile, 10.0);
  EXPECT_NEAR(ref.length(), 300.0, 1e-9);
  EXPECT_EIGEN_NEAR(ref.at(5.0).position, Vec2(0, 0), 1e-12);  // waiting before its start
  EXPECT_EIGEN_NEAR(ref.at(5.0).velocity, Vec2(0, 0), 1e-12);
  const double end = 10.0 + ref.duration();
  EXPECT_EIGEN_NEAR(ref.at(end + 1.0).position, Vec2(300, 0), 1e-12);
  EXPECT_EIGEN_NEAR(ref.at(end + 1.0).velocity, Vec2(0, 0), 1e-12);
  // Never faster than u / C_d, never more input than `input` (the grid's discretisation
  // allows a little), and the duration no shorter than at top speed throughout.
  double top = 0.0, most = 0.0;
  for (double t = 10.0; t < end; t += 0.01) {
    const PathReference::Sample s = ref.at(t);
    top = std::max(top, s.velocity.norm());
    most = std::max(most, input_needed(s, profile.drag));
  }
  EXPECT_LE(top, profile.input / profile.drag + 1e-9);
  EXPECT_GT(top, 0.95 * profile.input / profile.drag);  // it does get up to speed on 300 m
  EXPECT_LE(most, profile.input * 1.02);
  EXPECT_GT(ref.duration(), 300.0 / (profile.input / profile.drag));
}

TEST(PathReference, PositionAndVelocityAreContinuousAndConsistentRoundCorners) {
  PathProfile profile;
  profile.input = 14.7;
  profile.drag = 1.5;
  const PathReference ref({{0, 0}, {100, 0}, {100, 80}, {20, 120}}, profile, 0.0, 4.0);
  const double dt = 1e-3;
  double most = 0.0;
  int jumps = 0;
  for (double t = 0.01; t < ref.duration() - dt; t += 0.05) {
    const PathReference::Sample a = ref.at(t - dt), b = ref.at(t), c = ref.at(t + dt);
    // The velocity is the derivative of the position, the acceleration that of the velocity
    // (but where a line meets an arc: the curvature, and so the acceleration, jumps there).
    EXPECT_EIGEN_NEAR((c.position - a.position) / (2 * dt), b.velocity, 2e-2);
    jumps += ((c.velocity - a.velocity) / (2 * dt) - b.acceleration).norm() > 0.2;
    most = std::max(most, input_needed(b, profile.drag));
  }
  EXPECT_LE(jumps, 8);  // two corners: four line-arc junctions, each at most two samples
  EXPECT_LE(most, profile.input * 1.02);
}

// Sharp turns and corners close together: every corner arc, however short, limits the
// speed (a grid node at every piece's ends), so the input stays within its bound.
TEST(PathReference, SharpAndCloseCornersStayWithinTheInput) {
  PathProfile profile;
  profile.input = 0.8 * 18.4;
  profile.drag = 1.5;
  const std::vector<std::vector<Vec2>> paths{
      {{0, 0}, {200, 0}, {200 - 200 * std::cos(0.5236), 200 * std::sin(0.5236)}},  // a 150 degree turn
      {{0, 0}, {200, 0}, {0, 7}},                                                   // about 178 degrees
      {{0, 0}, {200, 0}, {200.6, 0.6}, {400, 200}},                                 // two 45 degree corners 0.8 m apart
      {{0, 0}, {200, 0}, {200, 0.3}, {0, 0.3}},                                     // a U-turn on a 0.3 m segment
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-60.0, 60.0);
  std::vector<std::vector<Vec2>> all = paths;
  for (int k = 0; k < 300; ++k) all.push_back({{0, 0}, {u(rng), u(rng)}, {u(rng), u(rng)}, {u(rng), u(rng)}, {u(rng), u(rng)}});
  for (std::size_t n = 0; n < all.size(); ++n) {
    const PathReference ref(all[n], profile, 0.0);
    double most = 0.0;
    for (double t = 0.0; t < ref.duration(); t += 0.002) most = std::max(most, input_needed(ref.at(t), profile.drag));
    ASSERT_LE(most, profile.input * 1.05) << "path " << n;
  }
}

// Shortest paths around random fields of rectangles, rounded: a fine sampling of every
// rounded path stays outside each rectangle grown by the planning margin less the corner
// cut the arcs are allowed (and so outside the rectangle by at least that).
TEST(PathReference, RoundedShortestPathsNeverEnterTheGrownObstacles) {
  std::mt19937_64 rng(2019);
  std::uniform_real_distribution<double> pos(-400.0, 400.0), side(20.0, 250.0);
  PathProfile profile;
  profile.input = 14.7;
  profile.drag = 1.5;
  profile.fillet_radius = 20.0;
  profile.corner_cut = 5.0;
  const double margin = 25.0;
  int checked = 0;
  for (int field = 0; field < 200; ++field) {
    std::vector<Rectangle> rects;
    for (int k = 0; k < 6; ++k) rects.push_back({{pos(rng), pos(rng)}, side(rng), side(rng)});
    const Vec2 a(-600, pos(rng)), b(600, pos(rng));
    const std::vector<Vec2> path = shortest_path(a, b, rects, margin);
    const PathReference ref(path, profile, 0.0);
    for (const Vec2& p : ref.sampled(0.25))
      for (const Rectangle& r : rects) {
        // A rectangle that held an end is ignored by the planner.
        if (rect_distance(r, a) < margin || rect_distance(r, b) < margin) continue;
        ASSERT_GE(rect_distance(r, p), margin - profile.corner_cut - 1e-6) << "field " << field;
        ++checked;
      }
  }
  EXPECT_GT(checked, 100000);
}

TEST(PathReference, WithTheQuadraticDragTheProfileKeepsItsInputAndTopSpeed) {
  // The same checks as for the linear drag, with F(v) = C_d |v| v: never faster than
  // sqrt(u / C_d), never more input than `input` round the corners, and it does get up to speed.
  PathProfile profile;
  profile.input = 0.8 * 22.14;
  profile.drag = 0.2;
  profile.drag_model = DragModel::Quadratic;
  const PathReference ref({{0, 0}, {400, 0}, {400, 300}, {100, 380}}, profile, 0.0);
  const EnvironmentParams env = profile.environment();
  double top = 0.0, most = 0.0;
  for (double t = 0.0; t < ref.duration(); t += 0.01) {
    const PathReference::Sample s = ref.at(t);
    top = std::max(top, s.velocity.norm());
    most = std::max(most, (env.accel(s.velocity) + s.acceleration).norm());
  }
  EXPECT_LE(top, std::sqrt(profile.input / profile.drag) + 1e-9);
  EXPECT_GT(top, 0.95 * std::sqrt(profile.input / profile.drag));
  EXPECT_LE(most, profile.input * 1.02);
}

namespace {

double length_of(const std::vector<Vec2>& samples) {
  double L = 0.0;
  for (std::size_t k = 1; k < samples.size(); ++k) L += (samples[k] - samples[k - 1]).norm();
  return L;
}

double nearest_to(const std::vector<Vec2>& samples, const Vec2& p) {
  double best = INFINITY;
  for (const Vec2& q : samples) best = std::min(best, (q - p).norm());
  return best;
}

}  // namespace

TEST(PathReference, ACornerArcComesNoNearerItsCornerThanTheCornerCutAllows) {
  // A right-angle corner at (100, 0), long segments: the arc of radius R passes its corner
  // at R (1 / cos 45 - 1) = 0.414 R. With a 2 m corner cut R = 4.83 m (the 20 m fillet
  // would pass it at 8.28 m); with a loose cut the fillet radius rules.
  PathProfile profile;
  profile.fillet_radius = 20.0;
  const std::vector<Vec2> path{{0, 0}, {100, 0}, {100, 100}};
  profile.corner_cut = 2.0;
  const PathReference tight(path, profile, 0.0);
  EXPECT_NEAR(nearest_to(tight.sampled(0.01), {100, 0}), 2.0, 1e-4);
  EXPECT_NEAR(tight.length(), 200.0 - 2 * 2.0 / (std::sqrt(2.0) - 1) + M_PI / 2 * 2.0 / (std::sqrt(2.0) - 1), 1e-9);
  profile.corner_cut = 50.0;
  const PathReference loose(path, profile, 0.0);
  EXPECT_NEAR(nearest_to(loose.sampled(0.01), {100, 0}), 20.0 * (std::sqrt(2.0) - 1), 1e-4);
}

TEST(PathReference, ACornerArcTakesAtMostHalfOfEitherSegment) {
  // Three sides of a 10 m square, a 20 m fillet and no corner-cut limit: each right-angle
  // arc may take half of the middle side, so R = 5 m and the two quarter circles meet in
  // its middle: 5 + 5 pi / 2 + 5 pi / 2 + 5 m, from the first vertex to the last.
  PathProfile profile;
  profile.fillet_radius = 20.0;
  profile.corner_cut = 1e6;
  const PathReference ref({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, profile, 0.0);
  EXPECT_NEAR(ref.length(), 10.0 + 5.0 * M_PI, 1e-9);
  const std::vector<Vec2> samples = ref.sampled(0.01);
  EXPECT_NEAR(length_of(samples), 10.0 + 5.0 * M_PI, 1e-3);
  EXPECT_EIGEN_NEAR(samples.front(), Vec2(0, 0), 1e-12);
  EXPECT_EIGEN_NEAR(samples.back(), Vec2(0, 10), 1e-12);
  EXPECT_LT(nearest_to(samples, {10, 5}), 0.01);  // the arcs meet on the middle side (samples 1 cm apart)
  for (const Vec2& p : samples) {  // within the square: no arc overshoots a segment's end
    EXPECT_GE(p.x(), -1e-9);
    EXPECT_LE(p.x(), 10 + 1e-9);
    EXPECT_GE(p.y(), -1e-9);
    EXPECT_LE(p.y(), 10 + 1e-9);
  }
}

TEST(PathReference, TheProfileStartsAtTheStartSpeedAndEndsAtRest) {
  PathProfile profile;
  profile.input = 0.8 * 18.4;
  profile.drag = 1.5;
  const double top = profile.input / profile.drag;  // 9.81 m/s
  const std::vector<Vec2> path{{0, 0}, {300, 0}};
  for (const double v0 : {0.0, 4.0, 2.0 * top}) {
    const PathReference ref(path, profile, 10.0, v0);
    // Just after the start: the defender's speed (at most the path's limit), along the path.
    EXPECT_NEAR(ref.at(10.0 + 1e-6).velocity.x(), std::min(v0, top), 1e-3) << "v0 " << v0;
    EXPECT_NEAR(ref.at(10.0 + 1e-6).velocity.y(), 0.0, 1e-12);
    // Just before the end: at rest on the last vertex (its velocity continuous there).
    const double end = 10.0 + ref.duration();
    EXPECT_LT(ref.at(end - 1e-4).velocity.norm(), 1e-2) << "v0 " << v0;
    EXPECT_NEAR(ref.at(end - 1e-4).position.x(), 300.0, 1e-3);
  }
  // A delayed copy waits, then starts from rest.
  const PathReference late = PathReference(path, profile, 10.0, 4.0).delayed(5.0);
  EXPECT_NEAR(late.at(15.0 + 1e-6).velocity.norm(), 0.0, 1e-3);
}

TEST(PathReference, APathShorterThanItsGridTakesTheRestToRestTime) {
  // With (next to) no drag the two-cell profile is bang-bang exactly: 2 sqrt(L / u), half
  // speeding up and half braking; with drag a little longer, never the 2 L / 0 of one cell.
  PathProfile profile;
  profile.input = 9.2;
  profile.drag = 1e-12;
  for (double L : {1e-6, 0.1, 0.3, 0.49}) {
    const PathReference ref({{0, 0}, {L, 0}}, profile, 0.0);
    const double bang_bang = 2.0 * std::sqrt(L / profile.input);
    EXPECT_NEAR(ref.duration(), bang_bang, 1e-9 * bang_bang) << "L = " << L;
    EXPECT_EIGEN_NEAR(ref.at(ref.duration()).position, Vec2(L, 0), 1e-12);
    EXPECT_NEAR(ref.at(0.5 * ref.duration()).position.x(), 0.5 * L, 1e-9 * L);  // symmetric
  }
  profile.drag = 1.5;
  const PathReference ref({{0, 0}, {0.1, 0.05}}, profile, 0.0);
  EXPECT_GT(ref.duration(), 2.0 * std::sqrt(std::hypot(0.1, 0.05) / profile.input));
  EXPECT_LT(ref.duration(), 1.0);
}

TEST(PathReference, TheWayLeftIsTheLengthLessTheWayTravelled) {
  // An L-shaped path, 300 m then 200 m, from t0 = 5 s: the way left at each time is the
  // length less the arc length travelled, summed here from the sampled positions.
  PathProfile profile;
  profile.input = 5.0;
  profile.drag = 1.5;
  profile.fillet_radius = 20.0;
  const PathReference ref({{0, 0}, {300, 0}, {300, 200}}, profile, 5.0);
  EXPECT_DOUBLE_EQ(ref.remaining(0.0), ref.length());  // waiting to start
  EXPECT_DOUBLE_EQ(ref.remaining(5.0), ref.length());
  EXPECT_EQ(ref.remaining(5.0 + ref.duration()), 0.0);
  double travelled = 0.0, last_left = ref.length();
  Vec2 last = ref.at(5.0).position;
  const double step = 0.01;
  for (double t = 5.0 + step; t < 5.0 + ref.duration(); t += step) {
    const Vec2 p = ref.at(t).position;
    travelled += (p - last).norm();
    last = p;
    const double left = ref.remaining(t);
    EXPECT_LE(left, last_left + 1e-12);
    last_left = left;
    EXPECT_NEAR(left, ref.length() - travelled, 0.05) << t;
  }
}
