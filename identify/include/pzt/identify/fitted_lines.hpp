#pragma once
// Spectral lines fitted as nuisance sinusoids (IdentifyOptions::fit_lines, `pzt identify
// --fit-lines`; docs/identify.md, "Spectral lines"): the lines the residual shows
// (spectral_lines.hpp; not those at a periodic input's harmonics, which are model error, unless
// at a multiple of 50 or 60 Hz too) get an
// amplitude and a phase per log. They enter the output linearly, so the fit alternates: the
// model on the logs less the lines, the lines by linear least squares on the logs less the
// model, until the lines no longer move (block coordinate descent on the joint least squares;
// a few rounds, as mains hum is nearly orthogonal to a stage's response).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pzt/identify/noise_model.hpp"

namespace pzt::identify {

struct FittedLine {
  double frequency_Hz = 0.0;
  // a cos(2 pi f (t - t0)) + b sin(2 pi f (t - t0)) = amplitude cos(2 pi f (t - t0) + phase),
  // t0 the log's first fitted sample's time.
  double cosine_m = 0.0, sine_m = 0.0;
  double amplitude_m = 0.0, phase_rad = 0.0;
  // The amplitude's standard error and 95 % interval under the log's noise model (the
  // sandwich of the sinusoids' least squares), the low end at least 0.
  double amplitude_std_error_m = 0.0, amplitude_ci_low_m = 0.0, amplitude_ci_high_m = 0.0;
};

// The least-squares sinusoids at frequencies_Hz (jointly) in x sampled at times t_s (the
// sinusoids' origin t_s[0]); their intervals under noise (in x's units; none: white noise of
// x's RMS about the fit).
std::vector<FittedLine> FitLines(const std::vector<double>& x, const std::vector<double>& t_s,
                                 const std::vector<double>& frequencies_Hz,
                                 const NoiseModel& noise);

// "50 Hz: 20.1 nm (95 %: 19.6 - 20.6 nm); 150 Hz: ...".
std::string DescribeFittedLines(const std::vector<FittedLine>& lines);

// The lines' sum at time t_s (origin t0_s).
double LinesAt(const std::vector<FittedLine>& lines, double t_s, double t0_s);

}  // namespace pzt::identify
