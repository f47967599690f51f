// String barriers: the segment between two defenders, and an agent's projection on
// it (r_bs, v_bs of eq. att_flock_control3).
#pragma once

#include "stringnet/types.hpp"

namespace stringnet {

// The projection of a point on a string, with the string's parameter t in [0, 1]
// (0 at the first defender, 1 at the second).
struct StringPoint {
  MovingPoint point;
  double t = 0.0;
};

// Nearest point of the segment [end0, end1] to r. Its velocity is that of the
// string's material point at t, (1 - t) v0 + t v1, the string moving rigidly with
// (linearly between) its two defenders. A degenerate segment (end0 = end1) gives t = 0.
StringPoint string_agent(const MovingPoint& end0, const MovingPoint& end1, const Vec2& r);

}  // namespace stringnet
