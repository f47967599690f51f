#include "stringnet/superellipse.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stringnet/validate.hpp"

// Projection onto the contour |X|^p + |Y|^p = 1 (X = x/A, Y = y/B, p = 2n, and
// A, B the contour's semi-axes a, b scaled by (1 + level)^(1/p)).
//
// 1. Symmetry: the nearest point lies in the closed quadrant of the query point
//    (reflecting a candidate into that quadrant never increases its distance), so
//    the query point is reflected into the first quadrant and the answer back.
// 2. Parametrisation: the quarter arc is split at its diagonal point
//    X = Y = 2^(-1/p) into two graphs, each parametrised by the coordinate along
//    its side: the upper piece x = A u, y = B (1 - u^p)^(1/p), u in [0, 2^(-1/p)],
//    and the right piece, the same with x and y swapped. On both, 1 - u^p lies in
//    [1/2, 1] and the slope is bounded, for every n >= 1; the angle parametrisation
//    would squeeze each flat side into a sliver of width ~2^(-n) of its range.
// 3. Exterior points: the region inside the contour is convex, so r - q is in the
//    outward normal cone at a contour point q exactly when q is the (unique) nearest
//    point. Inward normal lines of the quarter arc run with both coordinates
//    decreasing, so inside the first quadrant they stay inside the contour. Hence an
//    exterior point in the first quadrant is the foot of exactly one normal of the
//    quarter arc, and its squared distance along the arc is unimodal. The sign of
//    the distance's derivative at the diagonal point picks the piece; on it the
//    derivative g(u) changes sign once, from g(0) = -A x0 <= 0.
// 4. Root of g: a bracketed Newton iteration. The bracket [lo, hi] with
//    g(lo) <= 0 <= g(hi) always holds the root; a Newton step that leaves it, or that
//    does not halve the step before last, is replaced by bisection, so the bracket
//    shrinks geometrically, and near the root Newton steps are taken and converge
//    quadratically (g is smooth there: u^(p-2) with p >= 2).
// 5. Interior points (a collision: r is within the contour) may see several normals.
//    There the derivative's sign is sampled on a grid of kInteriorGrid intervals per
//    piece, every bracketed local minimum and both ends are refined or evaluated,
//    and the nearest candidate wins.

namespace stringnet {
namespace {

constexpr int kInteriorGrid = 16;
constexpr int kMaxIterations = 200;

// The upper piece of the quarter arc |x/A|^p + |y/B|^p = 1 and the squared
// distance to (x0, y0), as functions of u = x/A.
struct ArcPiece {
  double A, B, p, x0, y0;

  double w(double u) const { return 1.0 - std::pow(u, p); }
  double y(double u) const { return B * std::pow(w(u), 1.0 / p); }
  // dy/du = -B u^(p-1) w^(1/p - 1)
  double dy(double u) const { return -B * std::pow(u, p - 1.0) * std::pow(w(u), 1.0 / p - 1.0); }
  double dist2(double u) const {
    const double ex = A * u - x0, ey = y(u) - y0;
    return ex * ex + ey * ey;
  }
  // g = (1/2) d dist2 / du.
  double g(double u) const { return A * (A * u - x0) + dy(u) * (y(u) - y0); }
  // g and dg/du = A^2 + y'^2 + y'' (y - y0), with y'' = -B (p-1) u^(p-2) w^(1/p - 2), at
  // once from two powers: u^(p-2) and w^(1/p - 2) give every other one.
  std::pair<double, double> g_and_dg(double u) const {
    const double u_p2 = std::pow(u, p - 2.0), u_p1 = u_p2 * u;
    const double wu = 1.0 - u_p1 * u;
    const double w_2 = std::pow(wu, 1.0 / p - 2.0), w_1 = w_2 * wu;
    const double yu = B * w_1 * wu, yp = -B * u_p1 * w_1, ypp = -B * (p - 1.0) * u_p2 * w_2;
    return {A * (A * u - x0) + yp * (yu - y0), A * A + yp * yp + ypp * (yu - y0)};
  }
};

// Root of piece.g on [lo, hi], given g(lo) <= 0 <= g(hi) (ends returned when the
// signs say the minimum sits there).
double solve_bracketed(const ArcPiece& piece, double lo, double hi) {
  const double g_lo = piece.g(lo);
  if (g_lo >= 0.0) return lo;
  const double g_hi = piece.g(hi);
  if (g_hi <= 0.0) return hi;
  double u = 0.5 * (lo + hi);
  double step_before_last = hi - lo, step = step_before_last;
  for (int it = 0; it < kMaxIterations; ++it) {
    const auto [gu, dgu] = piece.g_and_dg(u);
    if (gu == 0.0) return u;
    if (gu < 0.0) lo = u; else hi = u;
    double next = 0.5 * (lo + hi);
    const bool newton_ok = dgu > 0.0 && std::isfinite(dgu) &&
                           std::abs(2.0 * gu) <= std::abs(step_before_last * dgu);
    if (newton_ok && u - gu / dgu > lo && u - gu / dgu < hi) next = u - gu / dgu;
    step_before_last = step;
    step = next - u;
    u = next;
    if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(u)) ||
        std::abs(step) <= std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(u)))
      break;
  }
  return u;
}

// Candidate nearest points on one piece for an interior query: every bracketed local
// minimum on a uniform grid, plus both ends. Returns the best u and its distance.
std::pair<double, double> best_on_piece(const ArcPiece& piece, double u_end) {
  double best_u = 0.0, best_d = piece.dist2(0.0);
  auto consider = [&](double u) {
    const double d = piece.dist2(u);
    if (d < best_d) { best_d = d; best_u = u; }
  };
  consider(u_end);
  double u_prev = 0.0, g_prev = piece.g(0.0);
  for (int k = 1; k <= kInteriorGrid; ++k) {
    const double u = u_end * k / kInteriorGrid;
    const double gu = piece.g(u);
    if (g_prev < 0.0 && gu >= 0.0) consider(solve_bracketed(piece, u_prev, u));
    u_prev = u;
    g_prev = gu;
  }
  return {best_u, best_d};
}

}  // namespace

void Rectangle::validate(std::string_view name) const {
  check::finite(check::join(name, "center[0]"), center.x());
  check::finite(check::join(name, "center[1]"), center.y());
  check::positive(check::join(name, "width"), width);
  check::positive(check::join(name, "height"), height);
}

void Superellipse::validate(std::string_view name) const {
  check::finite(check::join(name, "center[0]"), center.x());
  check::finite(check::join(name, "center[1]"), center.y());
  check::positive(check::join(name, "a"), a);
  check::positive(check::join(name, "b"), b);
  check::greater_equal(check::join(name, "n"), n, "1", 1.0);
  check::positive(check::join(name, "level"), level);
}

Superellipse Superellipse::around(const Rectangle& rect, double clearance) {
  rect.validate();
  check::positive("clearance", clearance);
  // With a = (w/2) 2^(1/(2n)): |(w/2 + c)/a|^(2n) = (1 + 2c/w)^(2n) / 2.
  const double lx = std::log1p(2.0 * clearance / rect.width);
  const double ly = std::log1p(2.0 * clearance / rect.height);
  auto exponent = [](double level) { return 1.0 / (-std::expm1(-level)); };
  // residual(level) = E(inflated corner) - level, strictly decreasing in level.
  auto residual = [&](double level) {
    const double two_n = 2.0 * exponent(level);
    return 0.5 * std::exp(two_n * lx) + 0.5 * std::exp(two_n * ly) - 1.0 - level;
  };
  double lo = 0.0, hi = 1.0;  // residual(0+) = +inf
  while (residual(hi) > 0.0) { lo = hi; hi *= 2.0; }
  for (int it = 0; it < kMaxIterations && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid) > 0.0 ? lo : hi) = mid;
  }
  Superellipse s;
  s.center = rect.center;
  s.level = 0.5 * (lo + hi);
  s.n = exponent(s.level);
  const double corner_scale = std::pow(2.0, 1.0 / (2.0 * s.n));
  s.a = 0.5 * rect.width * corner_scale;
  s.b = 0.5 * rect.height * corner_scale;
  return s;
}

Vec2 Superellipse::half_extent() const {
  const double scale = std::pow(1.0 + level, 1.0 / (2.0 * n));
  return {a * scale, b * scale};
}

double Superellipse::distance(const Vec2& r) const {
  const double p = 2.0 * n;
  return std::pow(std::abs((r.x() - center.x()) / a), p) +
         std::pow(std::abs((r.y() - center.y()) / b), p) - 1.0;
}

Vec2 Superellipse::gradient(const Vec2& r) const {
  const double p = 2.0 * n;
  const double X = (r.x() - center.x()) / a, Y = (r.y() - center.y()) / b;
  return {p / a * std::copysign(std::pow(std::abs(X), p - 1.0), X),
          p / b * std::copysign(std::pow(std::abs(Y), p - 1.0), Y)};
}

ContourPoint Superellipse::project(const Vec2& r) const {
  const double p = 2.0 * n;
  const double scale = std::pow(1.0 + level, 1.0 / p);
  const double A = a * scale, B = b * scale;
  const Vec2 d = r - center;
  const double sx = d.x() < 0.0 ? -1.0 : 1.0, sy = d.y() < 0.0 ? -1.0 : 1.0;
  const double x0 = std::abs(d.x()), y0 = std::abs(d.y());
  const double u_end = std::pow(2.0, -1.0 / p);

  const ArcPiece upper{A, B, p, x0, y0};
  const ArcPiece right{B, A, p, y0, x0};  // x and y swapped
  const bool inside = std::pow(x0 / A, p) + std::pow(y0 / B, p) < 1.0;

  bool on_upper;
  double u;
  if (!inside) {
    on_upper = upper.g(u_end) >= 0.0;
    u = solve_bracketed(on_upper ? upper : right, 0.0, u_end);
  } else {
    const auto [u_up, d_up] = best_on_piece(upper, u_end);
    const auto [u_right, d_right] = best_on_piece(right, u_end);
    on_upper = d_up <= d_right;
    u = on_upper ? u_up : u_right;
  }

  Vec2 point, normal;
  if (on_upper) {
    point = {A * u, upper.y(u)};
    normal = Vec2(-upper.dy(u), A).normalized();
  } else {
    point = {right.y(u), B * u};
    normal = Vec2(B, -right.dy(u)).normalized();
  }
  ContourPoint out;
  out.point = center + Vec2(sx * point.x(), sy * point.y());
  out.normal = Vec2(sx * normal.x(), sy * normal.y());
  out.tangent = Vec2(-out.normal.y(), out.normal.x());
  out.inside = inside;
  return out;
}

}  // namespace stringnet
