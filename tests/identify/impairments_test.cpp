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

// One sample of delay with the delay search off (delay fixed at 0): the misfit test fires.
TEST(identify_Impairments, AnUnmodelledDelayIsCalledOut) {
  IdentifyOptions off;
  off.delay_search_samples = 0;
  const ImpairmentResult r = RunImpairment(MakeImpairmentCase("delay", 0, 1, off));
  EXPECT_EQ(r.verdict, ImpairmentVerdict::kHonest);
}

// Two samples of delay by default: the residual's delay-like structure starts the delay
// search, the profile's least cost is at 2 samples, and the delay fitted free from there is
// the truth's within a fifth of a sample, m/k and b/k right, with no warning.
TEST(identify_Impairments, ADelayOfTwoSamplesIsFoundByDefault) {
  const ImpairmentCase c = MakeImpairmentCase("delay", 1, 1);
  ASSERT_EQ(c.base.generate.delay_samples, 2);
  const StageLog log = MakeImpairedLog(c);
  const IdentifyResult fit = Identify({log}, c.spec, c.options);
  EXPECT_EQ(fit.delay.how, "fitted") << fit.delay.note;
  EXPECT_EQ(fit.delay.samples, 2);
  EXPECT_NEAR(fit.logs[0].delay_s, 2e-4, 0.2e-4);
  EXPECT_TRUE(fit.uncertainty.Reported());
  EXPECT_EQ(JudgeImpairment(c, fit, CleanTolerance(c)).verdict, ImpairmentVerdict::kRight);
}

// A delay-free log: no delay-like structure, so no search, and the fit is the one with the
// delay held at 0 (the same values as with the search off).
TEST(identify_Impairments, ADelayFreeLogIsNotSearched) {
  const ImpairmentCase c = MakeImpairmentCase("white", 0, 1);
  const StageLog log = MakeImpairedLog(c);
  const IdentifyResult fit = Identify({log}, c.spec, c.options);
  EXPECT_EQ(fit.delay.how, "zero");
  IdentifyOptions off = c.options;
  off.delay_search_samples = 0;
  EXPECT_EQ(Identify({log}, c.spec, off).values, fit.values);
}

// Hum of 20 nm at 50 Hz and 7 nm at 150 Hz: both lines reported, at their frequencies within
// 0.1 Hz and their amplitudes within 5 %, marked as mains.
TEST(identify_Impairments, HumIsReportedAsSpectralLines) {
  const ImpairmentCase c = MakeImpairmentCase("hum", 1, 1);
  const IdentifyResult fit = Identify({MakeImpairedLog(c)}, c.spec, c.options);
  const std::vector<SpectralLine>& lines = fit.logs[0].spectral_lines;
  ASSERT_GE(lines.size(), 2u);
  EXPECT_NEAR(lines[0].frequency_Hz, 50.0, 0.1);
  EXPECT_NEAR(lines[0].amplitude_m, 20e-9, 1e-9);
  EXPECT_TRUE(lines[0].mains);
  EXPECT_NEAR(lines[1].frequency_Hz, 150.0, 0.1);
  EXPECT_NEAR(lines[1].amplitude_m, 7e-9, 0.35e-9);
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
