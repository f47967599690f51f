#include "stringnet/path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace stringnet {
namespace {

bool strictly_inside(const Vec2& p, const Rectangle& r) {
  return std::abs(p.x() - r.center.x()) < r.width / 2 && std::abs(p.y() - r.center.y()) < r.height / 2;
}

}  // namespace

bool segment_hits_rectangle(const Vec2& p, const Vec2& q, const Rectangle& rect) {
  // Liang-Barsky clipping of p + t (q - p), t in [0, 1], against the open box.
  const Vec2 d = q - p;
  double t0 = 0.0, t1 = 1.0;
  const double lo[2] = {rect.center.x() - rect.width / 2, rect.center.y() - rect.height / 2};
  const double hi[2] = {rect.center.x() + rect.width / 2, rect.center.y() + rect.height / 2};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (!(p[k] > lo[k] && p[k] < hi[k])) return false;
      continue;
    }
    double a = (lo[k] - p[k]) / d[k], b = (hi[k] - p[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  // A positive overlap (beyond rounding) enters the open interior; a touch does not.
  return t1 - t0 > 1e-9;
}

double rectangle_distance(const Rectangle& r, const Vec2& p) {
  const double dx = std::max(std::abs(p.x() - r.center.x()) - r.width / 2, 0.0);
  const double dy = std::max(std::abs(p.y() - r.center.y()) - r.height / 2, 0.0);
  return std::hypot(dx, dy);
}

double box_distance(const Rectangle& r, const Vec2& p) {
  return std::max({std::abs(p.x() - r.center.x()) - r.width / 2, std::abs(p.y() - r.center.y()) - r.height / 2, 0.0});
}

double segment_rectangle_distance(const Vec2& p, const Vec2& q, const Rectangle& r) {
  const Rectangle closed{r.center, r.width * (1 + 1e-12), r.height * (1 + 1e-12)};
  if (segment_hits_rectangle(p, q, closed) || rectangle_distance(r, p) == 0.0) return 0.0;
  double best = std::min(rectangle_distance(r, p), rectangle_distance(r, q));
  const Vec2 d = q - p;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const Vec2 c = r.center + Vec2(sx * r.width / 2, sy * r.height / 2);
      const double t = d.squaredNorm() > 0 ? std::clamp((c - p).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      best = std::min(best, (p + t * d - c).norm());
    }
  return best;
}

std::vector<Vec2> shortest_path(const Vec2& start, const Vec2& goal, const std::vector<Rectangle>& obstacles,
                                double margin, bool* found) {
  std::vector<Rectangle> grown;
  for (const auto& r : obstacles) {
    Rectangle g{r.center, r.width + 2 * margin, r.height + 2 * margin};
    if (!strictly_inside(start, g) && !strictly_inside(goal, g)) grown.push_back(g);
  }
  std::vector<Vec2> nodes{start, goal};
  const double push = 1e-7 * (1.0 + margin);  // corners just outside, so edges along sides are free
  for (const auto& g : grown)
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) {
        const Vec2 c = g.center + Vec2(sx * (g.width / 2 + push), sy * (g.height / 2 + push));
        if (std::none_of(grown.begin(), grown.end(), [&](const Rectangle& o) { return strictly_inside(c, o); }))
          nodes.push_back(c);
      }
  const std::size_t n = nodes.size();
  auto visible = [&](std::size_t a, std::size_t b) {
    return std::none_of(grown.begin(), grown.end(),
                        [&](const Rectangle& g) { return segment_hits_rectangle(nodes[a], nodes[b], g); });
  };
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> prev(n, n);
  std::vector<bool> done(n, false);
  dist[0] = 0.0;
  for (std::size_t iter = 0; iter < n; ++iter) {
    std::size_t u = n;
    for (std::size_t k = 0; k < n; ++k)
      if (!done[k] && (u == n || dist[k] < dist[u])) u = k;
    if (u == n || !std::isfinite(dist[u])) break;
    done[u] = true;
    if (u == 1) break;
    for (std::size_t v = 0; v < n; ++v) {
      if (done[v]) continue;
      const double cand = dist[u] + (nodes[u] - nodes[v]).norm();
      if (cand < dist[v] && visible(u, v)) {
        dist[v] = cand;
        prev[v] = u;
      }
    }
  }
  if (found) *found = std::isfinite(dist[1]);
  if (!std::isfinite(dist[1])) return {start, goal};
  std::vector<Vec2> path;
  for (std::size_t v = 1; v != n; v = prev[v]) path.push_back(nodes[v]);
  std::reverse(path.begin(), path.end());
  return path;
}

PathPoint last_entry(const std::vector<Vec2>& path, const Vec2& center, double rho) {
  PathPoint out;
  if (path.empty()) return out;
  out.point = path.front();
  if (path.size() > 1 && (path[1] - path[0]).norm() > 0) out.direction = (path[1] - path[0]).normalized();
  for (std::size_t k = path.size() - 1; k > 0; --k) {
    const Vec2 a = path[k - 1], b = path[k];
    if ((a - center).norm() < rho) continue;  // this segment starts inside: look earlier
    // a is outside (or on) the circle; find the last t in [0, 1] with |a + t(b - a) - c| = rho.
    const Vec2 d = b - a, f = a - center;
    const double A = d.squaredNorm(), B = 2 * f.dot(d), C = f.squaredNorm() - rho * rho;
    if (A == 0.0) continue;
    const double disc = B * B - 4 * A * C;
    if (disc < 0) continue;
    const double sq = std::sqrt(disc);
    // The entering root is the smaller one (C >= 0: starting outside).
    const double t = (-B - sq) / (2 * A);
    if (t < 0.0 || t > 1.0) continue;
    out.point = a + t * d;
    out.direction = d.normalized();
    out.found = true;
    return out;
  }
  return out;
}

}  // namespace stringnet
