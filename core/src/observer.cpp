#include "pzt/core/observer.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "pzt/core/errors.hpp"

namespace pzt {

Eigen::Matrix3d StageStateMatrix(const StageParams& p) {
  // The equation of motion is linear in [x, x', h]: its coefficients are its values at the
  // unit vectors.
  const StageMotion<double> motion(p);
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  A(0, 1) = 1.0;
  A(1, 0) = motion.Acceleration(1.0, 0.0, 0.0, 0.0);
  A(1, 1) = motion.Acceleration(0.0, 1.0, 0.0, 0.0);
  A(1, 2) = motion.Acceleration(0.0, 0.0, 0.0, 1.0);
  return A;
}

ObserverDesign DesignObserver(const StageParams& model, const std::array<double, 3>& poles) {
  Validate(model);
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(poles[i]))
      ThrowViolation("observer pole " + std::to_string(i + 1), poles[i], "finite");
    for (int j = 0; j < i; ++j)
      if (poles[i] == poles[j])
        ThrowViolation("observer pole " + std::to_string(i + 1), poles[i],
                       "poles are distinct (Ackermann placement of a single output)");
  }
  ObserverDesign out;
  out.A = StageStateMatrix(model);
  out.C << 1, 0, 0;
  // Ackermann: L = phi(A) O^-1 e3, with phi the desired characteristic polynomial and
  // O = [C; C A; C A^2] the observability matrix.
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d phi =
      (out.A - poles[0] * I) * (out.A - poles[1] * I) * (out.A - poles[2] * I);
  Eigen::Matrix3d O;
  O.row(0) = out.C;
  O.row(1) = out.C * out.A;
  O.row(2) = out.C * out.A * out.A;
  out.L = phi * O.inverse() * Eigen::Vector3d(0, 0, 1);
  const Eigen::Matrix3d closed = out.A - out.L * out.C;
  Eigen::EigenSolver<Eigen::Matrix3d> solver(closed);
  for (int i = 0; i < 3; ++i) out.eigenvalues[i] = solver.eigenvalues()[i];
  std::sort(out.eigenvalues.begin(), out.eigenvalues.end(),
            [](const auto& a, const auto& b) { return a.real() > b.real(); });
  return out;
}

}  // namespace pzt
