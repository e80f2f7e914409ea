// Fits of logs generated from the thesis parameters (generate.hpp: StageLoop and adaptive
// Dormand-Prince, not the fit's RK4 path) with 10 nm noise at 10 kHz.

#include <gtest/gtest.h>

#include "identify_test_util.hpp"
#include "pzt/identify/fit_json.hpp"

namespace pzt::identify {
namespace {

using testing::ExpectIdentifiableNear;
using testing::Generated;
using testing::Stage;

const StageParams kTruth;
constexpr double kNoise_m = 1e-8;

// The stage parameters with a standard error other than m and b (not identifiable alone)
// within `errors` of them from the truth.
void ExpectTruthWithinStdErrors(const IdentifyResult& r, double errors) {
  for (size_t i = 0; i < r.uncertainty.names.size(); ++i) {
    const std::string& name = r.uncertainty.names[i];
    if (name == "m" || name == "b" || name.find('[') != std::string::npos) continue;
    EXPECT_LE(std::abs(r.uncertainty.value[i] - GetStageParameter(kTruth, name)),
              errors * r.uncertainty.std_error[i])
        << name;
  }
}

class identify_DefaultStart : public ::testing::TestWithParam<Excitation> {};

TEST_P(identify_DefaultStart, RecoversIdentifiableParametersAtNoiseLevel) {
  const StageLog log = Generated(GetParam(), 1.0, 5);
  ASSERT_EQ(log.size(), 10001u);
  const IdentifyResult r = Identify({log}, ParameterSpec{}, IdentifyOptions{});
  EXPECT_TRUE(r.converged) << r.termination;
  ExpectIdentifiableNear(Stage(r), kTruth, 0.005);
  EXPECT_LE(r.logs[0].rmse_m, 1.05 * kNoise_m);
  EXPECT_DOUBLE_EQ(Stage(r).k_N_per_m, kTruth.k_N_per_m);  // fixed by default
  // The standard errors are honest: the truth lies within 5 of them.
  ASSERT_TRUE(r.uncertainty.available) << r.uncertainty.message;
  ExpectTruthWithinStdErrors(r, 5);
  const auto* b_over_k = r.uncertainty.Combination("b_over_k_s");
  ASSERT_NE(b_over_k, nullptr);
  EXPECT_NEAR(b_over_k->value, kTruth.b_Ns_per_m / kTruth.k_N_per_m, 5 * b_over_k->std_error);
}

INSTANTIATE_TEST_SUITE_P(Excitations, identify_DefaultStart,
                         ::testing::Values(Excitation::kTriangle, Excitation::kRandomTriangles,
                                           Excitation::kMultisine, Excitation::kChirp),
                         [](const auto& info) {
                           std::string name = ExcitationName(info.param);
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

class identify_FarStart : public ::testing::TestWithParam<double> {};

TEST_P(identify_FarStart, MultiStartRecoversFromEveryParameterScaled) {
  const StageLog log = Generated(Excitation::kRandomTriangles, 0.6, 7);
  ParameterSpec spec;
  for (const char* name : {"m", "b", "d", "alpha", "beta", "gamma"})
    spec.SetStart(name, GetStageParameter(kTruth, name) * GetParam());
  IdentifyOptions options;
  options.multistart = 6;
  options.seed = 3;
  // Far starts wander through poles far beyond the 10 kHz samples; 8 steps per sample interval
  // (poles up to 1.6e5 rad/s) keep this test fast without changing its answer.
  options.model.max_substeps = 8;
  const IdentifyResult r = Identify({log}, spec, options);
  ExpectIdentifiableNear(Stage(r), kTruth, 0.005);
  EXPECT_LE(r.logs[0].rmse_m, 1.05 * kNoise_m);
  EXPECT_EQ(r.starts, 7);
}

INSTANTIATE_TEST_SUITE_P(Factors, identify_FarStart, ::testing::Values(2.0, 0.5),
                         [](const auto& info) { return info.param > 1 ? "times2" : "half"; });

TEST(identify_Validation, FitOnOneLogPredictsAnotherAtNoiseLevel) {
  const StageLog fit_log = Generated(Excitation::kRandomTriangles, 0.6, 21);
  const StageLog other = Generated(Excitation::kMultisine, 0.6, 22, 3e-6);
  const IdentifyResult r = Identify({fit_log}, ParameterSpec{}, IdentifyOptions{});
  const LogFit v =
      EvaluateOnLog(*r.model, r.values, other, 0.0, InitialStateKind::kRest, ModelOptions{});
  EXPECT_LE(v.rmse_m, 1.05 * kNoise_m);
  EXPECT_NEAR(v.offset_m, 3e-6, 2e-9);
  EXPECT_GT(v.fit_percent, 99.9);
  // The static linear model is far from it: the loop is several um wide.
  const LinearBaseline linear = FitLinearBaseline({fit_log}, {other});
  EXPECT_GT(linear.validation[0].rmse_m, 100 * v.rmse_m);
}

TEST(identify_MultipleLogs, ShareParametersAndKeepTheirOwnOffsets) {
  const StageLog a = Generated(Excitation::kTriangle, 0.4, 31, 5e-6);
  const StageLog b = Generated(Excitation::kChirp, 0.4, 32, -2e-6);
  const IdentifyResult r = Identify({a, b}, ParameterSpec{}, IdentifyOptions{});
  ExpectIdentifiableNear(Stage(r), kTruth, 0.005);
  ASSERT_EQ(r.logs.size(), 2u);
  EXPECT_NEAR(r.logs[0].offset_m, 5e-6, 3e-9);
  EXPECT_NEAR(r.logs[1].offset_m, -2e-6, 3e-9);
  EXPECT_LE(r.logs[1].rmse_m, 1.05 * kNoise_m);
}

TEST(identify_Delay, IsRecoveredWhenFreeAndTradesOffAgainstTheFastPole) {
  const StageLog log = Generated(Excitation::kRandomTriangles, 0.6, 41);
  // The sensor reports 3 samples late: y'(t_i) = y(t_{i-3}).
  StageLog late = log;
  const int lag = 3;
  for (size_t i = 0; i < log.size(); ++i) late.y_m[i] = log.y_m[i < lag ? 0 : i - lag];
  ParameterSpec spec;
  spec.Free("delay");
  const IdentifyResult r = Identify({late}, spec, IdentifyOptions{});
  const Uncertainty& u = r.uncertainty;
  ASSERT_TRUE(u.available) << u.message;
  const auto index = [&](const std::string& name) {
    return static_cast<size_t>(std::find(u.names.begin(), u.names.end(), name) - u.names.begin());
  };
  const size_t delay = index("delay[0]"), m = index("m");
  ASSERT_LT(delay, u.names.size());
  EXPECT_NEAR(r.logs[0].delay_s, lag * 1e-4, 4 * u.std_error[delay]);
  EXPECT_NEAR(r.logs[0].delay_s, lag * 1e-4, 0.05 * lag * 1e-4);
  // A delay looks like the fast mechanical pole, so m/k is the parameter that pays for it.
  EXPECT_GT(std::abs(u.correlation(delay, m)), 0.9);
  bool named = false;  // a trade-off beyond 0.95 is named in the warnings
  for (const std::string& w : r.diagnostics.warnings)
    named = named || w.find("delay[0] and m trade off") != std::string::npos;
  EXPECT_EQ(named, std::abs(u.correlation(delay, m)) > 0.95);
  StageParams with_true_m = Stage(r);
  with_true_m.m_kg = kTruth.m_kg / kTruth.k_N_per_m * Stage(r).k_N_per_m;
  ExpectIdentifiableNear(with_true_m, kTruth, 0.005);
}

TEST(identify_Delay, AWindowIsNotFittedBeforeItsFirstInput) {
  // A window cut mid-motion from a longer run, its sensor 10 samples late: the first 10 samples
  // show motion from before the log's first input, which the model cannot know. Fitted, they
  // distort the fit (on the suite's 2 kHz triangle window m/k was 3x off with a tight
  // interval); the cost leaves them out, and so does the RMSE.
  GenerateOptions o;
  o.excitation = Excitation::kRandomTriangles;
  o.duration_s = 0.3;
  o.seed = 42;
  o.start = GeneratedStart::kWindow;
  o.delay_samples = 10;
  const StageLog log = GenerateLog(kTruth, o);
  ParameterSpec spec;
  spec.Fix("delay", 1e-3);  // known: free, it would trade off against the fast pole
  for (const char* name : {"m", "b", "d", "alpha", "beta", "gamma"})
    spec.SetStart(name, GetStageParameter(kTruth, name));
  IdentifyOptions options;
  options.initial_state = InitialStateChoice::kEstimate;
  options.screening_starts = 0;
  const IdentifyResult r = Identify({log}, spec, options);
  // The RMSE of a fit that includes those samples is 7 % above the noise; the parameters are
  // within their intervals (0.3 s determine gamma to about 4 %).
  EXPECT_LE(r.logs[0].rmse_m, 1.05 * kNoise_m);
  ASSERT_TRUE(r.uncertainty.Reported()) << r.uncertainty.message;
  ExpectTruthWithinStdErrors(r, 4);
  const auto* m_over_k = r.uncertainty.Combination("m_over_k_s2");
  EXPECT_NEAR(m_over_k->value, kTruth.m_kg / kTruth.k_N_per_m, 4 * m_over_k->std_error);
  EXPECT_NEAR(double(r.logs[0].fitted_samples), double(log.size() - 10), 1.0);
}

TEST(identify_Diagnostics, AFitThatDoesNotExplainTheLogWithholdsItsIntervals) {
  const StageLog log = Generated(Excitation::kRandomTriangles, 0.3, 96);
  ParameterSpec wrong;
  wrong.Fix("alpha", 0.1);  // far from the truth's 0.38: the fit cannot reach the noise
  const IdentifyResult r = Identify({log}, wrong, IdentifyOptions{});
  ASSERT_GT(r.diagnostics.rmse_over_noise, kTrustedRmseOverNoise);
  EXPECT_TRUE(r.uncertainty.available);
  EXPECT_TRUE(r.uncertainty.withheld);
  EXPECT_FALSE(r.uncertainty.Reported());
  const nlohmann::json j = FitToJson(r, {}, IdentifyOptions{});
  EXPECT_TRUE(j.at("std_error").is_null());
  EXPECT_TRUE(j.at("ci95").is_null());
  EXPECT_TRUE(j.at("intervals_withheld").get<bool>());
  EXPECT_FALSE(j.at("rank_deficient").get<bool>());
  EXPECT_TRUE(j.at("conditional_uncertainty").at("std_error").contains("beta"));
  // A log from rest: the unexplained fit escalates, but the window-only steps do not run.
  EXPECT_GT(j.at("escalated_starts").get<int>(), 0);
  EXPECT_EQ(j.at("regridded_starts").get<int>(), 0);
  EXPECT_FALSE(j.at("second_search").get<bool>());
  // The right model on the same log explains it and reports its intervals.
  const IdentifyResult right = Identify({log}, ParameterSpec{}, IdentifyOptions{});
  EXPECT_LE(right.diagnostics.rmse_over_noise, kTrustedRmseOverNoise);
  EXPECT_TRUE(right.uncertainty.Reported());
  const nlohmann::json explained = FitToJson(right, {}, IdentifyOptions{});
  EXPECT_FALSE(explained.contains("conditional_uncertainty"));
  EXPECT_EQ(explained.at("escalated_starts").get<int>(), 0);
  // It was the default start's fit, with white noise left: no global search ran. The wrong
  // model's fit is not white, so its search ran.
  EXPECT_TRUE(explained.at("search_skipped").get<bool>());
  EXPECT_EQ(explained.at("screened_starts").get<int>(), 0);
  EXPECT_FALSE(j.at("search_skipped").get<bool>());
  EXPECT_GT(j.at("screened_starts").get<int>(), 0);
}

// The same fit whatever --threads is: the white test that skips the search and the search's
// choices are hard thresholds, so they must see the same numbers. Two logs (Ceres splits the
// residual blocks between threads), one that the default start fits (a skipped search) and,
// with alpha held wrong, one that searches and escalates.
TEST(identify_Reproducibility, TheSameFitWithOneOrTwoThreads) {
  const std::vector<StageLog> logs = {Generated(Excitation::kRandomTriangles, 0.3, 96),
                                      Generated(Excitation::kMultisine, 0.3, 97)};
  ParameterSpec wrong;
  wrong.Fix("alpha", 0.1);
  for (const ParameterSpec& spec : {ParameterSpec{}, wrong}) {
    IdentifyOptions one, two;
    two.threads = 2;
    const IdentifyResult a = Identify(logs, spec, one), b = Identify(logs, spec, two);
    EXPECT_EQ(a.values, b.values);
    EXPECT_EQ(a.final_cost, b.final_cost);
    EXPECT_EQ(a.search_skipped, b.search_skipped);
    EXPECT_EQ(a.best_start, b.best_start);
    EXPECT_EQ(a.screened, b.screened);
    EXPECT_EQ(a.escalated, b.escalated);
  }
}

TEST(identify_RobustLoss, HuberIgnoresOutliersThatBiasLeastSquares) {
  StageLog log = Generated(Excitation::kRandomTriangles, 0.6, 51);
  for (size_t i = 50; i < log.size(); i += 97) log.y_m[i] += 3e-6;  // sensor glitches
  const IdentifyResult plain = Identify({log}, ParameterSpec{}, IdentifyOptions{});
  IdentifyOptions robust;
  robust.loss = LossKind::kHuber;
  robust.loss_scale_m = 3e-8;
  const IdentifyResult huber = Identify({log}, ParameterSpec{}, robust);
  ExpectIdentifiableNear(Stage(huber), kTruth, 0.005);
  const auto error = [](const StageParams& p) {
    return std::abs(p.gamma_per_V / kTruth.gamma_per_V - 1);
  };
  EXPECT_LT(error(Stage(huber)), error(Stage(plain)));
}

TEST(identify_RankDeficiency, IsReportedNotPrinted) {
  // A single rise from 0 V: only beta + gamma shapes the loop, not beta and gamma apart.
  const StageLog rise = Generated(Excitation::kTriangle, 0.09, 61);
  const IdentifyResult r = Identify({rise}, ParameterSpec{}, IdentifyOptions{});
  EXPECT_FALSE(r.uncertainty.available);
  EXPECT_NE(r.uncertainty.message.find("rank-deficient"), std::string::npos);
  const nlohmann::json j = FitToJson(r, {}, IdentifyOptions{});
  EXPECT_TRUE(j.at("rank_deficient").get<bool>());
  EXPECT_TRUE(j.at("std_error").is_null());
  EXPECT_TRUE(j.at("correlation").is_null());
  EXPECT_TRUE(j.at("ci95_simultaneous").is_null());
  // No Bonferroni family without intervals: the note points to the reason instead.
  EXPECT_EQ(j.at("simultaneous_note").get<std::string>().find("1 - 0.05/"), std::string::npos);
}

TEST(identify_Identifiability, FreeingMBAndKIsRefusedWithTheReason) {
  const StageLog log = Generated(Excitation::kTriangle, 0.2, 71);
  ParameterSpec spec;
  spec.Free("k");
  try {
    Identify({log}, spec, IdentifyOptions{});
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("m/k and b/k"), std::string::npos) << e.what();
  }
}

TEST(identify_Identifiability, FixingMInsteadOfKGivesTheSameRatios) {
  const StageLog log = Generated(Excitation::kRandomTriangles, 0.6, 81);
  ParameterSpec spec;
  spec.Free("k");
  spec.Fix("m", 1.0);
  const IdentifyResult r = Identify({log}, spec, IdentifyOptions{});
  EXPECT_DOUBLE_EQ(Stage(r).m_kg, 1.0);
  ExpectIdentifiableNear(Stage(r), kTruth, 0.005);
  EXPECT_NE(r.identifiability_note.find("m is fixed"), std::string::npos);
}

TEST(identify_ExplicitStart, IsUsedAsGivenWithoutTheDefaultGrid) {
  const StageLog log = Generated(Excitation::kTriangle, 0.1, 95);
  ParameterSpec spec;
  for (const char* name : {"m", "b", "d", "alpha", "beta", "gamma"})
    spec.SetStart(name, GetStageParameter(kTruth, name) * 1.3);
  IdentifyOptions options;
  options.max_iterations = 0;  // the result is the start itself
  const IdentifyResult r = Identify({log}, spec, options);
  for (const char* name : {"m", "b", "d", "alpha", "beta", "gamma"})
    EXPECT_NEAR(GetStageParameter(Stage(r), name) / GetStageParameter(kTruth, name), 1.3, 1e-9)
        << name;
}

TEST(identify_Diagnostics, ReportTheNoiseAndWarnOnAFitFarAboveIt) {
  const StageLog log = Generated(Excitation::kRandomTriangles, 0.3, 96);
  const IdentifyResult good = Identify({log}, ParameterSpec{}, IdentifyOptions{});
  EXPECT_NEAR(good.diagnostics.noise_m, kNoise_m, 0.1 * kNoise_m);
  EXPECT_LT(good.diagnostics.rmse_over_noise, 1.05);
  ParameterSpec wrong;
  wrong.Fix("alpha", 0.1);  // far from the truth's 0.38: the fit cannot reach the noise
  IdentifyOptions few;
  few.max_iterations = 10;  // enough to see it stay far above the noise
  const IdentifyResult bad = Identify({log}, wrong, few);
  EXPECT_GT(bad.diagnostics.rmse_over_noise, 1.5);
  bool warned = false;
  for (const std::string& w : bad.diagnostics.warnings)
    warned =
        warned || w.find("holds structure its noise model does not explain") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(identify_Divergence, AStartThatBlowsUpIsAnErrorNotANaN) {
  const StageLog log = Generated(Excitation::kTriangle, 0.2, 91);
  ParameterSpec spec;
  spec.SetStart("beta", 0.01);
  spec.SetStart("gamma", -0.5);  // beta + gamma < 0: h grows without bound
  IdentifyOptions options;
  options.model.divergence_limit_m = 1e-3;
  EXPECT_THROW(Identify({log}, spec, options), InvalidArgument);
}

}  // namespace
}  // namespace pzt::identify
