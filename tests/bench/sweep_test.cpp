// A small real sweep (2 tuners x 1 index x 2 seeds, 30 evaluations of a 0.05-s loop): files,
// determinism, resume and shards.

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/sweep/summary.hpp"
#include "pzt/sweep/sweep.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::sweep {
namespace {

namespace fs = std::filesystem;

SweepOptions SmallSweep() {
  SweepOptions o;
  o.tuners = {"pso", "nlopt:LN_BOBYQA"};  // stochastic global, deterministic local
  o.indices = {IndexKind::kITAE};
  o.seeds = 2;
  o.settings.budget_evaluations = 30;
  o.settings.problem = R"({"horizon_s": 0.05})";
  return o;
}

std::unique_ptr<tune::Problem> MakeProblem(IndexKind index) {
  tune::PidObjectiveOptions o;
  o.index = index;
  o.scenarios[0].t_end_s = 0.05;
  return std::make_unique<tune::PidProblem>(LoopSpec<double>{}, o);
}

// Per process: ctest runs the tests of this file in parallel processes.
fs::path ProcessDir() {
  return fs::path(::testing::TempDir()) / ("pzt_bench_test_" + std::to_string(::getpid()));
}

class RemoveProcessDir : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(ProcessDir()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new RemoveProcessDir);

std::string FreshDir(const std::string& name) {
  const fs::path dir = ProcessDir() / name;
  fs::remove_all(dir);
  return dir.string();
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
  return cells;
}

// The CSV with the named column blanked: wall times are the only figures allowed to differ.
std::string Without(const std::string& csv, const std::string& column) {
  std::string out;
  int at = -1;
  for (const std::string& line : Lines(csv)) {
    std::vector<std::string> cells = Cells(line);
    if (at < 0)
      at = static_cast<int>(std::find(cells.begin(), cells.end(), column) - cells.begin());
    if (at < static_cast<int>(cells.size())) cells[at].clear();
    for (const auto& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

SweepOutcome Sweep(const std::string& dir, const SweepOptions& o = SmallSweep()) {
  SweepOutcome outcome = RunSweep(dir, o, MakeProblem);
  WriteResults(dir, outcome.runs, o.settings, {});
  return outcome;
}

// One full sweep, made once and compared against by the tests.
const std::string& Reference() {
  static const std::string dir = [] {
    const std::string d = FreshDir("reference");
    Sweep(d);
    return d;
  }();
  return dir;
}

TEST(bench_Sweep, WritesOneRowPerRunAndOnePerTunerAndIndex) {
  const std::string dir = Reference();
  const auto runs = Lines(Read(dir + "/runs.csv"));
  ASSERT_EQ(runs.size(), 1u + 4u);
  EXPECT_EQ(runs[0].rfind("tuner,index,seed,run_seed,best_cost,gains,evaluations", 0), 0u);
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
  damaged[3].resize(damaged[3].size() - 3);  // last history value cut
  std::string text;
  for (const auto& l : damaged) text += l + "\n";
  std::ofstream(dir + "/runs.csv") << text;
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
  EXPECT_NE(progress.str().find("runs.csv:2: damaged row dropped"), std::string::npos)
      << progress.str();
  // The redone runs are the runs of the reference, so the file is whole again.
  EXPECT_EQ(Without(Read(dir + "/runs.csv"), "wall_time_s"),
            Without(Read(Reference() + "/runs.csv"), "wall_time_s"));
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

// The error message of a merge that must fail.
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

// Hand-edited rows once passed as "already recorded" (issue 28): each of these is dropped with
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
  const std::string first_gain = Cells(lines[1]).at(column("gains"));
  lines[1] = edit(1, "gains", first_gain.substr(0, first_gain.rfind(' ')));  // two values
  lines[2] = edit(2, "run_seed", "12345");
  lines[3] = edit(3, "termination", "finished");
  lines[4] = edit(4, "gains", "1e9 1e9 1e9");  // outside the bounds
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  text += edit(1, "tuner", "nosuch") + "\n";  // not a pzt tuner
  RunRecord seven = ReadRunsCsv(Reference() + "/runs.csv").front();
  seven.key.seed = 7;
  seven.run_seed = RunSeed(seven.key, 1);
  const std::vector<std::string> seven_lines = Lines(RunsCsv({seven}));
  text += seven_lines.at(1) + "\n";
  std::ofstream(dir + "/runs.csv") << text;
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
  lines[2] = edit(2, "gains", "100 100 0.01");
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
