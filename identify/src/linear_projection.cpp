#include "linear_projection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <unsupported/Eigen/MatrixFunctions>

namespace pzt::identify::detail {

Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& a, const Eigen::VectorXd& target,
                                        const std::vector<bool>& nonnegative) {
  const Eigen::Index columns = a.cols();
  std::vector<bool> passive(static_cast<size_t>(columns));
  for (Eigen::Index j = 0; j < columns; ++j) passive[size_t(j)] = !nonnegative[size_t(j)];
  auto solve_passive = [&] {
    std::vector<Eigen::Index> keep;
    for (Eigen::Index j = 0; j < columns; ++j)
      if (passive[size_t(j)]) keep.push_back(j);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(columns);
    if (keep.empty()) return z;
    Eigen::MatrixXd sub(a.rows(), Eigen::Index(keep.size()));
    for (size_t j = 0; j < keep.size(); ++j) sub.col(Eigen::Index(j)) = a.col(keep[j]);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(sub);
    qr.setThreshold(1e-12);
    const Eigen::VectorXd x = qr.solve(target);
    for (size_t j = 0; j < keep.size(); ++j) z(keep[j]) = x(Eigen::Index(j));
    return z;
  };
  Eigen::VectorXd w = solve_passive();
  const double tolerance = 1e-12 * std::max(1.0, (a.transpose() * target).cwiseAbs().maxCoeff());
  for (int outer = 0; outer < 3 * int(columns); ++outer) {
    const Eigen::VectorXd gradient = a.transpose() * (target - a * w);
    Eigen::Index enter = -1;
    for (Eigen::Index j = 0; j < columns; ++j)
      if (!passive[size_t(j)] && gradient(j) > tolerance &&
          (enter < 0 || gradient(j) > gradient(enter)))
        enter = j;
    if (enter < 0) break;  // the Kuhn-Tucker conditions hold
    passive[size_t(enter)] = true;
    for (int inner = 0; inner < int(columns); ++inner) {
      const Eigen::VectorXd z = solve_passive();
      double step = 1.0;
      for (Eigen::Index j = 0; j < columns; ++j)
        if (passive[size_t(j)] && nonnegative[size_t(j)] && z(j) <= 0)
          step = std::min(step, w(j) / (w(j) - z(j)));
      w += step * (z - w);
      if (step >= 1.0) break;
      for (Eigen::Index j = 0; j < columns; ++j)
        if (passive[size_t(j)] && nonnegative[size_t(j)] && w(j) <= 0) {
          passive[size_t(j)] = false;
          w(j) = 0.0;
        }
    }
  }
  return w;
}

Eigen::VectorXd ProjectedLeastSquares(Eigen::MatrixXd* stacked,
                                      const std::vector<bool>& nonnegative, double* sse) {
  *sse = std::numeric_limits<double>::infinity();
  const Eigen::Index columns = stacked->cols() - 1;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(columns);
  if (!stacked->allFinite()) return w;
  const Eigen::VectorXd norm = stacked->leftCols(columns).colwise().norm();
  for (Eigen::Index j = 0; j < columns; ++j)
    if (norm(j) > 0) stacked->col(j) /= norm(j);
  // Reused: a fresh QR of a long log per candidate lag costs page faults.
  thread_local Eigen::HouseholderQR<Eigen::MatrixXd> qr;
  qr.compute(*stacked);
  const Eigen::Index rows = std::min(stacked->rows(), stacked->cols());
  const Eigen::MatrixXd r =
      qr.matrixQR().topRows(rows).template triangularView<Eigen::Upper>().toDenseMatrix();
  const Eigen::MatrixXd r_a = r.leftCols(columns);
  const Eigen::VectorXd q = r.col(columns);
  const Eigen::VectorXd scaled = NonNegativeLeastSquares(r_a, q, nonnegative);
  if (!scaled.allFinite()) return w;
  *sse = (q - r_a * scaled).squaredNorm();
  for (Eigen::Index j = 0; j < columns; ++j) w(j) = norm(j) > 0 ? scaled(j) / norm(j) : 0.0;
  return w;
}

void LagResponses(double m, double b, double k, const std::vector<double>& t,
                  const Eigen::MatrixXd& drive, bool rest, InputHold hold, Eigen::MatrixXd* out) {
  const Eigen::Index n = drive.rows(), columns = drive.cols();
  out->resize(n, columns);
  if (n == 0) return;
  // States x, x', then the drive v and its slope over the interval (held: slope 0).
  Eigen::Matrix4d generator = Eigen::Matrix4d::Zero();
  generator(0, 1) = 1.0;
  generator(1, 0) = -k / m;
  generator(1, 1) = -b / m;
  generator(1, 2) = k / m;
  generator(2, 3) = 1.0;
  Eigen::Matrix4d transition = Eigen::Matrix4d::Identity();
  double cached_h = -1.0;
  Eigen::MatrixXd position =
      rest ? Eigen::MatrixXd(drive.row(0)) : Eigen::MatrixXd::Zero(1, columns);
  Eigen::MatrixXd rate = Eigen::MatrixXd::Zero(1, columns);
  out->row(0) = position;
  const bool held = hold == InputHold::kZeroOrderHold;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double h = t[size_t(i) + 1] - t[size_t(i)];
    if (!(std::abs(h - cached_h) <= 1e-9 * h)) {  // a time column's rounding: the same h
      transition = (generator * h).exp();
      cached_h = h;
    }
    const Eigen::RowVectorXd slope =
        held ? Eigen::RowVectorXd::Zero(columns)
             : Eigen::RowVectorXd((drive.row(i + 1) - drive.row(i)) / h);
    const Eigen::RowVectorXd x = transition(0, 0) * position + transition(0, 1) * rate +
                                 transition(0, 2) * drive.row(i) + transition(0, 3) * slope;
    rate = transition(1, 0) * position + transition(1, 1) * rate + transition(1, 2) * drive.row(i) +
           transition(1, 3) * slope;
    position = x;
    out->row(i + 1) = position;
  }
}

}  // namespace pzt::identify::detail
