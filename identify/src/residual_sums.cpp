#include "pzt/identify/residual_sums.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace pzt::identify {

namespace {

// Rows whitened and summed at a time: large enough for Eigen's matrix products, small enough
// to stay in cache.
constexpr int kChunk = 512;

}  // namespace

std::pair<Eigen::MatrixXd, int> PseudoInverse(const Eigen::MatrixXd& gram) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  const double top = gram.size() ? eig.eigenvalues().maxCoeff() : 0.0;
  Eigen::VectorXd inverse = Eigen::VectorXd::Zero(gram.cols());
  int rank = 0;
  for (Eigen::Index k = 0; k < gram.cols(); ++k)
    if (eig.eigenvalues()(k) > 1e-9 * top) {
      inverse(k) = 1.0 / eig.eigenvalues()(k);
      ++rank;
    }
  return {eig.eigenvectors() * inverse.asDiagonal() * eig.eigenvectors().transpose(), rank};
}

const std::vector<FamilyColumns>& MisfitFamilies() {
  static const std::vector<FamilyColumns> families = {
      {"slow", 0, 3}, {"creep", 3, 3}, {"delay", 6, 2}, {"input", 8, 4}};
  return families;
}

ResidualSums::ResidualSums(std::string log, std::vector<double> residual, const double* t_s,
                           const double* u, const double* prediction, double rate_Hz,
                           std::vector<bool> physical, bool robust_loss)
    : log_(std::move(log)),
      r_(std::move(residual)),
      t_(t_s),
      u_(u),
      y_(prediction),
      n_(r_.size()),
      physical_(std::move(physical)),
      robust_(robust_loss),
      noise_(FitNoiseModel(r_, rate_Hz)),
      p_(static_cast<int>(physical_.size())),
      scale_(kFamilyColumns, 1.0) {
  meat_ = Eigen::MatrixXd::Zero(p_, p_);
  z_.resize(noise_.order() + kChunk, p_);
  // The depletion's lags cost p^2 per lag and sample; skipped (G_0 only) where they could not
  // matter: the fit's p directions spread over the model's N / (2K + 1) resolved degrees of
  // freedom per band, below 1 % of them (a million samples of coloured noise).
  const int noise_order = noise_.order();
  const bool depleted = double(p_) * (2 * noise_order + 1) >= 1e-2 * double(n_);
  const int lags = depleted ? DepletionLags(noise_order) : 0;
  j_.resize(lags + kChunk, p_);
  lagged_.assign(size_t(lags) + 1, Eigen::MatrixXd::Zero(p_, p_));
  if (n_ < 100 || noise_.source == "none") return;
  for (size_t i = 0; i < n_; ++i) {
    ymean_ += y_[i] / double(n_);
    umean_ += u_[i] / double(n_);
  }
  // The families' least-squares part of the residual, from their Gram matrix with it (one
  // pass), and the test's noise model fitted to the rest (a second).
  const int m = kFamilyColumns + kCosineColumns;
  Eigen::VectorXd row(m + 1);
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(kFamilyColumns + 1, kFamilyColumns + 1);
  for (size_t i = 0; i < n_; ++i) {
    Regressors(i, row.data(), false);
    row(kFamilyColumns) = r_[i];
    gram.selfadjointView<Eigen::Lower>().rankUpdate(row.head(kFamilyColumns + 1));
  }
  gram = gram.selfadjointView<Eigen::Lower>();
  // Columns to unit RMS (a constant column stays as it is), as the regressors are from now on.
  for (int k = 0; k < kFamilyColumns; ++k) {
    const double rms = std::sqrt(gram(k, k) / double(n_));
    scale_[k] = rms > 0 ? 1.0 / rms : 1.0;
  }
  const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(scale_.data(), kFamilyColumns);
  const Eigen::MatrixXd ff =
      d.asDiagonal() * gram.topLeftCorner(kFamilyColumns, kFamilyColumns) * d.asDiagonal();
  const Eigen::VectorXd beta =
      PseudoInverse(ff).first * (d.asDiagonal() * gram.col(kFamilyColumns).head(kFamilyColumns));
  {
    std::vector<double> rest(n_);
    for (size_t i = 0; i < n_; ++i) {
      Regressors(i, row.data(), false);
      rest[i] = r_[i] - row.head(kFamilyColumns).dot(beta);
    }
    test_noise_ = FitNoiseModel(rest, rate_Hz);
  }
  // Spikes: the whitened residual beyond 6 robust standard deviations (a Gaussian sample does
  // so with probability 2e-9).
  const int order = test_noise_.order();
  if (n_ <= size_t(order)) return;
  std::vector<double> magnitude(n_ - size_t(order));
  const double sigma_w = std::max(test_noise_.innovation_rms, 1e-300);
  for (size_t i = size_t(order); i < n_; ++i) {
    double w = r_[i];
    for (int k = 1; k <= order; ++k) w += test_noise_.ar[size_t(k - 1)] * r_[i - size_t(k)];
    magnitude[i - size_t(order)] = std::abs(w / sigma_w);
  }
  std::vector<double> sorted = magnitude;
  const size_t half = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + long(half), sorted.end());
  const double robust_sigma = 1.4826 * sorted[half];
  outliers_ = double(std::count_if(magnitude.begin(), magnitude.end(),
                                   [&](double v) { return v > 6 * robust_sigma; }));
  raw_.resize(order + kChunk, p_ + m + 1);
  gram_ = Eigen::MatrixXd::Zero(p_ + m + 1, p_ + m + 1);
}

void ResidualSums::Regressors(size_t i, double* out, bool cosines) {
  // As the families were defined on whole columns (misfit.hpp): Legendre polynomials in time,
  // the prediction less its low-passed self at three time constants, the prediction's first
  // two derivatives, powers of the input and prediction; then cosines over the log's span.
  const double t0 = t_[0], span = std::max(t_[n_ - 1] - t0, 1e-300);
  const double s = 2 * (t_[i] - t0) / span - 1;
  out[0] = s;
  out[1] = 0.5 * (3 * s * s - 1);
  out[2] = 0.5 * (5 * s * s * s - 3 * s);
  static constexpr double kTaus[] = {0.01, 0.1, 1.0};
  const double dt = i > 0 ? t_[i] - t_[i - 1] : 0.0;
  for (int k = 0; k < 3; ++k) {
    if (i == 0) low_[k] = y_[0];
    low_[k] += (1 - std::exp(-dt / kTaus[k])) * (y_[i] - low_[k]);
    out[3 + k] = y_[i] - low_[k];
  }
  const auto slope = [&](size_t j) {
    const size_t a = j > 0 ? j - 1 : 0, b = std::min(j + 1, n_ - 1);
    return (y_[b] - y_[a]) / (t_[b] - t_[a]);
  };
  const size_t a = i > 0 ? i - 1 : 0, b = std::min(i + 1, n_ - 1);
  out[6] = slope(i);
  out[7] = (slope(b) - slope(a)) / (t_[b] - t_[a]);
  const double y = y_[i] - ymean_, u = u_[i] - umean_;
  out[8] = u * u;
  out[9] = u * u * u;
  out[10] = y * y;
  out[11] = y * y * y;
  for (int k = 0; k < kFamilyColumns; ++k) out[k] *= scale_[size_t(k)];
  if (!cosines) return;
  // cos(k theta) by the Chebyshev recurrence from cos(theta): one cosine per sample, not 21.
  const double c1 = std::cos(M_PI * (t_[i] - t0) / span);
  double previous = 1.0, current = c1;  // cos(0 theta), cos(1 theta)
  for (int k = 2; k <= 24; ++k) {
    const double next = 2 * c1 * current - previous;
    previous = current;
    current = next;
    if (k >= 4) out[kFamilyColumns + k - 4] = current;
  }
}

void ResidualSums::Add(const double* jacobian_row) {
  const size_t i = next_++;
  // The sandwich: z = A^-1 J, the AR model's inverse filter run forward in time, so that
  // J' Sigma J = sigma_w^2 z'z (up to the log's ends, where the filter starts at rest).
  const int o1 = noise_.order();
  auto z = z_.row(z_rows_);
  for (int k = 0; k < p_; ++k) z(k) = jacobian_row[k];
  for (int k = 1; k <= o1 && k <= z_rows_; ++k) z -= noise_.ar[size_t(k - 1)] * z_.row(z_rows_ - k);
  ++z_rows_;
  std::copy(jacobian_row, jacobian_row + p_, j_.row(j_rows_++).data());
  if (raw_.rows() > 0) {
    double* row = raw_.row(raw_rows_).data();
    std::copy(jacobian_row, jacobian_row + p_, row);
    Regressors(i, row + p_, true);
    row[raw_.cols() - 1] = r_[i];
    ++raw_rows_;
  }
  if (z_rows_ == z_.rows() || j_rows_ == j_.rows() || (raw_.rows() > 0 && raw_rows_ == raw_.rows()))
    Flush();
}

void ResidualSums::Flush() {
  // The sandwich's rows after its history (the last o1 rows, already summed).
  const int o1 = noise_.order();
  if (z_rows_ > z_summed_) {
    const auto fresh = z_.middleRows(z_summed_, z_rows_ - z_summed_);
    meat_.selfadjointView<Eigen::Lower>().rankUpdate(fresh.transpose());
  }
  const int z_keep = std::min(o1, z_rows_);
  z_.topRows(z_keep) = z_.middleRows(z_rows_ - z_keep, z_keep).eval();
  z_rows_ = z_summed_ = z_keep;
  // The lagged Gram matrices: each fresh row t against row t - k, as far back as the log goes.
  const int lags = static_cast<int>(lagged_.size()) - 1;
  for (int k = 0; k <= lags; ++k) {
    const int from = std::max(j_summed_, k);
    if (from < j_rows_)
      lagged_[size_t(k)].noalias() +=
          j_.middleRows(from - k, j_rows_ - from).transpose() * j_.middleRows(from, j_rows_ - from);
  }
  const int j_keep = std::min(lags, j_rows_);
  j_.topRows(j_keep) = j_.middleRows(j_rows_ - j_keep, j_keep).eval();
  j_rows_ = j_summed_ = j_keep;
  // The test: rows with every lag of its noise model, whitened, into the Gram matrix.
  if (raw_.rows() == 0) return;
  const int o2 = test_noise_.order();
  if (raw_rows_ > o2) {
    const int rows = raw_rows_ - o2;
    Eigen::MatrixXd w = raw_.middleRows(o2, rows);
    for (int k = 1; k <= o2; ++k)
      w += test_noise_.ar[size_t(k - 1)] * raw_.middleRows(o2 - k, rows);
    w /= std::max(test_noise_.innovation_rms, 1e-300);
    gram_.selfadjointView<Eigen::Lower>().rankUpdate(w.transpose());
    whitened_rows_ += rows;
    raw_.topRows(o2) = raw_.middleRows(raw_rows_ - o2, o2).eval();
    raw_rows_ = o2;
  }
}

Eigen::MatrixXd ResidualSums::Meat() {
  Flush();
  const double s2 = noise_.innovation_rms * noise_.innovation_rms;
  return s2 * Eigen::MatrixXd(meat_.selfadjointView<Eigen::Lower>());
}

MisfitSums ResidualSums::Misfit() {
  Flush();
  MisfitSums sums;
  sums.log = log_;
  sums.physical = physical_;
  sums.robust_loss = robust_;
  sums.noise = test_noise_;
  sums.tested = raw_.rows() > 0 && next_ == n_;
  if (!sums.tested) return sums;
  sums.gram = gram_.selfadjointView<Eigen::Lower>();
  sums.rows = whitened_rows_;
  sums.outliers = outliers_;
  return sums;
}

}  // namespace pzt::identify
