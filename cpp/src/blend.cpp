#include "stringnet/blend.hpp"

#include "stringnet/validate.hpp"

namespace stringnet {

void Doublet::validate(std::string_view name) const {
  check::non_negative(check::join(name, "lo"), lo);
  check::greater(check::join(name, "hi"), hi, check::join(name, "lo"), lo);
}

std::array<double, 4> blend_coefficients(const Doublet& d) {
  const double w3 = (d.hi - d.lo) * (d.hi - d.lo) * (d.hi - d.lo);
  return {2.0 / w3, -3.0 * (d.hi + d.lo) / w3, 6.0 * d.hi * d.lo / w3,
          d.hi * d.hi * (d.hi - 3.0 * d.lo) / w3};
}

double blend(const Doublet& d, double delta) {
  if (delta <= d.lo) return 1.0;
  if (delta >= d.hi) return 0.0;
  const double s = (delta - d.lo) / (d.hi - d.lo);
  return 1.0 - s * s * (3.0 - 2.0 * s);
}

double blend_derivative(const Doublet& d, double delta) {
  if (delta <= d.lo || delta >= d.hi) return 0.0;
  const double w = d.hi - d.lo;
  return 6.0 * (delta - d.lo) * (delta - d.hi) / (w * w * w);
}

}  // namespace stringnet
