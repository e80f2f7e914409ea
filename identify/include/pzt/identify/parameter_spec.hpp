#pragma once
// Which parameters a fit estimates, their start values, fixed values and bounds, and how they
// map to the unconstrained vector Ceres sees.
//
// Physical parameters (shared by all logs): m, b, k, d, alpha, beta, gamma. m, b, k, d, alpha
// and beta are positive and enter the solver as logarithms, so no step can make them zero or
// negative; gamma may be negative (beta + gamma > 0 is what makes h saturate) and is linear.
// Per-log nuisance parameters: offset [m] added to the output, h0 [m] the hysteresis at the
// first sample, delay [s] by which the output lags the input.

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/stage.hpp"

namespace pzt::identify {

constexpr int kPhysicalCount = 7;  // m, b, k, d, alpha, beta, gamma
constexpr int kNuisanceCount = 3;  // offset, h0, delay
const std::array<std::string, kPhysicalCount>& PhysicalNames();
const std::array<std::string, kNuisanceCount>& NuisanceNames();
inline bool IsLogParameter(int physical_index) { return physical_index < 6; }
// The solver sees offset and h0 in um and delay in ms (SI = internal * factor), so that every
// Jacobian column has a similar scale and the covariance's rank test is about information,
// not units.
constexpr std::array<double, kNuisanceCount> kNuisanceUnit = {1e-6, 1e-6, 1e-3};

struct ParameterSetting {
  bool free = true;
  // Start value of a free parameter, value of a fixed one; NaN: the default start decides.
  double value = std::numeric_limits<double>::quiet_NaN();
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool HasValue() const { return std::isfinite(value); }
};

struct ParameterSpec {
  // Default: k fixed at the thesis' 3e5 N/m, everything else physical free; offset and h0
  // free; delay fixed at 0.
  std::array<ParameterSetting, kPhysicalCount> physical;
  std::array<ParameterSetting, kNuisanceCount> nuisance;
  double n = 1.0;  // Bouc-Wen exponent; fixed (the exact update of hysteresis.hpp needs n = 1)

  ParameterSpec();

  // By name: m, b, k, d, alpha, beta, gamma, offset, h0, delay (n only for Fix).
  void Free(const std::string& name);
  void Fix(const std::string& name, double value);
  void SetStart(const std::string& name, double value);
  void SetBounds(const std::string& name, double lower, double upper);
  ParameterSetting& Setting(const std::string& name);
  const ParameterSetting& Setting(const std::string& name) const;

  // Throws InvalidArgument naming the violated constraint: free all of m, b, k (with the
  // identifiability explanation), nothing free, lower >= upper, a non-positive bound or value
  // of a positive parameter, a fixed value or start outside its bounds.
  void Validate() const;
  // "k is fixed at 300000 N/m: ..." when one of m, b, k is fixed, for the output.
  std::string IdentifiabilityNote() const;
};

// Applies a JSON spec {"free": [names], "fix": {name: value}, "start": {name: value},
// "bounds": {name: [lo, hi]}}; errors name the file and field.
void ApplySpecJson(const nlohmann::json& j, const std::string& file, ParameterSpec* spec);
// Applies "name=value" (fix, start) or "name=lo:hi" (bounds) from the command line.
void ApplyAssignment(const std::string& text, const std::string& what, ParameterSpec* spec);

// Solver coordinates of a physical value and back.
inline double ToInternal(int index, double value) {
  return IsLogParameter(index) ? std::log(value) : value;
}
inline double FromInternal(int index, double internal) {
  return IsLogParameter(index) ? std::exp(internal) : internal;
}

template <typename T>
StageParameters<T> StageFromInternal(const T* theta, double n) {
  using std::exp;
  StageParameters<T> p;
  p.m_kg = exp(theta[0]);
  p.b_Ns_per_m = exp(theta[1]);
  p.k_N_per_m = exp(theta[2]);
  p.d_m_per_V = exp(theta[3]);
  p.alpha = exp(theta[4]);
  p.beta_per_V = exp(theta[5]);
  p.gamma_per_V = theta[6];
  p.n = n;
  return p;
}

StageParams StageFromPhysical(const std::array<double, kPhysicalCount>& values, double n);
std::array<double, kPhysicalCount> PhysicalFromStage(const StageParams& p);

}  // namespace pzt::identify
