#include "pzt/identify/independent_noise.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pzt/identify/spectral_lines.hpp"

namespace pzt::identify {

namespace {

// Sum of (u[i + lag] - u[i])^2 over i in [from, n - lag), stopping once it exceeds `stop`.
double Mismatch(const std::vector<double>& u, size_t from, size_t lag, double stop) {
  double sum = 0.0;
  for (size_t i = from; i + lag < u.size() && sum <= stop; ++i) {
    const double d = u[i + lag] - u[i];
    sum += d * d;
  }
  return sum;
}

// Whether the log's sample instants are uniform within 1 % of the median interval (a shift
// by P samples is then a shift by P intervals).
bool Uniform(const StageLog& log) {
  const double dt = log.MedianInterval_s();
  for (size_t i = 1; i < log.size(); ++i)
    if (std::abs(log.t_s[i] - log.t_s[i - 1] - dt) > 0.01 * dt) return false;
  return dt > 0;
}

}  // namespace

double IndependentNoise::excess_rms_m() const {
  return residual_rms_m > rms_m ? std::sqrt(residual_rms_m * residual_rms_m - rms_m * rms_m) : 0;
}

std::string IndependentNoise::Describe() const {
  if (source == "none") return "no independent noise level";
  char text[400];
  std::snprintf(text, sizeof text,
                "%s: %.3g m RMS over %.3g-%.3g Hz; the residual's noise model %.3g m there "
                "(ratio %.3g, critical %.3g)",
                method.c_str(), rms_m, band_low_Hz, band_high_Hz, residual_rms_m, ratio,
                critical_ratio);
  return text;
}

size_t InputPeriod_samples(const StageLog& log) {
  const std::vector<double>& u = log.u_V;
  const size_t n = u.size(), from = n / 10;
  if (n < 100 || !Uniform(log)) return 0;
  double mean = 0.0, var = 0.0;
  for (size_t i = from; i < n; ++i) mean += u[i] / double(n - from);
  for (size_t i = from; i < n; ++i) var += (u[i] - mean) * (u[i] - mean) / double(n - from);
  if (!(var > 0)) return 0;
  const size_t longest = (n - from) / 3;
  // The lag where the input decorrelates (mean squared difference beyond its variance): a
  // slow input repeats itself within 1 % over short lags without being periodic.
  size_t lag = 10;
  while (lag <= longest && Mismatch(u, from, lag, INFINITY) / double(n - from - lag) <= var)
    lag *= 2;
  // From the last lag within the variance: the period may lie between it and the first beyond.
  for (lag = std::max<size_t>(10, lag / 2); lag <= longest; ++lag) {
    const double allowed = 1e-4 * var * double(n - from - lag);
    if (Mismatch(u, from, lag, allowed) > allowed) continue;
    // Lags next to the period repeat within 1 % too (a sample of a slow input's slope):
    // the least mismatch near the first lag that passes.
    size_t best = lag;
    double least = INFINITY;
    for (size_t p = lag; p <= std::min(longest, lag + std::max<size_t>(3, lag / 50)); ++p) {
      const double m = Mismatch(u, from, p, INFINITY) / double(n - from - p);
      if (m < least) least = m, best = p;
    }
    return best;
  }
  return 0;
}

IndependentNoise PeriodToPeriodNoise(const StageLog& log, size_t skip,
                                     const std::vector<SpectralLine>& lines) {
  IndependentNoise noise;
  const size_t period = InputPeriod_samples(log), n = log.size();
  if (period == 0) return noise;
  const size_t first = std::max(skip, n / 10) + period;  // after the first period
  if (first + period >= n || n - first - period < period) return noise;
  std::vector<double> d;
  for (size_t i = first; i + period < n; ++i)
    d.push_back((log.y_m[i + period] - log.y_m[i]) / std::sqrt(2.0));
  const double rate_Hz = 1.0 / log.MedianInterval_s();
  // The mean difference (a drift over one period) is removed by the AR model's mean; a line
  // that does not repeat with the period is left in the differences, and taken out.
  const NoiseModel model = FitNoiseModel(RemoveLines(d, rate_Hz, lines), rate_Hz);
  noise.source = "period-to-period";
  noise.period_samples = period;
  noise.pairs = d.size();
  noise.band_low_Hz = std::max(10.0 * rate_Hz / double(period), rate_Hz / 200.0);
  noise.band_high_Hz = 0.5 * rate_Hz;
  noise.rms_m = BandRms(model, noise.band_low_Hz, noise.band_high_Hz);
  char text[200];
  std::snprintf(text, sizeof text,
                "period-to-period differences of the output (the input repeats every %zu "
                "samples; %zu pairs after the first period)",
                period, d.size());
  noise.method = text;
  return noise;
}

IndependentNoise UserNoise(double rms_m, double bandwidth_Hz, double rate_Hz) {
  IndependentNoise noise;
  if (!(rms_m > 0)) return noise;
  noise.source = "user";
  noise.rms_m = rms_m;
  noise.band_high_Hz = bandwidth_Hz > 0 ? std::min(bandwidth_Hz, 0.5 * rate_Hz) : 0.5 * rate_Hz;
  noise.method = bandwidth_Hz > 0 ? "the given sensor noise (--sensor-noise RMS:BANDWIDTH_HZ)"
                                  : "the given sensor noise (--sensor-noise)";
  return noise;
}

double BandRms(const NoiseModel& model, double low_Hz, double high_Hz) {
  if (!(model.rms > 0) || !(high_Hz > low_Hz) || model.rate_Hz <= 0) return 0.0;
  // The one-sided density is rms^2 DensityRatio(f) / (rate / 2); the trapezoidal rule on a
  // grid finer than the AR model's resolution (rate / order).
  const int steps = 400;
  const double h = (high_Hz - low_Hz) / steps;
  double integral = 0.0;
  for (int k = 0; k <= steps; ++k)
    integral += (k == 0 || k == steps ? 0.5 : 1.0) * model.DensityRatio(low_Hz + k * h) * h;
  return model.rms * std::sqrt(integral / (0.5 * model.rate_Hz));
}

void CompareWithResidual(const NoiseModel& residual_m, size_t fitted_samples,
                         IndependentNoise* noise) {
  if (noise->source == "none" || residual_m.source == "none") return;
  noise->residual_rms_m = BandRms(residual_m, noise->band_low_Hz, noise->band_high_Hz);
  noise->ratio = noise->rms_m > 0 ? noise->residual_rms_m / noise->rms_m : 0.0;
  // An RMS over a band of width B from T seconds has ~2 B T degrees of freedom; its relative
  // standard error is 1 / sqrt(2 dof).
  const double fraction =
      (noise->band_high_Hz - noise->band_low_Hz) / std::max(0.5 * residual_m.rate_Hz, 1e-300);
  double relative_var = 1.0 / (2.0 * std::max(1.0, fraction * double(fitted_samples)));
  if (noise->source == "period-to-period")
    relative_var += 1.0 / (2.0 * std::max(1.0, fraction * double(noise->pairs)));
  noise->critical_ratio = 1.0 + kIndependentNoiseTolerance + 3.29 * std::sqrt(relative_var);
}

}  // namespace pzt::identify
