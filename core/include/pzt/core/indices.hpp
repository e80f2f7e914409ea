#pragma once
// Performance indices of a tracking error (thesis section 5.3.1) over the simulated horizon:
//   IAE = int |e| dt   ISE = int e^2 dt   ITAE = int t |e| dt   ITSE = int t e^2 dt
// and the thesis' "ITSE+AE", which it never defines: we take w_itse ITSE + w_iae IAE, with
// both weights 1 by default.

#include <string>
#include <vector>

namespace pzt {

enum class IndexKind { kIAE, kISE, kITAE, kITSE, kITSEPlusAE };

// Unit of the error the indices integrate. The thesis' gains act on e in volts.
enum class ErrorUnit { kVolt, kMetre, kMicrometre };

struct CompositeWeights {
  double itse = 1.0;  // weight of ITSE in ITSE+AE
  double iae = 1.0;   // weight of IAE in ITSE+AE
  void Validate() const;
};

// Integrals of the error in the unit they were computed in.
template <typename T>
struct IndicesT {
  T iae = T(0.0);
  T ise = T(0.0);
  T itae = T(0.0);
  T itse = T(0.0);

  T Get(IndexKind kind, const CompositeWeights& w = {}) const {
    switch (kind) {
      case IndexKind::kIAE:
        return iae;
      case IndexKind::kISE:
        return ise;
      case IndexKind::kITAE:
        return itae;
      case IndexKind::kITSE:
        return itse;
      case IndexKind::kITSEPlusAE:
        return w.itse * itse + w.iae * iae;
    }
    return iae;
  }
  // Indices of the same error expressed in another unit: e' = factor e.
  IndicesT Scaled(double factor) const {
    return {iae * factor, ise * (factor * factor), itae * factor, itse * (factor * factor)};
  }
};
using Indices = IndicesT<double>;

const std::vector<IndexKind>& AllIndexKinds();
std::string IndexName(IndexKind kind);  // "IAE", ..., "ITSE+AE"
// Case-insensitive; accepts "itse+ae", "itseae", "itse_ae". Unknown names list the valid ones.
IndexKind ParseIndexKind(const std::string& name);
ErrorUnit ParseErrorUnit(const std::string& name);  // "V", "m", "um"
std::string ErrorUnitName(ErrorUnit unit);
// Factor from an error in volts to the unit, for a stage with coefficient d [m/V].
double ErrorUnitFactor(ErrorUnit unit, double d_m_per_V);

// Indices of a sampled error by the trapezoidal rule, for logs and discrete controllers.
Indices IndicesFromSamples(const std::vector<double>& t_s, const std::vector<double>& e);

}  // namespace pzt
