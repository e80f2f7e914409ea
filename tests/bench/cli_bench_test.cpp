// pzt bench and pzt bench merge through the built program: exit codes and files, with plots
// when gnuplot is installed.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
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

}  // namespace
