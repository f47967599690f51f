// A moving reference along a planned path, for a defender to track (the finite-time
// tracker of eq. def_control1 takes its position, velocity and acceleration).
//
// The path is a polyline (a shortest path around grown obstacles); its corners are
// rounded by circular arcs so that the reference's velocity is continuous. Each arc's
// radius is at most `fillet_radius` and small enough that the arc leaves its corner by
// at most `corner_cut` (the arc runs inside the turn, toward the obstacle it goes round,
// so the planning margin must include it). The speed profile is the fastest one in
// which a defender that follows the reference needs no more than `input` of input:
// moving at speed v along a curve of radius R takes an input of norm
// sqrt((F(v) + a_t)^2 + (v^2 / R)^2) (F the drag, a_t the acceleration along the path), held
// within `input` while speeding up and slowing down (and slowing down within `braking`);
// the reference starts at speed v0 and ends at rest on the last vertex.
#pragma once

#include <cmath>
#include <vector>

#include "stringnet/params.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

struct PathProfile {
  double input = 1.0;          // input the reference may ask of the follower [m/s^2]
  double drag = 1.0;           // C_d [1/s] (linear) or [1/m] (quadratic)
  DragModel drag_model = DragModel::Linear;
  EnvironmentParams environment() const { return {drag, drag_model}; }
  double fillet_radius = 20.0; // largest corner arc [m]
  double corner_cut = 5.0;     // largest distance of an arc from its corner [m]
  // Largest deceleration along the path [m/s^2] (besides `input`): what is carried along
  // (a herded swarm) may need a gentler stop than the carrier could make.
  double braking = INFINITY;
};

class PathReference {
 public:
  struct Sample {
    Vec2 position = Vec2::Zero(), velocity = Vec2::Zero(), acceleration = Vec2::Zero();
  };

  PathReference() = default;
  // A path of one point (or none) is a reference at rest there.
  PathReference(const std::vector<Vec2>& path, const PathProfile& profile, double start_time, double start_speed = 0.0);

  // The reference at time t: before the start time at rest on the first point (the start
  // speed applies from the start time on), after the end at rest on the last point.
  Sample at(double t) const;
  double start_time() const { return t0_; }
  // The same path started `by` later from rest (it waits at its first point meanwhile).
  PathReference delayed(double by) const { return by > 0.0 ? PathReference(path_, profile_, t0_ + by, 0.0) : *this; }
  double duration() const { return times_.empty() ? 0.0 : times_.back(); }
  double length() const { return s_.empty() ? 0.0 : s_.back(); }
  // The path's length still ahead of the reference at time t [m].
  double remaining(double t) const;
  // The rounded path, sampled (for drawing and for checks against obstacles) every
  // `spacing` of arc length, or coarser on a path so long that it would take more than
  // kMaxSamples + 1 points: sample_spacing(spacing) is the spacing used.
  static constexpr int kMaxSamples = 20000;
  double sample_spacing(double spacing) const;
  std::vector<Vec2> sampled(double spacing) const;

 private:
  struct Piece {
    bool arc = false;
    Vec2 start = Vec2::Zero(), direction = Vec2::UnitX();  // a line
    Vec2 center = Vec2::Zero();                             // an arc
    double radius = 0.0, angle0 = 0.0, turn = 0.0;          // turn: signed, radians
    double length = 0.0, s0 = 0.0;
  };
  // Position, unit tangent and signed curvature at arc length s.
  void geometry(double s, Vec2* point, Vec2* tangent, double* curvature) const;

  std::vector<Piece> pieces_;
  // The speed profile on a grid of arc lengths: s_[k], speed v_[k], time times_[k].
  std::vector<double> s_, v_, times_;
  double t0_ = 0.0;
  Vec2 end_ = Vec2::Zero();
  std::vector<Vec2> path_;  // as given, for a delayed copy
  PathProfile profile_;
};

}  // namespace stringnet
