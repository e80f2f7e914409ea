// The generalized Bouc-Wen exponent n as a fitted parameter (--free n): its update against the
// kernel's, its derivative against finite differences, and n recovered with the other
// parameters from a log generated at n = 1.5 (StageLoop's own update and adaptive
// Dormand-Prince, not the fit's path).

#include <cmath>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "identify_test_util.hpp"
#include "pzt/core/hysteresis.hpp"
#include "pzt/models/piezo_stage_system.hpp"

namespace pzt::identify {
namespace {

using testing::ExpectIdentifiableNear;
using testing::Stage;

// The thesis stage with the loop of the same voltage scale at exponent n: h saturates at
// (alpha d / (beta + gamma))^(1/n), which is the thesis' alpha d / (beta + gamma) when
// beta + gamma = (alpha d)^(1-n) (beta + gamma)_thesis^n (beta's share unchanged).
StageParams TruthAtExponent(double n) {
  StageParams p;
  const double sum = p.beta_per_V + p.gamma_per_V;
  const double scaled = std::pow(p.alpha * p.d_m_per_V, 1.0 - n) * std::pow(sum, n);
  p.beta_per_V *= scaled / sum;
  p.gamma_per_V *= scaled / sum;
  p.n = n;
  return p;
}

TEST(identify_Exponent, UpdateAgreesWithTheKernelAndConvergesWhereTheKernelCannotGo) {
  // From below zero up through the crossing, back down from near saturation, a small step.
  const std::pair<double, double> moves[] = {{-2e-6, 60.0}, {5e-6, -30.0}, {0.0, 0.5}};
  for (double n : {1.0, 1.5}) {
    const StageParams p = TruthAtExponent(n);
    const HysteresisCoefficients<double> c = HysteresisCoefficients<double>::FromStage(p);
    for (auto [h0, du] : moves) {
      // Exact at n = 1; RK4 in u on far finer sub-increments than ours otherwise. RK4 across the
      // kink of the slope at h = 0 is first order there: 1e-5 of the saturation value.
      const double kernel = AdvanceHysteresis(c, h0, du);
      EXPECT_NEAR(AdvanceWithExponent(c, n, h0, du, 4096), kernel, 1e-5 * 5.4e-6)
          << "n " << n << " h0 " << h0 << " du " << du;
    }
  }
  // At n = 2.5 the kernel's sub-increments (5 % of 1 / (beta + gamma), a voltage only at n = 1)
  // are too many to count; ours converge: one call against 400 chained ones.
  const StageParams p = TruthAtExponent(2.5);
  const HysteresisCoefficients<double> c = HysteresisCoefficients<double>::FromStage(p);
  for (auto [h0, du] : moves) {
    double chained = h0;
    for (int i = 0; i < 400; ++i) chained = AdvanceWithExponent(c, 2.5, chained, du / 400);
    EXPECT_NEAR(AdvanceWithExponent(c, 2.5, h0, du, 4096), chained, 1e-5 * 5.4e-6)
        << h0 << " " << du;
  }
}

TEST(identify_Exponent, DerivativeInNMatchesFiniteDifferencesAndIsFiniteAtZero) {
  using Jet = ceres::Jet<double, 2>;  // d/dn, d/dh0
  const StageParams p = TruthAtExponent(1.5);
  HysteresisCoefficients<Jet> c = HysteresisCoefficients<Jet>::FromStage(p.Cast<Jet>());
  const HysteresisCoefficients<double> cd = HysteresisCoefficients<double>::FromStage(p);
  for (double h0 : {3e-6, 0.0}) {
    const Jet n(1.5, 0), h(h0, 1);
    const Jet out = AdvanceWithExponent(c, n, h, Jet(10.0));
    const double e = 1e-6;
    const double fd_n =
        (AdvanceWithExponent(cd, 1.5 + e, h0, 10.0) - AdvanceWithExponent(cd, 1.5 - e, h0, 10.0)) /
        (2 * e);
    ASSERT_TRUE(std::isfinite(out.v[0]) && std::isfinite(out.v[1])) << h0;
    EXPECT_NEAR(out.v[0], fd_n, 1e-5 * std::abs(fd_n)) << h0;
    const double eh = 1e-12;
    const double fd_h = (AdvanceWithExponent(cd, 1.5, h0 + eh, 10.0) -
                         AdvanceWithExponent(cd, 1.5, h0 - eh, 10.0)) /
                        (2 * eh);
    EXPECT_NEAR(out.v[1], fd_h, 1e-4 * std::abs(fd_h)) << h0;
  }
  // At h = 0 itself |h|^n and its derivatives vanish: no log(0) reaches the Jet.
  EXPECT_EQ(AbsPower(Jet(0.0, 1), Jet(1.5, 0)).v.norm(), 0.0);
}

TEST(identify_Exponent, FreeNIsRecoveredWithTheOthersFromALogGeneratedAtOnePointFive) {
  const StageParams truth = TruthAtExponent(1.5);
  GenerateOptions o;
  o.excitation = Excitation::kRandomTriangles;
  o.duration_s = 0.6;
  o.seed = 51;
  const StageLog log = GenerateLog(truth, o);
  ParameterSpec spec;
  spec.Free("n");
  // The default start grids n with the loop (PiezoStage::DefaultStart); the global search
  // (the default command's, which finds the same fit) would take this test 30 s.
  IdentifyOptions options;
  options.screening_starts = 0;
  const IdentifyResult r = Identify({log}, spec, options);
  ExpectIdentifiableNear(Stage(r), truth, 0.005);
  EXPECT_NEAR(r.values[PiezoStage::kN], 1.5, 0.005 * 1.5);
  EXPECT_LE(r.logs[0].rmse_m, 1.05 * o.noise_m);
  ASSERT_TRUE(r.uncertainty.available) << r.uncertainty.message;
  const auto& names = r.uncertainty.names;
  const size_t n = std::find(names.begin(), names.end(), "n") - names.begin();
  ASSERT_LT(n, names.size());
  EXPECT_LE(std::abs(r.uncertainty.value[n] - 1.5), 5 * r.uncertainty.std_error[n]);
  // The exponent is reported like every other parameter, and not at its bounds [1, 4].
  for (const std::string& w : r.diagnostics.warnings)
    EXPECT_EQ(w.find("n = "), std::string::npos) << w;
}

TEST(identify_Exponent, AtOneTheIntervalsContainTheTruth) {
  // The truth n = 1 is the lower bound. n trades off against beta and gamma (their units are
  // 1/(V m^(n-1))), so those are determined less well than with n fixed, and their intervals say
  // so: the truth within 3 standard errors of n, beta and gamma.
  GenerateOptions o;
  o.excitation = Excitation::kTriangle;
  o.duration_s = 0.4;
  o.seed = 52;
  const StageLog log = GenerateLog(StageParams{}, o);
  ParameterSpec spec;
  spec.Free("n");
  IdentifyOptions options;
  options.screening_starts = 0;
  const IdentifyResult r = Identify({log}, spec, options);
  ASSERT_TRUE(r.uncertainty.available) << r.uncertainty.message;
  const StageParams truth;
  for (const char* name : {"n", "beta", "gamma", "alpha", "d"}) {
    const auto& names = r.uncertainty.names;
    const size_t i = std::find(names.begin(), names.end(), name) - names.begin();
    ASSERT_LT(i, names.size()) << name;
    EXPECT_LE(std::abs(r.uncertainty.value[i] - GetStageParameter(truth, name)),
              3 * r.uncertainty.std_error[i])
        << name;
  }
  EXPECT_GE(r.values[PiezoStage::kN], 1.0);
}

}  // namespace
}  // namespace pzt::identify
