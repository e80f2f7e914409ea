// pzt bench and pzt bench merge through the built program: exit codes and files, with plots
// when gnuplot is installed.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

const std::string kPzt = std::string(PZT_BINARY_DIR) + "/pzt";

int Exit(const std::string& arguments) {
  const int status = std::system((kPzt + " " + arguments + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class bench_Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kPzt)) GTEST_SKIP() << kPzt << " is not built";
    dir_ = fs::path(::testing::TempDir()) / ("pzt_bench_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Dir(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

const std::string kSmall =
    "bench --tuners pso,nlopt:LN_BOBYQA --indices itae --seeds 2 --budget 20 --t-end 0.05 --quiet";

TEST_F(bench_Cli, ShardsAndMergeWriteTheReport) {
  ASSERT_EQ(Exit(kSmall + " --shard 1/2 --no-plots --out " + Dir("a")), 0);
  ASSERT_EQ(Exit(kSmall + " --shard 2/2 --no-plots --out " + Dir("b")), 0);
  ASSERT_EQ(Exit("bench merge " + Dir("a") + " " + Dir("b") + " --out " + Dir("m")), 0);
  for (const char* file : {"runs.csv", "summary.csv", "report.md", "sweep.json"})
    EXPECT_TRUE(fs::exists(Dir("m") + "/" + file)) << file;
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(Dir("m") + "/convergence.png"), 1000u);
    EXPECT_GT(fs::file_size(Dir("m") + "/ecdf.png"), 1000u);
  }
}

TEST_F(bench_Cli, BadInputExitsWithCodeTwo) {
  EXPECT_EQ(Exit(kSmall + " --shard 3/2 --out " + Dir("x")), 2);
  EXPECT_EQ(Exit(kSmall + " --tuners nosuch --out " + Dir("x")), 2);
  EXPECT_EQ(Exit(kSmall), 2);  // no --out
  EXPECT_EQ(Exit(kSmall + " --patience 5 --out " + Dir("x")), 2);
  EXPECT_FALSE(fs::exists(Dir("x")));
  ASSERT_EQ(Exit(kSmall + " --no-plots --out " + Dir("y")), 0);
  EXPECT_EQ(Exit(kSmall + " --budget 21 --no-plots --out " + Dir("y")), 2);  // other settings
  EXPECT_EQ(Exit("bench merge " + Dir("x") + " --out " + Dir("z")), 2);
}

// A suite of two tiny problems (3-D and 6-D), one tuner plus the references CMA-ES and xNES.
TEST_F(bench_Cli, ASuiteSweepsEveryProblemAndWritesTheSuiteReport) {
  fs::create_directories(dir_);
  const std::string suite = Dir("tiny.json");
  std::ofstream(suite) << R"({"suite": "tiny", "version": 2, "description": "two tiny problems",
    "tuners": ["pso"], "budget": 20, "seeds": 1, "problems": [
    {"name": "step", "hard": "short", "args": ["--t-end", "0.02"], "index": "IAE",
     "best_known": {"cost": 1e-9, "found_by": "made up, below any run"}},
    {"name": "poles", "hard": "six-dimensional",
     "args": ["--t-end", "0.02", "--tune-observer-poles", "-300:-1"], "index": "ITAE"}]})";
  ASSERT_EQ(Exit("bench --suite " + suite + " --quiet --no-plots --jobs 2 --out " + Dir("s")), 0);
  std::ifstream in(Dir("s") + "/suite.md");
  const std::string report((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* text : {"# Suite tiny v2", "| step | 3 | IAE | 1e-09 |", "| poles | 6 | ITAE |",
                           "| step | pagmo:cmaes |", "| poles | pagmo:xnes |", "| poles | pso |"})
    EXPECT_NE(report.find(text), std::string::npos) << text << "\n" << report;
  for (const char* problem : {"step", "poles"})
    EXPECT_TRUE(fs::exists(Dir("s") + "/" + problem + "/runs.csv")) << problem;
  std::ifstream settings(Dir("s") + "/step/sweep.json");
  const std::string json((std::istreambuf_iterator<char>(settings)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"best_known\""), std::string::npos) << json;
  // Bad suite files and bad problem options: exit code 2.
  std::ofstream(Dir("bad.json")) << R"({"suite": "bad"})";
  EXPECT_EQ(Exit("bench --suite " + Dir("bad.json") + " --out " + Dir("b")), 2);
  std::ofstream(Dir("badargs.json")) << R"({"suite": "t", "version": 1, "description": "d",
    "tuners": ["pso"], "budget": 20, "seeds": 1, "problems": [
    {"name": "x", "hard": "h", "args": ["--no-such-option"], "index": "IAE"}]})";
  EXPECT_EQ(Exit("bench --suite " + Dir("badargs.json") + " --out " + Dir("b")), 2);
  EXPECT_EQ(Exit("bench --suite no-such-suite --out " + Dir("b")), 2);
  EXPECT_EQ(Exit("bench --list-suites"), 0);
}

TEST_F(bench_Cli, TunerParametersAreCheckedByName) {
  EXPECT_EQ(Exit(kSmall + " --param pso:swarm_size=5 --no-plots --out " + Dir("p")), 0);
  EXPECT_EQ(Exit(kSmall + " --param pso:no_such=1 --out " + Dir("q")), 2);
  EXPECT_EQ(Exit(kSmall + " --param ga:population=10 --out " + Dir("q")), 2);  // ga not swept
  EXPECT_EQ(Exit(kSmall + " --param swarm_size=5 --out " + Dir("q")), 2);
  EXPECT_EQ(Exit("bench --list-tuners --budget 1500"), 0);
}

}  // namespace

namespace {

int Rows(const std::string& csv) {
  std::ifstream in(csv);
  int rows = -1;  // the header
  for (std::string line; std::getline(in, line);) rows += !line.empty();
  return rows;
}

}  // namespace

// Two `pzt bench` at once into one directory (another tuner each): both runs.csv rewrites keep
// the other's rows (24 of 48 runs were once lost, both exit 0).
TEST_F(bench_Cli, TwoBenchesIntoOneDirectoryLoseNoRuns) {
  const std::string common =
      " --indices itae --seeds 3 --budget 20 --t-end 0.05 --quiet --no-plots --out " + Dir("d");
  const std::string both = "(" + kPzt + " bench --tuners pso" + common + " >/dev/null 2>&1 & " +
                           kPzt + " bench --tuners nlopt:LN_BOBYQA" + common +
                           " >/dev/null 2>&1 & wait)";
  ASSERT_EQ(std::system(both.c_str()), 0);
  EXPECT_EQ(Rows(Dir("d") + "/runs.csv"), 6);
  // A third run of either finds all of its runs recorded.
  ASSERT_EQ(Exit("bench --tuners pso" + common), 0);
  EXPECT_EQ(Rows(Dir("d") + "/runs.csv"), 6);
}

// The winner of each index is handed over as a gains file that simulate and export read.
TEST_F(bench_Cli, TheBestRunOfEachIndexIsAGainsFileForSimulateAndExport) {
  ASSERT_EQ(Exit(kSmall + " --no-plots --u-limit -30:150 --out " + Dir("w")), 0);
  const std::string best = Dir("w") + "/best_ITAE.gains.json";
  ASSERT_TRUE(fs::exists(best));
  std::ifstream in(best);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"bench_run\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"u_max_V\": 150.0"), std::string::npos) << text;
  EXPECT_EQ(Exit("simulate --t-end 0.01 --gains " + best), 0);
  EXPECT_EQ(Exit("export --gains " + best + " --format json --out " + Dir("c.json")), 0);
  // designs.csv flags runs that claim convergence far from the best (a column for every run).
  std::ifstream designs(Dir("w") + "/designs.csv");
  std::string header;
  std::getline(designs, header);
  EXPECT_NE(header.find(",converged_far_from_best"), std::string::npos) << header;
}
