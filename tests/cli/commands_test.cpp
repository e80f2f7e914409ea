// The commands as a library: one command line run in-process behaves as in a shell (errors and
// their exit classes), and the pipeline checks everything before its first step and names the
// step that fails.

#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pipeline.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"
#include "support/scratch_dir.hpp"

namespace pzt::cli {
namespace {

namespace fs = std::filesystem;

using cli_RunPipelineTest = test_support::ScratchDirTest;

TEST(cli_RunCommandLine, RunsACommandAndCapturesItsStdout) {
  std::ostringstream out;
  RunCommandLine({"simulate", "--t-end", "0.01", "--sample-interval", "1e-3"}, &out);
  const auto j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["mode"], "hybrid");
  EXPECT_TRUE(j["indices"]["IAE"].is_number());
}

TEST(cli_RunCommandLine, ErrorsKeepTheirExitClass) {
  std::ostringstream out;
  // A parse error (exit 2 in a shell).
  EXPECT_THROW(RunCommandLine({"simulate", "--no-such-option"}, &out), InvalidArgument);
  EXPECT_THROW(RunCommandLine({"simulate", "--t-end", "nan"}, &out), InvalidArgument);
  // A diverging loop: exit 3.
  EXPECT_THROW(
      RunCommandLine({"simulate", "--mode", "pid", "--kp", "-1000", "--t-end", "0.1"}, &out),
      UnusableResult);
}

TEST(cli_CommandLineText, QuotesWhatAShellWouldSplit) {
  EXPECT_EQ(CommandLineText({"export", "--out", "my dir/c.h", "--scenario", "step:amplitude=8"}),
            "pzt export --out 'my dir/c.h' --scenario step:amplitude=8");
  EXPECT_EQ(CommandLineText({"x", "it's"}), "pzt x 'it'\\''s'");
}

TEST_F(cli_RunPipelineTest, ChecksEveryOptionBeforeTheFirstStep) {
  PipelineOptions o;
  o.logs = {std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv"};
  o.out_dir = Path("run");
  for (auto bad : {+[](PipelineOptions& p) { p.formats = "json,excel"; },
                   +[](PipelineOptions& p) { p.target = "plc"; },
                   +[](PipelineOptions& p) { p.tuner = "no-such-tuner"; },
                   +[](PipelineOptions& p) { p.loop_initial_state = "warm"; },
                   +[](PipelineOptions& p) { p.u_limit = "150"; }}) {
    PipelineOptions p = o;
    bad(p);
    EXPECT_THROW(RunPipeline(p), InvalidArgument);
    EXPECT_FALSE(fs::exists(o.out_dir));
  }
}

TEST_F(cli_RunPipelineTest, AFailingStepIsNamed) {
  PipelineOptions o;
  o.logs = {std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv"};
  o.validate = {Path("missing.csv")};
  o.out_dir = Path("run");
  try {
    RunPipeline(o);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline step 'identify the stage from its log'"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.csv"), std::string::npos) << e.what();
  }
}

// Every option of pzt identify and pzt tune is the pipeline's too (under its own name where
// the two steps share a flag), but those the pipeline sets itself.
TEST(cli_PipelineOptions, OfferEveryOptionOfItsSteps) {
  CLI::App app;
  RegisterCommands(app);
  const CLI::App* pipeline = app.get_subcommand("pipeline");
  const std::map<std::string, std::set<std::string>> set_by_the_pipeline = {
      {"identify", {"--out", "--report", "--force", "--help"}},
      {"tune",
       {"--out", "--plant", "--quiet", "--mode", "--gains", "--derivative-noise",
        "--max-ringing-pp", "--force", "--help"}}};
  const std::map<std::string, std::string> identify_renamed = {
      {"--model", "--fit-model"},
      {"--bounds", "--fit-bounds"},
      {"--initial-state", "--fit-initial-state"},
      {"--seed", "--fit-seed"},
      {"--threads", "--fit-threads"}};
  for (const auto& [step, skipped] : set_by_the_pipeline)
    for (const CLI::Option* o : app.get_subcommand(step)->get_options()) {
      if (!o->nonpositional() || skipped.count(o->get_name())) continue;
      std::string name = o->get_name();
      if (step == "identify" && identify_renamed.count(name)) name = identify_renamed.at(name);
      EXPECT_NE(pipeline->get_option_no_throw(name), nullptr) << step << " " << o->get_name();
    }
  ForgetActions(app);
}

// Options the pipeline once dropped reach their steps: identify's robust loss is in the fit
// it writes, and tune refuses a --max-du-rms that is not > 0 on a command line that carries
// --sensor-quantum too.
TEST_F(cli_RunPipelineTest, PassesStepOptionsOnAsGiven) {
  const std::string log = std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv";
  try {
    RunCommandLine({"pipeline", log, "--loss", "huber", "--loss-scale", "3e-8",
                    "--screening-starts", "0", "--max-du-rms", "-1", "--sensor-quantum", "1e-9",
                    "--budget", "10", "--out", Path("run")});
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("pipeline step 'tune"), std::string::npos) << what;
    EXPECT_NE(what.find("--max-du-rms -1"), std::string::npos) << what;
    EXPECT_NE(what.find("--sensor-quantum 1e-9"), std::string::npos) << what;
  }
  const nlohmann::json fit = ReadJsonFile(Path("run/fit.json"));
  EXPECT_EQ(fit["loss"]["kind"], "huber");
  EXPECT_EQ(fit["loss"]["scale_m"].get<double>(), 3e-8);
}

}  // namespace
}  // namespace pzt::cli
