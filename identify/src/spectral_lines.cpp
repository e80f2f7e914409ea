#include "pzt/identify/spectral_lines.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

#include <unsupported/Eigen/FFT>

namespace pzt::identify {

namespace {

// The least-squares sinusoid a cos(w i) + b sin(w i) in x at w (rad per sample): its explained
// energy, and its amplitude through *amplitude. Cosine and sine by rotation, not per sample.
double Sinusoid(const std::vector<double>& x, double w, double* amplitude,
                std::vector<double>* remove = nullptr) {
  double scc = 0, sss = 0, scs = 0, sxc = 0, sxs = 0;
  const std::complex<double> step = std::polar(1.0, w);
  std::complex<double> z = 1.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double c = z.real(), s = z.imag();
    scc += c * c, sss += s * s, scs += c * s, sxc += x[i] * c, sxs += x[i] * s;
    z *= step;
    if (i % 1024 == 1023) z /= std::abs(z);  // keep it on the unit circle
  }
  const double det = scc * sss - scs * scs;
  if (!(det > 0)) return 0.0;
  const double a = (sss * sxc - scs * sxs) / det, b = (scc * sxs - scs * sxc) / det;
  if (amplitude) *amplitude = std::hypot(a, b);
  if (remove) {
    z = 1.0;
    for (size_t i = 0; i < remove->size(); ++i) {
      (*remove)[i] -= a * z.real() + b * z.imag();
      z *= step;
      if (i % 1024 == 1023) z /= std::abs(z);
    }
  }
  return a * sxc + b * sxs;
}

bool NearMultiple(double f, double base, double tolerance) {
  const double k = std::round(f / base);
  return k >= 1 && std::abs(f - k * base) <= tolerance;
}

}  // namespace

std::vector<SpectralLine> FindSpectralLines(const std::vector<double>& residual, double rate_Hz,
                                            double input_period_s) {
  std::vector<SpectralLine> lines;
  const size_t n = residual.size();
  if (n < 256 || !(rate_Hz > 0)) return lines;
  double mean = 0;
  for (double v : residual) mean += v / double(n);
  std::vector<double> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = residual[i] - mean;
  size_t size = 1;
  while (size < n) size *= 2;
  std::vector<double> windowed(size, 0.0);
  for (size_t i = 0; i < n; ++i)
    windowed[i] = x[i] * 0.5 * (1 - std::cos(2 * M_PI * double(i) / double(n - 1)));
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spectrum;
  fft.fwd(spectrum, windowed);
  const size_t bins = size / 2;
  std::vector<double> power(bins);
  for (size_t k = 0; k < bins; ++k) power[k] = std::norm(spectrum[k]);
  // The noise about each bin: the running median over +-half bins, over ln 2 (the median of
  // an exponential variable, as a periodogram bin of noise is, is ln 2 times its mean).
  const size_t half = 64, pad = size / n + 1;  // pad: bins per independent bin, rounded up
  // Every 8th bin's median serves its 8 neighbours (the noise varies over many more bins).
  std::vector<double> ratio(bins, 0.0), around;
  const size_t every = 8;
  for (size_t centre = every / 2; centre < bins + every / 2; centre += every) {
    const size_t k = std::min(centre, bins - 1);
    const size_t lo = k > half ? k - half : 1, hi = std::min(bins, k + half + 1);
    around.assign(power.begin() + long(lo), power.begin() + long(hi));
    std::nth_element(around.begin(), around.begin() + long(around.size() / 2), around.end());
    const double noise = around[around.size() / 2] / std::log(2.0);
    for (size_t j = centre - every / 2; j < std::min(bins, centre + every / 2); ++j)
      ratio[j] = j > 0 && noise > 0 ? power[j] / noise : 0.0;
  }
  // Noise exceeds t in a bin with probability exp(-t): at 1e-3 over the independent bins.
  const double threshold = std::log(0.5 * double(n) / 1e-3);
  std::vector<size_t> peaks;
  for (size_t k = 1; k + 1 < bins; ++k) {
    if (ratio[k] <= threshold) continue;
    bool top = true;
    for (size_t j = k > 2 * pad ? k - 2 * pad : 1; j <= std::min(bins - 1, k + 2 * pad); ++j)
      top = top && (j == k || power[j] < power[k] || (power[j] == power[k] && j > k));
    if (top) peaks.push_back(k);
  }
  std::sort(peaks.begin(), peaks.end(), [&](size_t a, size_t b) { return ratio[a] > ratio[b]; });
  if (peaks.size() > kMaxSpectralLines) peaks.resize(kMaxSpectralLines);
  const double bin_Hz = rate_Hz / double(n);
  for (size_t k : peaks) {
    // Golden-section search of the least-squares frequency within a bin of the peak's.
    const double to_w = 2 * M_PI / rate_Hz;
    double a = (double(k) * rate_Hz / double(size) - bin_Hz), b = a + 2 * bin_Hz;
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = Sinusoid(x, c * to_w, nullptr), fd = Sinusoid(x, d * to_w, nullptr);
    for (int it = 0; it < 30; ++it) {
      if (fc > fd) {
        b = d, d = c, fd = fc, c = b - g * (b - a), fc = Sinusoid(x, c * to_w, nullptr);
      } else {
        a = c, c = d, fc = fd, d = a + g * (b - a), fd = Sinusoid(x, d * to_w, nullptr);
      }
    }
    SpectralLine line;
    line.frequency_Hz = 0.5 * (a + b);
    Sinusoid(x, line.frequency_Hz * to_w, &line.amplitude_m);
    line.power_over_noise = ratio[k];
    const double tolerance = std::max(0.005 * line.frequency_Hz, bin_Hz);
    line.mains = NearMultiple(line.frequency_Hz, 50.0, tolerance) ||
                 NearMultiple(line.frequency_Hz, 60.0, tolerance);
    line.input_harmonic =
        input_period_s > 0 && NearMultiple(line.frequency_Hz, 1.0 / input_period_s, bin_Hz);
    lines.push_back(line);
  }
  return lines;
}

std::vector<double> RemoveLines(std::vector<double> x, double rate_Hz,
                                const std::vector<SpectralLine>& lines) {
  for (const SpectralLine& l : lines) {
    const std::vector<double> before = x;
    Sinusoid(before, 2 * M_PI * l.frequency_Hz / rate_Hz, nullptr, &x);
  }
  return x;
}

std::string DescribeLines(const std::vector<SpectralLine>& lines) {
  std::string text;
  for (const SpectralLine& l : lines) {
    char one[160];
    std::snprintf(
        one, sizeof one, "%.4g Hz%s%s, amplitude %.3g m", l.frequency_Hz, l.mains ? " (mains)" : "",
        l.input_harmonic ? " (a harmonic of the periodic input: model error?)" : "", l.amplitude_m);
    text += (text.empty() ? "" : "; ") + std::string(one);
  }
  return text;
}

}  // namespace pzt::identify
