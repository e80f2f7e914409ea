// The output policy and the option parser of every command, end to end through the pzt program:
// what an output may replace, how a number option is read, which combinations are
// refused, and that every refusal is exit 2 naming the option with nothing written.

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_pzt.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;

using Result = pzt::test_support::PztResult;
using pzt::test_support::RunPzt;

std::string Slurp(const std::string& path) {
  std::stringstream s;
  s << std::ifstream(path, std::ios::binary).rdbuf();
  return s.str();
}

const std::string kLog = std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv";
const std::string kFit = std::string(PZT_SOURCE_DIR) + "/datasets/piezo-pi-p885/fit.json";
const std::string kShortRun = "simulate --mode open-loop --t-end 0.002 --sample-interval 1e-3 ";

using cli_OutputPolicy = pzt::test_support::ScratchDirTest;

TEST_F(cli_OutputPolicy, AnExistingFileIsReplacedOnlyWithForce) {
  Write("t.csv", "keep me\n");
  Result r = RunPzt(kShortRun + "--out " + Path("t.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--out '" + Path("t.csv") + "' exists; pass --force"), std::string::npos)
      << r.out;
  EXPECT_EQ(Slurp(Path("t.csv")), "keep me\n");
  r = RunPzt(kShortRun + "--force --out " + Path("t.csv"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(Slurp(Path("t.csv")).rfind("t_s,u_ref_V", 0), 0u);
  // The same for every command that writes a file.
  Write("g.json", "{}");
  r = RunPzt("tune --tuner pso --index IAE --budget 4 --t-end 0.01 --quiet --out " +
             Path("g.json"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(Slurp(Path("g.json")), "{}");
  r = RunPzt("reproduce --json " + Path("g.json"));
  EXPECT_EQ(r.code, 2) << r.out;
}

TEST_F(cli_OutputPolicy, AnOutputIsNeverAnInputOfTheSameRun) {
  fs::copy_file(kLog, Path("log.csv"));
  const std::string log = Slurp(Path("log.csv"));
  Result r = RunPzt("identify " + Path("log.csv") + " --force --out " + Path("log.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("is also an input of this run"), std::string::npos) << r.out;
  EXPECT_EQ(Slurp(Path("log.csv")), log);
  fs::copy_file(kFit, Path("fit.json"));
  const std::string fit = Slurp(Path("fit.json"));
  r = RunPzt("tune --tuner pso --index IAE --budget 4 --quiet --plant " + Path("fit.json") +
             " --force --out " + Path("fit.json"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--plant"), std::string::npos) << r.out;
  EXPECT_EQ(Slurp(Path("fit.json")), fit);
  // Through a symlink too.
  fs::create_symlink(Path("fit.json"), Path("link.json"));
  r = RunPzt("tune --tuner pso --index IAE --budget 4 --quiet --plant " + Path("fit.json") +
             " --force --out " + Path("link.json"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(Slurp(Path("fit.json")), fit);
  // Two outputs the same file.
  r = RunPzt(kShortRun + "--out " + Path("a") + " --json " + Path("a"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--out and --json name the same file"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("a")));
}

TEST_F(cli_OutputPolicy, SymlinksDevicesAndDirectories) {
  Write("target.csv", "old\n");
  fs::create_symlink("target.csv", Path("link.csv"));
  Result r = RunPzt(kShortRun + "--force --out " + Path("link.csv"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::is_symlink(Path("link.csv")));
  EXPECT_EQ(Slurp(Path("target.csv")).rfind("t_s,", 0), 0u);
  // A device is written through, not replaced; no --force needed.
  r = RunPzt(kShortRun + "--out /dev/null");
  ASSERT_EQ(r.code, 0) << r.out;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  // A FIFO without a reader is refused rather than waited on; it stays a FIFO.
  ASSERT_EQ(::mkfifo(Path("fifo").c_str(), 0600), 0);
  r = RunPzt(kShortRun + "--out " + Path("fifo"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("no reader"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_fifo(Path("fifo")));
  fs::create_directory(Path("d"));
  r = RunPzt(kShortRun + "--force --out " + Path("d"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("is a directory"), std::string::npos) << r.out;
}

TEST_F(cli_OutputPolicy, AFailedCommandLeavesNoOutputDirectory) {
  Write("bad.csv", "t_s,voltage_V,displacement_m\n0,1,x\n");
  Result r = RunPzt("pipeline " + Path("bad.csv") + " --out " + Path("run/deep"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bad.csv:2"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("run"))) << "an empty --out folder was left";
  // A directory that was there stays, and one holding files needs --force.
  fs::create_directory(Path("kept"));
  r = RunPzt("pipeline " + Path("bad.csv") + " --out " + Path("kept"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(fs::is_directory(Path("kept")));
  Write("kept/notes.txt", "mine");
  r = RunPzt("pipeline " + kLog + " --out " + Path("kept"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("holds files already; pass --force"), std::string::npos) << r.out;
}

using cli_Options = pzt::test_support::ScratchDirTest;

// Each case: exit 2, the option named by its flag, nothing written.
TEST_F(cli_Options, NumbersAreReadWholeDecimalAndInRange) {
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"tune --tuner pso --index IAE --seed -1", "--seed: '-1' is negative"},
      {"tune --tuner pso --index IAE --seed 99999999999999999999", "--seed: "},
      {"tune --tuner pso --index IAE --budget 1e20", "--budget: '1e20' is not an integer"},
      {"tune --tuner pso --index IAE --budget ''", "--budget: "},
      {"tune --tuner pso --index IAE --budget 0x10", "--budget: '0x10' is not an integer"},
      {"simulate --t-end 0x10", "--t-end: '0x10' is not a decimal number"},
      {"simulate --t-end ''", "--t-end: "},
      {"simulate --t-end ' 1'", "--t-end: "},
      {"simulate --sample-interval -0", "--sample-interval: '-0' is a negative zero"},
      {"simulate --sample-interval -1", "--sample-interval = -1"},
      {"simulate --t-end -1", "--t-end '-1': must be > 0"},
      {"tune --tuner pso --index IAE --ts -1", "--ts '-1': must be > 0"},
      {"identify --threads 99999999999", "--threads"},
  };
  for (const auto& c : cases) {
    const Result r = RunPzt(std::string(c.args) + " --out " + Path("x"));
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.find("cli_Options::"), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(Path("x"))) << c.args;
  }
  // Leading zeros are decimal (CLI11 alone reads 010 as octal 8).
  const Result r = RunPzt("bench --list-tuners --budget 010");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("as a run of budget 10 uses them"), std::string::npos) << r.out;
}

TEST_F(cli_Options, ContradictionsAreRefusedUpFront) {
  Result r = RunPzt("identify " + kLog + " --input-col 2 --output-col 2 --out " + Path("x"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--input-col and --output-col both name column '2'"), std::string::npos)
      << r.out;
  r = RunPzt("identify " + kLog + " --time-col voltage_V --input-col VOLTAGE_V --out " + Path("x"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--time-col and --input-col"), std::string::npos) << r.out;
  // The same column by index and by name: caught where the log is read.
  r = RunPzt("identify " + kLog + " --input-col 2 --output-col voltage_V --out " + Path("x"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--input-col and --output-col are the same column, column 2 (voltage_V)"),
            std::string::npos)
      << r.out;
  r = RunPzt("identify " + kLog + " --skip-samples 3001 --out " + Path("x"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--skip-samples 3001 is at or beyond the length"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(Path("x")));
}

// A sampled: signal reads t_ms as milliseconds, as identify does.
TEST_F(cli_Options, SampledSignalsHonourTheTimeUnitOfTheHeader) {
  Write("ref_ms.csv", "t_ms,u_V\n0,0\n10,10\n");
  Write("ref_s.csv", "t_s,u_V\n0,0\n0.01,10\n");
  for (const char* file : {"ref_ms.csv", "ref_s.csv"}) {
    const Result r = RunPzt(
        "simulate --mode open-loop --t-end 0.01 --sample-interval 5e-3 "
        "--signal sampled:file=" +
        Path(file) + " --force --out " + Path("t.csv"));
    ASSERT_EQ(r.code, 0) << file << "\n" << r.out;
    std::ifstream in(Path("t.csv"));
    std::string line;
    std::getline(in, line);
    std::getline(in, line);
    std::getline(in, line);  // t = 5 ms
    std::stringstream row(line);
    std::string t, u_ref;
    std::getline(row, t, ',');
    std::getline(row, u_ref, ',');
    EXPECT_NEAR(std::stod(t), 0.005, 1e-12) << file;
    EXPECT_NEAR(std::stod(u_ref), 5.0, 1e-9) << file;
  }
}

}  // namespace
