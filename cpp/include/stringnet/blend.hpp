// The blending function sigma(delta) of eq. (1) (eq:blendFun).
//
// sigma is 1 up to the doublet's lower end, 0 from its upper end, and the cubic
// A d^3 + B d^2 + C d + D in between, with the paper's coefficients chosen so that
// sigma is C^1. The argument is a Euclidean distance or a superelliptic distance,
// depending on the pair of objects.
#pragma once

#include <array>
#include <string_view>

namespace stringnet {

struct Doublet {
  double lo = 0.0;  // underline{delta}: sigma = 1 at and below
  double hi = 1.0;  // bar{delta}:       sigma = 0 at and above

  // Throws ParameterError unless 0 <= lo < hi, both finite. `name` prefixes the fields.
  void validate(std::string_view name = "Doublet") const;
};

// {A, B, C, D} of eq. (1).
std::array<double, 4> blend_coefficients(const Doublet& d);

// sigma(delta). Inside the doublet it is evaluated in the normalised form
// 1 - 3 s^2 + 2 s^3, s = (delta - lo) / (hi - lo): the same cubic as the paper's
// coefficients give (a test checks it), without their cancellation for large delta.
double blend(const Doublet& d, double delta);

// d sigma / d delta = 6 (delta - lo)(delta - hi) / (hi - lo)^3 inside, 0 outside.
double blend_derivative(const Doublet& d, double delta);

}  // namespace stringnet
