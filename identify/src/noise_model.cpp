#include "pzt/identify/noise_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pzt::identify {

std::string NoiseModel::Describe(double unit_to_m) const {
  if (source == "none") return "no noise model (too few samples)";
  char text[300];
  std::snprintf(text, sizeof text,
                "AR(%d) fitted to the residual by Burg's method (order by AIC): %.3g m RMS, "
                "equivalent noise bandwidth %.3g Hz (white: %.3g Hz), low-frequency density "
                "%.3g times white's",
                order(), rms * unit_to_m, bandwidth_Hz(), 0.5 * rate_Hz, low_frequency_ratio);
  return text;
}

double NoiseModel::DensityRatio(double f_Hz) const {
  if (!(rms > 0) || rate_Hz <= 0) return 1.0;
  const double w = 2 * M_PI * f_Hz / rate_Hz;
  double re = 1, im = 0;
  for (size_t k = 0; k < ar.size(); ++k) {
    re += ar[k] * std::cos(w * double(k + 1));
    im -= ar[k] * std::sin(w * double(k + 1));
  }
  return innovation_rms * innovation_rms / std::max(re * re + im * im, 1e-300) / (rms * rms);
}

bool NoiseModel::TopAttenuated() const {
  // Against the density at a tenth of the rate, not the RMS: a residual dominated by a smooth
  // model error has a small density at the top relative to its RMS, and a white one there.
  return source == "residual" &&
         DensityRatio(0.5 * rate_Hz) < kAttenuatedTop * DensityRatio(0.1 * rate_Hz);
}

NoiseModel FitNoiseModel(const std::vector<double>& input, double rate_Hz, int max_order) {
  NoiseModel model;
  model.rate_Hz = rate_Hz;
  const size_t n = input.size();
  if (n < 20) return model;
  double mean = 0;
  for (double v : input) mean += v / double(n);
  std::vector<double> f(n), b(n);
  double energy = 0;
  for (size_t i = 0; i < n; ++i) {
    f[i] = b[i] = input[i] - mean;
    energy += f[i] * f[i];
  }
  model.source = "residual";
  model.rms = std::sqrt(energy / double(n));
  model.innovation_rms = model.rms;
  if (!(energy > 0)) return model;
  // Burg: reflection coefficients minimising the forward and backward prediction errors,
  // always a stable (minimum-phase) filter. Akaike's criterion n ln(E_m) + 2 m picks the order.
  max_order = std::clamp(max_order, 0, static_cast<int>(n / 50));
  std::vector<double> a = {1.0}, best = a;
  double e = energy / double(n), best_aic = double(n) * std::log(e), best_e = e;
  for (int m = 1; m <= max_order; ++m) {
    double num = 0, den = 0;
    for (size_t i = size_t(m); i < n; ++i) {
      num += f[i] * b[i - 1];
      den += f[i] * f[i] + b[i - 1] * b[i - 1];
    }
    if (!(den > 0)) break;
    const double k = -2 * num / den;
    a.push_back(0.0);
    const std::vector<double> old = a;
    for (int i = 0; i <= m; ++i) a[i] = old[i] + k * old[m - i];
    for (size_t i = n - 1; i >= size_t(m); --i) {
      const double fi = f[i] + k * b[i - 1], bi = b[i - 1] + k * f[i];
      f[i] = fi;
      b[i] = bi;
    }
    e *= 1 - k * k;
    const double aic = double(n) * std::log(e) + 2.0 * m;
    if (aic < best_aic) {
      best_aic = aic;
      best = a;
      best_e = e;
    }
  }
  model.ar.assign(best.begin() + 1, best.end());
  model.innovation_rms = std::sqrt(best_e);
  double gain = 1;  // A(1) = sum of the filter's coefficients
  for (double c : model.ar) gain += c;
  // S(0) = sigma_w^2 / A(1)^2 against white noise's rms^2 (both per unit of normalised frequency).
  model.low_frequency_ratio = best_e / std::max(gain * gain, 1e-300) / (model.rms * model.rms);
  return model;
}

Eigen::MatrixXd Whiten(const NoiseModel& model, const Eigen::MatrixXd& x) {
  Eigen::MatrixXd w = x;
  const Eigen::Index n = x.rows();
  // Column by column, lag by lag: contiguous and vectorised (Eigen is column-major).
  for (int k = 1; k <= model.order() && k < n; ++k)
    w.bottomRows(n - k) += model.ar[k - 1] * x.topRows(n - k);
  return w / std::max(model.innovation_rms, 1e-300);
}

Eigen::MatrixXd CovarianceSandwich(const NoiseModel& model, const Eigen::MatrixXd& jacobian) {
  Eigen::MatrixXd z = jacobian;
  const Eigen::Index n = z.rows();
  const int p = model.order();
  for (Eigen::Index j = 0; j < z.cols(); ++j) {  // the recursion runs down each column
    double* c = z.col(j).data();
    for (Eigen::Index t = n - 1; t >= 0; --t) {
      double sum = 0;
      for (int k = 1; k <= p && t + k < n; ++k) sum += model.ar[k - 1] * c[t + k];
      c[t] -= sum;
    }
  }
  const double s2 = model.innovation_rms * model.innovation_rms;
  return s2 * (z.transpose() * z);
}

int DepletionLags(int order) { return 2 * order + 10; }

Eigen::MatrixXd DepletionMeat(const NoiseModel& model,
                              const std::vector<Eigen::MatrixXd>& lagged_gram,
                              const Eigen::MatrixXd& jtj_inverse, size_t samples) {
  const Eigen::Index p = jtj_inverse.rows();
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(p, p);
  const int order = model.order(), lags = static_cast<int>(lagged_gram.size()) - 1;
  if (samples == 0 || lags < order || !(model.innovation_rms > 0)) return meat;
  // The leverage density's lags up to the model's order, eta_k = tr(C G_k) / N.
  std::vector<double> eta(size_t(order) + 1);
  for (int k = 0; k <= order; ++k)
    eta[size_t(k)] =
        (jtj_inverse.array() * lagged_gram[size_t(k)].transpose().array()).sum() / double(samples);
  // On a grid of F + 1 frequencies w_j = pi j / F: the AR density S, the smoothed leverage
  // h_K (at most 0.9: a fit cannot take out more than the band holds) and the depletion's
  // density D = S h_K / (1 - h_K); then its covariance d_k = (1 / pi) int_0^pi D cos(k w) dw
  // by the trapezoidal rule, exact for the trigonometric polynomials of degree below 2F.
  const int grid = 8 * std::max(lags, 64);
  std::vector<double> cosine(size_t(2 * grid));  // cos(pi i / F), i = 0 .. 2F - 1
  for (int i = 0; i < 2 * grid; ++i) cosine[size_t(i)] = std::cos(M_PI * i / grid);
  const auto cos_at = [&](long i) { return cosine[size_t(i % (2 * grid))]; };
  const double s2 = model.innovation_rms * model.innovation_rms;
  std::vector<double> depletion(size_t(grid) + 1);
  for (int j = 0; j <= grid; ++j) {
    double re = 1, im = 0, h = eta[0];
    for (int k = 1; k <= order; ++k) {
      re += model.ar[size_t(k - 1)] * cos_at(long(k) * j);
      im -= model.ar[size_t(k - 1)] * cos_at(long(k) * j + 3 * grid / 2);  // sin = cos(x - pi/2)
      h += 2 * eta[size_t(k)] * cos_at(long(k) * j);
    }
    h = std::clamp(h, 0.0, 0.9);
    depletion[size_t(j)] = s2 / std::max(re * re + im * im, 1e-300) * h / (1 - h);
  }
  for (int k = 0; k <= lags; ++k) {
    double d = 0.5 * (depletion[0] + depletion[size_t(grid)] * cos_at(long(k) * grid));
    for (int j = 1; j < grid; ++j) d += depletion[size_t(j)] * cos_at(long(k) * j);
    d /= grid;
    const Eigen::MatrixXd& g = lagged_gram[size_t(k)];
    meat += k == 0 ? Eigen::MatrixXd(d * g) : Eigen::MatrixXd(d * (g + g.transpose()));
  }
  return meat;
}

}  // namespace pzt::identify
