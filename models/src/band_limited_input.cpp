#include "pzt/models/band_limited_input.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "pzt/core/errors.hpp"

namespace pzt {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct KernelValue {
  double value, slope;  // w(x) and dw/dx
};

// Kaiser-windowed sinc of half-width W at x (samples), |x| <= W.
KernelValue WindowedSinc(double x) {
  const double W = BandLimitedInput::kHalfWidth;
  const double beta = BandLimitedInput::kKaiserBeta;
  const double i0_beta = std::cyl_bessel_i(0.0, beta);
  double sinc = 1.0, dsinc = 0.0;
  if (std::abs(x) > 1e-12) {
    sinc = std::sin(kPi * x) / (kPi * x);
    dsinc = (std::cos(kPi * x) - sinc) / x;
  }
  const double r2 = std::min(1.0, (x / W) * (x / W));
  const double s = std::sqrt(1.0 - r2);
  const double window = std::cyl_bessel_i(0.0, beta * s) / i0_beta;
  // d/dx I0(beta s) = I1(beta s) beta ds/dx, ds/dx = -x / (W^2 s); I1(beta s) / s -> beta / 2.
  const double i1_over_s = s > 1e-9 ? std::cyl_bessel_i(1.0, beta * s) / s : 0.5 * beta;
  const double dwindow = -i1_over_s * beta * x / (W * W) / i0_beta;
  return {sinc * window, dsinc * window + sinc * dwindow};
}

}  // namespace

BandLimitedInput::BandLimitedInput(double t0_s, double interval_s, std::vector<double> values,
                                   Extension extension)
    : t0_s_(t0_s),
      interval_s_(interval_s),
      grid_s_(interval_s / kOversample),
      samples_(std::move(values)),
      extension_(extension) {
  if (samples_.size() < 2)
    ThrowViolation("BandLimitedInput::samples", samples_.size(), "at least 2 samples");
  if (!(interval_s > 0) || !std::isfinite(interval_s))
    ThrowViolation("BandLimitedInput::interval_s", interval_s, "interval_s > 0");
  // Weights for each fractional position f = q / kOversample: taps at sample offsets
  // k = -W + 1 .. W from the integer part, x = f - k. Normalised so that a constant input stays
  // exactly constant (the window leaves a ~1e-7 ripple in the sum).
  constexpr int kTaps = 2 * kHalfWidth;
  std::array<std::array<double, kTaps>, kOversample> w_value, w_slope;
  for (int q = 0; q < kOversample; ++q) {
    const double f = double(q) / kOversample;
    double sum = 0.0, slope_sum = 0.0;
    for (int k = -kHalfWidth + 1; k <= kHalfWidth; ++k) {
      const KernelValue w = WindowedSinc(f - k);
      w_value[q][k + kHalfWidth - 1] = w.value;
      w_slope[q][k + kHalfWidth - 1] = w.slope;
      sum += w.value;
      slope_sum += w.slope;
    }
    for (int j = 0; j < kTaps; ++j) {
      w_value[q][j] /= sum;
      w_slope[q][j] -= slope_sum / kTaps;
    }
  }
  const long n = static_cast<long>(samples_.size());
  const long n_grid =
      extension_ == Extension::kPeriodic ? n * kOversample + 1 : (n - 1) * kOversample + 1;
  grid_value_.resize(n_grid);
  grid_slope_.resize(n_grid);
  for (long j = 0; j < n_grid; ++j) {
    const long base = j / kOversample;
    const int q = static_cast<int>(j % kOversample);
    double value = 0.0, slope = 0.0;
    for (int k = -kHalfWidth + 1; k <= kHalfWidth; ++k) {
      const double s = SampleAt(base + k);
      value += w_value[q][k + kHalfWidth - 1] * s;
      slope += w_slope[q][k + kHalfWidth - 1] * s;
    }
    // x = f - k grows with t, so dw(t)/dt = w'(x) / interval.
    grid_value_[j] = value;
    grid_slope_[j] = slope / interval_s_;
  }
}

size_t BandLimitedInput::FirstNonUniformSample(const std::vector<double>& t,
                                               double relative_tolerance) {
  if (t.size() < 2) return t.size();
  const double mean = (t.back() - t.front()) / double(t.size() - 1);
  for (size_t i = 1; i < t.size(); ++i)
    if (!(std::abs(t[i] - t[i - 1] - mean) <= relative_tolerance * mean)) return i;
  return t.size();
}

double BandLimitedInput::SampleAt(long i) const {
  const long n = static_cast<long>(samples_.size());
  if (extension_ == Extension::kPeriodic) return samples_[((i % n) + n) % n];
  return samples_[std::clamp(i, 0L, n - 1)];
}

double BandLimitedInput::Value(double t_s) const {
  double position = (t_s - t0_s_) / grid_s_;
  const long last = static_cast<long>(grid_value_.size()) - 1;
  if (extension_ == Extension::kPeriodic) {
    position = std::fmod(position, double(last));
    if (position < 0) position += double(last);
  } else {
    if (position <= 0) return samples_.front();
    if (position >= double(last)) return samples_.back();
  }
  const long j = std::min(static_cast<long>(position), last - 1);
  const double s = position - double(j);
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * grid_value_[j] + (s3 - 2 * s2 + s) * grid_s_ * grid_slope_[j] +
         (-2 * s3 + 3 * s2) * grid_value_[j + 1] + (s3 - s2) * grid_s_ * grid_slope_[j + 1];
}

}  // namespace pzt
