// pzt identify end to end: the shipped generated logs against their truth, the fit file read
// back by simulate, and bad input as exit code 2 with nothing written.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "pzt/identify/identify.hpp"
#include "pzt/identify/testing/generate.hpp"
#include "pzt/io/json_io.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define PZT_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PZT_ADDRESS_SANITIZER 1
#endif
#endif

namespace {

struct CommandResult {
  int code;
  std::string out, err;
};

CommandResult Pzt(const std::string& args) {
  // Per test: ctest runs the test cases of this file in parallel.
  const std::string dir = ::testing::TempDir(),
                    name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string out = dir + "/pzt_identify_cli_" + name + ".out",
                    err = dir + "/pzt_identify_cli_" + name + ".err";
  const std::string command =
      std::string(PZT_BINARY_DIR) + "/pzt " + args + " > " + out + " 2> " + err;
  const int status = std::system(command.c_str());
  auto slurp = [](const std::string& path) {
    std::stringstream s;
    s << std::ifstream(path).rdbuf();
    return s.str();
  };
  return {WEXITSTATUS(status), slurp(out), slurp(err)};
}

const std::string kData = std::string(PZT_SOURCE_DIR) + "/datasets/generated/";

TEST(cli_IdentifyCli, RecoversTheShippedTruthAndSimulateReadsTheFit) {
  const std::string fit = ::testing::TempDir() + "/pzt_identify_fit.json";
  std::filesystem::remove(fit);
  const CommandResult r = Pzt("identify " + kData + "random-triangles.csv --validate " + kData +
                              "multisine.csv --out " + fit);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = pzt::ReadJsonFile(fit);
  const nlohmann::json truth = pzt::ReadJsonFile(kData + "truth.json").at("parameters");
  for (const char* key :
       {"model", "parameters", "std_error", "ci95", "correlation", "free", "fixed", "logs",
        "validation", "termination", "iterations", "wall_time_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"d", "alpha", "beta", "gamma"})
    EXPECT_NEAR(j["parameters"][key].get<double>() / truth[key].get<double>(), 1.0, 0.005) << key;
  const double b_over_k = j["parameters"]["b"].get<double>() / j["parameters"]["k"].get<double>();
  EXPECT_NEAR(b_over_k / (truth["b"].get<double>() / truth["k"].get<double>()), 1.0, 0.005);
  for (const char* key :
       {"file", "samples", "rmse_m", "max_abs_error_m", "fit_percent", "offset_m"})
    EXPECT_TRUE(j["logs"][0].contains(key)) << key;
  EXPECT_LT(j["validation"][0]["rmse_m"].get<double>(), 1.05e-8);
  EXPECT_NE(r.err.find("k is fixed"), std::string::npos) << r.err;

  const CommandResult sim = Pzt("simulate --plant " + fit + " --mode open-loop --t-end 0.01");
  EXPECT_EQ(sim.code, 0) << sim.err;
  EXPECT_NEAR(nlohmann::json::parse(sim.out)["plant"]["d"].get<double>(),
              j["parameters"]["d"].get<double>(), 1e-15);
}

// --model auto on the shipped generated stage log: the stage is picked (its truth recovered as
// by --model piezo-stage), and the comparison is the same whatever the --validate log: the
// cross-validation reads the training log alone.
TEST(cli_IdentifyCli, AutoPicksTheStageAndNeverReadsTheValidationLog) {
  nlohmann::json table[2];
  const char* validation[] = {"multisine.csv", "chirp.csv"};
  for (int run = 0; run < 2; ++run) {
    const std::string fit = ::testing::TempDir() + "/pzt_identify_auto" + std::to_string(run);
    const CommandResult r = Pzt("identify " + kData + "random-triangles.csv --model auto" +
                                " --screening-starts 0 --validate " + kData + validation[run] +
                                " --out " + fit + " --force");
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = pzt::ReadJsonFile(fit);
    EXPECT_EQ(j["model"], "piezo-stage");
    EXPECT_EQ(j["model_selection"]["chosen"], "piezo-stage") << j["model_selection"].dump(1);
    EXPECT_LT(j["validation"][0]["rmse_m"].get<double>(), 1.05e-8);
    table[run] = j["model_selection"];
    for (nlohmann::json& row : table[run]["candidates"]) row.erase("cpu_s");
  }
  EXPECT_EQ(table[0], table[1]);
}

TEST(cli_IdentifyCli, FreeingMBAndKIsRefusedWithTheReason) {
  const CommandResult r = Pzt("identify " + kData + "triangle.csv --free k");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("m/k and b/k"), std::string::npos) << r.err;
}

TEST(cli_IdentifyCli, BadInputExitsTwoAndWritesNothing) {
  const std::string fit = ::testing::TempDir() + "/pzt_identify_bad.json";
  std::filesystem::remove(fit);
  const CommandResult missing =
      Pzt("identify " + kData + "triangle.csv --output-col force_N --out " + fit);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("triangle.csv: field 'force_N'"), std::string::npos) << missing.err;
  const std::string bad = ::testing::TempDir() + "/pzt_identify_bad.csv";
  std::ofstream(bad) << "t_s,voltage_V,displacement_m\n0,0,0\n0.1,1,x\n";
  const CommandResult validate =
      Pzt("identify " + kData + "triangle.csv --validate " + bad + " --out " + fit);
  EXPECT_EQ(validate.code, 2);
  EXPECT_NE(validate.err.find(bad + ":3"), std::string::npos) << validate.err;
  EXPECT_FALSE(std::filesystem::exists(fit));
}

// The shipped triangle log (3,001 samples at 10 kHz) with the 20 rows around its peak at
// t = 0.1 s taken out: a 2.1 ms gap before file line 992 of the new file. Refused with --gaps
// refuse (exit 2, the file and line named, nothing written); split by default into two fitted
// segments.
TEST(cli_IdentifyCli, AGapIsSplitByDefaultAndRefusedByOption) {
  const std::string log = ::testing::TempDir() + "/pzt_identify_gap.csv";
  {
    std::ifstream in(kData + "triangle.csv");
    std::ofstream out(log);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number)
      if (number < 992 || number > 1011) out << line << "\n";
  }
  const std::string fit = ::testing::TempDir() + "/pzt_identify_gap.json";
  std::filesystem::remove(fit);
  const CommandResult refused = Pzt("identify " + log + " --gaps refuse --out " + fit);
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find(log + ":992"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("2.1 ms, 21x the median step"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(fit));

  const CommandResult split = Pzt("identify " + log + " --screening-starts 0 --out " + fit);
  ASSERT_EQ(split.code, 0) << split.err;
  EXPECT_NE(split.err.find("split into 2 segments"), std::string::npos) << split.err;
  const nlohmann::json j = pzt::ReadJsonFile(fit);
  ASSERT_EQ(j["gaps"].size(), 1u);
  ASSERT_EQ(j["logs"].size(), 2u);
  EXPECT_NE(j["logs"][1]["segment"].get<std::string>().find("lines 992-2982"), std::string::npos);
  EXPECT_EQ(j["logs"][1]["initial_state"]["kind"], "estimate");
}

TEST(cli_IdentifyCli, AFitThatWouldNotFitInMaxMemoryIsRefusedUpFront) {
  const std::string fit = ::testing::TempDir() + "/pzt_identify_memory.json";
  std::filesystem::remove(fit);
  const CommandResult r = Pzt("identify " + kData + "triangle.csv --max-memory 20M --out " + fit);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("the fit of 3001 samples would take about"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than --max-memory 20M"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(fit));
  EXPECT_EQ(Pzt("identify " + kData + "triangle.csv --max-memory 2x").code, 2);
}

// The peak resident memory of `pzt identify LOG` in bytes (the child's own, from wait4), -1 if
// it failed.
double IdentifyPeak_bytes(const std::string& log) {
  const std::string pzt = std::string(PZT_BINARY_DIR) + "/pzt", fit = log + ".fit.json";
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execl(pzt.c_str(), pzt.c_str(), "identify", log.c_str(), "--force", "--out", fit.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return -1;
  return 1024.0 * double(usage.ru_maxrss);  // kilobytes on Linux
}

// Memory per sample (issue: at most ~150 bytes at 1M samples): the growth of the peak from a
// 20k- to a 200k-sample log. The check of the residual held every sample's Jacobian row and
// the misfit test's regressors (2.4 KB per sample) before it streamed them.
TEST(cli_IdentifyCli, ALongLogTakesAtMost150BytesPerSampleAndNoMoreThanEstimated) {
#ifdef PZT_ADDRESS_SANITIZER
  GTEST_SKIP() << "AddressSanitizer's shadow memory and redzones are not the program's";
#endif
  std::vector<double> samples, peaks;
  for (const double duration_s : {2.0, 20.0}) {
    pzt::identify::GenerateOptions o;
    o.duration_s = duration_s;
    const pzt::identify::StageLog log = pzt::identify::GenerateLog(pzt::StageParams{}, o);
    const std::string path =
        ::testing::TempDir() + "/pzt_identify_memory_" + std::to_string(log.size()) + ".csv";
    pzt::identify::WriteStageLog(path, log);
    const double peak = IdentifyPeak_bytes(path);
    ASSERT_GT(peak, 0) << path;
    EXPECT_LE(peak, pzt::identify::IdentifyMemory_bytes({log}, pzt::identify::ParameterSpec{},
                                                        pzt::identify::IdentifyOptions{}));
    samples.push_back(double(log.size()));
    peaks.push_back(peak);
  }
  const double per_sample = (peaks[1] - peaks[0]) / (samples[1] - samples[0]);
  EXPECT_LT(per_sample, 150.0) << peaks[0] << " and " << peaks[1] << " bytes";
}

}  // namespace
