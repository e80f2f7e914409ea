// The sweep's plan and its checks: merges of shards refused where they do not make one sweep,
// shards that partition the plan, invalid options, run seeds, rows read back checked against
// the sweep, and a run that converged far from the best.

#include <set>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "sweep_test_util.hpp"

namespace pzt::sweep {
namespace {

using namespace sweep_test;

std::string MergeError(const std::vector<std::string>& dirs) {
  SweepSettings settings;
  try {
    MergeSweeps(dirs, FreshDir("refused"), &settings);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "merged";
}

TEST(bench_Sweep, MergeRefusesShardsOfOtherSweepsAndIncompleteOnes) {
  SweepOptions first = SmallSweep(), second = SmallSweep();
  first.shard = Shard::Parse("1/2");
  second.shard = Shard::Parse("2/2");
  const std::string a = FreshDir("m1"), b = FreshDir("m2");
  Sweep(a, first);
  Sweep(b, second);
  // Another sweep: three seeds instead of two, same settings otherwise.
  SweepOptions wider = second;
  wider.seeds = 3;
  const std::string c = FreshDir("m3");
  Sweep(c, wider);
  EXPECT_NE(MergeError({a, c}).find("different sweeps"), std::string::npos) << MergeError({a, c});
  EXPECT_NE(MergeError({a}).find("missing shard(s) 2/2"), std::string::npos) << MergeError({a});
  EXPECT_NE(MergeError({a, a}).find("given twice"), std::string::npos);
  // A shard with a run deleted.
  const std::string d = FreshDir("m4");
  fs::create_directories(d);
  fs::copy(b, d, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::vector<std::string> lines = Lines(Read(d + "/runs.csv"));
  std::ofstream(d + "/runs.csv") << lines[0] << "\n" << lines[1] << "\n";
  EXPECT_NE(MergeError({a, d}).find("lacks 1 of its runs"), std::string::npos)
      << MergeError({a, d});
  // A shard holding a run of the other shard.
  std::ofstream(d + "/runs.csv") << Read(b + "/runs.csv") << Lines(Read(a + "/runs.csv"))[1]
                                 << "\n";
  std::ofstream(d + "/histories.csv")
      << Read(b + "/histories.csv")
      << Read(a + "/histories.csv").substr(Lines(Read(a + "/histories.csv"))[0].size() + 1);
  EXPECT_NE(MergeError({a, d}).find("not in its shard"), std::string::npos) << MergeError({a, d});
  EXPECT_EQ(MergeError({b, a}), "merged");
}

TEST(bench_Sweep, ShardsPartitionThePlan) {
  SweepOptions o = SmallSweep();
  o.seeds = 5;  // 10 runs over 3 shards: 4 + 3 + 3
  std::multiset<std::string> seen;
  for (int k = 1; k <= 3; ++k) {
    o.shard = Shard::Parse(std::to_string(k) + "/3");
    const auto mine = ShardPlan(o);
    EXPECT_EQ(mine.size(), k == 1 ? 4u : 3u);
    for (const auto& key : mine) seen.insert(key.Label());
  }
  EXPECT_EQ(seen.size(), 10u);
  EXPECT_EQ(std::set<std::string>(seen.begin(), seen.end()).size(), 10u);
}

TEST(bench_Sweep, InvalidOptionsNameTheConstraint) {
  EXPECT_THROW(Shard::Parse("3/2"), InvalidArgument);
  EXPECT_THROW(Shard::Parse("0/2"), InvalidArgument);
  EXPECT_THROW(Shard::Parse("1-2"), InvalidArgument);
  EXPECT_THROW(Shard::Parse("1/2x"), InvalidArgument);
  try {  // once read by sscanf("%d") as K = -1
    Shard::Parse("99999999999999999999/1");
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("--shard K: '99999999999999999999' is out of range"),
              std::string::npos)
        << e.what();
  }
  SweepOptions o = SmallSweep();
  o.tuners = {"pso", "nosuch"};
  EXPECT_THROW(o.Validate(), InvalidArgument);
  o = SmallSweep();
  o.tuners = {"pso", "pso"};
  EXPECT_THROW(o.Validate(), InvalidArgument);
  o = SmallSweep();
  o.seeds = 0;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("seeds = 0"), std::string::npos) << e.what();
  }
  o = SmallSweep();
  o.settings.budget_evaluations = 0;
  EXPECT_THROW(o.Validate(), InvalidArgument);
}

TEST(bench_Sweep, RunSeedsDependOnTheKeyAlone) {
  const RunKey key{"pso", IndexKind::kIAE, 3};
  EXPECT_EQ(RunSeed(key, 1), RunSeed(RunKey{"pso", IndexKind::kIAE, 3}, 1));
  EXPECT_NE(RunSeed(key, 1), RunSeed(key, 2));
  EXPECT_NE(RunSeed(key, 1), RunSeed(RunKey{"pso", IndexKind::kIAE, 4}, 1));
  EXPECT_NE(RunSeed(key, 1), RunSeed(RunKey{"ga", IndexKind::kIAE, 3}, 1));
  EXPECT_NE(RunSeed(key, 1), RunSeed(RunKey{"pso", IndexKind::kISE, 3}, 1));
  const tune::Bounds bounds{{0.0, -1.0}, {10.0, 1.0}};
  const std::vector<double> x = RandomStart(bounds, RunSeed(key, 1));
  EXPECT_TRUE(bounds.Contains(x));
  EXPECT_EQ(x, RandomStart(bounds, RunSeed(key, 1)));
  EXPECT_NE(x, RandomStart(bounds, RunSeed(key, 2)));
}

// Hand-edited rows once passed as "already recorded": each of these is dropped with
// the reason, its run redone, and the file ends as the reference's; rows of another tuner or
// seed never reach the summary.
TEST(bench_Sweep, KeptRowsAreCheckedAgainstTheSweep) {
  const std::string dir = FreshDir("edited");
  fs::create_directories(dir);
  fs::copy(Reference(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::vector<std::string> lines = Lines(Read(dir + "/runs.csv"));
  ASSERT_EQ(lines.size(), 5u);
  const std::vector<std::string> header = Cells(lines[0]);
  const auto column = [&](const char* name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const auto edit = [&](size_t row, const char* name, const std::string& value) {
    std::vector<std::string> cells = Cells(lines[row]);
    cells.at(column(name)) = value;
    std::string joined;
    for (const auto& c : cells) joined += (joined.empty() ? "" : ",") + c;
    return joined;
  };
  const std::vector<std::string> reference = lines;
  lines[1] = edit(1, "Kd", "");  // two values
  lines[2] = edit(2, "run_seed", "12345");
  lines[3] = edit(3, "termination", "finished");
  lines[4] = edit(4, "Kp", "1e9");  // outside the bounds
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  text += edit(1, "tuner", "nosuch") + "\n";  // not a pzt tuner
  RunRecord seven = ReadRunsCsv(Reference() + "/runs.csv").front();
  seven.key.seed = 7;
  seven.run_seed = RunSeed(seven.key, 1);
  const std::vector<std::string> seven_lines = Lines(RunsCsv({seven}));
  text += seven_lines.at(1) + "\n";
  std::ofstream(dir + "/runs.csv") << text;
  // Their histories, so that the rows fail on the checks above.
  std::string histories = Read(dir + "/histories.csv");
  for (const auto& l : Lines(HistoriesCsv({seven})))
    if (l.rfind("tuner,", 0) != 0) histories += l + "\n";
  const std::vector<std::string> row1 = Cells(reference[1]);
  const std::string run1 = row1[0] + "," + row1[1] + "," + row1[2] + ",";
  for (const auto& l : Lines(Read(dir + "/histories.csv")))
    if (l.rfind(run1, 0) == 0) histories += "nosuch" + l.substr(row1[0].size()) + "\n";
  std::ofstream(dir + "/histories.csv") << histories;
  const SweepOutcome outcome = Sweep(dir);
  EXPECT_EQ(outcome.ran, 4);
  std::string problems;
  for (const auto& d : outcome.damaged) problems += d.problem + "\n";
  for (const char* why :
       {"gains has 2 values; the problem has 3", "run_seed 12345 is not",
        "termination 'finished' is unknown", "is outside [", "tuner 'nosuch' is not a pzt tuner"})
    EXPECT_NE(problems.find(why), std::string::npos) << why << "\n" << problems;
  EXPECT_EQ(outcome.runs.size(), 4u);
  // The valid row of seed 7 stays in runs.csv, out of this sweep's summary.
  const std::string runs_csv = Read(dir + "/runs.csv");
  EXPECT_EQ(Lines(runs_csv).size(), 6u);
  EXPECT_EQ(Read(dir + "/summary.csv").find("nosuch"), std::string::npos);
  std::string without_seven;
  for (const auto& l : Lines(runs_csv))
    if (Cells(l).at(column("seed")) != "7") without_seven += l + "\n";
  EXPECT_EQ(Without(without_seven, "wall_time_s"),
            Without(Read(Reference() + "/runs.csv"), "wall_time_s"));
  // Evaluations short of the budget with termination "budget"; gains changed within the bounds
  // (their cost, evaluated once on resume, is not the recorded one).
  lines = reference;
  lines[1] = edit(1, "termination", "budget");
  lines[1] =
      Cells(lines[1]).at(column("evaluations")) == "30" ? edit(1, "evaluations", "29") : lines[1];
  lines[2] = edit(2, "Kp", "100");
  lines[2] = edit(2, "Ki", "100");
  lines[2] = edit(2, "Kd", "0.01");
  text.clear();
  for (const auto& l : lines) text += l + "\n";
  std::ofstream(dir + "/runs.csv") << text;
  const SweepOutcome second = Sweep(dir);
  ASSERT_EQ(second.damaged.size(), 2u);
  EXPECT_NE(second.damaged[0].problem.find("evaluations"), std::string::npos)
      << second.damaged[0].problem;
  EXPECT_NE(second.damaged[1].problem.find("is not the cost of its gains"), std::string::npos)
      << second.damaged[1].problem;
  EXPECT_EQ(Without(Read(dir + "/runs.csv"), "wall_time_s"),
            Without(Read(Reference() + "/runs.csv"), "wall_time_s"));
}

// A run that stops on its own tolerance far from the best is flagged, not taken as optimal.
TEST(bench_Sweep, ConvergedFarFromTheBestIsFlagged) {
  std::vector<RunRecord> runs = ReadRunsCsv(Reference() + "/runs.csv");
  ASSERT_EQ(runs.size(), 4u);
  for (auto& r : runs) r.termination = "iterations";
  EXPECT_TRUE(ConvergedFarFromBest(runs, {}).empty());
  const auto best = BestRuns(runs).at(IndexKind::kITAE);
  RunRecord* worst = &runs[0];
  for (auto& r : runs)
    if (r.best_cost > worst->best_cost) worst = &r;
  ASSERT_GT(worst->best_cost, best->best_cost * 1.1)
      << "the reference has no run far from its best";
  worst->termination = "converged";
  const auto far = ConvergedFarFromBest(runs, {});
  ASSERT_EQ(far.size(), 1u);
  EXPECT_EQ(far[0], worst);
  SweepSettings settings;
  const std::string report = ReportMarkdown(runs, settings, {});
  EXPECT_NE(report.find("## Converged far from the best"), std::string::npos) << report;
  EXPECT_NE(report.find(worst->key.Label()), std::string::npos) << report;
}

}  // namespace
}  // namespace pzt::sweep
