// pzt identify's workflow as a library call (workflow.hpp), without the command line: the
// shipped generated logs against their truth, gaps in fit and validation logs, and the summary.

#include "pzt/identify/workflow.hpp"

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/identify/model.hpp"
#include "pzt/io/json_io.hpp"

namespace pzt::identify {
namespace {

const std::string kData = std::string(PZT_SOURCE_DIR) + "/datasets/generated/";

StageLog Read(const std::string& name) { return ReadStageLog(kData + name); }

// The log with samples [from, to) removed: a gap of to - from sample intervals.
StageLog WithGap(StageLog log, size_t from, size_t to) {
  for (auto* v : {&log.t_s, &log.u_V, &log.y_m}) v->erase(v->begin() + from, v->begin() + to);
  log.line.erase(log.line.begin() + from, log.line.begin() + to);
  return log;
}

IdentifyWorkflowOptions FastOptions() {
  IdentifyWorkflowOptions options;
  options.fit.screening_starts = 0;
  options.Validate();
  return options;
}

TEST(identify_Workflow, FitsValidatesAndReportsAsTheCommandDoes) {
  const ParameterSpec spec(FindModel(kDefaultModel));
  IdentifyWorkflowOptions options;
  options.Validate();
  const PreparedIdentifyLogs logs = PrepareIdentifyLogs(
      {{Read("random-triangles.csv")}, {Read("multisine.csv")}, {}}, *spec.model, options);
  const IdentifyWorkflowResult r = RunIdentifyWorkflow(logs, spec, options);
  const nlohmann::json truth = ReadJsonFile(kData + "truth.json").at("parameters");
  for (const char* key : {"d", "alpha", "beta", "gamma"})
    EXPECT_NEAR(r.fit_json["parameters"][key].get<double>() / truth[key].get<double>(), 1.0, 0.005)
        << key;
  // The generated logs carry 1e-8 m of white noise: the validation log is predicted to it.
  ASSERT_EQ(r.validation.size(), 1u);
  EXPECT_LT(r.validation[0].rmse_m, 1.05e-8);
  EXPECT_EQ(r.fit_json["validation"][0]["rmse_m"].get<double>(), r.validation[0].rmse_m);
  EXPECT_EQ(r.validation_predictions_m[0].size(), logs.logs.validation[0].size());
  // The linear baseline cannot follow the hysteresis.
  EXPECT_GT(r.fit.linear.logs[0].rmse_m, 10 * r.fit.logs[0].rmse_m);
  EXPECT_TRUE(r.fit_json["gaps"].empty());
  EXPECT_TRUE(r.fit_json["validation_periodic"].empty());

  const IdentifyWorkflowSummary& s = r.summary;
  EXPECT_EQ(s.fit_samples, logs.logs.fit[0].size());
  EXPECT_EQ(s.validation_logs, 1u);
  EXPECT_EQ(s.rmse_m, r.fit.logs[0].rmse_m);
  const std::string brief = s.BriefReport();
  EXPECT_EQ(brief.find("piezo-stage fitted to 1 log (" + std::to_string(s.fit_samples)), 0u)
      << brief;
  EXPECT_NE(brief.find(r.fit.converged ? "converged" : "NOT converged"), std::string::npos);
  const std::string full = s.FullReport();
  EXPECT_EQ(full.find(brief + "\n"), 0u);
  EXPECT_NE(full.find("note: k is fixed"), std::string::npos) << full;
  EXPECT_NE(full.find("note: RMSE / noise = "), std::string::npos) << full;
  EXPECT_EQ(s.Warnings(), r.fit.diagnostics.warnings.size());
  // The plots' prediction of the fit log is the fit's: its RMSE is the fit's.
  const std::vector<double> p = FitLogPrediction_m(r.fit, logs.logs.fit[0], 0);
  EXPECT_NEAR(ScoreFit(logs.logs.fit[0], p).rmse_m / r.fit.logs[0].rmse_m, 1.0, 1e-9);
}

TEST(identify_Workflow, SplitsAFitLogAtItsGapAndIntegratesThroughAValidationLogs) {
  const ParameterSpec spec(FindModel(kDefaultModel));
  const StageLog gapped = WithGap(Read("triangle.csv"), 1000, 1030);
  const IdentifyWorkflowOptions options = FastOptions();
  const PreparedIdentifyLogs logs =
      PrepareIdentifyLogs({{gapped}, {gapped}, {}}, *spec.model, options);
  ASSERT_EQ(logs.logs.fit.size(), 2u);  // split at the gap
  EXPECT_TRUE(logs.logs.fit[1].after_gap);
  ASSERT_EQ(logs.logs.validation.size(), 1u);  // never split
  EXPECT_EQ(logs.logs.validation[0].size(), gapped.size());
  EXPECT_EQ(logs.gap_notes.size(), 1u);
  EXPECT_EQ(logs.gap_warnings.size(), 1u);

  const IdentifyWorkflowResult r = RunIdentifyWorkflow(logs, spec, options);
  EXPECT_EQ(r.fit_json["gaps"].size(), 2u);
  EXPECT_NE(r.summary.FullReport().find("warning: " + logs.gap_warnings[0]), std::string::npos);

  IdentifyWorkflowOptions refuse = options;
  refuse.gaps.handling = GapHandling::kRefuse;
  EXPECT_THROW(PrepareIdentifyLogs({{gapped}, {}, {}}, *spec.model, refuse), InputError);
}

TEST(identify_Workflow, RefusesASkipAsLongAsALog) {
  const ParameterSpec spec(FindModel(kDefaultModel));
  IdentifyWorkflowOptions options = FastOptions();
  const StageLog log = Read("triangle.csv");
  options.fit.skip_samples = log.size();
  EXPECT_THROW(PrepareIdentifyLogs({{log}, {}, {}}, *spec.model, options), InvalidArgument);
}

}  // namespace
}  // namespace pzt::identify
