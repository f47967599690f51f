#include "stringnet/herd_route.hpp"

#include <algorithm>

#include "stringnet/path.hpp"
#include "stringnet/world.hpp"

namespace stringnet {
namespace {

constexpr double kEndShare = 0.999;
constexpr double kPassageTolerance = 0.01;  // [m]

std::vector<Rectangle> with_protected_area(const std::vector<Rectangle>& obstacles, const Disc& p) {
  std::vector<Rectangle> out = obstacles;
  out.push_back({p.center, 2.0 * p.radius, 2.0 * p.radius});
  return out;
}

}  // namespace

HerdRoute herd_route(const Vec2& start, const Disc& protected_area, const Disc& safe_area,
                     const std::vector<Rectangle>& obstacles, const std::vector<double>& growths, double p_growth) {
  // A start within P's grown square first goes straight out of it, away from P's centre:
  // from there the net clears P by the whole growth (a route that kept only the start's
  // distance from P took the net over P's edge, and the attackers in it into P).
  const Vec2 away = start - protected_area.center;
  const double reach = protected_area.radius + p_growth;
  Vec2 from = start;
  if (away.cwiseAbs().maxCoeff() < reach && away.norm() > 0.0 &&
      box_distance({safe_area.center, 0.0, 0.0}, protected_area.center) > reach) {
    // Far enough that P keeps its whole growth below (an end's growth is capped at kEndShare of its distance).
    const Vec2 dir = away.normalized();
    const double exit = protected_area.radius + p_growth / kEndShare * (1.0 + 1e-9);
    from = protected_area.center + dir * (exit / dir.cwiseAbs().maxCoeff());
  }
  std::vector<Rectangle> grown;
  const std::vector<Rectangle> all = with_protected_area(obstacles, protected_area);
  for (std::size_t k = 0; k < all.size(); ++k) {
    const Rectangle& r = all[k];
    const double wanted = k < obstacles.size() ? growths.at(k) : p_growth;
    const double g = std::min(wanted, kEndShare * std::min(box_distance(r, from), box_distance(r, safe_area.center)));
    grown.push_back({r.center, r.width + 2.0 * std::max(g, 0.0), r.height + 2.0 * std::max(g, 0.0)});
  }
  HerdRoute out;
  out.path = shortest_path(from, safe_area.center, grown, 0.0, &out.found);
  if (from != start) out.path.insert(out.path.begin(), start);
  return out;
}

double widest_passage(const Vec2& start, const Disc& protected_area, const Disc& safe_area,
                      const std::vector<Rectangle>& obstacles, double cap) {
  const std::vector<Rectangle> all = with_protected_area(obstacles, protected_area);
  auto passes = [&](double g) {
    for (const Rectangle& r : all)
      if (rectangle_distance(r, start) <= g || rectangle_distance(r, safe_area.center) <= g) return false;
    bool found = false;
    shortest_path(start, safe_area.center, all, g, &found);
    return found;
  };
  if (passes(cap)) return cap;
  if (!passes(0.0)) return 0.0;
  double lo = 0.0, hi = cap;
  while (hi - lo > kPassageTolerance) {
    const double mid = 0.5 * (lo + hi);
    (passes(mid) ? lo : hi) = mid;
  }
  return lo;
}

std::vector<double> herd_route_growths(const Scenario& s, const Derived& d) {
  std::vector<double> out;
  for (const Rectangle& r : s.obstacles) {
    const Vec2 half = herd_contour(r, s, d).half_extent();
    out.push_back(std::max({half.x() - r.width / 2, half.y() - r.height / 2, d.herd_clearance}) +
                  s.params.herding.obstacle.potential.R_hat);
  }
  return out;
}

double herd_route_p_growth(const Scenario& s, const Derived& d) {
  return d.rho_sn + s.params.defenders.radius + d.rho_bar + s.params.herding.protected_area.potential.R_hat;
}

HerdRoute herd_route(const Vec2& start, const Scenario& s, const Derived& d) {
  const double cut = s.strategy.path_corner_cut;
  std::vector<double> growths = herd_route_growths(s, d);
  for (double& g : growths) g += cut;
  const double p_growth = herd_route_p_growth(s, d) + cut;
  HerdRoute full = herd_route(start, s.protected_area, s.safe_area, s.obstacles, growths, p_growth);
  if (full.found) return full;
  auto scaled = [&](double share) {
    std::vector<double> g = growths;
    for (double& x : g) x *= share;
    HerdRoute r = herd_route(start, s.protected_area, s.safe_area, s.obstacles, g, share * p_growth);
    r.share = share;
    return r;
  };
  HerdRoute best = scaled(0.0);
  if (!best.found) return full;
  constexpr double kShareTolerance = 1e-3;
  double lo = 0.0, hi = 1.0;
  while (hi - lo > kShareTolerance) {
    const double mid = 0.5 * (lo + hi);
    HerdRoute r = scaled(mid);
    if (r.found) {
      lo = mid;
      best = std::move(r);
    } else {
      hi = mid;
    }
  }
  return best;
}

}  // namespace stringnet
