// Gaps in the time column (stage_log.hpp, docs/identify.md "Gaps in the time column"): found
// where they are, split into segments with their own initial states, refused by option. The
// logs are generated from the thesis parameters, and the gap is rows taken out of them, so the
// truth is known on both sides of it.

#include <gtest/gtest.h>

#include "identify_test_util.hpp"
#include "pzt/core/errors.hpp"
#include "support/thrown_message.hpp"

namespace pzt::identify {
namespace {

using testing::ExpectIdentifiableNear;
using testing::Stage;

const StageParams kTruth;
constexpr double kNoise_m = 1e-8;

// The thesis triangle at 10 kHz for 1 s (at rest at the start; corners every 0.1 s) with rows
// [first, first + count) taken out, and file lines as a CSV with a header would have them.
StageLog LogWithGap(size_t first, size_t count) {
  StageLog full = testing::Generated(Excitation::kTriangle, 1.0, 5);
  StageLog log;
  log.file = "gap.csv";
  for (size_t i = 0; i < full.size(); ++i) {
    if (i >= first && i < first + count) continue;
    log.t_s.push_back(full.t_s[i]);
    log.u_V.push_back(full.u_V[i]);
    log.y_m.push_back(full.y_m[i]);
    log.line.push_back(static_cast<int>(i) + 2);
  }
  return log;
}

TEST(identify_Gaps, FoundWhereTheRowsAreMissingAndSplitThere) {
  // 20 rows lost around the triangle's peak at t = 0.5 s: a step of 2.1 ms, 21x the median.
  const StageLog log = LogWithGap(4990, 20);
  const std::vector<TimeGap> gaps = FindTimeGaps(log, 5.0);
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].index, 4990u);
  EXPECT_EQ(gaps[0].line, 5012);
  EXPECT_NEAR(gaps[0].step_s, 2.1e-3, 1e-12);
  EXPECT_NEAR(gaps[0].median_step_s, 1e-4, 1e-15);
  const std::string description = DescribeGap(log, gaps[0]);
  for (const char* needle : {"line 5012", "2.1 ms", "21x the median step of 100 us"})
    EXPECT_NE(description.find(needle), std::string::npos) << description;

  const std::vector<StageLog> segments = SplitAtGaps(log, gaps, 20);
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_EQ(segments[0].size(), 4990u);
  EXPECT_EQ(segments[1].size(), log.size() - 4990);
  EXPECT_FALSE(segments[0].after_gap);
  EXPECT_TRUE(segments[1].after_gap);
  EXPECT_EQ(segments[1].t_s.front(), log.t_s[4990]);
  EXPECT_EQ(segments[1].line.front(), 5012);
  EXPECT_NE(segments[1].segment.find("lines 5012-10002"), std::string::npos) << segments[1].segment;
  std::string reason;
  EXPECT_EQ(ChooseInitialState(segments[1], InitialStateChoice::kAuto, &reason),
            InitialStateKind::kEstimate);
  EXPECT_EQ(ChooseInitialState(segments[0], InitialStateChoice::kAuto, &reason),
            InitialStateKind::kRest);

  // Four dropped rows in a row (a step of 5x the median) are not a gap at the default factor.
  EXPECT_TRUE(FindTimeGaps(LogWithGap(3000, 4), 5.0).empty());
  // A segment shorter than the minimum is left out, and said so.
  std::vector<std::string> notes;
  const std::vector<StageLog> kept = HandleGaps({LogWithGap(10, 30)}, GapOptions{}, &notes);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_TRUE(kept[0].after_gap);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("1 segment shorter than 20 samples left out"), std::string::npos)
      << notes[0];
}

TEST(identify_Gaps, RefusedByOptionNamingTheFileAndLine) {
  GapOptions refuse;
  refuse.handling = GapHandling::kRefuse;
  const std::string message = test_support::MessageOf<InputError>(
      [&] { HandleGaps({LogWithGap(4990, 20)}, refuse, nullptr); });
  EXPECT_NE(message.find("gap.csv:5012"), std::string::npos) << message;
  EXPECT_NE(message.find("21x the median"), std::string::npos) << message;
}

// The split fits both segments with the parameters shared and the second segment's state at
// its first sample estimated: the truth within 0.5 % and 5 standard errors, at the noise level.
// Integrated through (ignore), the input interpolated across the peak is 0.8 V short of the one
// the stage saw, and the fit cannot reach the noise level: the test sees the gap.
TEST(identify_Gaps, SplitRecoversTheTruthWhereIntegratingThroughCannot) {
  const StageLog log = LogWithGap(4990, 20);
  std::vector<std::string> notes;
  const std::vector<StageLog> segments = HandleGaps({log}, GapOptions{}, &notes);
  ASSERT_EQ(segments.size(), 2u);
  IdentifyOptions options;
  options.screening_starts = 0;  // the default start alone: the test is about the split
  const IdentifyResult split = Identify(segments, ParameterSpec{}, options);
  ExpectIdentifiableNear(Stage(split), kTruth, 0.005);
  ASSERT_EQ(split.logs.size(), 2u);
  EXPECT_EQ(split.logs[1].initial_state, InitialStateKind::kEstimate);
  for (const LogFit& f : split.logs) EXPECT_LE(f.rmse_m, 1.05 * kNoise_m) << f.segment;
  ASSERT_TRUE(split.uncertainty.available) << split.uncertainty.message;
  for (size_t i = 0; i < split.uncertainty.names.size(); ++i) {
    const std::string& name = split.uncertainty.names[i];
    if (name == "m" || name == "b" || name.find('[') != std::string::npos) continue;
    EXPECT_LE(std::abs(split.uncertainty.value[i] - GetStageParameter(kTruth, name)),
              5 * split.uncertainty.std_error[i])
        << name;
  }

  const IdentifyResult through = Identify({log}, ParameterSpec{}, options);
  EXPECT_GT(through.logs[0].rmse_m, 1.2 * kNoise_m);
}

}  // namespace
}  // namespace pzt::identify
