#pragma once
// The pipeline, pzt's whole job on one stage log, as a library function: identify the stage,
// tune its hybrid controller (for the continuous loop, or for the law an export target runs at
// Ts), replay the tuned loop, export and verify the controller, and write DIR/report.md.
//
// Each step is the pzt command a user would run, run in this process by that command's own
// parser and code (RunCommandLine): the report lists the command lines, and they are exactly
// what ran, so the pipeline is a worked example of using pzt on one's own stage, not a second
// implementation of it.

#include <string>
#include <vector>

namespace pzt::cli {

struct PipelineOptions {
  std::vector<std::string> logs;      // fitted together; the first one sets the scenario
  std::vector<std::string> validate;  // logs to validate the fit on
  // How to read the logs (pzt identify's options of the same names; empty: its defaults).
  std::string time_col, input_col, output_col, input_unit, output_unit;
  double rate_Hz = 0.0;  // 0: the logs have a time column
  int multistart = 10;
  std::string tuner = "pso", index = "IAE";
  std::string u_limit;   // "LO:HI" [V]; empty: no limit
  std::string scenario;  // empty: a step to 80 % of the first log's largest input
  long budget = 400;
  unsigned long seed = 1;
  double ts_s = 1e-4;  // the exported controller's sample period [s]
  std::string target;  // empty: tune the continuous loop; else its law at ts_s, verified first
  std::string initial_state = "rest";          // of the sampled-data runs (tune --target, verify)
  std::string formats = "json,c-header,ros2";  // comma-separated export formats
  std::string out_dir;
  // Every option the later steps take, checked before the first step runs, so that a typo in
  // `formats` does not surface after identify and tune have filled half the directory.
  void Validate() const;
};

struct PipelineStep {
  std::string title, command;  // command: CommandLineText of what ran
};

struct PipelineResult {
  std::vector<PipelineStep> steps;
  std::vector<std::string> exported;  // "controller.h (c-header)", in DIR
  std::string report_file;            // DIR/report.md
};

// Writes fit.json, identify/, gains.json, step_response.{csv,png}, simulate.json,
// controller.*, verification.json and report.md into options.out_dir (created; an existing
// file in the way is a user error). A step's user error throws InvalidArgument naming the step
// (exit 2); a step whose result is unusable throws UnusableResult (exit 3), the step's outputs
// written for inspection and no report.
PipelineResult RunPipeline(const PipelineOptions& options);

// The report of a finished run (pipeline_report.cpp), from the files the steps wrote.
std::string PipelineReport(const PipelineOptions& options, const PipelineResult& result);
// The tuned loop's step response (its first 20 ms) from the replay's trace, as PNG.
void WriteStepPlot(const std::string& csv, const std::string& png);

}  // namespace pzt::cli
