#include "pzt/identify/fitted_lines.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

namespace pzt::identify {

std::vector<FittedLine> FitLines(const std::vector<double>& x, const std::vector<double>& t_s,
                                 const std::vector<double>& frequencies_Hz,
                                 const NoiseModel& noise) {
  const size_t n = std::min(x.size(), t_s.size()), m = frequencies_Hz.size();
  if (m == 0 || n < 4 * m + 4) return {};
  // Columns: a constant (the residual's mean is not a line), then cos and sin per line.
  Eigen::MatrixXd columns(long(n), long(2 * m + 1));
  for (size_t i = 0; i < n; ++i) {
    columns(long(i), 0) = 1.0;
    for (size_t k = 0; k < m; ++k) {
      const double w = 2 * M_PI * frequencies_Hz[k] * (t_s[i] - t_s[0]);
      columns(long(i), long(2 * k + 1)) = std::cos(w);
      columns(long(i), long(2 * k + 2)) = std::sin(w);
    }
  }
  const Eigen::Map<const Eigen::VectorXd> y(x.data(), long(n));
  const Eigen::MatrixXd gram = columns.transpose() * columns;
  const Eigen::LDLT<Eigen::MatrixXd> solve(gram);
  const Eigen::VectorXd coefficients = solve.solve(columns.transpose() * y);
  const Eigen::MatrixXd inverse = solve.solve(Eigen::MatrixXd::Identity(gram.rows(), gram.cols()));
  Eigen::MatrixXd covariance;
  if (noise.source == "none") {
    const double dof = double(n) - double(2 * m + 1);
    covariance = (y - columns * coefficients).squaredNorm() / dof * inverse;
  } else {
    covariance = inverse * CovarianceSandwich(noise, columns) * inverse;
  }
  std::vector<FittedLine> lines;
  for (size_t k = 0; k < m; ++k) {
    FittedLine l;
    const long c = long(2 * k + 1), s = c + 1;
    l.frequency_Hz = frequencies_Hz[k];
    l.cosine_m = coefficients(c);
    l.sine_m = coefficients(s);
    l.amplitude_m = std::hypot(l.cosine_m, l.sine_m);
    l.phase_rad = std::atan2(-l.sine_m, l.cosine_m);
    // The amplitude's gradient (a, b) / A through the covariance of (a, b).
    const Eigen::Vector2d g = l.amplitude_m > 0
                                  ? Eigen::Vector2d(l.cosine_m, l.sine_m) / l.amplitude_m
                                  : Eigen::Vector2d(1.0, 0.0);
    Eigen::Matrix2d block;
    block << covariance(c, c), covariance(c, s), covariance(s, c), covariance(s, s);
    l.amplitude_std_error_m = std::sqrt(std::max(g.dot(block * g), 0.0));
    l.amplitude_ci_low_m = std::max(0.0, l.amplitude_m - 1.96 * l.amplitude_std_error_m);
    l.amplitude_ci_high_m = l.amplitude_m + 1.96 * l.amplitude_std_error_m;
    lines.push_back(l);
  }
  return lines;
}

std::string DescribeFittedLines(const std::vector<FittedLine>& lines) {
  std::string text;
  for (const FittedLine& l : lines) {
    char one[160];
    std::snprintf(one, sizeof one, "%.4g Hz: %.3g nm (95 %%: %.3g - %.3g nm)", l.frequency_Hz,
                  1e9 * l.amplitude_m, 1e9 * l.amplitude_ci_low_m, 1e9 * l.amplitude_ci_high_m);
    text += (text.empty() ? "" : "; ") + std::string(one);
  }
  return text;
}

double LinesAt(const std::vector<FittedLine>& lines, double t_s, double t0_s) {
  double sum = 0;
  for (const FittedLine& l : lines) {
    const double w = 2 * M_PI * l.frequency_Hz * (t_s - t0_s);
    sum += l.cosine_m * std::cos(w) + l.sine_m * std::sin(w);
  }
  return sum;
}

}  // namespace pzt::identify
