#pragma once
// The whole of `pzt identify` as a library call, without the command line: the logs prepared
// (gaps, input units, the samples left to fit), the fit (Identify), the static linear baseline,
// the validation logs predicted from their input alone, the periodic validation logs, the
// warnings, fit.json and a summary (as Ceres' Solver::Summary: BriefReport, FullReport).
//
//   IdentifyWorkflowOptions options;          // options.fit: Identify's; options.gaps
//   options.Validate();
//   const PreparedIdentifyLogs prepared = PrepareIdentifyLogs(logs, *spec.model, options);
//   const IdentifyWorkflowResult result = RunIdentifyWorkflow(prepared, spec, options);
//   std::cout << result.summary.FullReport() << result.fit_json.dump(2) << "\n";
//
// It is two calls so that a caller can refuse prepared logs before the fit (pzt identify's
// --max-memory, IdentifyMemory_bytes).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/identify/fit_types.hpp"
#include "pzt/identify/periodic_validation.hpp"

namespace pzt::identify {

struct IdentifyWorkflowOptions {
  IdentifyOptions fit;
  // The fit logs' gaps as gaps.handling says (split by default); a validation log is predicted
  // from its input alone, so it is never split (split integrates through its gaps and says so;
  // refuse refuses it).
  GapOptions gaps;
  void Validate() const;  // fit.Validate() and gaps.Validate()
};

// Logs as read (ReadStageLog): fitted together, validated on (--validate), and periodic
// validation logs (one period of a periodic steady state, --validate-periodic).
struct IdentifyLogs {
  std::vector<StageLog> fit, validation, periodic;
};

struct PreparedIdentifyLogs {
  IdentifyLogs logs;  // after the gaps were handled
  // What was found and done about gaps: integrated through (warnings) or split (notes).
  std::vector<std::string> gap_notes, gap_warnings;
};

// The logs' gaps handled, their input units checked against the model's, and every fit log
// longer than options.fit.skip_samples. Throws InvalidArgument (InputError for a refused gap).
PreparedIdentifyLogs PrepareIdentifyLogs(IdentifyLogs logs, const Model& model,
                                         const IdentifyWorkflowOptions& options);

// One note or warning of a run, in the order pzt identify prints them.
struct IdentifyMessage {
  enum class Kind { kNote, kWarning } kind = Kind::kNote;
  std::string text;
};

struct IdentifyWorkflowSummary {
  std::string model;  // the model's tag
  size_t fit_logs = 0, fit_samples = 0, validation_logs = 0, periodic_logs = 0;
  double rmse_m = 0.0;  // of the first fit log
  double fit_percent = 0.0;
  double rmse_over_noise = 0.0;
  bool converged = false;
  int iterations = 0, starts = 0;
  std::string termination;
  std::vector<IdentifyMessage> messages;
  size_t Warnings() const;
  // One line: the model, the logs, the first log's RMSE and fit, convergence.
  std::string BriefReport() const;
  // The brief report, then every note and warning on its own line ("note: ...").
  std::string FullReport() const;
};

struct IdentifyWorkflowResult {
  IdentifyResult fit;  // fit.linear holds the baseline, fit.diagnostics.warnings every warning
  std::vector<LogFit> validation;
  std::vector<std::vector<double>> validation_predictions_m;  // per validation log
  std::vector<PeriodicLogFit> periodic;
  nlohmann::json fit_json;  // what pzt identify prints and --out writes
  IdentifyWorkflowSummary summary;
};

// Throws InvalidArgument as Identify does, and when the fitted model diverges on a validation
// log's input.
IdentifyWorkflowResult RunIdentifyWorkflow(const PreparedIdentifyLogs& logs,
                                           const ParameterSpec& spec,
                                           const IdentifyWorkflowOptions& options);

// The fit's prediction of its fit log `index` (with that log's fitted nuisance parameters and
// initial state), for plots.
std::vector<double> FitLogPrediction_m(const IdentifyResult& fit, const StageLog& log,
                                       size_t index);

}  // namespace pzt::identify
