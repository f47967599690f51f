// The pairwise potential of eq. (potential_function1) and the control of
// eq. (potential_function_control).
//
//   V(R) = ln( R~ / (R - R^) + (R - R^) / R~ ),   R > R^,
//
// with R^ the safety distance and R~ the desired gap beyond it: V is infinite as
// R -> R^+, has its unique minimum ln 2 at R = R^ + R~ and grows like ln R beyond.
#pragma once

#include <string_view>

#include "stringnet/types.hpp"

namespace stringnet {

struct Potential {
  double R_hat = 1.0;    // safety distance R^ [m]
  double R_tilde = 2.0;  // desired gap R~ beyond R^ [m]; the paper asks R~ > R^
  double mu = 1.0;       // gain on -grad V [m^2/s^2]
  double zeta = 0.0;     // gain on the relative velocity [1/s]

  // Throws ParameterError unless R^ > 0, R~ > R^, mu > 0, zeta >= 0, all finite.
  void validate(std::string_view name = "Potential") const;
};

// V(R). Throws DomainError for R <= R^ (or a non-finite R): the potential is never
// evaluated at or inside the safety distance.
double potential_value(const Potential& p, double R);

// dV/dR = (q^2 - 1) / (R~ q (q^2 + 1)), q = (R - R^)/R~. Throws as potential_value.
double potential_derivative(const Potential& p, double R);

// grad_{r_i} V(||r_i - r_j||) = dV/dR (r_i - r_j)/R. Throws as potential_value.
Vec2 potential_gradient(const Potential& p, const Vec2& r_i, const Vec2& r_j);

// u_p(x_i^j) = -zeta (v_i - v_j) - mu grad_{r_i} V. Throws as potential_value.
Vec2 potential_control(const Potential& p, const MovingPoint& i, const MovingPoint& j);

}  // namespace stringnet
