// Statistics of the sweep on hand-made histories whose answers are worked out by hand.

#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/io/table.hpp"
#include "pzt/sweep/records.hpp"
#include "pzt/sweep/stats.hpp"
#include "pzt/sweep/summary.hpp"

namespace pzt::sweep {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(bench_Stats, QuantileInterpolatesLinearlyBetweenOrderStatistics) {
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0};  // unsorted on purpose
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.25), 1.75);  // position 0.75 between 1 and 2
  EXPECT_DOUBLE_EQ(Quantile(v, 0.75), 3.25);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile({7.0}, 0.3), 7.0);
}

TEST(bench_Stats, QuantileOfInfiniteValuesIsNeverNaN) {
  EXPECT_DOUBLE_EQ(Quantile({1.0, kInf, kInf}, 0.0), 1.0);
  EXPECT_EQ(Quantile({1.0, kInf, kInf}, 0.5), kInf);
  EXPECT_EQ(Quantile({kInf, kInf}, 0.25), kInf);
}

TEST(bench_Stats, QuantileRejectsEmptySamplesAndBadLevels) {
  EXPECT_THROW(Quantile({}, 0.5), InvalidArgument);
  EXPECT_THROW(Quantile({1.0}, 1.5), InvalidArgument);
  EXPECT_THROW(Quantile({1.0}, -0.1), InvalidArgument);
}

const std::vector<tune::HistoryPoint> kHistory = {{1, 10.0}, {5, 4.0}, {20, 1.0}};

TEST(bench_Stats, BestSoFarIsTheStepFunctionOfTheHistory) {
  EXPECT_EQ(BestSoFar(kHistory, 0), kInf);
  EXPECT_DOUBLE_EQ(BestSoFar(kHistory, 1), 10.0);
  EXPECT_DOUBLE_EQ(BestSoFar(kHistory, 4), 10.0);
  EXPECT_DOUBLE_EQ(BestSoFar(kHistory, 5), 4.0);
  EXPECT_DOUBLE_EQ(BestSoFar(kHistory, 19), 4.0);
  EXPECT_DOUBLE_EQ(BestSoFar(kHistory, 1000), 1.0);
}

TEST(bench_Stats, EvaluationsToReachIsTheFirstImprovementAtOrBelowTheTarget) {
  EXPECT_EQ(EvaluationsToReach(kHistory, 10.0), 1);
  EXPECT_EQ(EvaluationsToReach(kHistory, 4.0), 5);
  EXPECT_EQ(EvaluationsToReach(kHistory, 3.9), 20);
  EXPECT_EQ(EvaluationsToReach(kHistory, 0.5), -1);
  EXPECT_EQ(EvaluationsToReach({}, 1e30), -1);
}

TEST(bench_Stats, ErtCountsFailedRunsInFull) {
  // Reached after 5 and 20 evaluations; the failure used 100: (5 + 100 + 20) / 2.
  const std::vector<Attempt> attempts = {{5, 100}, {-1, 100}, {20, 50}};
  EXPECT_DOUBLE_EQ(ExpectedRunningTime(attempts), 62.5);
  EXPECT_DOUBLE_EQ(SuccessRate(attempts), 2.0 / 3.0);
  // A run that stopped early (converged after 30) contributes what it used.
  EXPECT_DOUBLE_EQ(ExpectedRunningTime({{10, 400}, {-1, 30}}), 40.0);
}

TEST(bench_Stats, ErtWithoutSuccessIsInfinite) {
  EXPECT_EQ(ExpectedRunningTime({{-1, 100}, {-1, 7}}), kInf);
  EXPECT_DOUBLE_EQ(SuccessRate({{-1, 100}}), 0.0);
  EXPECT_DOUBLE_EQ(SuccessRate({}), 0.0);
}

TEST(bench_Stats, TargetsLieAboveTheBestForAnySign) {
  EXPECT_DOUBLE_EQ(TargetValue(2.0, 0.1), 2.2);
  EXPECT_DOUBLE_EQ(TargetValue(-2.0, 0.1), -1.8);
}

RunRecord Run(const std::string& tuner, int seed, std::vector<tune::HistoryPoint> history,
              long evaluations) {
  RunRecord r;
  r.key = {tuner, IndexKind::kIAE, seed};
  r.best_cost = history.back().best;
  r.gains = {1.0, 2.0, 0.5};
  r.evaluations = evaluations;
  r.termination = "budget";
  r.history = std::move(history);
  return r;
}

// Best 1.0, targets 1.1, 1.01, 1.001. a reaches all three after 3 evaluations; b reaches
// 1.1 after 2 and 1.01 after 6, never 1.001.
std::vector<RunRecord> TwoRuns() {
  return {Run("a", 1, {{1, 10.0}, {3, 1.0}}, 6), Run("b", 1, {{2, 1.05}, {6, 1.005}}, 6)};
}

TEST(bench_Stats, TargetsComeFromTheBestRunOfEachIndex) {
  const Targets t = ComputeTargets(TwoRuns());
  ASSERT_EQ(t.size(), 1u);
  ASSERT_EQ(t.at(IndexKind::kIAE).size(), 3u);
  EXPECT_DOUBLE_EQ(t.at(IndexKind::kIAE)[0], 1.1);
  EXPECT_DOUBLE_EQ(t.at(IndexKind::kIAE)[1], 1.01);
  EXPECT_DOUBLE_EQ(t.at(IndexKind::kIAE)[2], 1.001);
}

TEST(bench_Stats, RuntimeEcdfCountsRunTargetPairs) {
  const std::vector<RunRecord> runs = TwoRuns();
  const std::vector<double> ecdf = RuntimeEcdf({&runs[0], &runs[1]}, ComputeTargets(runs), 6);
  const std::vector<double> expected = {0.0, 1.0 / 6, 4.0 / 6, 4.0 / 6, 4.0 / 6, 5.0 / 6};
  ASSERT_EQ(ecdf.size(), expected.size());
  for (size_t i = 0; i < ecdf.size(); ++i) EXPECT_DOUBLE_EQ(ecdf[i], expected[i]) << i;
}

TEST(bench_Stats, ConvergenceBandIsTheQuartilesOfTheBestSoFar) {
  const std::vector<RunRecord> runs = TwoRuns();
  const ConvergenceBand band = Convergence({&runs[0], &runs[1]}, 3);
  ASSERT_EQ(band.evaluations.size(), 3u);
  EXPECT_EQ(band.median[0], kInf);          // b's first evaluation is its second
  EXPECT_DOUBLE_EQ(band.median[1], 5.525);  // (10 + 1.05) / 2
  EXPECT_DOUBLE_EQ(band.q25[1], 1.05 + 0.25 * (10.0 - 1.05));
  EXPECT_DOUBLE_EQ(band.q75[2], 1.0 + 0.75 * 0.05);
}

TEST(bench_Stats, SummaryGivesSuccessAndErtPerTarget) {
  const std::vector<SummaryRow> rows = Summarize(TwoRuns());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].tuner, "a");
  EXPECT_EQ(rows[0].ert_evaluations, (std::vector<double>{3.0, 3.0, 3.0}));
  EXPECT_EQ(rows[1].tuner, "b");
  EXPECT_EQ(rows[1].success_rate, (std::vector<double>{1.0, 1.0, 0.0}));
  EXPECT_DOUBLE_EQ(rows[1].ert_evaluations[0], 2.0);
  EXPECT_DOUBLE_EQ(rows[1].ert_evaluations[1], 6.0);
  EXPECT_EQ(rows[1].ert_evaluations[2], kInf);
  EXPECT_DOUBLE_EQ(rows[1].median_cost, 1.005);
}

TEST(bench_Stats, RunsCsvRoundTripsExactly) {
  std::vector<RunRecord> runs = TwoRuns();
  runs[0].best_cost = runs[0].history.back().best = 0.1 + 0.2;  // not a short decimal
  runs[0].wall_time_s = 0.25;
  const std::vector<std::string> names = {"Kp", "Ki", "Kd"};
  const std::string path = ::testing::TempDir() + "/bench_roundtrip_runs.csv";
  WriteRunsFiles(path, runs, {}, names);
  EXPECT_EQ(HistoriesPath(path), ::testing::TempDir() + "/bench_roundtrip_histories.csv");
  std::vector<std::string> read_names;
  const std::vector<RunRecord> back = ReadRunsCsv(path, nullptr, &read_names);
  EXPECT_EQ(read_names, names);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].best_cost, 0.1 + 0.2);
  EXPECT_EQ(back[0].gains, runs[0].gains);
  EXPECT_EQ(back[1].history.size(), 2u);
  EXPECT_EQ(back[1].history[1].evaluations, 6);
  EXPECT_EQ(RunsCsv(back, {}, names), RunsCsv(runs, {}, names));
  EXPECT_EQ(HistoriesCsv(back), HistoriesCsv(runs));
  // One column per gain, one line per history point: nothing packed into a cell.
  EXPECT_EQ(RunsCsv(runs, {}, names)
                .rfind("tuner,index,seed,run_seed,best_cost,Kp,Ki,Kd,evaluations,wall_time_s,", 0),
            0u);
  EXPECT_EQ(HistoriesCsv(runs),
            "tuner,index,seed,run_seed,evaluation,best_cost\n"
            "a,IAE,1,0,1,10\na,IAE,1,0,3,0.30000000000000004\n"
            "b,IAE,1,0,2,1.05\nb,IAE,1,0,6,1.0049999999999999\n");
}

// The runs.csv written before histories.csv (gains and history packed into cells) still
// reads, to the same runs.
TEST(bench_Stats, APackedRunsCsvOfEarlierVersionsReads) {
  const std::string path = ::testing::TempDir() + "/bench_packed_runs.csv";
  WriteFileAtomically(path,
                      "tuner,index,seed,run_seed,best_cost,gains,evaluations,wall_time_s,"
                      "termination,native_code,evals_to_eps_1e-01,evals_to_eps_1e-02,"
                      "evals_to_eps_1e-03,history\n"
                      "a,IAE,1,0,1,1 2 0.5,6,0,budget,0,3,3,3,1:10 3:1\n"
                      "b,IAE,1,0,1.0049999999999999,1 2 0.5,6,0,budget,0,2,6,,2:1.05 "
                      "6:1.0049999999999999\n");
  const std::vector<RunRecord> back = ReadRunsCsv(path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].gains, (std::vector<double>{1, 2, 0.5}));
  EXPECT_EQ(HistoriesCsv(back), HistoriesCsv(TwoRuns()));
  EXPECT_EQ(back[1].best_cost, 1.005);
}

TEST(bench_Stats, RunsCsvNamesTheLineOfABadRow) {
  const std::string path = ::testing::TempDir() + "/bench_bad_runs.csv";
  WriteRunsFiles(path, TwoRuns(), {}, {});
  std::string text = RunsCsv(TwoRuns());
  text += "a,IAE,zz\n";
  WriteFileAtomically(path, text);
  try {
    ReadRunsCsv(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":4"), std::string::npos) << e.what();
  }
}

// A run whose history lines are cut, missing or of another run_seed is damaged, named by its
// line in histories.csv; the other run is kept.
TEST(bench_Stats, ARunWithoutItsWholeHistoryIsDamaged) {
  const std::string path = ::testing::TempDir() + "/bench_history_runs.csv";
  const std::string histories = HistoriesCsv(TwoRuns());
  for (const auto& [edit, why] : std::vector<std::pair<std::string, std::string>>{
           {"b,IAE,1,0,6,1.0049999999999999\n", "does not end at best_cost"},
           {"b,IAE,1,0,6,1.00x\n", "histories.csv:5: best_cost"},
           {"b,IAE,1,7,6,1.0049999999999999\n", "run_seed differs from the run's earlier lines"}}) {
    std::string text = histories;
    const std::string last = "b,IAE,1,0,6,1.0049999999999999\n";
    text.replace(text.find(last), last.size(), edit == last ? "" : edit);
    WriteFileAtomically(path, RunsCsv(TwoRuns()));
    WriteFileAtomically(HistoriesPath(path), text);
    std::vector<DamagedRow> damaged;
    const std::vector<RunRecord> kept = ReadRunsCsv(path, &damaged);
    ASSERT_EQ(kept.size(), 1u) << why;
    EXPECT_EQ(kept[0].key.tuner, "a");
    ASSERT_EQ(damaged.size(), 1u) << why;
    EXPECT_EQ(damaged[0].line, 3);
    EXPECT_NE(damaged[0].problem.find(why), std::string::npos) << damaged[0].problem;
  }
  std::filesystem::remove(HistoriesPath(path));
  std::vector<DamagedRow> damaged;
  EXPECT_TRUE(ReadRunsCsv(path, &damaged).empty());
  EXPECT_EQ(damaged.size(), 2u);
}

TEST(bench_Stats, AKeyRecordedTwiceIsAnError) {
  std::vector<RunRecord> runs = TwoRuns();
  runs.push_back(runs[0]);
  EXPECT_THROW(Canonical(runs), InvalidArgument);
}

}  // namespace
}  // namespace pzt::sweep
