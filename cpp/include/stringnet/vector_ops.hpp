// The two nonlinear vector maps of the controllers: the power sig^alpha and the
// norm saturation. Both are defined (as zero) at the origin.
#pragma once

#include <cmath>

#include "stringnet/types.hpp"

namespace stringnet {

// sig^alpha(x) = x ||x||^(alpha - 1) (Notation section); 0 at x = 0 for every alpha > 0,
// which is the continuous extension (||sig^alpha(x)|| = ||x||^alpha -> 0).
inline Vec2 sig(const Vec2& x, double alpha) {
  const double n = x.norm();
  if (n == 0.0) return Vec2::Zero();
  return x * std::pow(n, alpha - 1.0);
}

// min(u_max, ||u||) u / ||u|| (eqs. att_flock_control, def_des_control3); 0 at u = 0.
inline Vec2 saturate(const Vec2& u, double u_max) {
  const double n = u.norm();
  if (n <= u_max) return u;
  return u * (u_max / n);
}

}  // namespace stringnet
