// A small real sweep (2 tuners x 1 index x 2 seeds, 30 evaluations of a 0.05-s loop): files,
// determinism, resume and shards.

#include <set>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "sweep_test_util.hpp"

namespace pzt::sweep {
namespace {

using namespace sweep_test;

TEST(bench_Sweep, WritesOneRowPerRunAndOnePerTunerAndIndex) {
  const std::string dir = Reference();
  const auto runs = Lines(Read(dir + "/runs.csv"));
  ASSERT_EQ(runs.size(), 1u + 4u);
  EXPECT_EQ(runs[0].rfind("tuner,index,seed,run_seed,best_cost,Kp,Ki,Kd,evaluations", 0), 0u)
      << runs[0];
  const auto histories = Lines(Read(dir + "/histories.csv"));
  ASSERT_GT(histories.size(), 1u + 4u);  // a line per improvement
  EXPECT_EQ(histories[0], "tuner,index,seed,run_seed,evaluation,best_cost");
  EXPECT_EQ(Lines(Read(dir + "/summary.csv")).size(), 1u + 2u);
  const std::string report = Read(dir + "/report.md");
  EXPECT_NE(report.find("| nlopt:LN_BOBYQA | ITAE | 2 |"), std::string::npos) << report;
  EXPECT_NE(report.find("| pso | ITAE | 2 |"), std::string::npos) << report;
  EXPECT_TRUE(fs::exists(dir + "/sweep.json"));
}

TEST(bench_Sweep, EveryRunSpendsAtMostTheBudgetAndEndsOnItsHistory) {
  const std::vector<RunRecord> runs = ReadRunsCsv(Reference() + "/runs.csv");
  ASSERT_EQ(runs.size(), 4u);
  std::set<std::uint64_t> seeds;
  for (const auto& r : runs) {
    EXPECT_GT(r.evaluations, 0) << r.key.Label();
    EXPECT_LE(r.evaluations, 30) << r.key.Label();
    ASSERT_FALSE(r.history.empty()) << r.key.Label();
    EXPECT_EQ(r.best_cost, r.history.back().best) << r.key.Label();
    EXPECT_EQ(r.gains.size(), 3u);
    EXPECT_EQ(r.run_seed, RunSeed(r.key, 1));
    seeds.insert(r.run_seed);
  }
  EXPECT_EQ(seeds.size(), 4u);
  // The random starts make the local tuner's seeds differ.
  EXPECT_NE(runs[0].best_cost, runs[1].best_cost);
}

TEST(bench_Sweep, TheSameCommandGivesTheSameRunsApartFromWallTimes) {
  const std::string dir = FreshDir("again");
  Sweep(dir);
  EXPECT_EQ(Without(Read(dir + "/runs.csv"), "wall_time_s"),
            Without(Read(Reference() + "/runs.csv"), "wall_time_s"));
}

TEST(bench_Sweep, ResumeSkipsRecordedRunsAndRerunsOnlyADeletedOne) {
  const std::string dir = FreshDir("resume");
  fs::create_directories(dir);
  fs::copy(Reference(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const std::string before = Read(dir + "/runs.csv");
  SweepOutcome second = Sweep(dir);
  EXPECT_EQ(second.ran, 0);
  EXPECT_EQ(second.skipped, 4);
  EXPECT_EQ(Read(dir + "/runs.csv"), before);  // wall times included: nothing was rerun
  EXPECT_EQ(Read(dir + "/histories.csv"), Read(Reference() + "/histories.csv"));

  std::vector<std::string> lines = Lines(before);
  std::string without_one;
  for (size_t i = 0; i < lines.size(); ++i)
    if (i != 2) without_one += lines[i] + "\n";
  std::ofstream(dir + "/runs.csv") << without_one;
  SweepOutcome third = Sweep(dir);
  EXPECT_EQ(third.ran, 1);
  EXPECT_EQ(third.skipped, 3);
  const std::vector<std::string> after = Lines(Read(dir + "/runs.csv"));
  ASSERT_EQ(after.size(), lines.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    if (i == 2) continue;  // the deleted row, rerun
    EXPECT_EQ(after[i], lines[i]) << "row " << i << " was rerun";
  }
  EXPECT_EQ(Without(Read(dir + "/runs.csv"), "wall_time_s"), Without(before, "wall_time_s"));
}

// The probe's case: a cell with junk appended, or a history cut mid-number, once passed
// std::stod and was kept as "already recorded", changing success rates with exit 0.
TEST(bench_Sweep, ResumeRedoesADamagedRowAndReportsIt) {
  const std::string dir = FreshDir("damaged");
  fs::create_directories(dir);
  fs::copy(Reference(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const std::vector<std::string> lines = Lines(Read(dir + "/runs.csv"));
  std::vector<std::string> damaged = lines;
  std::vector<std::string> cells = Cells(damaged[1]);
  cells[4] += "x";  // best_cost "0.0123x"
  damaged[1].clear();
  for (const auto& c : cells) damaged[1] += (damaged[1].empty() ? "" : ",") + c;
  // The last history value of row 4's run cut (histories.csv).
  const std::vector<std::string> row4 = Cells(lines[3]);
  const std::string run4 = row4[0] + "," + row4[1] + "," + row4[2] + ",";
  std::vector<std::string> history = Lines(Read(dir + "/histories.csv"));
  size_t last = 0;
  for (size_t i = 1; i < history.size(); ++i)
    if (history[i].rfind(run4, 0) == 0) last = i;
  ASSERT_GT(last, 0u);
  history[last].resize(history[last].size() - 3);
  std::string text, history_text;
  for (const auto& l : damaged) text += l + "\n";
  for (const auto& l : history) history_text += l + "\n";
  std::ofstream(dir + "/runs.csv") << text;
  std::ofstream(dir + "/histories.csv") << history_text;
  std::ostringstream progress;
  SweepOptions o = SmallSweep();
  o.progress = &progress;
  const SweepOutcome outcome = Sweep(dir, o);
  EXPECT_EQ(outcome.ran, 2);
  EXPECT_EQ(outcome.skipped, 2);
  ASSERT_EQ(outcome.damaged.size(), 2u);
  EXPECT_EQ(outcome.damaged[0].line, 2);
  EXPECT_NE(outcome.damaged[0].problem.find("best_cost"), std::string::npos)
      << outcome.damaged[0].problem;
  EXPECT_EQ(outcome.damaged[1].line, 4);
  // Cut to another number or to junk ("8.42e"): either way the run's history is refused.
  const std::string& cut = outcome.damaged[1].problem;
  EXPECT_TRUE(cut.find("does not end at best_cost") != std::string::npos ||
              cut.find("histories.csv:") != std::string::npos)
      << cut;
  EXPECT_NE(progress.str().find("runs.csv:2: damaged row dropped"), std::string::npos)
      << progress.str();
  // The redone runs are the runs of the reference, so the files are whole again.
  EXPECT_EQ(Without(Read(dir + "/runs.csv"), "wall_time_s"),
            Without(Read(Reference() + "/runs.csv"), "wall_time_s"));
  EXPECT_EQ(Read(dir + "/histories.csv"), Read(Reference() + "/histories.csv"));
  // merge never drops rows: a damaged shard is an error naming the line.
  std::ofstream(dir + "/runs.csv") << text;
  SweepSettings settings;
  try {
    MergeSweeps({dir}, FreshDir("merge_damaged"), &settings);
    FAIL() << "merged a damaged runs.csv";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("runs.csv:2"), std::string::npos) << e.what();
  }
}

TEST(bench_Sweep, TwoShardsMergedGiveTheSummaryOfOneRun) {
  SweepOptions first = SmallSweep(), second = SmallSweep();
  first.shard = Shard::Parse("1/2");
  second.shard = Shard::Parse("2/2");
  const std::string a = FreshDir("shard1"), b = FreshDir("shard2"), merged = FreshDir("merged");
  EXPECT_EQ(Sweep(a, first).ran, 2);
  EXPECT_EQ(Sweep(b, second).ran, 2);
  SweepSettings settings;
  const std::vector<RunRecord> runs = MergeSweeps({a, b}, merged, &settings);
  EXPECT_EQ(runs.size(), 4u);
  WriteResults(merged, runs, settings, {});
  EXPECT_EQ(Without(Read(merged + "/summary.csv"), "median_wall_time_s"),
            Without(Read(Reference() + "/summary.csv"), "median_wall_time_s"));
  EXPECT_EQ(Without(Read(merged + "/runs.csv"), "wall_time_s"),
            Without(Read(Reference() + "/runs.csv"), "wall_time_s"));
  EXPECT_EQ(Read(merged + "/histories.csv"), Read(Reference() + "/histories.csv"));
  // Merging a shard twice would count its runs twice.
  EXPECT_THROW(MergeSweeps({a, a}, FreshDir("twice"), &settings), InvalidArgument);
}

TEST(bench_Sweep, ADirectorySweptWithOtherSettingsIsRefused) {
  const std::string dir = FreshDir("other");
  fs::create_directories(dir);
  fs::copy(Reference(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  SweepOptions o = SmallSweep();
  o.settings.budget_evaluations = 31;
  EXPECT_THROW(RunSweep(dir, o, MakeProblem), InvalidArgument);
  o = SmallSweep();
  o.settings.problem = R"({"horizon_s": 0.1})";
  EXPECT_THROW(RunSweep(dir, o, MakeProblem), InvalidArgument);
  SweepSettings merged;
  EXPECT_THROW(MergeSweeps({FreshDir("not_a_sweep")}, FreshDir("m"), &merged), InvalidArgument);
}

TEST(bench_Sweep, JobsRunAtOnceWithTheResultsOfOneJob) {
  // Ipopt's runs may not overlap (TunerInfo::concurrent_runs), the others may.
  SweepOptions o = SmallSweep();
  o.tuners = {"pso", "nlopt:LN_BOBYQA", "ipopt"};
  SweepOptions parallel = o;
  parallel.jobs = 3;
  const std::string one = FreshDir("jobs1"), three = FreshDir("jobs3");
  EXPECT_EQ(Sweep(one, o).ran, 6);
  EXPECT_EQ(Sweep(three, parallel).ran, 6);
  EXPECT_EQ(Without(Read(three + "/runs.csv"), "wall_time_s"),
            Without(Read(one + "/runs.csv"), "wall_time_s"));
  EXPECT_EQ(Read(three + "/histories.csv"), Read(one + "/histories.csv"));
}

TEST(bench_Sweep, EveryRunOfPsoAndGaUsesTheWholeBudget) {
  // The regression: PSO and GA ran their default lengths (1000 and 1902
  // evaluations) whatever the budget. A cheap problem: only the counting matters.
  for (long budget : {1500L, 2500L}) {
    SweepOptions o = SmallSweep();
    o.tuners = {"pso", "ga"};
    o.seeds = 1;
    o.settings.budget_evaluations = budget;
    const SweepOutcome out =
        RunSweep(FreshDir("budget" + std::to_string(budget)), o,
                 [](IndexKind) { return std::make_unique<tune::RosenbrockProblem>(2); });
    ASSERT_EQ(out.runs.size(), 2u);
    for (const auto& r : out.runs) {
      EXPECT_EQ(r.evaluations, budget) << r.key.Label();
      EXPECT_EQ(r.termination, "budget") << r.key.Label();
    }
  }
}

TEST(bench_Sweep, HyperparametersReachTheRunsAndAreRecorded) {
  SweepOptions o = SmallSweep();
  o.parameters["pso"].Set("swarm_size", "5");
  const std::string dir = FreshDir("params");
  const SweepOutcome out = Sweep(dir, o);
  EXPECT_NE(Read(dir + "/sweep.json").find("\"swarm_size\": \"5\""), std::string::npos);
  // 30 evaluations, 5 particles: 6 iterations, recorded as sized.
  EXPECT_NE(Read(dir + "/sweep.json").find("\"iterations\": \"6\""), std::string::npos);
  EXPECT_NE(Without(Read(dir + "/runs.csv"), "wall_time_s"),
            Without(Read(Reference() + "/runs.csv"), "wall_time_s"));
  // Resuming with other hyperparameters for a recorded tuner is refused.
  SweepOptions other = o;
  other.parameters["pso"].Set("swarm_size", "6");
  EXPECT_THROW(RunSweep(dir, other, MakeProblem), InvalidArgument);
  SweepOptions unknown = SmallSweep();
  unknown.parameters["ga"].Set("population", "10");  // ga is not swept
  EXPECT_THROW(unknown.Validate(), InvalidArgument);
}

}  // namespace
}  // namespace pzt::sweep
