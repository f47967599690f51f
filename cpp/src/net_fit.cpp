#include "stringnet/net_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stringnet/path.hpp"

namespace stringnet {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double segment_distance(const Vec2& p, const Vec2& q, const Vec2& x) {
  const Vec2 d = q - p;
  const double len2 = d.squaredNorm();
  const double f = len2 > 0.0 ? std::clamp((x - p).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (x - (p + f * d)).norm();
}

}  // namespace

Vec2 net_place(const Vec2& center, double base, double rho_sn, int defenders, int k) {
  const double a = base + M_PI * (2.0 * k + 1.0) / defenders;
  return center + rho_sn * Vec2(std::cos(a), std::sin(a));
}

double NetSlack::score() const { return std::min({places, protected_area, attackers}); }

NetSlack net_slack(const Vec2& center, double base, const NetFitRules& rules, const std::vector<Vec2>& attackers,
                   const Disc& swarm, const std::vector<Rectangle>& obstacles, const Disc& protected_area) {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  const int n = rules.defenders;
  NetSlack out{kNone, kNone, kNone};
  std::vector<Vec2> places(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) places[static_cast<std::size_t>(k)] = net_place(center, base, rules.rho_sn, n, k);
  for (const Vec2& p : places) {
    for (const Rectangle& r : obstacles) out.places = std::min(out.places, rectangle_distance(r, p) - rules.place_margin);
    out.attackers = std::min(out.attackers, (p - swarm.center).norm() - swarm.radius - rules.attacker_margin);
  }
  // The places go round counter-clockwise: a point's inward distance from side k is
  // cross(side, point - start) / |side|, positive inside.
  bool p_inside = true;
  double p_nearest = kNone;
  for (int k = 0; k < n; ++k) {
    const Vec2& a = places[static_cast<std::size_t>(k)];
    const Vec2& b = places[static_cast<std::size_t>((k + 1) % n)];
    const Vec2 side = b - a;
    const double len = side.norm();
    p_nearest = std::min(p_nearest, segment_distance(a, b, protected_area.center));
    p_inside = p_inside && cross(side, protected_area.center - a) > 0.0;
    for (const Vec2& x : attackers) out.attackers = std::min(out.attackers, cross(side, x - a) / len - rules.attacker_margin);
  }
  out.protected_area = (p_inside ? -p_nearest : p_nearest) - rules.p_clearance;
  return out;
}

namespace {

std::string broken_words(const NetSlack& s) {
  std::string out;
  auto add = [&](double slack, const char* what) {
    if (slack >= 0.0) return;
    if (!out.empty()) out += ", ";
    out += what;
  };
  add(s.places, "a place within its margin of an obstacle (a)");
  add(s.protected_area, "a string too near P (b)");
  add(s.attackers, "an attacker outside the net or too near a string, or a place in the swarm's region (c)");
  return out;
}

}  // namespace

NetFit fit_net(const Vec2& center, double base, const NetFitRules& rules, const std::vector<Vec2>& defenders,
               const std::vector<Vec2>& attackers, const Disc& swarm, const std::vector<Rectangle>& obstacles,
               const Disc& protected_area) {
  const int n = rules.defenders;
  const NetSlack nominal = net_slack(center, base, rules, attackers, swarm, obstacles, protected_area);
  NetFit fit;
  fit.fits = nominal.score() >= 0.0;
  fit.score = nominal.score();
  fit.broken = broken_words(nominal);
  if (nominal.places >= 0.0) return fit;

  auto farthest_way = [&](const Vec2& c, double b) {
    double way = 0.0;
    for (int k = 0; k < n && k < static_cast<int>(defenders.size()); ++k)
      way = std::max(way, (defenders[static_cast<std::size_t>(k)] - net_place(c, b, rules.rho_sn, n, k)).norm());
    return way;
  };
  const double step = std::max(rules.step, 1e-3);
  const int rings = static_cast<int>(std::floor(rules.search_radius / step + 1e-9));
  const int turns = std::max(rules.turns, 1);
  const double sector = 2.0 * M_PI / n;
  bool found = false;
  double best_way = std::numeric_limits<double>::infinity(), best_shift = 0.0;
  NetFit least_broken = fit;
  double least_broken_places = nominal.places;
  for (int ring = 0; ring <= rings; ++ring) {
    const double r = ring * step;
    const int directions = ring == 0 ? 1 : std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * r / step)));
    for (int i = 0; i < directions; ++i) {
      const double a = 2.0 * M_PI * i / directions;
      const Vec2 shift = r * Vec2(std::cos(a), std::sin(a));
      for (int j = 0; j < turns; ++j) {
        double turn = sector * j / turns;
        if (turn > sector / 2 + 1e-12) turn -= sector;
        if (ring == 0 && j == 0) continue;  // the nominal polygon
        const NetSlack s = net_slack(center + shift, base + turn, rules, attackers, swarm, obstacles, protected_area);
        const double score = s.score();
        if (score >= 0.0) {
          const double way = farthest_way(center + shift, base + turn);
          if (!found || way < best_way - 1e-9 || (way < best_way + 1e-9 && r < best_shift)) {
            found = true;
            best_way = way;
            best_shift = r;
            fit = {true, true, shift, turn, score, ""};
          }
        } else if (!found && s.protected_area >= 0.0 && s.attackers >= 0.0 && s.places > least_broken_places) {
          least_broken_places = s.places;
          least_broken = {true, false, shift, turn, score, broken_words(s)};
        }
      }
    }
  }
  return found ? fit : least_broken;
}

}  // namespace stringnet
