// The pipeline's gates: for each, a run that must be refused (exit 3 as UnusableResult, no
// controller file, report.md saying which check failed) and one that passes. The logs are the
// generated 10 kHz triangle (datasets/generated: the thesis-like stage with known truth),
// rewritten as each case needs, so that every run takes about a second.

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pipeline.hpp"
#include "pipeline_gates.hpp"
#include "pzt/identify/testing/impairments.hpp"
#include "pzt/io/json_io.hpp"
#include "support/scratch_dir.hpp"

namespace pzt::cli {
namespace {

namespace fs = std::filesystem;

class cli_PipelineGates : public test_support::ScratchDirTest {
 protected:
  // The triangle log with every `keep`-th sample, the time scaled by time_factor and the
  // header given.
  std::string Log(const std::string& name, const std::string& header, double time_factor = 1.0,
                  int keep = 1) const {
    std::ifstream in(std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv");
    std::string line;
    std::getline(in, line);
    std::ostringstream out;
    out.precision(12);
    out << header << "\n";
    for (int row = 0; std::getline(in, line); ++row) {
      if (row % keep) continue;
      std::stringstream cells(line);
      std::string t, u, x;
      std::getline(cells, t, ',');
      std::getline(cells, u, ',');
      std::getline(cells, x, ',');
      out << std::stod(t) * time_factor << "," << u << "," << x << "\n";
    }
    return Write(name, out.str());
  }

  PipelineOptions Options(const std::string& log, const std::string& out) const {
    PipelineOptions o;
    o.logs = {log};
    o.u_limit = "-30:150";
    o.budget = 20;
    o.formats = "json";
    o.out_dir = Path(out);
    return o;
  }

  // Runs the pipeline; true when it was refused. A refusal leaves no controller file and a
  // report that names the failed check.
  bool Refused(const PipelineOptions& o, const std::string& check) const {
    bool refused = false;
    try {
      RunPipeline(o);
    } catch (const UnusableResult& e) {
      refused = true;
      EXPECT_NE(std::string(e.what()).find(check), std::string::npos) << e.what();
    }
    std::ifstream in(o.out_dir + "/report.md");
    std::stringstream report;
    report << in.rdbuf();
    EXPECT_FALSE(report.str().empty()) << "no report";
    int controllers = 0;
    for (const auto& e : fs::directory_iterator(o.out_dir))
      controllers += e.path().filename().string().find("controller") != std::string::npos;
    EXPECT_EQ(controllers > 0, !refused);
    if (refused) {
      EXPECT_NE(report.str().find("REFUSED"), std::string::npos) << report.str();
      EXPECT_NE(report.str().find("The " + check + " check failed"), std::string::npos)
          << report.str();
    } else {
      EXPECT_TRUE(fs::exists(o.out_dir + "/verification.json"));
      EXPECT_NE(report.str().find("Passed every refusing check"), std::string::npos);
    }
    return refused;
  }
};

TEST_F(cli_PipelineGates, TimeInMillisecondsIsRefusedUntilTheUnitIsGiven) {
  // A lab log: time in ms in a column named `Time` reads as seconds, a 10 Hz log.
  const std::string log = Log("lab.csv", "Time,voltage_V,displacement_m", 1e3);
  EXPECT_TRUE(Refused(Options(log, "bare"), "units"));
  PipelineOptions o = Options(log, "ms");
  o.log.read.time_unit = "ms";
  EXPECT_FALSE(Refused(o, "units"));
}

TEST_F(cli_PipelineGates, AStepTheAmplifierCannotReachIsRefused) {
  const std::string log = Log("t.csv", "t_s,voltage_V,displacement_m");
  PipelineOptions o = Options(log, "low");
  o.u_limit = "0:10";  // the stage needs ~80 V for the 80 V step's position
  o.scenario = "step:amplitude=80";
  EXPECT_TRUE(Refused(o, "arrival"));
  o.u_limit = "-30:150";
  o.out_dir = Path("ok");
  EXPECT_FALSE(Refused(o, "arrival"));
}

TEST_F(cli_PipelineGates, ChatterUnderTheSensorNoiseIsRefused) {
  const std::string log = Log("t.csv", "t_s,voltage_V,displacement_m");
  PipelineOptions o = Options(log, "chatter");
  // An unfiltered derivative (Tf = Ts) held high on 20 nm of sensor noise.
  o.sensor_noise_m = 20e-9;
  o.tf_s = 1e-4;
  o.gain_bounds = "0:300,0:300,0.05:0.1";
  o.min_phase_margin_deg = 1;  // only the chatter may refuse
  o.max_sensitivity = 100;
  EXPECT_TRUE(Refused(o, "ringing under the sensor noise"));
  // Tf chosen from the same noise, the gains free.
  PipelineOptions p = Options(log, "filtered");
  p.sensor_noise_m = 20e-9;
  EXPECT_FALSE(Refused(p, "ringing under the sensor noise"));
}

// The sensor noise in tuning and the checks: the noise model's RMS over the whole band, which
// reads 1 kHz-filtered noise right where the top of the band reads it ten times too low; but
// when the misfit test says the residual holds model error, only the top of the band speaks
// for the sensor.
TEST_F(cli_PipelineGates, TheSensorNoiseIsTheNoiseModelsUnlessTheResidualHoldsModelError) {
  nlohmann::json fit = {
      {"diagnostics", {{"noise_m", 0.96e-9}}},
      {"misfit", {{"fired", false}}},
      {"logs",
       {{{"file", "a.csv"}, {"noise_model", {{"rms_m", 9.95e-9}, {"bandwidth_Hz", 1223.0}}}},
        {{"file", "b.csv"}, {"noise_model", {{"rms_m", 7e-9}, {"bandwidth_Hz", 5000.0}}}}}}};
  FitNoise n = FitNoiseOf(fit);
  EXPECT_DOUBLE_EQ(n.rms_m, 9.95e-9);  // the larger of the logs'
  EXPECT_NE(n.description.find("a.csv"), std::string::npos) << n.description;
  fit["misfit"]["fired"] = true;
  n = FitNoiseOf(fit);
  EXPECT_DOUBLE_EQ(n.rms_m, 0.96e-9);
  EXPECT_NE(n.description.find("model error"), std::string::npos) << n.description;
  fit.erase("misfit");
  fit["logs"] = nlohmann::json::array();  // a fit.json from before the noise models
  EXPECT_DOUBLE_EQ(FitNoiseOf(fit).rms_m, 0.96e-9);
}

// Without --u-limit the design never counts on a voltage no log has shown the amplifier give:
// the command is limited to the logs' voltage range, and the report says so.
TEST_F(cli_PipelineGates, WithoutULimitTheLogsVoltageRangeLimitsTheCommand) {
  const std::string log = Log("t.csv", "t_s,voltage_V,displacement_m");
  PipelineOptions o = Options(log, "unlimited");
  o.u_limit.clear();
  EXPECT_FALSE(Refused(o, "arrival"));
  std::ifstream in(o.out_dir + "/gains.json");
  const nlohmann::json gains = nlohmann::json::parse(in);
  const nlohmann::json& limit = gains["constraints"]["u_limit_V"];
  ASSERT_TRUE(limit.is_array()) << gains.dump();
  // The generated triangle runs from 0 to 80 V.
  EXPECT_NEAR(limit[0].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(limit[1].get<double>(), 80.0, 1e-6);
  std::ifstream r(o.out_dir + "/report.md");
  std::stringstream report;
  report << r.rdbuf();
  EXPECT_NE(report.str().find("No --u-limit"), std::string::npos);
}

// On a log whose 10 nm of sensor noise passed a 1 kHz low-pass (impairments.hpp), tuning and
// the checks run under the noise's full RMS, not the top of the band's tenth of it, and the
// controller the pipeline deploys is stable and as good as designed on the true stage.
TEST_F(cli_PipelineGates, FilteredSensorNoiseEntersAtItsFullRms) {
  const identify::ImpairmentCase c = identify::MakeImpairmentCase("filtered-1k", 0, 1);
  const std::string log = Path("filtered.csv");
  identify::WriteStageLog(log, identify::MakeImpairedLog(c));
  PipelineOptions o = Options(log, "filtered-1k");
  EXPECT_FALSE(Refused(o, "ringing under the sensor noise"));
  std::ifstream in(o.out_dir + "/gains.json");
  const nlohmann::json gains = nlohmann::json::parse(in);
  const double noise_m = gains["target"]["sensor"]["noise_rms_m"].get<double>();
  EXPECT_NEAR(noise_m, 10e-9, 1.5e-9) << gains["target"].dump();
  // The deployed law on the true stage: stable, its IAE within the pipeline's own 25 % of the
  // design (export --verify throws UnusableResult, exit 3, otherwise).
  const std::string truth = Write("truth.json", StageToJson(c.base.truth).dump());
  std::ostringstream verification;
  EXPECT_NO_THROW(
      RunCommandLine({"export", "--gains", o.out_dir + "/gains.json", "--plant", truth, "--format",
                      "json", "--ts", "1e-4", "--verify", "--max-degradation", "25", "--scenario",
                      "step:amplitude=64", "--out", Path("truth_check.json")},
                     &verification));
  EXPECT_NE(verification.str().find("\"stable\": true"), std::string::npos) << verification.str();
}

// A fit that ended outside the stage's valid region (the hysteresis switched off, beta + gamma
// < 0: seen on a clipped log) is a refusal with a report, not a user error about fit.json.
TEST_F(cli_PipelineGates, AFitOutsideTheStagesValidRegionIsRefused) {
  const nlohmann::json fit = {{"model", "piezo-stage"},
                              {"parameters",
                               {{"m", 1.0},
                                {"b", 3000.0},
                                {"k", 3e5},
                                {"d", 1e-6},
                                {"alpha", 1e-4},
                                {"beta", -0.3},
                                {"gamma", 0.08},
                                {"n", 1.0}}}};
  const std::vector<GateVerdict> v = FitGates(Options("unused.csv", "unused"), fit);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].name, "fitted stage");
  EXPECT_EQ(v[0].kind, GateVerdict::Kind::kRefuse);
  EXPECT_NE(v[0].measured.find("beta + gamma"), std::string::npos) << v[0].measured;
}

TEST_F(cli_PipelineGates, AFamilyTheLoopsDoNotCarryIsRefusedWithTheFamiliesTheyDo) {
  // What --fit-model auto picks on the PI log: the operator with its even term g2.
  nlohmann::json parameters = {
      {"m", 1.0}, {"b", 3000.0}, {"k", 3e5}, {"r_max", 5.0}, {"g2", -2.4e-7}};
  for (int i = 0; i < 15; ++i) parameters["w" + std::to_string(i)] = 1e-6;
  const nlohmann::json fit = {{"model", "pi"}, {"parameters", parameters}};
  const std::vector<GateVerdict> v = FitGates(Options("unused.csv", "unused"), fit);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].kind, GateVerdict::Kind::kRefuse);
  EXPECT_NE(v[0].measured.find("parameters.g2"), std::string::npos) << v[0].measured;
  EXPECT_NE(v[0].why.find("--fit-model pi"), std::string::npos) << v[0].why;
}

TEST_F(cli_PipelineGates, ACrossoverBeyondTheLogsNyquistIsRefused) {
  // 500 Hz: the log's Nyquist frequency is 1571 rad/s.
  const std::string log = Log("slow.csv", "t_s,voltage_V,displacement_m", 1.0, 20);
  PipelineOptions o = Options(log, "fast");
  o.sensor_noise_m = 0;  // only the crossover may refuse
  o.max_crossover_rad_per_s = 1e6;
  EXPECT_TRUE(Refused(o, "data support"));
  // By default the tuning keeps the crossover below half the log's Nyquist frequency.
  PipelineOptions p = Options(log, "default");
  p.sensor_noise_m = 0;
  EXPECT_FALSE(Refused(p, "data support"));
}

TEST_F(cli_PipelineGates, AFitWorseThanAStraightLineIsRefusedAndALeftoverResidualWarns) {
  PipelineOptions o;
  o.logs = {Log("t.csv", "t_s,voltage_V,displacement_m")};
  nlohmann::json fit = {{"parameters",
                         {{"m", 0.01},
                          {"b", 1e3},
                          {"k", 1e6},
                          {"d", 1e-6},
                          {"alpha", 0.3},
                          {"beta", 0.5},
                          {"gamma", 0.1}}},
                        {"logs", {{{"file", "t.csv"}, {"rmse_m", 2e-7}}}},
                        {"linear_baseline", {{"logs", {{{"file", "t.csv"}, {"rmse_m", 1e-7}}}}}},
                        {"diagnostics", {{"rmse_over_noise", 3.0}, {"noise_m", 1e-9}}}};
  auto kind_of = [](const std::vector<GateVerdict>& v, const std::string& name) {
    for (const auto& g : v)
      if (g.name == name) return g.kind;
    ADD_FAILURE() << name;
    return GateVerdict::Kind::kPass;
  };
  std::vector<GateVerdict> v = FitGates(o, fit);
  EXPECT_EQ(kind_of(v, "fit explains the log"), GateVerdict::Kind::kRefuse);
  EXPECT_EQ(kind_of(v, "fit leaves only noise"), GateVerdict::Kind::kWarn);
  EXPECT_EQ(kind_of(v, "units"), GateVerdict::Kind::kPass);
  fit["logs"][0]["rmse_m"] = 0.5e-7;
  fit["diagnostics"]["rmse_over_noise"] = 1.0;
  v = FitGates(o, fit);
  EXPECT_EQ(kind_of(v, "fit explains the log"), GateVerdict::Kind::kPass);
  EXPECT_EQ(kind_of(v, "fit leaves only noise"), GateVerdict::Kind::kPass);
  EXPECT_FALSE(Refuses(v));
  // A fit with identify's misfit test is judged by it, not by the ratio: filtered noise reads
  // well above 1.1 x a third-difference estimate while the test is quiet, and a small creep
  // fires the test at a ratio near 1.
  fit["diagnostics"]["rmse_over_noise"] = 10.5;
  fit["misfit"] = {{"fired", false}, {"level", 1e-3}};
  EXPECT_EQ(kind_of(FitGates(o, fit), "fit leaves only noise"), GateVerdict::Kind::kPass);
  fit["diagnostics"]["rmse_over_noise"] = 1.02;
  fit["misfit"]["fired"] = true;
  EXPECT_EQ(kind_of(FitGates(o, fit), "fit leaves only noise"), GateVerdict::Kind::kWarn);
}

TEST_F(cli_PipelineGates, AnUnstableOrDegradedVerificationIsRefused) {
  PipelineOptions o;
  const nlohmann::json tuned = {{"indices", {{"IAE", 0.30}}}};
  nlohmann::json ver = {{"stable", true}, {"index", "IAE"}, {"discrete", {{"IAE", 0.33}}}};
  EXPECT_EQ(VerificationGate(o, ver, tuned).kind, GateVerdict::Kind::kPass);  // +10 %
  ver["discrete"]["IAE"] = 0.45;                                              // +50 %
  EXPECT_EQ(VerificationGate(o, ver, tuned).kind, GateVerdict::Kind::kRefuse);
  o.max_degradation_pct = 60;
  EXPECT_EQ(VerificationGate(o, ver, tuned).kind, GateVerdict::Kind::kPass);
  ver["stable"] = false;
  EXPECT_EQ(VerificationGate(o, ver, tuned).kind, GateVerdict::Kind::kRefuse);
}

TEST_F(cli_PipelineGates, GainsOnAnUpperBoundAreRetunedOnceWithItWidened) {
  PipelineOptions o = Options(Log("t.csv", "t_s,voltage_V,displacement_m"), "capped");
  o.gain_bounds = "0:2,0:300,0:0.1";  // Kp capped below what the loop takes
  o.budget = 80;
  EXPECT_FALSE(Refused(o, ""));
  EXPECT_TRUE(fs::exists(o.out_dir + "/gains_widened.json"));
  std::ifstream in(o.out_dir + "/report.md");
  std::stringstream report;
  report << in.rdbuf();
  EXPECT_NE(report.str().find("retuned with the bounds widened 4x (0:8,0:300,0:0.1)"),
            std::string::npos)
      << report.str();
  EXPECT_NE(report.str().find("the optimum "), std::string::npos);
}

TEST_F(cli_PipelineGates, EachFormatGetsItsConsumersFileNameDistroAndUnit) {
  PipelineOptions o = Options(Log("t.csv", "t_s,voltage_V,displacement_m"), "formats");
  o.formats = "matlab,linuxcnc,ros2";
  o.unit = "mm";
  o.ros_distro = "humble";
  EXPECT_FALSE(Refused(o, ""));
  auto text = [&](const std::string& name) {
    std::ifstream in(o.out_dir + "/" + name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_NE(text("controller.m").find("error_unit=mm"), std::string::npos);
  EXPECT_NE(text("controller.ini").find("machine unit mm"), std::string::npos);
  EXPECT_NE(text("controller.ros2.yaml").find("ros_distro=humble"), std::string::npos);
}

TEST_F(cli_PipelineGates, TheRecipeRerunsTheRunExactly) {
  const std::string log = Log("t.csv", "t_s,voltage_V,displacement_m");
  RunCommandLine({"pipeline", log, "--u-limit", "-30:150", "--budget", "20", "--formats", "json",
                  "--out", Path("first")});
  RunCommandLine({"pipeline", "--recipe", Path("first/recipe.yaml"), "--out", Path("again")});
  auto gains = [&](const std::string& dir) {
    std::ifstream in(Path(dir + "/gains.json"));
    const auto j = nlohmann::json::parse(in);
    return std::vector<double>{j["Kp"], j["Ki"], j["Kd"]};
  };
  EXPECT_EQ(gains("first"), gains("again"));
  // Beside a recipe only --out may be given; --initial-state is ambiguous here.
  EXPECT_THROW(RunCommandLine({"pipeline", "--recipe", Path("first/recipe.yaml"), "--budget", "30",
                               "--out", Path("x")}),
               InvalidArgument);
  EXPECT_THROW(RunCommandLine({"pipeline", log, "--initial-state", "rest", "--out", Path("y")}),
               InvalidArgument);
}

}  // namespace
}  // namespace pzt::cli
