#pragma once
// A noise level that does not come from the fit's residual (docs/identify.md, "Noise model"):
// the sensor's noise as the user knows it (--sensor-noise RMS[:BANDWIDTH_HZ]), or, when the
// input is periodic, the noise from differences of the output between periods: the stage's
// response repeats with its input, so y(t + P) - y(t) holds only the noise (twice its
// variance), whatever model is fitted. The residual's noise model (noise_model.hpp) takes all
// of the residual for noise; held against an independent level over the same band, a residual
// well above it is model error the misfit test's families may not span, and a residual well
// below a given sensor noise says the given number does not describe this log.

#include <cstddef>
#include <string>
#include <vector>

#include "pzt/identify/noise_model.hpp"
#include "pzt/identify/spectral_lines.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::identify {

struct IndependentNoise {
  // "user" (IdentifyOptions::sensor_noise_m), "period-to-period", or "none".
  std::string source = "none";
  std::string method;  // how it was measured, for fit.json and the message
  double rms_m = 0.0;  // over [band_low_Hz, band_high_Hz]
  double band_low_Hz = 0.0, band_high_Hz = 0.0;
  size_t period_samples = 0;  // period-to-period: the input's period
  size_t pairs = 0;           // ... and the sample pairs differenced
  // The residual's noise model over the same band, and its ratio to rms_m.
  double residual_rms_m = 0.0;
  double ratio = 0.0;
  // The ratio beyond which the residual holds more than the noise (and its inverse below which
  // a given sensor noise is more than the log's).
  double critical_ratio = 0.0;
  bool excess() const { return source != "none" && ratio > critical_ratio; }
  bool below() const { return source == "user" && ratio > 0 && ratio < 1.0 / critical_ratio; }
  // The residual's RMS beyond the noise, sqrt(residual^2 - noise^2) (0 when below it).
  double excess_rms_m() const;
  // "period-to-period differences (period 2000 samples, 3 periods): 10.1 nm RMS above 50 Hz;
  // the residual's noise model 10.2 nm there (ratio 1.01, critical 1.12)".
  std::string Describe() const;
};

// The relative tolerance of an independent noise level before statistics: a datasheet's or a
// lab's RMS is known to about 10 %, and the period-to-period estimate's differences keep the
// part of slow noise correlated over a period.
constexpr double kIndependentNoiseTolerance = 0.1;

// The input's period in samples: the shortest lag P (at least 10 samples, at most a third of
// the samples after the first tenth) at which the input after the first tenth of the log
// repeats within 1 % of its RMS. 0: not periodic (or not uniformly sampled).
size_t InputPeriod_samples(const StageLog& log);

// The noise from the output's differences between periods over the log's fitted samples (from
// `skip`), leaving out the first period after the first tenth (a start-up transient):
// "period-to-period", or "none" when the input is not periodic over at least 3 periods.
// The band is from max(10 / period, rate / 200) to the Nyquist frequency: the differences
// cancel noise slower than a period, and their spectrum, 2 (1 - cos(2 pi f P)) S(f), averages
// to 2 S(f) only over bands much wider than 1 / P.
// Lines of the residual that do not repeat with the period are taken out of the differences.
IndependentNoise PeriodToPeriodNoise(const StageLog& log, size_t skip,
                                     const std::vector<SpectralLine>& lines = {});

// The user's sensor noise: rms_m over [0, bandwidth_Hz] (0: up to the Nyquist frequency).
IndependentNoise UserNoise(double rms_m, double bandwidth_Hz, double rate_Hz);

// Fills the residual's side: its noise model's RMS over the noise's band, the ratio, and the
// critical ratio (1 + kIndependentNoiseTolerance + 3.29 standard errors of the two RMS
// estimates from fitted_samples and the pairs).
void CompareWithResidual(const NoiseModel& residual_m, size_t fitted_samples,
                         IndependentNoise* noise);

// The RMS of the noise model (in its units) over [low_Hz, high_Hz].
double BandRms(const NoiseModel& model, double low_Hz, double high_Hz);

}  // namespace pzt::identify
