#include "stringnet/potential.hpp"

#include <cmath>
#include <sstream>

#include "stringnet/validate.hpp"

namespace stringnet {
namespace {

// q = (R - R^)/R~ > 0, or DomainError.
double gap_ratio(const Potential& p, double R) {
  if (!(R > p.R_hat) || !std::isfinite(R)) {
    std::ostringstream msg;
    msg << "potential evaluated at distance " << R << ", at or inside its safety distance R_hat = "
        << p.R_hat << " (a collision)";
    throw DomainError(msg.str());
  }
  return (R - p.R_hat) / p.R_tilde;
}

}  // namespace

void Potential::validate(std::string_view name) const {
  check::positive(check::join(name, "R_hat"), R_hat);
  check::greater(check::join(name, "R_tilde"), R_tilde, check::join(name, "R_hat"), R_hat);
  check::positive(check::join(name, "mu"), mu);
  check::non_negative(check::join(name, "zeta"), zeta);
}

double potential_value(const Potential& p, double R) {
  const double q = gap_ratio(p, R);
  // ln(q + 1/q), written so that neither q^2 nor 1/q^2 can overflow.
  return q >= 1.0 ? std::log(q) + std::log1p(1.0 / (q * q)) : -std::log(q) + std::log1p(q * q);
}

double potential_derivative(const Potential& p, double R) {
  const double q = gap_ratio(p, R);
  if (q >= 1.0) {
    const double iq = 1.0 / q;
    return (1.0 - iq * iq) / (p.R_tilde * (q + iq));
  }
  return (q * q - 1.0) / (p.R_tilde * q * (q * q + 1.0));
}

Vec2 potential_gradient(const Potential& p, const Vec2& r_i, const Vec2& r_j) {
  const Vec2 d = r_i - r_j;
  const double R = d.norm();
  return potential_derivative(p, R) * (d / R);
}

Vec2 potential_control(const Potential& p, const MovingPoint& i, const MovingPoint& j) {
  return -p.zeta * (i.velocity - j.velocity) - p.mu * potential_gradient(p, i.position, j.position);
}

}  // namespace stringnet
