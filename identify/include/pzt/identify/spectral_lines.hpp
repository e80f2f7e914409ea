#pragma once
// Spectral lines in a fit's residual (docs/identify.md, "Spectral lines"): mains hum at 50 or
// 60 Hz and its harmonics, a fan, a pump, or model error repeating with a periodic input.
// The noise model (noise_model.hpp) whitens a line, so the fit and its intervals stay right
// under hum; the lines are found and reported so that a user sees what the sensor picks up.
// Found in the Hann-windowed periodogram against its running median (the level of the noise
// about each bin), at a false-alarm probability of 1e-3 over the whole spectrum, and refined
// by least squares of a sinusoid at the peak's frequency.

#include <string>
#include <vector>

namespace pzt::identify {

struct SpectralLine {
  double frequency_Hz = 0.0;
  double amplitude_m = 0.0;       // of the sinusoid (its RMS is amplitude / sqrt 2)
  double power_over_noise = 0.0;  // the peak's periodogram over the noise about it
  bool mains = false;             // within 0.5 % of a multiple of 50 or 60 Hz
  bool input_harmonic = false;    // within a bin of a multiple of the periodic input's frequency
};

// At most this many lines, the strongest first.
constexpr size_t kMaxSpectralLines = 8;

// The lines of residual (uniformly sampled at rate_Hz). input_period_s > 0: a periodic input's
// period, to mark lines at its harmonics (model error repeats with the input).
std::vector<SpectralLine> FindSpectralLines(const std::vector<double>& residual, double rate_Hz,
                                            double input_period_s = 0.0);

// x without the lines: at each line's frequency, the least-squares sinusoid subtracted.
std::vector<double> RemoveLines(std::vector<double> x, double rate_Hz,
                                const std::vector<SpectralLine>& lines);

// "50 Hz (mains), 20 nm; 150 Hz (mains), 7 nm".
std::string DescribeLines(const std::vector<SpectralLine>& lines);

}  // namespace pzt::identify
