#include "stringnet/safety.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stringnet/validate.hpp"

namespace stringnet {

using check::join;

void SafetyParams::validate(std::string_view name) const {
  check::positive(join(name, "rate"), rate);
  check::non_negative(join(name, "margin"), margin);
  check::positive(join(name, "braking"), braking);
  check::less_equal(join(name, "braking"), braking, "1 (all of u_md)", 1.0);
  check::positive(join(name, "sensing_radius"), sensing_radius);
  check::non_negative(join(name, "attacker_margin"), attacker_margin);
  check::non_negative(join(name, "herding_margin"), herding_margin);
  check::non_negative(join(name, "push_rate"), push_rate);
  check::non_negative(join(name, "foreign_clearance"), foreign_clearance);
}

std::string Barrier::name() const {
  if (kind == HazardKind::String) return "the string at defender " + std::to_string(index);
  const char* what = kind == HazardKind::Obstacle ? "obstacle " : kind == HazardKind::Defender ? "defender " : "attacker ";
  return what + std::to_string(index);
}

double least_deceleration(double gap, double closing, double braking, double dt, double target) {
  // After the step: s1 = s - A dt, d1 = d - s dt + A dt^2 / 2, h1 = d1 - max(s1, 0)^2 / (2 b),
  // increasing in A. Where the step ends still closing (A < s / dt) h1 - target is the
  // concave quadratic -p A^2 + q A + K, increasing there; beyond, h1 = d1 is linear.
  const double s = closing, b = braking;
  const double at_rest = s / dt;  // A that ends the step at s1 = 0
  if (gap - s * dt + 0.5 * at_rest * dt * dt >= target) {
    const double p = dt * dt / (2.0 * b), q = 0.5 * dt * dt + s * dt / b;
    const double K = gap - s * dt - s * s / (2.0 * b) - target;
    const double D = std::max(q * q + 4.0 * p * K, 0.0);
    return -2.0 * K / (q + std::sqrt(D));  // the smaller root, in a form that does not cancel
  }
  return 2.0 * (target - gap + s * dt) / (dt * dt);
}

bool closing_barrier(double gap, const Vec2& normal, double closing, double braking, double share, double rate,
                     double dt, double drag, double u_max, bool restoring, Barrier& out) {
  const double h = gap - (closing > 0.0 ? closing * closing / (2.0 * braking) : 0.0);
  const double keep = std::max(0.0, 1.0 - rate * dt);
  const double target = h >= 0.0 || restoring ? keep * h : h;
  const double bound = share * least_deceleration(gap, closing, braking, dt, target) + drag;
  if (bound <= -u_max) return false;  // every admissible input satisfies it
  out.normal = normal;
  out.bound = bound;
  return true;
}

HazardBarriers::HazardBarriers(const SafetyParams& safety, const EnvironmentParams& env, double u_md, double dt,
                               const MovingPoint& self, std::vector<Barrier>* out)
    : safety_(safety), env_(env), u_md_(u_md), dt_(dt), braking_(safety.braking * u_md), self_(self),
      drag_self_(env.accel(self.velocity)), inv_braking_(1.0 / braking_), inv_rate_(1.0 / safety.rate),
      out_(out ? out : &own_) {
  out_->clear();
}

double HazardBarriers::reach(double closing_max, double inv_b, double inv_share, double drag_max) const {
  // Within the step the input may add (u_md + drag) dt to the closing speed.
  // 2 (s (1 + K / b) / alpha + s^2 / (2 b)) + s dt, in one product (this runs for every
  // pair of agents near each other, every step).
  const double K = (u_md_ + drag_max) * inv_share;
  const double s = closing_max + K * dt_;
  return s * ((2.0 + 2.0 * K * inv_b) * inv_rate_ + s * inv_b + dt_);
}

void HazardBarriers::add(double gap, const Vec2& n, double closing, double b, double share, double drag, HazardKind kind,
                         int index, bool soft) {
  Barrier bar;
  const bool restoring = kind == HazardKind::Obstacle || kind == HazardKind::Defender;
  if (!closing_barrier(gap, n, closing, b, share, safety_.rate, dt_, drag, u_md_, restoring, bar))
    return;
  bar.kind = kind;
  bar.index = index;
  bar.soft = soft;
  out_->push_back(bar);
}

double HazardBarriers::obstacle_reach(double R_hat) const {
  return reach(self_.velocity.norm(), inv_braking_, 1.0, drag_self_.norm()) + R_hat + safety_.margin;
}

void HazardBarriers::obstacle(const ContourPoint& q, double R_hat, int index) {
  const double from = (self_.position - q.point).norm();
  const double gap = (q.inside ? -from : from) - R_hat - safety_.margin;
  add(gap, q.normal, -q.normal.dot(self_.velocity), braking_, 1.0, q.normal.dot(drag_self_), HazardKind::Obstacle, index);
}

void HazardBarriers::defender(const MovingPoint& other, double R_hat, int index) {
  const Vec2 apart = self_.position - other.position;
  const double R = apart.norm();
  if (R == 0.0) return;  // coincident: a collision, judged before any input is computed
  const double gap = R - R_hat - safety_.margin;
  const Vec2 drag_other = env_.accel(other.velocity);
  const double speeds = self_.velocity.norm() + other.velocity.norm();
  if (gap > reach(speeds, 0.5 * inv_braking_, 2.0, 0.5 * (drag_self_.norm() + drag_other.norm()))) return;
  const Vec2 n = apart / R;
  add(gap, n, -n.dot(self_.velocity - other.velocity), 2.0 * braking_, 0.5, 0.5 * n.dot(drag_self_ - drag_other),
      HazardKind::Defender, index);
}

void HazardBarriers::attacker(const MovingPoint& attacker, double R_hat, int index, bool herding,
                              const Vec2& acceleration, bool soft) {
  const Vec2 apart = self_.position - attacker.position;
  const double R = apart.norm();
  if (R == 0.0) return;
  const double gap = R - R_hat - (herding ? safety_.herding_margin : safety_.attacker_margin);
  const double speeds = self_.velocity.norm() + attacker.velocity.norm();
  if (gap > reach(speeds, inv_braking_, 1.0, drag_self_.norm())) return;
  const Vec2 n = apart / R;
  // Keeping its course; and, but for a herding net's corner, also standing where it is
  // (the defender's own closing: an attacker that brakes ahead is not run into).
  double closing = -n.dot(self_.velocity - attacker.velocity);
  if (!herding) closing = std::max(closing, -n.dot(self_.velocity));
  // While herding the attacker keeps its measured acceleration over the step: one
  // slowing ahead of a corner is met beyond R_hat, not crept into a step late each time.
  const double free = n.dot(drag_self_) + (herding ? n.dot(acceleration) : 0.0);
  add(gap, n, closing, braking_, 1.0, free, HazardKind::Attacker, index, soft);
}

void HazardBarriers::pinned_attacker(const MovingPoint& attacker, const Vec2& n, double gap, int index) {
  // h = kappa gap + n . v >= 0, held over the step: n . u >= F(v) . n - kappa n . v_a - alpha h.
  const double kappa = safety_.push_rate;
  if (!(kappa > 0.0)) return;  // off
  const double h = kappa * gap + n.dot(self_.velocity);
  const double bound = n.dot(drag_self_) - kappa * n.dot(attacker.velocity) - safety_.rate * h;
  if (bound <= -u_md_) return;
  Barrier bar;
  bar.normal = n;
  bar.bound = bound;
  bar.kind = HazardKind::Attacker;
  bar.index = index;
  out_->push_back(bar);
}

void HazardBarriers::string_point(const MovingPoint& mine, double weight, const MovingPoint& other, double clearance,
                                  int index) {
  const Vec2 apart = mine.position - other.position;
  const double R = apart.norm();
  if (R == 0.0 || !(weight > 0.0)) return;  // crossing strings: nothing this barrier can win back
  const double gap = R - clearance;
  // The point's deceleration is weight times this defender's, the other's held.
  const double inv_b = inv_braking_ / weight;
  if (gap > reach(mine.velocity.norm() + other.velocity.norm(), inv_b, weight, drag_self_.norm())) return;
  const Vec2 n = apart / R;
  add(gap, n, -n.dot(mine.velocity - other.velocity), weight * braking_, 1.0 / weight, n.dot(drag_self_),
      HazardKind::String, index, true);
}

namespace {

// Boundary points are computed, not searched: admit them within rounding.
bool admits(const Vec2& u, double u_max, const std::vector<Barrier>& barriers) {
  if (u.norm() > u_max * (1.0 + 1e-12)) return false;
  for (const Barrier& b : barriers)
    if (b.normal.dot(u) < b.bound - 1e-9 * (1.0 + std::abs(b.bound))) return false;
  return true;
}

// The point of {|u| <= u_max, n_i . u >= c_i} nearest to `desired`, if the set is not
// empty. The nearest point of a closed convex set of the plane is `desired` itself, or
// the nearest point of one boundary (a line or the circle), or a point where two
// boundaries meet: every candidate of those kinds that is admissible is compared.
bool project(const Vec2& desired, double u_max, const std::vector<Barrier>& barriers, Vec2& out) {
  if (admits(desired, u_max, barriers)) {
    out = desired;
    return true;
  }
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec2& u) {
    const double d = (u - desired).squaredNorm();
    if (d < best && admits(u, u_max, barriers)) best = d, out = u;
  };
  const double r = desired.norm();
  if (r > u_max) consider(desired * (u_max / r));
  const std::size_t m = barriers.size();
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2& n = barriers[i].normal;
    const double c = barriers[i].bound;
    consider(desired + (c - n.dot(desired)) * n);
    if (std::abs(c) <= u_max) {  // the line meets the circle: n is a unit normal, c n its foot
      const Vec2 along(-n.y(), n.x());
      const double t = std::sqrt(std::max(0.0, u_max * u_max - c * c));
      consider(c * n + t * along);
      consider(c * n - t * along);
    }
    for (std::size_t j = i + 1; j < m; ++j) {
      const Vec2& q = barriers[j].normal;
      const double det = n.x() * q.y() - n.y() * q.x();
      if (std::abs(det) < 1e-12) continue;
      const double d = barriers[j].bound;
      consider(Vec2((c * q.y() - d * n.y()) / det, (n.x() * d - q.x() * c) / det));
    }
  }
  return std::isfinite(best);
}

std::string names_violated(const Vec2& u, const std::vector<Barrier>& barriers) {
  std::string out;
  for (const Barrier& b : barriers)
    if (b.normal.dot(u) < b.bound - 1e-9 * (1.0 + std::abs(b.bound))) out += (out.empty() ? "" : ", ") + b.name();
  return out;
}

}  // namespace

FilteredInput safe_input(const Vec2& desired, double u_max, const std::vector<Barrier>& barriers) {
  FilteredInput f;
  auto done = [&](const Vec2& u) {
    f.u = u;
    f.changed = (u - desired).norm() > 1e-12 * (1.0 + desired.norm());
    if (!f.feasible) f.given_up = names_violated(u, barriers);
    return f;
  };
  Vec2 u;
  if (project(desired, u_max, barriers, u)) return done(u);
  f.feasible = false;
  // Relax by rank: the clearances kept beyond contact first (soft: other teams' strings
  // and attackers), then the attackers' barriers, then the other defenders' (each of
  // which filters its own input too), the obstacles' last. The relaxed ones are shifted
  // together by the least t that makes the set non-empty (bisection; at t = -(max c +
  // u_max) u = 0 holds every shifted barrier), the rest held.
  constexpr int kLast = 3;
  auto rank = [](const Barrier& b) {
    if (b.soft) return 0;
    return b.kind == HazardKind::Attacker || b.kind == HazardKind::String ? 1 : b.kind == HazardKind::Defender ? 2 : kLast;
  };
  std::vector<Barrier> shifted = barriers;
  for (int relaxed = 0; relaxed <= kLast; ++relaxed) {
    std::vector<Barrier> held;
    bool any = false;
    for (const Barrier& b : barriers) {
      if (rank(b) > relaxed) held.push_back(b);
      any = any || rank(b) == relaxed;
    }
    if (!any && relaxed < kLast) continue;  // nothing of this rank: the next
    Vec2 start = Vec2::Zero();  // holds every relaxed barrier at the least shift, and the held ones
    if (relaxed < kLast && !project(Vec2::Zero(), u_max, held, start)) continue;  // even the held ones conflict
    double lo = -u_max, hi = 0.0;
    for (const Barrier& b : barriers) lo = std::min(lo, -(b.bound + u_max));
    auto shift = [&](double t) {
      for (std::size_t k = 0; k < barriers.size(); ++k)
        shifted[k].bound = barriers[k].bound + (rank(barriers[k]) <= relaxed ? t : 0.0);
    };
    for (int it = 0; it < 60; ++it) {
      const double t = 0.5 * (lo + hi);
      shift(t);
      (project(desired, u_max, shifted, u) ? lo : hi) = t;
    }
    // At the very least shift the set may be a single point that rounding admits
    // anywhere along a boundary: back off a little (a looser set, so not empty), and take
    // the nearest input there.
    shift(lo - 1e-6 * (1.0 + std::abs(lo)));
    return done(project(desired, u_max, shifted, u) ? u : start);
  }
  return done(Vec2::Zero());  // not reached: with every barrier relaxed the zero input holds
}

}  // namespace stringnet
