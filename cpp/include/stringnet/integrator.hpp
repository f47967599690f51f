// Time integration of the double integrators with drag, eqs. (attackDyn1),
// (defendDyn1): r' = v, v' = u - F(v), F(v) = C_d v (linear, the paper's) or
// C_d |v| v (quadratic, the authors' later work), with u held constant over the step
// (the controls are computed from the state at the start of the step, as a digital
// controller would). Offered: RK4 (default), explicit Euler, and, for the linear drag
// only, the exact zero-order-hold solution.
#pragma once

#include "stringnet/params.hpp"
#include "stringnet/scenario.hpp"
#include "stringnet/types.hpp"

namespace stringnet {

// Advances (r, v) by dt under the held input u, in place: one agent per row (N x 2).
// Integrator::Exact with the quadratic drag is refused by Scenario::validate; here it
// falls back to RK4.
template <class R, class V, class U>
void integrate(Integrator method, const EnvironmentParams& env, double dt, R& r, V& v, const U& u);

// The same for one agent as a column vector (the herding virtual agent).
void integrate(Integrator method, const EnvironmentParams& env, double dt, Vec2& r, Vec2& v, const Vec2& u);

}  // namespace stringnet

#include <cmath>

namespace stringnet {

namespace detail {

// F(v) row by row.
template <class V>
Points drag_rows(const EnvironmentParams& env, const V& v) {
  if (env.drag_model == DragModel::Linear) return env.drag * v;
  Points out = v;
  for (Eigen::Index i = 0; i < out.rows(); ++i) out.row(i) *= env.drag * v.row(i).norm();
  return out;
}

}  // namespace detail

template <class R, class V, class U>
void integrate(Integrator method, const EnvironmentParams& env, double dt, R& r, V& v, const U& u) {
  const double drag = env.drag;
  const bool linear = env.drag_model == DragModel::Linear;
  if (method == Integrator::Euler) {
    r += dt * v;
    if (linear) v += dt * (u - drag * v);
    else v += dt * (u - detail::drag_rows(env, v));
    return;
  }
  if (method == Integrator::Exact && linear) {
    const double decay = std::exp(-drag * dt);
    const double g = -std::expm1(-drag * dt) / drag;  // (1 - e^{-c h}) / c
    r += g * v + ((dt - g) / drag) * u;
    v = decay * v + g * u;
    return;
  }
  if (linear) {  // RK4, the linear drag as plain expressions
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
  const Points k1v = u - detail::drag_rows(env, v);
  const Points v2 = v + 0.5 * dt * k1v;
  const Points k2v = u - detail::drag_rows(env, v2);
  const Points v3 = v + 0.5 * dt * k2v;
  const Points k3v = u - detail::drag_rows(env, v3);
  const Points v4 = v + dt * k3v;
  const Points k4v = u - detail::drag_rows(env, v4);
  r += (dt / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4);
  v += (dt / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

inline void integrate(Integrator method, const EnvironmentParams& env, double dt, Vec2& r, Vec2& v, const Vec2& u) {
  Eigen::Matrix<double, 1, 2> rr = r.transpose(), vv = v.transpose();
  const Eigen::Matrix<double, 1, 2> uu = u.transpose();
  integrate(method, env, dt, rr, vv, uu);
  r = rr.transpose();
  v = vv.transpose();
}

}  // namespace stringnet
