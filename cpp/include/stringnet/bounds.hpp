// The design bounds of the Herding section: the StringNet's minimum number of
// defenders, the tracking-error bound b_d of Theorem 1 and the herding formation's
// worst-case overshoot rho_bar of Theorem 2.
#pragma once

#include <Eigen/Core>

#include "stringnet/params.hpp"

namespace stringnet {

// N_d^min = ceil( pi / acos( (rho_ac + b_d) / (rho_sn_max - b_d) ) ): the fewest
// defenders whose regular polygon, shrunk by b_d, still clears the attackers'
// connectivity region grown by b_d. Throws ParameterError unless rho_ac > 0, b_d >= 0
// and rho_ac + 2 b_d < rho_sn_max (otherwise no polygon fits). The ceiling forgives a
// relative 1e-12 above an integer, so that pi / acos(cos(pi/5)) gives 5, not 6.
int minimum_defenders(double rho_ac, double b_d, double rho_sn_max);

// The defenders a net of radius rho_sn needs round a swarm of rho_ac: the fewest sides
// n >= 3 of the regular polygon of that radius whose inscribed circle rho_sn cos(pi / n)
// holds rho_ac + b_d (the team size of multi_defense.hpp: the net a team closes has
// its derived rho_sn, not the widest rho_sn_max - b_d allows). At most `most` (the
// answer when rho_sn <= rho_ac + b_d: no polygon holds it). ParameterError unless
// rho_sn > 0, rho_ac > 0, b_d >= 0 and most >= 3.
int net_defenders(double rho_sn, double rho_ac, double b_d, int most = 64);

// The solution P of A^T P + P A = -Q (A Hurwitz, Q symmetric positive definite),
// via the Kronecker form (I (x) A^T + A^T (x) I) vec(P) = -vec(Q). Throws
// ParameterError if A is not Hurwitz or Q is not symmetric positive definite.
Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

// Theorem 1's ultimate bound for the StringNet formation error dynamics
// e' = A e + g, A = [[0, 1], [-k_position, -k_velocity]] (per axis; the planar
// system is A (x) I_2 with the same eigenvalues), ||g|| <= disturbance:
//   c1 = lmin(P), c2 = lmax(P), c3 = lmin(Q), c4 = 2 lmax(P),
//   b_d = (c4 / c3) sqrt(c2 / c1) disturbance / c0,   0 < c0 < 1.
// Any Q = q I gives the same b_d (P scales with q); Q defaults to I.
struct TrackingBound {
  Eigen::Matrix2d P;
  double c1 = 0.0, c2 = 0.0, c3 = 0.0, c4 = 0.0;
  double bound = 0.0;  // b_d [m]
};
TrackingBound tracking_error_bound(double k_position, double k_velocity, double disturbance,
                                   double c0, const Eigen::Matrix2d& Q = Eigen::Matrix2d::Identity());

// The practical b_d: the exact worst case of ||e|| for the same error dynamics from
// e(0) = e'(0) = 0 over every disturbance with ||g(t)|| <= disturbance,
//   disturbance * integral_0^inf |h(t)| dt,
// h the impulse response from g to the position error. With real poles h >= 0 and the
// integral is 1/k_position; with complex poles -a +- i w (a = k_velocity / 2) the
// half-periods of h shrink by q = exp(-a pi / w) each and the integral is
// (1 + q) / ((1 - q) k_position). An initial error decays into this bound; unlike
// Theorem 1's, it is reached (by g = disturbance * sign h(t_final - t)).
double peak_tracking_error(double k_position, double k_velocity, double disturbance);

// rho_bar (Theorem 2): how far the herding formation can still travel toward an
// obstacle in the worst case, braking at u_md^h from its top speed with the drag's help:
// u_md^h (1 - ln 2) / C_d^2 with the linear drag (the paper's), ln 2 / (2 C_d) with the
// quadratic (the integral of v dv / (u + C_d v^2) up to v^2 = u / C_d).
double herding_overshoot(double max_accel_herd, double drag);
double herding_overshoot(double max_accel_herd, const EnvironmentParams& env);

}  // namespace stringnet
