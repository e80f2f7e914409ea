// A few seeded cases of the generated-truth acceptance suite (truth_suite.hpp), fitted by the
// default options and held to the suite's criterion; the whole suite is
// scripts/identify_suite.sh. Also checks the generator's start kinds and held input, and that
// the criterion does reject a wrong fit.

#include <cmath>

#include <gtest/gtest.h>

#include "pzt/identify/diagnostics.hpp"
#include "pzt/identify/piezo_stage.hpp"
#include "pzt/identify/testing/truth_suite.hpp"
#include "pzt/identify/uncertainty.hpp"

namespace pzt::identify {
namespace {

constexpr uint64_t kSuiteSeed = 1;

class identify_TruthSuite : public ::testing::TestWithParam<int> {};

TEST_P(identify_TruthSuite, DefaultFitIsRightAndNeverConfidentlyWrong) {
  const SuiteCase c = MakeSuiteCase(GetParam(), kSuiteSeed);
  const CaseVerdict v = JudgeCase(c, IdentifyOptions{});
  std::string errors;
  for (int i = 0; i < kIdentifiable; ++i)
    errors += IdentifiableNames()[i] + " " + std::to_string(100 * v.error[i]) + " % (floor " +
              std::to_string(100 * v.floor_error[i]) + " %) ";
  EXPECT_TRUE(v.right) << v.label << ": " << errors;
  EXPECT_FALSE(v.confidently_wrong) << v.label << ": " << errors;
  EXPECT_LE(v.rmse_over_noise, 1.05) << v.label;
}

// Cases 1 (random triangles from rest, held input: a local minimum from the default start
// alone), 9 (a window cut mid-motion: the initial state must be estimated), 17 (2 kHz,
// zero-history, held input, a 2-sample delay), 11 (a chirp window: a local minimum at 2.3x
// the noise unless every screened start is also solved with the state estimated), 44 (a
// triangle window with drift: a local minimum at 2.4x the noise, with the mechanics 10x too
// fast, unless an unexplained window gets the second global search).
INSTANTIATE_TEST_SUITE_P(Seeded, identify_TruthSuite, ::testing::Values(1, 9, 11, 17, 44),
                         [](const auto& info) { return "case" + std::to_string(info.param); });

// The global search is skipped only when the default start's fit leaves white noise. Case 28
// (a triangle from zero history, a 2-sample delay) is the suite's trap: the default start alone
// ends in a local minimum with m/k 4.4x the truth's at 1.07x the noise, an RMSE that alone
// looks explained; both halves of the white test reject it. (The fit here runs to
// convergence; the probe that decides the skip stops at 30 iterations, at no lower a cost.)
TEST(identify_TruthSuite, ALocalMinimumNearTheNoiseIsNotTakenForWhiteNoise) {
  const SuiteCase c = MakeSuiteCase(28, kSuiteSeed);
  const StageLog log = GenerateLog(c.truth, c.generate);
  IdentifyOptions alone;
  alone.screening_starts = 0;
  const IdentifyResult local = Identify({log}, CaseSpec(c), CaseOptions(c, alone));
  const double m_over_k = local.values[PiezoStage::kM] / local.values[PiezoStage::kK];
  ASSERT_GT(m_over_k, 2 * c.truth.m_kg / c.truth.k_N_per_m) << "not the known local minimum";
  EXPECT_LT(local.diagnostics.rmse_over_noise, kTrustedRmseOverNoise);
  EXPECT_GT(local.logs[0].residual_lag1, 3.0 / std::sqrt(double(local.logs[0].fitted_samples)));
  EXPECT_FALSE(ResidualIsWhiteNoise(local.logs));
  // Cases the default start does fit skip the search: case 4 (a triangle from zero history).
  const SuiteCase easy = MakeSuiteCase(4, kSuiteSeed);
  const IdentifyResult fit = Identify({GenerateLog(easy.truth, easy.generate)}, CaseSpec(easy),
                                      CaseOptions(easy, IdentifyOptions{}));
  EXPECT_TRUE(fit.search_skipped);
  EXPECT_EQ(fit.screened, 0);
  EXPECT_TRUE(ResidualIsWhiteNoise(fit.logs));
}

// Case 47 of seed 2 (a chirp window at 2 kHz): the two best screened starts have fast poles
// the screening's longer RK4 steps allowed and the full log cannot simulate, so neither full fit
// is usable. The escalation then goes on to the next screened starts (before, the fit ended in
// "no start gave a usable fit").
TEST(identify_TruthSuite, NoUsableFullFitEscalatesInsteadOfFailing) {
  const SuiteCase c = MakeSuiteCase(47, 2);
  const CaseVerdict v = JudgeCase(c, IdentifyOptions{});
  EXPECT_TRUE(v.right) << v.label;
  EXPECT_LE(v.rmse_over_noise, 1.05) << v.label;
  EXPECT_NE(v.search.find("escalated"), std::string::npos) << v.search;
}

// Case 44 of seed 2 (a triangle window at 2 kHz): the screened copy of the window's default
// start ranks below a local minimum (gamma -304 % at 1.04x the noise, white enough to pass, with
// tight intervals: confidently wrong); its own full fit is right.
TEST(identify_TruthSuite, AWindowsDefaultStartGetsItsOwnFullFit) {
  const CaseVerdict v = JudgeCase(MakeSuiteCase(44, 2), IdentifyOptions{});
  EXPECT_TRUE(v.right) << v.label;
  EXPECT_FALSE(v.confidently_wrong) << v.label;
  EXPECT_EQ(v.chosen_initial_state, "estimate");
}

// Case 19 of seed 2 (a chirp to 200 Hz at 2 kHz): RK4 steps set by the fastest pole alone
// leave an evaluation error of about 0.23x the noise (sqrt(1.061^2 - 1.036^2): RMSE 1.061x the
// noise, the same from the truth);
// the step refinement halves the step and polishes, to the 1.036x that 16x shorter steps give.
TEST(identify_TruthSuite, TheStepRefinementRemovesTheEvaluationError) {
  const SuiteCase c = MakeSuiteCase(19, 2);
  const StageLog log = GenerateLog(c.truth, c.generate);
  const IdentifyResult fit = Identify({log}, CaseSpec(c), CaseOptions(c, IdentifyOptions{}));
  EXPECT_GE(fit.step_halvings, 1);
  EXPECT_LT(fit.model_options.stability_fraction, IdentifyOptions{}.model.stability_fraction);
  EXPECT_LE(fit.logs.front().rmse_m / c.generate.noise_m, 1.045);
  EXPECT_TRUE(JudgeCase(c, IdentifyOptions{}).right);
}

// Case 36 of seed 2 (a 2 kHz triangle, 2-sample delay and drift): m/k is 2.5x the truth, which
// lies 5.5 standard errors (of log m) out, outside the Jacobian's simultaneous interval; the cost
// with m held there rises by only 2.59^2 / 2 residual variances, so the profile-likelihood interval
// contains it.
TEST(identify_TruthSuite, TheProfileIntervalContainsATruthTheJacobiansMisses) {
  const SuiteCase c = MakeSuiteCase(36, 2);
  const StageLog log = GenerateLog(c.truth, c.generate);
  const IdentifyResult fit = Identify({log}, CaseSpec(c), CaseOptions(c, IdentifyOptions{}));
  const Uncertainty& u = fit.uncertainty;
  ASSERT_TRUE(u.Reported()) << u.message;
  const auto* m_over_k = u.Combination("m_over_k_s2");
  ASSERT_NE(m_over_k, nullptr);
  const double truth = c.truth.m_kg / c.truth.k_N_per_m;
  const double jacobian_low =
      m_over_k->value * std::exp(-u.simultaneous_z * m_over_k->std_error / m_over_k->value);
  EXPECT_GT(jacobian_low, truth);
  EXPECT_LE(m_over_k->simultaneous_low, truth);
  EXPECT_GE(m_over_k->simultaneous_high, truth);
  EXPECT_NE(u.message.find("profile likelihood"), std::string::npos) << u.message;
  EXPECT_TRUE(JudgeCase(c, IdentifyOptions{}).right);
}

// Case 35 of seed 2 (a chirp window at 10 kHz): two basins of nearly equal depth along gamma.
// The fit lands in neither's bottom, and says so in one of two ways: the misfit test finds the
// structure a local minimum leaves in the residual, or (when that is quiet) holding gamma away
// from the fit and refitting the rest reaches a lower cost. Either way it withholds its
// intervals (in seed 3's case 8 they were tight around wrong values: confidently wrong). Which
// one speaks depends on where Levenberg-Marquardt stops in this flat valley, which rounding
// decides: with the reduced rows (model_cost.hpp) it stops at the iteration limit and the
// misfit test fires first.
TEST(identify_TruthSuite, ALowerCostAlongAParameterWithholdsTheIntervals) {
  const SuiteCase c = MakeSuiteCase(35, 2);
  const StageLog log = GenerateLog(c.truth, c.generate);
  const IdentifyResult fit = Identify({log}, CaseSpec(c), CaseOptions(c, IdentifyOptions{}));
  EXPECT_TRUE(fit.uncertainty.withheld) << fit.uncertainty.message;
  bool lower_cost = false, local_minimum = false;
  std::string warnings;
  for (const std::string& w : fit.diagnostics.warnings) {
    lower_cost |= w.find("reached a lower cost") != std::string::npos;
    local_minimum |= w.find("a local minimum") != std::string::npos;
    warnings += w + "\n";
  }
  EXPECT_TRUE(lower_cost || local_minimum) << warnings;
  if (lower_cost) {
    EXPECT_NE(fit.uncertainty.message.find("lower cost"), std::string::npos);
  }
}

TEST(identify_TruthSuite, CriterionRejectsAFitLeftAtTheDefaultStart) {
  IdentifyOptions unfitted;
  unfitted.screening_starts = 0;
  unfitted.max_iterations = 0;  // the default start's grid values, not a fit
  const CaseVerdict v = JudgeCase(MakeSuiteCase(2, kSuiteSeed), unfitted);
  EXPECT_FALSE(v.right) << v.label;
  EXPECT_GT(v.rmse_over_noise, 2.0);
}

TEST(identify_Generate, StartsAndHoldAreWhatTheyClaim) {
  GenerateOptions o;
  o.excitation = Excitation::kTriangle;
  o.duration_s = 0.2;
  o.noise_m = 0.0;
  const StageParams truth;
  const StageLog rest = GenerateLog(truth, o);
  EXPECT_EQ(rest.u_V.front(), 0.0);
  EXPECT_EQ(rest.y_m.front(), 0.0);
  o.start = GeneratedStart::kZeroHistory;
  const StageLog jump = GenerateLog(truth, o);
  EXPECT_GE(jump.u_V.front(), 0.2 * o.max_voltage_V);
  EXPECT_NEAR(jump.y_m.front(), 0.0, 1e-9);  // the mechanics have not moved yet
  EXPECT_GT(jump.y_m[10], 1e-7);
  o.start = GeneratedStart::kWindow;
  const StageLog window = GenerateLog(truth, o);
  EXPECT_GT(std::abs(window.y_m[1] - window.y_m[0]), 1e-8);  // mid-motion
  // A held input: the truth sees each sample until the next, so it lags the linear one.
  o.start = GeneratedStart::kRest;
  o.hold = InputHold::kZeroOrderHold;
  const StageLog held = GenerateLog(truth, o);
  EXPECT_EQ(held.u_V, rest.u_V);
  double lag = 0;
  for (size_t i = 0; i < 500; ++i) lag += rest.y_m[i] - held.y_m[i];
  EXPECT_GT(lag / 500, 1e-9);  // a rising input: the held one is behind
  // Delay and drift.
  o.hold = InputHold::kLinear;
  o.delay_samples = 3;
  o.drift_m_per_s = 1e-6;
  const StageLog late = GenerateLog(truth, o);
  EXPECT_NEAR(late.y_m[100], rest.y_m[97] + 1e-6 * late.t_s[100], 1e-15);
}

// The coverage measurement's fresh noise draws: the same excitation (a multisine's phases come
// from the seed), independent noise of the same level.
TEST(identify_Generate, NoiseSeedRedrawsTheNoiseAlone) {
  GenerateOptions o;
  o.excitation = Excitation::kMultisine;
  o.duration_s = 0.1;
  o.noise_m = 1e-8;
  const StageParams truth;
  const StageLog first = GenerateLog(truth, o);
  o.noise_seed = 99;
  const StageLog again = GenerateLog(truth, o);
  EXPECT_EQ(again.u_V, first.u_V);
  double squares = 0.0;
  for (size_t i = 0; i < first.size(); ++i) squares += std::pow(again.y_m[i] - first.y_m[i], 2);
  // Two independent draws differ by sqrt(2) x the noise level (RMS, over 1000 samples).
  EXPECT_NEAR(std::sqrt(squares / first.size()), std::sqrt(2.0) * o.noise_m, 0.1 * o.noise_m);
}

}  // namespace
}  // namespace pzt::identify
