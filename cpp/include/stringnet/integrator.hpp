// Time integration of the double integrators with linear drag, eqs. (attackDyn1),
// (defendDyn1): r' = v, v' = u - C_d v, with u held constant over the step (the
// controls are computed from the state at the start of the step, as a digital
// controller would). Offered: RK4 (default), explicit Euler, and the exact
// zero-order-hold solution of this linear system.
#pragma once

#include "stringnet/scenario.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

// Advances (r, v) by dt under the held input u, in place. Works for any number of rows.
template <class R, class V, class U>
void integrate(Integrator method, double drag, double dt, R& r, V& v, const U& u);

}  // namespace stringnet

#include <cmath>

namespace stringnet {

template <class R, class V, class U>
void integrate(Integrator method, double drag, double dt, R& r, V& v, const U& u) {
  switch (method) {
    case Integrator::Euler: {
      r += dt * v;
      v += dt * (u - drag * v);
      return;
    }
    case Integrator::Exact: {
      const double decay = std::exp(-drag * dt);
      const double g = -std::expm1(-drag * dt) / drag;  // (1 - e^{-c h}) / c
      r += g * v + ((dt - g) / drag) * u;
      v = decay * v + g * u;
      return;
    }
    case Integrator::RK4:
    default: {
      const auto k1v = (u - drag * v).eval();
      const auto v2 = (v + 0.5 * dt * k1v).eval();
      const auto k2v = (u - drag * v2).eval();
      const auto v3 = (v + 0.5 * dt * k2v).eval();
      const auto k3v = (u - drag * v3).eval();
      const auto v4 = (v + dt * k3v).eval();
      const auto k4v = (u - drag * v4).eval();
      r += (dt / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4);
      v += (dt / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
      return;
    }
  }
}

}  // namespace stringnet
