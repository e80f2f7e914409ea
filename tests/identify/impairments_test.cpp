// A few cases of the impairment suite (impairments.hpp; scripts/identify_impairments.sh runs
// all of them): logs with known truth and one impairment, fitted by the default command (or
// the remedy the case names) and judged against the truth.

#include <gtest/gtest.h>

#include "pzt/identify/identify.hpp"
#include "pzt/identify/noise_model.hpp"
#include "pzt/identify/testing/impairments.hpp"

namespace pzt::identify {
namespace {

ImpairmentVerdict Verdict(const std::string& impairment, int draw) {
  const ImpairmentResult r = RunImpairment(MakeImpairmentCase(impairment, draw, 1));
  return r.verdict;
}

// 10 nm of 1 kHz-filtered noise: the parameters right, the intervals under the noise model
// containing the truth, and no warning (the third-difference gate withheld them).
TEST(identify_Impairments, FilteredNoiseIsRight) {
  EXPECT_EQ(Verdict("filtered-1k", 1), ImpairmentVerdict::kRight);
}

// 1 % log creep moves gamma by 14 %: the misfit test says creep- or drift-like and withholds.
TEST(identify_Impairments, CreepIsCalledOut) {
  const ImpairmentResult r = RunImpairment(MakeImpairmentCase("creep-1%", 1, 1));
  EXPECT_EQ(r.verdict, ImpairmentVerdict::kHonest);
  EXPECT_FALSE(r.intervals);
  EXPECT_NE(r.first_warning.find("slow structure"), std::string::npos) << r.first_warning;
}

// Spikes with --loss huber: the robust scale lets the intervals through.
TEST(identify_Impairments, SpikesWithHuberAreRight) {
  EXPECT_EQ(Verdict("spikes-huber", 0), ImpairmentVerdict::kRight);
}

// One sample of delay, fitted with the delay fixed at 0: the misfit test fires.
TEST(identify_Impairments, AnUnmodelledDelayIsCalledOut) {
  EXPECT_EQ(Verdict("delay", 0), ImpairmentVerdict::kHonest);
}

// The noise model of a fit is fitted to every sample's residual, though Ceres solves on each
// log's residuals reduced to a few rows (model_cost.hpp): 10 nm of 1 kHz-filtered noise reads
// as 10 nm with a bandwidth near the filter's, not as the reduced rows' numbers.
TEST(identify_Impairments, TheNoiseModelSeesEverySampleOfAReducedFit) {
  const ImpairmentCase c = MakeImpairmentCase("filtered-1k", 1, 1);
  const StageLog log = MakeImpairedLog(c);
  const IdentifyResult fit = Identify({log}, c.spec, c.options);
  ASSERT_EQ(fit.logs.size(), 1u);
  const NoiseModel& noise = fit.logs[0].noise_model;
  EXPECT_EQ(noise.source, "residual");
  EXPECT_NEAR(noise.rms, 10e-9, 1.5e-9);
  EXPECT_GT(noise.bandwidth_Hz(), 500.0);
  EXPECT_LT(noise.bandwidth_Hz(), 2500.0);
}

}  // namespace
}  // namespace pzt::identify
