#pragma once
// The anti-alias filter of a decimating data acquisition, as seen at the output sample rate.
//
// Simulators and instruments that sample at a high rate and decimate (MATLAB's
// decimate(x, r, 30, 'fir'), one linear-phase Hamming FIR of order 30 and cutoff 1/r of Nyquist
// per stage, delay compensated) deliver a low-pass filtered output: the Noel-Schoukens
// benchmark decimates 15 kHz by 2, 2 and 5, which changes its 750 Hz output by -2.4e-4 at 35 Hz,
// +1.3e-3 at 150 Hz and -20 % at 300 Hz. A model compared with such data should be filtered the
// same way. At the output rate fs the chain acts (for content below ~0.4 fs) as a symmetric FIR
// y[i] = g0 x[i] + sum_k gk (x[i-k] + x[i+k]), fitted here by least squares to the chain's
// frequency response over [0, 0.4 fs]: within 1e-5 there with 12 taps a side.

#include <algorithm>
#include <string>
#include <vector>

namespace pzt {

class ZeroPhaseFir {
 public:
  explicit ZeroPhaseFir(std::vector<double> taps) : taps_(std::move(taps)) {}
  const std::vector<double>& taps() const { return taps_; }  // g0, g1, ..., gK
  double Response(double f_over_fs) const;                   // real: the filter is zero-phase

  // Filters x into out (resized). Before the first and after the last sample the signal holds
  // its end values, or repeats with period x.size() when periodic.
  template <typename T>
  void Apply(const std::vector<T>& x, bool periodic, std::vector<T>* out) const {
    const long n = static_cast<long>(x.size());
    const int K = static_cast<int>(taps_.size()) - 1;
    out->resize(x.size());
    for (long i = 0; i < n; ++i) {
      T sum = taps_[0] * x[i];
      for (int k = 1; k <= K; ++k) {
        long a = i - k, b = i + k;
        if (periodic) {
          a = ((a % n) + n) % n;
          b = b % n;
        } else {
          a = std::max(a, 0L);
          b = std::min(b, n - 1);
        }
        sum += taps_[k] * (x[a] + x[b]);
      }
      (*out)[i] = sum;
    }
  }

 private:
  std::vector<double> taps_;
};

// Frequency response at f [Hz] of decimate-style stages (factors in order) ending at the output
// rate output_rate_Hz, each a Hamming-windowed FIR of the given order with cutoff 1/r of its
// input's Nyquist and unit gain at DC.
double DecimationChainResponse(const std::vector<int>& factors, int order, double output_rate_Hz,
                               double f_Hz);

// The chain's equivalent at the output rate (see above).
ZeroPhaseFir DecimationChainEquivalent(const std::vector<int>& factors, int order = 30,
                                       int half_width = 12);

// Output filters by name: "none" (empty taps: no filter) or "benchmark-decimation" (the
// Noel-Schoukens chain 2-2-5, order 30). Throws InvalidArgument listing the names.
ZeroPhaseFir OutputFilterByName(const std::string& name);
const std::vector<std::string>& OutputFilterNames();

}  // namespace pzt
