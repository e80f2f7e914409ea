// The thesis numbers, as verified by an independent simulation (docs/model.md#the-thesis-numbers).

#include "pzt/thesis/thesis.hpp"

#include <map>

#include <gtest/gtest.h>

#include "core/test_util.hpp"

namespace pzt {
namespace {

using testing::RelativelyNear;

TEST(thesis_Thesis, OpenLoopTriangleErrorRangeWithinOnePercent) {
  const auto r = RunThesisTriangle(LoopMode::kOpenLoop, {});
  EXPECT_TRUE(RelativelyNear(r.errors.error_min_um, -7.4332, 0.01));
  EXPECT_TRUE(RelativelyNear(r.errors.error_max_um, 7.5000, 0.01));
  EXPECT_TRUE(RelativelyNear(r.errors.max_error_pct, 10.402, 0.01));
}

TEST(thesis_Thesis, FeedforwardTriangleErrorRangeWithinOnePercent) {
  const auto r = RunThesisTriangle(LoopMode::kFeedforward, {});
  EXPECT_TRUE(RelativelyNear(r.errors.error_min_um, -3.2537, 0.01));
  EXPECT_TRUE(RelativelyNear(r.errors.error_max_um, 3.2488, 0.01));
  EXPECT_TRUE(RelativelyNear(r.errors.max_error_pct, 4.507, 0.01));
}

TEST(thesis_Thesis, HybridTriangleMinimumWithinThreePercent) {
  const auto r = RunThesisTriangle(LoopMode::kHybrid, ThesisTriangleGains());
  EXPECT_TRUE(RelativelyNear(r.errors.error_min_um, ThesisHybridTriangle().error_min_um, 0.03));
}

// Not the thesis' figure: its +0.071 um maximum appears only in later periods (pzt reproduce
// prints both); in the first period an independent simulation peaks at +0.0451 um.
TEST(thesis_HybridTriangle, FirstPeriodMaximumMatchesAnIndependentSimulation) {
  const auto r = RunThesisTriangle(LoopMode::kHybrid, ThesisTriangleGains());
  EXPECT_TRUE(RelativelyNear(r.errors.error_min_um, -0.0783, 0.03));
  EXPECT_TRUE(RelativelyNear(r.errors.error_max_um, 0.0451, 0.03));
}

TEST(thesis_Thesis, OpenLoopStepStartsWithTheFullError) {
  const auto r = ReproduceThesis();
  EXPECT_NEAR(r.open_loop_step_initial_error_um, 72.104, 0.001);
  ASSERT_EQ(r.steps.size(), 5u);
}

TEST(thesis_Thesis, HybridStepStartsAtAbout5088Volts) {
  const auto spec = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  SimulationOptions opt;
  opt.t_end_s = 1e-4;
  double u0 = 0.0;
  SimulateLoop(spec, opt, [&](const LoopSample<double>& s) {
    if (s.t_s == 0.0) u0 = s.u_V;
  });
  // u = u_ref + Kp e at t = 0 with e = 80 V: 80 + 62.61 * 80.
  EXPECT_NEAR(u0, 80.0 + 62.61 * 80.0, 1e-9);
}

TEST(thesis_Thesis, RiseTimesOfIaeAndItaeMatchZeroToNinetyPercent) {
  for (const auto& row : ThesisStepTable()) {
    if (row.index != IndexKind::kIAE && row.index != IndexKind::kITAE) continue;
    const auto r = RunThesisStep(row.index, row.gains);
    EXPECT_TRUE(RelativelyNear(r.info.rise_time_0_90_s * 1e3, row.rise_time_ms, 0.02))
        << IndexName(row.index);
  }
}

TEST(thesis_Thesis, OvershootsAreOrderedAsInTable54) {
  std::map<IndexKind, double> overshoot;
  for (const auto& row : ThesisStepTable())
    overshoot[row.index] = RunThesisStep(row.index, row.gains).info.overshoot_pct;
  EXPECT_GT(overshoot[IndexKind::kITSE], overshoot[IndexKind::kISE]);
  EXPECT_GT(overshoot[IndexKind::kISE], overshoot[IndexKind::kITAE]);
  EXPECT_GT(overshoot[IndexKind::kITAE], overshoot[IndexKind::kITSEPlusAE]);
  EXPECT_GT(overshoot[IndexKind::kIAE], overshoot[IndexKind::kITSEPlusAE]);
}

TEST(thesis_Thesis, IndicesFallAsTheGainsGrowWithoutAVoltageLimit) {
  // docs/model.md#no-voltage-limit: doubling an index's thesis gains lowers IAE (IAE row) to x0.73
  // and ITSE (ITSE row) to x0.50, so without a voltage limit no finite optimum exists.
  for (const auto& row : ThesisStepTable()) {
    if (row.index != IndexKind::kIAE && row.index != IndexKind::kITSE) continue;
    const PidGains g = row.gains;
    const auto base = RunThesisStep(row.index, g);
    const auto doubled = RunThesisStep(row.index, {2 * g.kp, 2 * g.ki, 2 * g.kd});
    const double expected = row.index == IndexKind::kIAE ? 0.73 : 0.50;
    EXPECT_NEAR(doubled.indices.Get(row.index) / base.indices.Get(row.index), expected, 0.01)
        << IndexName(row.index);
  }
}

}  // namespace
}  // namespace pzt
