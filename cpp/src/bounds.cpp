#include "stringnet/bounds.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "stringnet/validate.hpp"

namespace stringnet {

int minimum_defenders(double rho_ac, double b_d, double rho_sn_max) {
  check::positive("rho_ac", rho_ac);
  check::non_negative("b_d", b_d);
  check::greater("rho_sn_max", rho_sn_max, "rho_ac + 2 b_d", rho_ac + 2.0 * b_d);
  const double ratio = (rho_ac + b_d) / (rho_sn_max - b_d);
  const double count = M_PI / std::acos(ratio);
  return static_cast<int>(std::ceil(count * (1.0 - 1e-12)));
}

int net_defenders(double rho_sn, double rho_ac, double b_d, int most) {
  check::positive("rho_sn", rho_sn);
  check::positive("rho_ac", rho_ac);
  check::non_negative("b_d", b_d);
  if (most < 3) throw ParameterError("most = " + std::to_string(most) + ": must be at least 3 (a closed net)");
  int n = 3;
  while (n < most && rho_sn * std::cos(M_PI / n) < rho_ac + b_d) ++n;
  return n;
}

Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || Q.rows() != n || Q.cols() != n || n == 0)
    throw ParameterError("solve_lyapunov: A and Q must be square matrices of one size");
  if (!A.allFinite() || !Q.allFinite()) throw ParameterError("solve_lyapunov: A and Q must be finite");
  const Eigen::VectorXcd eig = A.eigenvalues();
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(eig[i].real() < 0.0)) {
      std::ostringstream msg;
      msg << "A: must be Hurwitz (every eigenvalue with a negative real part); eigenvalue "
          << eig[i].real() << (eig[i].imag() < 0 ? " - " : " + ") << std::abs(eig[i].imag()) << "i";
      throw ParameterError(msg.str());
    }
  if (!Q.isApprox(Q.transpose(), 1e-12) ||
      !(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Q).eigenvalues().minCoeff() > 0.0))
    throw ParameterError("Q: must be symmetric positive definite");

  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd K(n * n, n * n);
  // Column-major vec: vec(A^T P) = (I (x) A^T) vec(P), vec(P A) = (A^T (x) I) vec(P).
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      K.block(i * n, j * n, n, n) = I(i, j) * A.transpose() + A(j, i) * I;
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  const Eigen::VectorXd p = K.fullPivLu().solve(-q);
  const Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  return 0.5 * (P + P.transpose());
}

TrackingBound tracking_error_bound(double k_position, double k_velocity, double disturbance,
                                   double c0, const Eigen::Matrix2d& Q) {
  check::positive("k_position", k_position);
  check::positive("k_velocity", k_velocity);
  check::non_negative("disturbance", disturbance);
  check::open_interval("c0", c0, 0.0, 1.0);
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -k_position, -k_velocity;
  TrackingBound out;
  out.P = solve_lyapunov(A, Q);
  const Eigen::Vector2d lp = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(out.P).eigenvalues();
  const Eigen::Vector2d lq = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Q).eigenvalues();
  out.c1 = lp.minCoeff();
  out.c2 = lp.maxCoeff();
  out.c3 = lq.minCoeff();
  out.c4 = 2.0 * out.c2;
  out.bound = out.c4 / out.c3 * std::sqrt(out.c2 / out.c1) * disturbance / c0;
  return out;
}

double peak_tracking_error(double k_position, double k_velocity, double disturbance) {
  check::positive("k_position", k_position);
  check::positive("k_velocity", k_velocity);
  check::non_negative("disturbance", disturbance);
  const double a = 0.5 * k_velocity;
  const double w2 = k_position - a * a;
  if (w2 <= 0.0) return disturbance / k_position;  // real poles: h never changes sign
  const double q = std::exp(-a * M_PI / std::sqrt(w2));
  return disturbance * (1.0 + q) / ((1.0 - q) * k_position);
}

double herding_overshoot(double max_accel_herd, double drag) {
  check::positive("max_accel_herd", max_accel_herd);
  check::positive("drag", drag);
  return max_accel_herd * (1.0 - std::log(2.0)) / (drag * drag);
}

double herding_overshoot(double max_accel_herd, const EnvironmentParams& env) {
  if (env.drag_model == DragModel::Linear) return herding_overshoot(max_accel_herd, env.drag);
  check::positive("max_accel_herd", max_accel_herd);
  check::positive("drag", env.drag);
  return std::log(2.0) / (2.0 * env.drag);
}

}  // namespace stringnet
