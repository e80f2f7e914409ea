#pragma once
// A uniformly sampled input reconstructed as a band-limited signal between its samples.
//
// Linear interpolation attenuates a sampled sine by sinc^2(f / fs): 0.7 % at 35 Hz from 750 Hz
// samples, which is a 0.7 % error in the resonant response of a lightly damped oscillator. When
// the true input was band-limited (a multisine, a chirp, a signal through an anti-alias filter)
// the samples determine it between them, and a windowed-sinc interpolator recovers it: the
// Kaiser window (beta 12, 32 taps) keeps the passband flat to ~1e-6 up to 0.37 fs and the images
// below ~1e-6. The interpolator runs once onto a grid 8 times finer than the samples (values and
// slopes); between grid points the input is the cubic Hermite interpolant, whose error is
// ~(2 pi f h)^4 / 384, 2e-6 at 150 Hz from 750 Hz samples.
//
// Outside the log the input holds its end values (Extension::kHold), or repeats with the log's
// length as its period (Extension::kPeriodic: one or more whole periods of a periodic input).

#include <cstddef>
#include <vector>

namespace pzt {

class BandLimitedInput {
 public:
  enum class Extension { kHold, kPeriodic };
  static constexpr int kHalfWidth = 16;  // samples on each side of the interpolation point
  static constexpr int kOversample = 8;  // grid points per sample interval
  static constexpr double kKaiserBeta = 12.0;

  // Samples values[i] at t0_s + i * interval_s; at least 2 samples, interval_s > 0.
  BandLimitedInput(double t0_s, double interval_s, std::vector<double> values,
                   Extension extension = Extension::kHold);

  double t0_s() const { return t0_s_; }
  double interval_s() const { return interval_s_; }
  size_t samples() const { return samples_.size(); }
  const std::vector<double>& sample_values() const { return samples_; }
  Extension extension() const { return extension_; }

  // Index of the first sample whose interval to the previous one differs from the mean
  // interval by more than relative_tolerance of it (times rounded to 9 digits pass), or
  // times.size() when the times are uniform. The reconstruction needs a uniform rate.
  static size_t FirstNonUniformSample(const std::vector<double>& times_s,
                                      double relative_tolerance = 1e-5);

  // Value at time t_s: O(1), the grid is uniform.
  double Value(double t_s) const;

 private:
  double SampleAt(long i) const;  // samples with the extension applied

  double t0_s_, interval_s_, grid_s_;
  std::vector<double> samples_;
  Extension extension_;
  std::vector<double> grid_value_, grid_slope_;  // on t0 + j grid_s, j in [0, n_grid)
};

}  // namespace pzt
