#include "pzt/core/indices.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "pzt/core/errors.hpp"

namespace pzt {

namespace {
std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
}  // namespace

void CompositeWeights::Validate() const {
  if (!(std::isfinite(itse) && itse >= 0))
    ThrowViolation("CompositeWeights::itse", itse, "finite and >= 0");
  if (!(std::isfinite(iae) && iae >= 0))
    ThrowViolation("CompositeWeights::iae", iae, "finite and >= 0");
  if (itse + iae <= 0) ThrowViolation("CompositeWeights::itse + iae", itse + iae, "> 0");
}

const std::vector<IndexKind>& AllIndexKinds() {
  static const std::vector<IndexKind> kinds = {IndexKind::kIAE, IndexKind::kISE, IndexKind::kITAE,
                                               IndexKind::kITSE, IndexKind::kITSEPlusAE};
  return kinds;
}

std::string IndexName(IndexKind kind) {
  switch (kind) {
    case IndexKind::kIAE:
      return "IAE";
    case IndexKind::kISE:
      return "ISE";
    case IndexKind::kITAE:
      return "ITAE";
    case IndexKind::kITSE:
      return "ITSE";
    case IndexKind::kITSEPlusAE:
      return "ITSE+AE";
  }
  return "?";
}

IndexKind ParseIndexKind(const std::string& name) {
  const std::string n = Lower(name);
  for (IndexKind k : AllIndexKinds())
    if (Lower(IndexName(k)) == n) return k;
  if (n == "itseae" || n == "itse_ae" || n == "itse-ae") return IndexKind::kITSEPlusAE;
  throw InvalidArgument("unknown index '" + name + "'; valid: IAE, ISE, ITAE, ITSE, ITSE+AE");
}

ErrorUnit ParseErrorUnit(const std::string& name) {
  const std::string n = Lower(name);
  if (n == "v" || n == "volt") return ErrorUnit::kVolt;
  if (n == "m" || n == "metre" || n == "meter") return ErrorUnit::kMetre;
  if (n == "um" || n == "micrometre" || n == "micrometer") return ErrorUnit::kMicrometre;
  throw InvalidArgument("unknown error unit '" + name + "'; valid: V, m, um");
}

std::string ErrorUnitName(ErrorUnit unit) {
  switch (unit) {
    case ErrorUnit::kVolt:
      return "V";
    case ErrorUnit::kMetre:
      return "m";
    case ErrorUnit::kMicrometre:
      return "um";
  }
  return "?";
}

double ErrorUnitFactor(ErrorUnit unit, double d_m_per_V) {
  switch (unit) {
    case ErrorUnit::kVolt:
      return 1.0;
    case ErrorUnit::kMetre:
      return d_m_per_V;
    case ErrorUnit::kMicrometre:
      return d_m_per_V * 1e6;
  }
  return 1.0;
}

Indices IndicesFromSamples(const std::vector<double>& t, const std::vector<double>& e) {
  if (t.size() != e.size()) throw InvalidArgument("IndicesFromSamples: t and e differ in length");
  Indices out;
  for (size_t i = 1; i < t.size(); ++i) {
    const double dt = t[i] - t[i - 1];
    out.iae += 0.5 * dt * (std::abs(e[i]) + std::abs(e[i - 1]));
    out.ise += 0.5 * dt * (e[i] * e[i] + e[i - 1] * e[i - 1]);
    out.itae += 0.5 * dt * (t[i] * std::abs(e[i]) + t[i - 1] * std::abs(e[i - 1]));
    out.itse += 0.5 * dt * (t[i] * e[i] * e[i] + t[i - 1] * e[i - 1] * e[i - 1]);
  }
  return out;
}

}  // namespace pzt
