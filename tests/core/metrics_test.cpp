#include "pzt/core/step_metrics.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/indices.hpp"

namespace pzt {
namespace {

std::vector<double> Times(double t_end, int n) {
  std::vector<double> t(n + 1);
  for (int i = 0; i <= n; ++i) t[i] = t_end * i / n;
  return t;
}

TEST(core_StepInfo, FirstOrderResponseHasAnalyticRiseAndSettling) {
  const double tau = 0.01;
  const auto t = Times(0.2, 200000);
  std::vector<double> y(t.size());
  for (size_t i = 0; i < t.size(); ++i) y[i] = 1.0 - std::exp(-t[i] / tau);
  StepInfoOptions o;
  o.y_final = 1.0;
  const StepInfo s = ComputeStepInfo(t, y, o, 1.0);
  EXPECT_NEAR(s.rise_time_s, tau * std::log(9.0), 1e-6);
  EXPECT_NEAR(s.rise_time_0_90_s, tau * std::log(10.0), 1e-6);
  EXPECT_NEAR(s.settling_time_s, tau * std::log(50.0), 1e-6);
  EXPECT_NEAR(s.overshoot_pct, 0.0, 1e-12);
  EXPECT_NEAR(s.steady_state_error, std::exp(-20.0), 1e-12);
}

TEST(core_StepInfo, UnderdampedSecondOrderHasAnalyticOvershootAndPeakTime) {
  const double zeta = 0.3, wn = 100.0, wd = wn * std::sqrt(1 - zeta * zeta);
  const auto t = Times(0.5, 500000);
  std::vector<double> y(t.size());
  for (size_t i = 0; i < t.size(); ++i)
    y[i] = 1 - std::exp(-zeta * wn * t[i]) *
                   (std::cos(wd * t[i]) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t[i]));
  const StepInfo s = ComputeStepInfo(t, y);
  EXPECT_NEAR(s.overshoot_pct, 100 * std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta)), 1e-3);
  EXPECT_NEAR(s.peak_time_s, M_PI / wd, 1e-5);
  EXPECT_NEAR(s.peak, 1 + std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta)), 1e-5);
  EXPECT_GT(s.settling_time_s, s.peak_time_s);
}

TEST(core_StepInfo, ConfigurableLimitsAndBand) {
  const auto t = Times(1.0, 100000);
  std::vector<double> y(t.size());
  for (size_t i = 0; i < t.size(); ++i) y[i] = std::min(1.0, t[i] / 0.5);  // ramp to 1 at 0.5 s
  StepInfoOptions o;
  o.rise_low = 0.05;
  o.rise_high = 0.95;
  o.settling_band = 0.05;
  const StepInfo s = ComputeStepInfo(t, y, o);
  EXPECT_NEAR(s.rise_time_s, 0.45, 1e-4);
  EXPECT_NEAR(s.settling_time_s, 0.475, 1e-4);
  o.rise_low = 0.96;
  EXPECT_THROW(o.Validate(), InvalidArgument);
}

TEST(core_StepInfo, UndershootOfANonMinimumPhaseResponse) {
  const auto t = Times(1.0, 100000);
  std::vector<double> y(t.size());
  for (size_t i = 0; i < t.size(); ++i)
    y[i] = 1 - std::exp(-10 * t[i]) - 2 * t[i] * std::exp(-20 * t[i]) * 10;
  const StepInfo s = ComputeStepInfo(t, y);
  EXPECT_GT(s.undershoot_pct, 0.0);
}

TEST(core_Indices, TrapezoidalIndicesOfAnExponentialError) {
  const auto t = Times(2.0, 200000);
  std::vector<double> e(t.size());
  for (size_t i = 0; i < t.size(); ++i) e[i] = std::exp(-t[i]);
  const Indices ix = IndicesFromSamples(t, e);
  const double T = 2.0;
  EXPECT_NEAR(ix[IndexKind::kIAE], 1 - std::exp(-T), 1e-8);
  EXPECT_NEAR(ix[IndexKind::kISE], 0.5 * (1 - std::exp(-2 * T)), 1e-8);
  EXPECT_NEAR(ix[IndexKind::kITAE], 1 - (1 + T) * std::exp(-T), 1e-8);
  EXPECT_NEAR(ix[IndexKind::kITSE], 0.25 * (1 - (1 + 2 * T) * std::exp(-2 * T)), 1e-8);
  CompositeWeights w{2.0, 3.0};
  EXPECT_NEAR(ix.Get(IndexKind::kITSEPlusAE, w), 2 * ix[IndexKind::kITSE] + 3 * ix[IndexKind::kIAE],
              1e-15);
  EXPECT_NEAR(ix.Get(IndexKind::kITSEPlusAE), ix[IndexKind::kITSE] + ix[IndexKind::kIAE], 1e-15);
  const Indices um = ix.Scaled(0.5);
  EXPECT_NEAR(um[IndexKind::kISE], 0.25 * ix[IndexKind::kISE], 1e-15);
}

TEST(core_ErrorStats, MinMaxAndRms) {
  const auto t = Times(1.0, 100000);
  std::vector<double> e(t.size());
  for (size_t i = 0; i < t.size(); ++i) e[i] = std::sin(2 * M_PI * t[i]);
  const ErrorStats s = ComputeErrorStats(t, e, 0.0, 1.0);
  EXPECT_NEAR(s.min, -1.0, 1e-8);
  EXPECT_NEAR(s.max, 1.0, 1e-8);
  EXPECT_NEAR(s.rms, 1 / std::sqrt(2.0), 1e-8);
}

TEST(core_IndexNames, ParseAndReject) {
  EXPECT_EQ(ParseIndexKind("itse+ae"), IndexKind::kITSEPlusAE);
  EXPECT_EQ(ParseIndexKind("IAE"), IndexKind::kIAE);
  try {
    ParseIndexKind("iea");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ITSE+AE"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("IT2AE"), std::string::npos);
  }
  EXPECT_EQ(ParseIndexKind("it2ae"), IndexKind::kIT2AE);
  EXPECT_EQ(ParseIndexKind("itse_ae"), IndexKind::kITSEPlusAE);
  EXPECT_EQ(IndexNameList(" or "), "IAE, ISE, ITAE, ITSE, ITSE+AE or IT2AE");
  EXPECT_THROW(Indices()[IndexKind::kITSEPlusAE], InvalidArgument);  // a composite: Get
}

}  // namespace
}  // namespace pzt
