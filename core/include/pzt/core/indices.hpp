#pragma once
// Performance indices of a tracking error (thesis section 5.3.1) over the simulated horizon,
// defined once, in kIndexSpecs below: every integration path (the stage loop's quadrature
// states under any integrator, exponential collocation's exact moments, the sampled-data
// loop's closed forms and quadrature, the trapezoidal rule of logs), the names parse errors and
// help list, and the JSON outputs read the table. An index is either an integral
//   int t^time_power |e|^error_power dt
// (IAE, ISE, ITAE, ITSE, IT2AE) or a weighted sum of integral ones (the thesis' "ITSE+AE",
// which it never defines: we take w_itse ITSE + w_iae IAE, both weights 1 by default).
//
// Adding an index: its enumerator in IndexKind and its row in kIndexSpecs (same order), and a
// row in the EveryIndexOnEveryIntegrator test (tests/core/every_index_test.cpp).

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "pzt/core/scalar.hpp"

namespace pzt {

enum class IndexKind { kIAE, kISE, kITAE, kITSE, kITSEPlusAE, kIT2AE };

// Unit of the error the indices integrate. The thesis' gains act on e in volts.
enum class ErrorUnit { kVolt, kMetre, kMicrometre };

struct CompositeWeights {
  double itse = 1.0;  // weight of ITSE in ITSE+AE
  double iae = 1.0;   // weight of IAE in ITSE+AE
  void Validate() const;
};

// One term of a composite index: an integral index times a weight from CompositeWeights.
struct IndexTerm {
  IndexKind index = IndexKind::kIAE;
  double CompositeWeights::*weight = nullptr;  // null: no term
};

struct IndexSpec {
  IndexKind kind;
  std::string_view name;     // as printed, parsed case-insensitively
  std::string_view aliases;  // other spellings the parser accepts, space-separated
  int time_power = 0;        // integral indices: int t^time_power |e|^error_power dt
  int error_power = 0;       // 1 or 2; 0 for a composite
  // Whether the adaptive integrators' step-size control watches this index's quadrature. The
  // four thesis integrals do; one added with `true` changes every other index's value in its
  // last digits (the steps change), so later rows are integrated along the steps the others
  // choose (a quadrature does not feed back; EveryIndexOnEveryIntegrator checks its accuracy).
  bool controls_steps = false;
  std::array<IndexTerm, 2> terms = {};  // a composite's weighted integral indices
  constexpr bool composite() const { return error_power == 0; }
};

// clang-format off
inline constexpr IndexSpec kIndexSpecs[] = {
    {IndexKind::kIAE, "IAE", "", 0, 1, true},
    {IndexKind::kISE, "ISE", "", 0, 2, true},
    {IndexKind::kITAE, "ITAE", "", 1, 1, true},
    {IndexKind::kITSE, "ITSE", "", 1, 2, true},
    {IndexKind::kITSEPlusAE, "ITSE+AE", "itseae itse_ae itse-ae", 0, 0, false,
     {{{IndexKind::kITSE, &CompositeWeights::itse}, {IndexKind::kIAE, &CompositeWeights::iae}}}},
    {IndexKind::kIT2AE, "IT2AE", "", 2, 1, false},
};
// clang-format on

inline constexpr int kIndexCount = static_cast<int>(std::size(kIndexSpecs));
// The highest time power the integration paths integrate exactly (their moments of t^k).
inline constexpr int kMaxIndexTimePower = 4;

namespace detail {
constexpr int CountIntegralIndices() {
  int n = 0;
  for (const IndexSpec& s : kIndexSpecs) n += s.composite() ? 0 : 1;
  return n;
}
constexpr bool IndexTableIsConsistent() {
  for (int i = 0; i < kIndexCount; ++i) {
    const IndexSpec& s = kIndexSpecs[i];
    if (static_cast<int>(s.kind) != i) return false;  // rows in the enum's order
    if (s.composite()) {
      for (const IndexTerm& term : s.terms)
        if (term.weight && kIndexSpecs[static_cast<int>(term.index)].composite()) return false;
    } else if (s.error_power > 2 || s.time_power < 0 || s.time_power > kMaxIndexTimePower) {
      return false;
    }
  }
  return true;
}
}  // namespace detail

static_assert(detail::IndexTableIsConsistent(),
              "kIndexSpecs: rows in IndexKind's order; integral indices of |e| or e^2 "
              "(error_power 1 or 2) with 0 <= time_power <= kMaxIndexTimePower, the forms "
              "every integration path integrates; composites of integral indices only");

inline constexpr int kIntegralIndexCount = detail::CountIntegralIndices();

constexpr const IndexSpec& Spec(IndexKind kind) { return kIndexSpecs[static_cast<int>(kind)]; }

// Position of an integral index among the integral ones (its quadrature state, its slot in
// IndicesT); -1 for a composite.
constexpr int IntegralSlot(IndexKind kind) {
  if (Spec(kind).composite()) return -1;
  int slot = 0;
  for (int i = 0; i < static_cast<int>(kind); ++i) slot += kIndexSpecs[i].composite() ? 0 : 1;
  return slot;
}

// The spec of the integral index in a slot (0 <= slot < kIntegralIndexCount).
constexpr const IndexSpec& IntegralSpec(int slot) {
  for (const IndexSpec& s : kIndexSpecs)
    if (!s.composite() && slot-- == 0) return s;
  return kIndexSpecs[0];
}

// t^k |e|^p at one instant, multiplied left to right from `weight` (quadrature rules).
template <typename T>
T WeightedIntegrand(const IndexSpec& spec, double weight, double t, const T& e) {
  using std::abs;
  double factor = weight;
  for (int k = 0; k < spec.time_power; ++k) factor *= t;
  return spec.error_power == 2 ? T(factor * e * e) : T(factor * abs(e));
}

// Integrals of the error in the unit they were computed in, one per integral index (by
// IntegralSlot); composites are computed from them.
template <typename T>
struct IndicesT {
  std::array<T, kIntegralIndexCount> integral;

  IndicesT() { integral.fill(T(0.0)); }

  // An integral index (InvalidArgument for a composite: use Get).
  T& operator[](IndexKind kind) { return integral[CheckedSlot(kind)]; }
  const T& operator[](IndexKind kind) const { return integral[CheckedSlot(kind)]; }

  T Get(IndexKind kind, const CompositeWeights& w = {}) const {
    const IndexSpec& spec = Spec(kind);
    if (!spec.composite()) return integral[IntegralSlot(kind)];
    T sum = T(0.0);
    for (const IndexTerm& term : spec.terms)
      if (term.weight) sum = sum + w.*term.weight * integral[IntegralSlot(term.index)];
    return sum;
  }
  // Indices of the same error expressed in another unit: e' = factor e.
  IndicesT Scaled(double factor) const {
    IndicesT out;
    for (int slot = 0; slot < kIntegralIndexCount; ++slot) {
      double power = 1.0;
      for (int p = 0; p < IntegralSpec(slot).error_power; ++p) power *= factor;
      out.integral[slot] = integral[slot] * power;
    }
    return out;
  }
  IndicesT& operator+=(const IndicesT& other) {
    for (int slot = 0; slot < kIntegralIndexCount; ++slot) integral[slot] += other.integral[slot];
    return *this;
  }

 private:
  static int CheckedSlot(IndexKind kind);
};
using Indices = IndicesT<double>;

[[noreturn]] void ThrowCompositeIndexAccess(IndexKind kind);

template <typename T>
int IndicesT<T>::CheckedSlot(IndexKind kind) {
  const int slot = IntegralSlot(kind);
  if (slot < 0) ThrowCompositeIndexAccess(kind);
  return slot;
}

// The values of Jet indices (the indices themselves for doubles).
template <typename T>
Indices IndexValues(const IndicesT<T>& indices);

const std::vector<IndexKind>& AllIndexKinds();
std::string IndexName(IndexKind kind);  // "IAE", ..., "ITSE+AE"
// "IAE, ISE, ..." (the table's names, for help and errors); `last` joins the final two.
std::string IndexNameList(const std::string& last = ", ");
// Case-insensitive; accepts the aliases of the table ("itse+ae", "itseae", "itse_ae").
// Unknown names list the valid ones.
IndexKind ParseIndexKind(const std::string& name);
ErrorUnit ParseErrorUnit(const std::string& name);  // "V", "m", "um"
std::string ErrorUnitName(ErrorUnit unit);
// Factor from an error in volts to the unit, for a stage with coefficient d [m/V].
double ErrorUnitFactor(ErrorUnit unit, double d_m_per_V);

// Indices of a sampled error by the trapezoidal rule, for logs and discrete controllers.
Indices IndicesFromSamples(const std::vector<double>& t_s, const std::vector<double>& e);

template <typename T>
Indices IndexValues(const IndicesT<T>& indices) {
  Indices out;
  for (int slot = 0; slot < kIntegralIndexCount; ++slot)
    out.integral[slot] = ScalarValue(indices.integral[slot]);
  return out;
}
}  // namespace pzt
