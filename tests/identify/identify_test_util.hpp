#pragma once
// Helpers shared by the identify tests: generated logs and the identifiable-parameter check.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "pzt/identify/identify.hpp"
#include "pzt/identify/piezo_stage.hpp"
#include "pzt/identify/testing/generate.hpp"

namespace pzt::identify::testing {

inline StageLog Generated(Excitation e, double duration_s, uint64_t seed, double offset_m = 0.0) {
  GenerateOptions o;
  o.excitation = e;
  o.duration_s = duration_s;
  o.seed = seed;
  o.offset_m = offset_m;
  return GenerateLog(StageParams{}, o);
}

// The fitted stage of a piezo-stage result.
inline StageParams Stage(const IdentifyResult& r) { return PiezoStage::Stage(r.values.data()); }

// m/k, b/k, d, alpha, beta, gamma of `fit` within `tolerance` (relative) of `truth`.
inline void ExpectIdentifiableNear(const StageParams& fit, const StageParams& truth,
                                   double tolerance) {
  auto rel = [](double a, double b) { return std::abs(a / b - 1.0); };
  EXPECT_LE(rel(fit.m_kg / fit.k_N_per_m, truth.m_kg / truth.k_N_per_m), tolerance) << "m/k";
  EXPECT_LE(rel(fit.b_Ns_per_m / fit.k_N_per_m, truth.b_Ns_per_m / truth.k_N_per_m), tolerance)
      << "b/k";
  EXPECT_LE(rel(fit.d_m_per_V, truth.d_m_per_V), tolerance) << "d";
  EXPECT_LE(rel(fit.alpha, truth.alpha), tolerance) << "alpha";
  EXPECT_LE(rel(fit.beta_per_V, truth.beta_per_V), tolerance) << "beta";
  EXPECT_LE(rel(fit.gamma_per_V, truth.gamma_per_V), tolerance) << "gamma";
}

}  // namespace pzt::identify::testing
