#include "stringnet/reference.hpp"

#include <algorithm>
#include <cmath>

namespace stringnet {
namespace {

constexpr double kGridSpacing = 0.5;  // arc length between profile samples [m]
constexpr int kMaxGrid = 40000;       // a longer path takes a coarser grid
constexpr double kMinDeflection = 1e-9;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
Vec2 left(const Vec2& d) { return {-d.y(), d.x()}; }

// The fastest steady speed on a curve of curvature kappa: sqrt(F(v)^2 + (v^2 kappa)^2) = u;
// with the quadratic drag v^4 (C_d^2 + kappa^2) = u^2.
double speed_limit(double input, const EnvironmentParams& env, double kappa) {
  if (kappa == 0.0) return env.top_speed(input);
  const double k2 = kappa * kappa, drag = env.drag;
  if (env.drag_model == DragModel::Quadratic) return std::sqrt(input / std::sqrt(drag * drag + k2));
  const double x = (-drag * drag + std::sqrt(drag * drag * drag * drag + 4.0 * input * input * k2)) / (2.0 * k2);
  return std::sqrt(std::max(x, 0.0));
}

// What is left of the input along the path at speed v on curvature kappa.
double along_budget(double input, double v, double kappa) {
  const double lateral = v * v * std::abs(kappa);
  return std::sqrt(std::max(input * input - lateral * lateral, 0.0));
}

}  // namespace

PathReference::PathReference(const std::vector<Vec2>& path, const PathProfile& profile, double start_time,
                             double start_speed)
    : t0_(start_time), path_(path), profile_(profile) {
  std::vector<Vec2> pts;
  for (const Vec2& p : path)
    if (pts.empty() || (p - pts.back()).norm() > 1e-9) pts.push_back(p);
  if (pts.empty()) pts.push_back(Vec2::Zero());
  end_ = pts.back();
  if (pts.size() < 2) {
    Piece still;
    still.start = pts.front();
    pieces_.push_back(still);
    s_ = {0.0};
    v_ = {0.0};
    times_ = {0.0};
    return;
  }
  // Corner arcs: tangent lengths T = R tan(theta / 2), at most half of each neighbouring
  // segment, and the arc within corner_cut of its corner: R (1 / cos(theta / 2) - 1).
  const std::size_t n = pts.size();
  std::vector<double> tangent_length(n, 0.0), radius(n, 0.0), deflection(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2 d1 = (pts[i] - pts[i - 1]).normalized(), d2 = (pts[i + 1] - pts[i]).normalized();
    const double theta = std::acos(std::clamp(d1.dot(d2), -1.0, 1.0));
    if (theta < kMinDeflection) continue;
    const double half_tan = std::tan(theta / 2.0);
    double R = profile.fillet_radius;
    const double bulge = 1.0 / std::cos(theta / 2.0) - 1.0;
    if (bulge > 0.0) R = std::min(R, profile.corner_cut / bulge);
    const double room = 0.5 * std::min((pts[i] - pts[i - 1]).norm(), (pts[i + 1] - pts[i]).norm());
    R = std::min(R, room / half_tan);
    radius[i] = R;
    tangent_length[i] = R * half_tan;
    deflection[i] = cross(d1, d2) >= 0.0 ? theta : -theta;
  }
  double s = 0.0;
  Vec2 cursor = pts.front();
  for (std::size_t i = 1; i < n; ++i) {
    const Vec2 d = (pts[i] - pts[i - 1]).normalized();
    const Vec2 line_end = pts[i] - tangent_length[i] * d;
    Piece line;
    line.start = cursor;
    line.direction = d;
    line.length = (line_end - cursor).norm();
    line.s0 = s;
    if (line.length > 0.0) pieces_.push_back(line), s += line.length;
    cursor = line_end;
    if (i + 1 < n && radius[i] > 0.0) {
      Piece arc;
      arc.arc = true;
      arc.radius = radius[i];
      arc.turn = deflection[i];
      const double side = arc.turn > 0.0 ? 1.0 : -1.0;
      arc.center = cursor + side * arc.radius * left(d);
      const Vec2 from_center = cursor - arc.center;
      arc.angle0 = std::atan2(from_center.y(), from_center.x());
      arc.length = arc.radius * std::abs(arc.turn);
      arc.s0 = s;
      pieces_.push_back(arc);
      s += arc.length;
      const Vec2 d2 = (pts[i + 1] - pts[i]).normalized();
      cursor = pts[i] + tangent_length[i] * d2;
    }
  }
  if (pieces_.empty()) {  // every segment vanished into arcs of zero length
    Piece still;
    still.start = end_;
    pieces_.push_back(still);
  }
  // The speed profile on a grid of arc lengths that has a node at every piece's ends, so
  // that no cell straddles a line and an arc (a short arc would slip between nodes):
  // each node's limit is that of the curvature on either side, forward (speeding up
  // within the input left after the drag and the turn), backward (slowing down to rest).
  // At least two cells: a path that starts and ends at rest needs a node between with a
  // speed (one cell from rest to rest would take 2 L / 0, and held the supervisor, which
  // waits for the longest route, for 10^11 s).
  const double L = s;
  const int cells = std::clamp(static_cast<int>(std::ceil(L / kGridSpacing)), 2, kMaxGrid);
  s_.clear();
  for (int k = 0; k <= cells; ++k) s_.push_back(L * k / cells);
  for (const Piece& p : pieces_) s_.push_back(p.s0), s_.push_back(p.s0 + p.length);
  std::sort(s_.begin(), s_.end());
  s_.erase(std::unique(s_.begin(), s_.end(), [](double x, double y) { return y - x < 1e-9; }), s_.end());
  s_.back() = L;
  const std::size_t nodes = s_.size();
  std::vector<double> kappa(nodes - 1);  // each cell's |curvature|, at its middle
  for (std::size_t c = 0; c + 1 < nodes; ++c) {
    Vec2 p, t;
    geometry(0.5 * (s_[c] + s_[c + 1]), &p, &t, &kappa[c]);
    kappa[c] = std::abs(kappa[c]);
  }
  v_.assign(nodes, 0.0);
  for (std::size_t k = 0; k < nodes; ++k) {
    const double left_k = k > 0 ? kappa[k - 1] : 0.0, right_k = k + 1 < nodes ? kappa[k] : 0.0;
    v_[k] = speed_limit(profile.input, profile.environment(), std::max(left_k, right_k));
  }
  v_[0] = std::min(v_[0], std::max(start_speed, 0.0));
  v_[nodes - 1] = 0.0;
  for (std::size_t c = 0; c + 1 < nodes; ++c) {
    // The cell's constant acceleration a = (v1^2 - v0^2) / (2 ds) plus the drag at its end
    // speed within the budget: v1^2 + 2 ds C_d v1 = v0^2 + 2 ds B (linear), v1^2 (1 + 2 ds
    // C_d) = v0^2 + 2 ds B (quadratic), B taken at the end's speed limit (the fastest the
    // cell can end, so the least budget: on the safe side).
    const double ds = s_[c + 1] - s_[c], drag_ds = ds * profile.drag;
    const double B = along_budget(profile.input, v_[c + 1], kappa[c]);
    const double reach = profile.drag_model == DragModel::Linear
                             ? -drag_ds + std::sqrt(drag_ds * drag_ds + v_[c] * v_[c] + 2.0 * ds * B)
                             : std::sqrt((v_[c] * v_[c] + 2.0 * ds * B) / (1.0 + 2.0 * drag_ds));
    v_[c + 1] = std::min(v_[c + 1], reach);
  }
  for (std::size_t c = nodes - 1; c > 0; --c) {
    // Braking over cell c - 1, its budget at the fastest the cell can start (the least).
    const double ds = s_[c] - s_[c - 1];
    const double b = std::min(along_budget(profile.input, v_[c - 1], kappa[c - 1]), profile.braking);
    v_[c - 1] = std::min(v_[c - 1], std::sqrt(v_[c] * v_[c] + 2.0 * b * ds));
  }
  times_.assign(nodes, 0.0);
  for (std::size_t c = 0; c + 1 < nodes; ++c)
    times_[c + 1] = times_[c] + 2.0 * (s_[c + 1] - s_[c]) / std::max(v_[c] + v_[c + 1], 1e-12);
}

void PathReference::geometry(double s, Vec2* point, Vec2* tangent, double* curvature) const {
  std::size_t k = 0;
  while (k + 1 < pieces_.size() && s >= pieces_[k + 1].s0) ++k;
  const Piece& p = pieces_[k];
  const double along = std::clamp(s - p.s0, 0.0, p.length);
  if (!p.arc) {
    *point = p.start + along * p.direction;
    *tangent = p.direction;
    *curvature = 0.0;
    return;
  }
  const double side = p.turn > 0.0 ? 1.0 : -1.0;
  const double phi = p.angle0 + side * along / p.radius;
  *point = p.center + p.radius * Vec2(std::cos(phi), std::sin(phi));
  *tangent = side * Vec2(-std::sin(phi), std::cos(phi));
  *curvature = side / p.radius;
}

PathReference::Sample PathReference::at(double t) const {
  Sample out;
  const double tau = t - t0_;
  if (times_.size() < 2 || tau >= times_.back()) {
    out.position = end_;
    return out;
  }
  Vec2 tangent;
  double kappa;
  if (tau <= 0.0) {  // waiting to start: at rest on the first point
    geometry(0.0, &out.position, &tangent, &kappa);
    return out;
  }
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), tau) - times_.begin()) - 1;
  const double ds = s_[k + 1] - s_[k];
  const double a = (v_[k + 1] * v_[k + 1] - v_[k] * v_[k]) / (2.0 * ds);  // constant along the cell
  const double dt = tau - times_[k];
  const double v = v_[k] + a * dt;
  const double s = s_[k] + v_[k] * dt + 0.5 * a * dt * dt;
  geometry(std::min(s, s_[k + 1]), &out.position, &tangent, &kappa);
  out.velocity = v * tangent;
  out.acceleration = a * tangent + v * v * kappa * left(tangent);
  return out;
}

double PathReference::remaining(double t) const {
  const double tau = t - t0_;
  if (times_.size() < 2 || tau >= times_.back()) return 0.0;
  if (tau <= 0.0) return length();
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), tau) - times_.begin()) - 1;
  const double ds = s_[k + 1] - s_[k];
  const double a = (v_[k + 1] * v_[k + 1] - v_[k] * v_[k]) / (2.0 * ds);
  const double dt = tau - times_[k];
  return length() - std::min(s_[k] + v_[k] * dt + 0.5 * a * dt * dt, s_[k + 1]);
}

double PathReference::sample_spacing(double spacing) const {
  const double L = length();
  const double n = std::clamp(std::ceil(L / std::max(spacing, 1e-6)), 1.0, static_cast<double>(kMaxSamples));
  return L / n;
}

std::vector<Vec2> PathReference::sampled(double spacing) const {
  std::vector<Vec2> out;
  const double L = length();
  const int n = std::max(1, static_cast<int>(std::lround(L / std::max(sample_spacing(spacing), 1e-300))));
  for (int k = 0; k <= n; ++k) {
    Vec2 p, t;
    double kappa;
    geometry(L * k / n, &p, &t, &kappa);
    out.push_back(p);
  }
  return out;
}

}  // namespace stringnet
