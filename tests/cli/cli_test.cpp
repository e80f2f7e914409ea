// The pzt program end to end: outputs a script can parse, exit codes, no partial files.

#include <sys/wait.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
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

using cli_Cli = pzt::test_support::ScratchDirTest;

// The thesis' Kp and Ki with Kd = 0, as a gains file at `path`.
std::string WriteThesisPiGains(const std::string& path) {
  std::ofstream(path) << R"({"Kp": 62.61, "Ki": 80.0102, "Kd": 0.0})";
  return path;
}

TEST_F(cli_Cli, ReproduceWritesTheDocumentedJson) {
  const Result r = RunPzt("reproduce --json " + Path("r.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("thesis"), std::string::npos);
  std::ifstream in(Path("r.json"));
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"open_loop_triangle", "feedforward_triangle", "hybrid_triangle"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    for (const char* field : {"error_min_um", "error_max_um", "max_error_pct"})
      EXPECT_TRUE(j[key][field].is_number()) << key << "." << field;
  }
  EXPECT_NEAR(j["open_loop_triangle"]["max_error_pct"].get<double>(), 10.402, 0.01);
  EXPECT_EQ(j["observer"]["L"].size(), 3u);
  EXPECT_EQ(j["observer"]["eigenvalues"].size(), 3u);
  ASSERT_EQ(j["step"].size(), 5u);
  for (const auto& row : j["step"])
    for (const char* field :
         {"Kp", "Ki", "Kd", "rise_time_ms", "rise_time_0_90_ms", "overshoot_pct",
          "settling_time_ms", "steady_state_error_nm", "IAE", "ISE", "ITAE", "ITSE", "ITSE+AE"})
      EXPECT_TRUE(row[field].is_number()) << field;
  EXPECT_EQ(j["step"][0]["index"], "IAE");
}

TEST_F(cli_Cli, SimulateWritesTraceAndSummary) {
  const Result r =
      RunPzt("simulate --signal triangle:amplitude=80,frequency=1 --mode open-loop --out " +
             Path("t.csv") + " --json " + Path("s.json") + " --sample-interval 1e-3");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream csv(Path("t.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t_s,u_ref_V,u_V,x_m,h_m,hhat_m,e_V");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1001);
  std::ifstream js(Path("s.json"));
  const auto j = nlohmann::json::parse(js);
  EXPECT_NEAR(j["tracking_error_um"]["min"].get<double>(), -7.4332 * 1.0, 0.01);
  EXPECT_TRUE(j["indices"]["IAE"].is_number());
}

// The oscillator's simulation writes through the same output policy as the stage's: an
// existing --out needs --force, which must not be refused as a stage-only option.
TEST_F(cli_Cli, TheOscillatorsSimulationTakesForce) {
  const std::string run =
      "simulate --model bouc-wen-oscillator --signal sine:amplitude=10,frequency=5 --t-end 0.01 "
      "--out " +
      Path("o.csv");
  ASSERT_EQ(RunPzt(run).code, 0);
  const Result again = RunPzt(run);
  EXPECT_EQ(again.code, 2) << again.out;  // exists: needs --force
  const Result forced = RunPzt(run + " --force");
  EXPECT_EQ(forced.code, 0) << forced.out;
}

TEST_F(cli_Cli, SimulateStepReportsStepMetricsAndReplaysGains) {
  std::ofstream(Path("g.json")) << R"({"Kp": 80.0408, "Ki": 79.1211, "Kd": 0.0251, "tuner": "x"})";
  const Result r = RunPzt("simulate --gains " + Path("g.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["step_metrics"]["rise_time_0_90_ms"].get<double>(), 0.92, 0.02);
  EXPECT_EQ(j["gains"]["Kp"], 80.0408);
}

TEST_F(cli_Cli, BadInputExitsWithTwoAndWritesNothing) {
  Result r = RunPzt("simulate --kp abc --out " + Path("t.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunPzt("simulate --no-such-option");
  EXPECT_EQ(r.code, 2) << r.out;
  std::ofstream(Path("p.json")) << R"({"m": -1})";
  r = RunPzt("simulate --plant " + Path("p.json") + " --out " + Path("t.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("p.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("StageParams::m"), std::string::npos) << r.out;
  std::ofstream(Path("broken.json")) << "{\"m\": 2,\n \"k\": }";
  r = RunPzt("simulate --plant " + Path("broken.json"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("broken.json:2"), std::string::npos) << r.out;
  r = RunPzt("simulate --signal square:amplitude=1 --out " + Path("t.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunPzt("simulate --u-limit 5 --out " + Path("t.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(Path("t.csv")));
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_))
    files += e.path().filename().string()[0] == '.';
  EXPECT_EQ(files, 0) << "temporary files left behind";
}

// Cases of a probe that once ended as "internal error" (exit 1), ran for minutes, or left files.
TEST_F(cli_Cli, UserErrorsExitTwoWithALocatedMessage) {
  std::ofstream(Path("g.json")) << "{\"Kp\": 62.61,\n \"Ki\": 1e400, \"Kd\": 0}";
  Result r = RunPzt("simulate --gains " + Path("g.json"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("g.json:2: field 'Ki': "), std::string::npos) << r.out;
  for (const char* bad : {"--t-end nan", "--t-end 1e400", "--kp inf", "--tolerance 1e-7x"}) {
    r = RunPzt(std::string("simulate ") + bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
  }
  // 1e9 samples: refused before the run, not after 4 GB of trace.
  r = RunPzt("simulate --sample-interval 1e-9 --out " + Path("t.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--max-samples"), std::string::npos) << r.out;
  // --json failing leaves no trace either.
  r = RunPzt("simulate --t-end 0.01 --out " + Path("t.csv") + " --json " + Path("no/dir/s.json"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(Path("t.csv")));
  std::ofstream(Path("file")) << "x";
  for (const std::string& command :
       {"reproduce --out " + Path("file"),
        "identify " + std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv --report " +
            Path("file"),
        "bench --seeds 1 --budget 5 --t-end 0.01 --quiet --out " + Path("file")}) {
    r = RunPzt(command);
    EXPECT_EQ(r.code, 2) << command << ": " << r.out;
    EXPECT_NE(r.out.find("is a file, not a directory"), std::string::npos) << r.out;
  }
}

TEST_F(cli_Cli, APlantFileThatLeavesParametersOutSaysWhich) {
  std::ofstream(Path("p.json")) << R"({"d": 1e-6, "k": 3e5, "n": 1})";
  Result r = RunPzt("simulate --t-end 0.01 --plant " + Path("p.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("p.json does not give m = 2.17, b = 4378.67, alpha = 0.38"),
            std::string::npos)
      << r.out;
  std::ofstream(Path("full.json")) << R"({"m": 2, "b": 4000, "k": 3e5, "d": 1e-6, "alpha": 0.4,
                                          "beta": 0.03, "gamma": 0.03})";
  r = RunPzt("simulate --t-end 0.01 --plant " + Path("full.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("does not give"), std::string::npos) << r.out;
}

TEST_F(cli_Cli, ExportWritesVerifiesAndChecks) {
  const std::string gains = WriteThesisPiGains(Path("g.json"));
  Result r = RunPzt("export --gains " + gains +
                    " --format ros2 --ts 1e-5 --verify --t-end 0.1 --out " + Path("c.yaml"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("degradation_pct"), std::string::npos) << r.out;
  r = RunPzt("export --gains " + gains + " --format ros2 --out " + Path("c.yaml"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--force"), std::string::npos) << r.out;
  r = RunPzt("export --check " + Path("c.yaml"));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_NEAR(j["gains_on_error_in_V"]["Kp"].get<double>(), 62.61, 1e-9);
  r = RunPzt("export --gains " + gains + " --format excel --out " + Path("x"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(Path("x")));
}

TEST_F(cli_Cli, ExportVerifyExitsThreeForAnUnstableLoopAndCheckReadsTheLimits) {
  const std::string gains = WriteThesisPiGains(Path("g.json"));
  // Unstable at Ts = 2 ms: exit 3, the file and the record still written for inspection.
  Result r = RunPzt("export --gains " + gains +
                    " --format c-header --ts 2e-3 --verify --t-end 0.2 --out " + Path("c.h"));
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("unstable"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(Path("c.h")));
  r = RunPzt("export --gains " + gains +
             " --format matlab --u-limit -30:150 --anti-windup back-calculation --tf 2e-4 --out " +
             Path("c.m"));
  ASSERT_EQ(r.code, 0) << r.out;
  r = RunPzt("export --check " + Path("c.m"));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["limits_V"], nlohmann::json::parse("[-30.0, 150.0]")) << r.out;
  EXPECT_EQ(j["anti_windup"], "back-calculation") << r.out;
  EXPECT_EQ(j["derivative_filter_s"].get<double>(), 2e-4) << r.out;
}

TEST_F(cli_Cli, PipelineIdentifiesTunesExportsAndReports) {
  const std::string log = std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv";
  const Result r = RunPzt("pipeline " + log + " --multistart 1 --budget 40 --u-limit -30:150 " +
                          "--formats json,c-header --out " + Path("run"));
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f :
       {"fit.json", "gains.json", "controller.json", "controller.h", "verification.json",
        "step_response.png", "bode.png", "nyquist.png", "deployed.csv", "recipe.yaml", "report.md"})
    EXPECT_TRUE(fs::exists(Path("run/") + f)) << f;
  std::ifstream in(Path("run/report.md"));
  std::stringstream text;
  text << in.rdbuf();
  for (const char* section :
       {"## Verdict", "## 1. The fitted stage", "## 2. The tuned controller",
        "## 3. The deployed loop", "## 4. The exported controller", "pzt identify", "pzt tune",
        "pzt export", "Verification of the json file's own law", "phase margin (deployed)",
        "peak sensitivity Ms (deployed)", "bandwidth [rad/s]", "| deployed |", "| continuous |"})
    EXPECT_NE(text.str().find(section), std::string::npos) << section;
  EXPECT_EQ(text.str().find("phase margin n/a"), std::string::npos) << text.str();
  // The fit recovers the generated stage's d (truth 9.013e-7 m/V).
  std::ifstream fit(Path("run/fit.json"));
  const auto j = nlohmann::json::parse(fit);
  EXPECT_NEAR(j["parameters"]["d"].get<double>(), 9.013e-7, 0.005 * 9.013e-7);
  const Result bad = RunPzt("pipeline " + Path("missing.csv") + " --out " + Path("run2"));
  EXPECT_EQ(bad.code, 2) << bad.out;
}

TEST_F(cli_Cli, SimulateReplaysTheLimitsTheGainsWereTunedWith) {
  Result r = RunPzt(
      "tune --tuner pso --index IAE --budget 20 --t-end 0.05 --u-limit -30:150 --quiet --out " +
      Path("g.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  auto max_applied = [&](const std::string& csv) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    double hi = -1e300;
    while (std::getline(in, line)) {
      std::stringstream row(line);
      std::string cell;
      for (int c = 0; c < 3; ++c) std::getline(row, cell, ',');  // t_s, u_ref_V, u_V
      hi = std::max(hi, std::stod(cell));
    }
    return hi;
  };
  r = RunPzt("simulate --gains " + Path("g.json") + " --t-end 0.05 --out " + Path("t.csv") +
             " --json " + Path("s.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(Path("s.json"));
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["controller"]["u_min_V"], -30.0);
  EXPECT_EQ(j["controller"]["u_max_V"], 150.0);
  // Unlimited, the tuned gains command thousands of volts at the step.
  EXPECT_NEAR(max_applied(Path("t.csv")), 150.0, 1e-9);
  // A flag replaces the file's value.
  r = RunPzt("simulate --gains " + Path("g.json") + " --t-end 0.05 --u-limit -10:100 --out " +
             Path("t2.csv"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NEAR(max_applied(Path("t2.csv")), 100.0, 1e-9);
}

TEST_F(cli_Cli, PipelineTunesForTheTargetAndVerifiesItsLawFirst) {
  const std::string log = std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv";
  const Result r = RunPzt("pipeline " + log + " --multistart 1 --budget 20 --u-limit -30:150 " +
                          "--target ros2 --formats json --out " + Path("run"));
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream gains_in(Path("run/gains.json"));
  const auto gains = nlohmann::json::parse(gains_in);
  EXPECT_EQ(gains["target"]["format"], "ros2");
  EXPECT_EQ(gains["initial_state"], "rest");
  EXPECT_EQ(gains["controller"]["u_max_V"], 150.0);
  std::ifstream verification_in(Path("run/verification.json"));
  const auto v = nlohmann::json::parse(verification_in);
  EXPECT_EQ(v["target"], "ros2");
  EXPECT_EQ(v["initial_state"], "rest");
  EXPECT_GE(v["applied_voltage_V"][0].get<double>(), -30.0);
  EXPECT_LE(v["applied_voltage_V"][1].get<double>(), 150.0);
  EXPECT_TRUE(fs::exists(Path("run/controller.ros2.yaml")));
  EXPECT_TRUE(fs::exists(Path("run/controller.json")));
  std::ifstream in(Path("run/report.md"));
  std::stringstream text;
  text << in.rdbuf();
  for (const char* part : {"Tuned for the ros2 law", "--target ros2", "the ros2 law",
                           "controller.ros2.yaml (ros2)", "cannot carry", "as tuned for this law"})
    EXPECT_NE(text.str().find(part), std::string::npos) << part << "\n" << text.str();
  // Tuned for the ros2 law, it is not told to retune for the target (like with like).
  EXPECT_EQ(text.str().find("retune"), std::string::npos) << text.str();
  // The export of the ros2 file is listed first, with the verification.
  EXPECT_LT(text.str().find("--format ros2"), text.str().find("--format json"));
  // A bad target is refused before anything is written.
  const Result bad = RunPzt("pipeline " + log + " --target excel --out " + Path("run2"));
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_FALSE(fs::exists(Path("run2")));
}

TEST_F(cli_Cli, HelpExplainsTheCommands) {
  const Result r = RunPzt("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("simulate"), std::string::npos);
  EXPECT_NE(r.out.find("reproduce"), std::string::npos);
  const Result s = RunPzt("simulate --help");
  EXPECT_NE(s.out.find("--u-limit"), std::string::npos);
}

// pzt tune --robust on the PI fit (with its uncertainty) and a phase-margin constraint: the
// record holds the margins and the fresh-draw check; misuse exits 2.
TEST_F(cli_Cli, TuneRobustlyRecordsMarginsAndTheFreshDrawCheck) {
  const std::string fit = std::string(PZT_SOURCE_DIR) + "/datasets/piezo-pi-p885/fit.json";
  const std::string base =
      "tune --tuner nlopt:LN_BOBYQA --index ITAE --quiet --budget 12 "
      "--u-limit 0:10 --scenario step:amplitude=5 --t-end 0.02 --plant " +
      fit;
  const Result r = RunPzt(base +
                          " --robust 2 --robust-check 3 --robust-stat worst "
                          "--min-phase-margin 45 --out " +
                          Path("g.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("margins: "), std::string::npos) << r.out;
  std::ifstream in(Path("g.json"));
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["robust"]["statistic"], "worst");
  EXPECT_EQ(j["robust"]["check"]["plants"], 3);
  EXPECT_TRUE(j["margins"]["phase_margin_deg"].is_number());
  EXPECT_EQ(j["constraints"]["min_phase_margin_deg"], 45.0);
  for (const char* bad : {" --robust 2 --robust-stat median", " --robust-stat worst",
                          " --min-phase-margin 200", " --max-sensitivity 0.5"})
    EXPECT_EQ(RunPzt(base + bad + " --out " + Path("x.json")).code, 2) << bad;
  EXPECT_EQ(RunPzt("tune --tuner pso --index IAE --robust 2 --out " + Path("x.json")).code, 2)
      << "--robust without a --plant fit";
  EXPECT_FALSE(fs::exists(Path("x.json")));
}

}  // namespace
