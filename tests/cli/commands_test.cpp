// The commands as a library: one command line run in-process behaves as in a shell (errors and
// their exit classes), and the pipeline checks everything before its first step and names the
// step that fails.

#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pipeline.hpp"
#include "pzt/core/errors.hpp"
#include "support/scratch_dir.hpp"

namespace pzt::cli {
namespace {

namespace fs = std::filesystem;

using RunPipelineTest = test_support::ScratchDirTest;

TEST(RunCommandLine, RunsACommandAndCapturesItsStdout) {
  std::ostringstream out;
  RunCommandLine({"simulate", "--t-end", "0.01", "--sample-interval", "1e-3"}, &out);
  const auto j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["mode"], "hybrid");
  EXPECT_TRUE(j["indices"]["IAE"].is_number());
}

TEST(RunCommandLine, ErrorsKeepTheirExitClass) {
  std::ostringstream out;
  // A parse error (exit 2 in a shell).
  EXPECT_THROW(RunCommandLine({"simulate", "--no-such-option"}, &out), InvalidArgument);
  EXPECT_THROW(RunCommandLine({"simulate", "--t-end", "nan"}, &out), InvalidArgument);
  // A diverging loop: exit 3.
  EXPECT_THROW(
      RunCommandLine({"simulate", "--mode", "pid", "--kp", "-1000", "--t-end", "0.1"}, &out),
      UnusableResult);
}

TEST(CommandLineText, QuotesWhatAShellWouldSplit) {
  EXPECT_EQ(CommandLineText({"export", "--out", "my dir/c.h", "--scenario", "step:amplitude=8"}),
            "pzt export --out 'my dir/c.h' --scenario step:amplitude=8");
  EXPECT_EQ(CommandLineText({"x", "it's"}), "pzt x 'it'\\''s'");
}

TEST_F(RunPipelineTest, ChecksEveryOptionBeforeTheFirstStep) {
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

TEST_F(RunPipelineTest, AFailingStepIsNamed) {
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

}  // namespace
}  // namespace pzt::cli
