#include "pzt/models/decimation_filter.hpp"

#include <cmath>

#include <Eigen/Dense>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"

namespace pzt {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Hamming-windowed sinc low-pass of order M (M + 1 taps), cutoff `cutoff` of Nyquist, unit DC
// gain: MATLAB's fir1(M, cutoff) and scipy's firwin(M + 1, cutoff).
std::vector<double> HammingLowPass(int order, double cutoff) {
  std::vector<double> h(order + 1);
  double sum = 0.0;
  for (int i = 0; i <= order; ++i) {
    const double x = cutoff * (i - 0.5 * order);
    const double sinc = std::abs(x) < 1e-15 ? 1.0 : std::sin(kPi * x) / (kPi * x);
    h[i] = cutoff * sinc * (0.54 - 0.46 * std::cos(2 * kPi * i / order));
    sum += h[i];
  }
  for (double& v : h) v /= sum;
  return h;
}

// Zero-phase response of a symmetric FIR at f / fs.
double CenteredResponse(const std::vector<double>& h, double f_over_fs) {
  const double centre = 0.5 * (static_cast<double>(h.size()) - 1);
  double r = 0.0;
  for (size_t i = 0; i < h.size(); ++i) r += h[i] * std::cos(2 * kPi * f_over_fs * (i - centre));
  return r;
}

}  // namespace

double ZeroPhaseFir::Response(double f_over_fs) const {
  if (taps_.empty()) return 1.0;
  double r = taps_[0];
  for (size_t k = 1; k < taps_.size(); ++k) r += 2 * taps_[k] * std::cos(2 * kPi * f_over_fs * k);
  return r;
}

double DecimationChainResponse(const std::vector<int>& factors, int order, double output_rate_Hz,
                               double f_Hz) {
  double rate_Hz = output_rate_Hz;
  for (int r : factors) rate_Hz *= r;
  double response = 1.0;
  for (int r : factors) {
    response *= CenteredResponse(HammingLowPass(order, 1.0 / r), f_Hz / rate_Hz);
    rate_Hz /= r;
  }
  return response;
}

ZeroPhaseFir DecimationChainEquivalent(const std::vector<int>& factors, int order, int half_width) {
  for (int r : factors)
    if (r < 2) ThrowViolation("DecimationChainEquivalent: factor", r, "factors >= 2");
  if (order < 2) ThrowViolation("DecimationChainEquivalent: order", order, "order >= 2");
  // In units of the output rate (fs = 1): columns 1 and 2 cos(2 pi f k) for k = 1..K.
  const int points = 40 * (half_width + 1);
  Eigen::MatrixXd A(points, half_width + 1);
  Eigen::VectorXd b(points);
  for (int i = 0; i < points; ++i) {
    const double f = 0.4 * i / (points - 1);
    A(i, 0) = 1.0;
    for (int k = 1; k <= half_width; ++k) A(i, k) = 2 * std::cos(2 * kPi * f * k);
    b(i) = DecimationChainResponse(factors, order, 1.0, f);
  }
  Eigen::VectorXd g = A.colPivHouseholderQr().solve(b);
  g /= g(0) + 2 * g.tail(half_width).sum();  // unit gain at DC, as the chain has
  return ZeroPhaseFir(std::vector<double>(g.data(), g.data() + g.size()));
}

const std::vector<std::string>& OutputFilterNames() {
  static const std::vector<std::string> names = {"none", "benchmark-decimation"};
  return names;
}

ZeroPhaseFir OutputFilterByName(const std::string& name) {
  if (name == "none") return ZeroPhaseFir({});
  if (name == "benchmark-decimation") return DecimationChainEquivalent({2, 2, 5});
  throw InvalidArgument("unknown output filter '" + name +
                        "'; valid: " + JoinNames(OutputFilterNames()));
}

}  // namespace pzt
