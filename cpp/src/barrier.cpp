#include "stringnet/barrier.hpp"

#include <algorithm>

namespace stringnet {

StringPoint string_agent(const MovingPoint& end0, const MovingPoint& end1, const Vec2& r) {
  const Vec2 span = end1.position - end0.position;
  const double length2 = span.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((r - end0.position).dot(span) / length2, 0.0, 1.0) : 0.0;
  StringPoint out;
  out.t = t;
  out.point.position = end0.position + t * span;
  out.point.velocity = (1.0 - t) * end0.velocity + t * end1.velocity;
  return out;
}

}  // namespace stringnet
