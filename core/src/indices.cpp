#include "pzt/core/indices.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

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

void ThrowCompositeIndexAccess(IndexKind kind) {
  throw InvalidArgument("index " + IndexName(kind) +
                        " is a composite: read it with Get(kind, weights), not operator[]");
}

const std::vector<IndexKind>& AllIndexKinds() {
  static const std::vector<IndexKind> kinds = [] {
    std::vector<IndexKind> out;
    for (const IndexSpec& s : kIndexSpecs) out.push_back(s.kind);
    return out;
  }();
  return kinds;
}

std::string IndexName(IndexKind kind) { return std::string(Spec(kind).name); }

std::string IndexNameList(const std::string& last) {
  std::string out;
  for (int i = 0; i < kIndexCount; ++i)
    out += (i == 0 ? "" : i + 1 == kIndexCount ? last : ", ") + std::string(kIndexSpecs[i].name);
  return out;
}

IndexKind ParseIndexKind(const std::string& name) {
  const std::string n = Lower(name);
  for (const IndexSpec& s : kIndexSpecs)
    if (Lower(std::string(s.name)) == n) return s.kind;
  for (const IndexSpec& s : kIndexSpecs) {
    std::istringstream aliases{std::string(s.aliases)};
    for (std::string alias; aliases >> alias;)
      if (alias == n) return s.kind;
  }
  throw InvalidArgument("unknown index '" + name + "'; valid: " + IndexNameList());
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
    for (int slot = 0; slot < kIntegralIndexCount; ++slot) {
      const IndexSpec& spec = IntegralSpec(slot);
      out.integral[slot] += 0.5 * dt *
                            (WeightedIntegrand(spec, 1.0, t[i], e[i]) +
                             WeightedIntegrand(spec, 1.0, t[i - 1], e[i - 1]));
    }
  }
  return out;
}

}  // namespace pzt
