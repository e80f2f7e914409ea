#pragma once
// The pipeline, pzt's whole job on one stage log, as a library function: identify the stage,
// tune its hybrid controller for the law it will run (the target's discrete law at Ts, under
// the fit's sensor noise), check the deployed loop (gates, pipeline_gates.hpp), export and
// verify the controller, and write DIR/report.md with plots and DIR/recipe.yaml.
//
// Each step is the pzt command a user would run, run in this process by that command's own
// parser and code (RunCommandLine): the report lists the command lines, and they are exactly
// what ran, so the pipeline is a worked example of using pzt on one's own stage, not a second
// implementation of it.

#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pzt::cli {

struct PipelineOptions {
  std::vector<std::string> logs;      // fitted together; the first one sets the scenario
  std::vector<std::string> validate;  // logs to validate the fit on
  // How to read the logs (pzt identify's options of the same names; empty: its defaults).
  std::string time_col, input_col, output_col, input_unit, output_unit, time_unit;
  double rate_Hz = 0.0;  // 0: the logs have a time column
  // pzt identify's options (empty / 0: identify's defaults; no global search unless needed).
  int multistart = 0;
  std::vector<std::string> free, fix, fit_bounds;
  std::string fit_initial_state;  // identify --initial-state
  // pzt tune's options.
  std::string tuner = "pso", index = "IAE";
  std::string u_limit;      // "LO:HI" [V]; empty: no limit
  std::string scenario;     // empty: a step to 80 % of the first log's largest input
  std::string gain_bounds;  // tune --bounds
  long budget = 400;
  unsigned long seed = 1;
  int robust = 0;
  double max_overshoot_pct = std::numeric_limits<double>::infinity();
  // Design constraints of the deployed (sampled-data) loop, on by default.
  double min_phase_margin_deg = 45.0, max_sensitivity = 1.7;
  double max_crossover_rad_per_s = 0.0;  // 0: half the identification log's Nyquist frequency
  // The deployed law.
  double ts_s = 1e-4;          // the exported controller's sample period [s]
  std::string target = "pzt";  // whose law is tuned and verified first (pzt, ros2, linuxcnc)
  bool computation_delay = false;
  double tf_s = 0.0;                        // 0: Tf from the sensor noise (pzt law)
  double sensor_noise_m = -1;               // < 0: the fit's noise estimate
  std::string loop_initial_state = "rest";  // of the sampled-data runs (tune --target, verify)
  std::string ros_distro = "jazzy", unit = "um", dof = "stage_x";
  std::string formats = "json,c-header,ros2";  // comma-separated export formats
  // Gates.
  double max_ringing_pct = 10.0;      // p-p of the command after arrival, % of the drive range
  double max_degradation_pct = 25.0;  // verified law against the tuned one
  std::string out_dir;
  // Every option the later steps take, checked before the first step runs, so that a typo in
  // `formats` does not surface after identify and tune have filled half the directory.
  void Validate() const;
};

struct PipelineStep {
  std::string title, command;  // command: CommandLineText of what ran
};

// One check of the run (pipeline_gates.hpp): refusing ones stop the pipeline (exit 3, no
// controller file), warning ones head the report.
struct GateVerdict {
  std::string name;      // "units", "fit", "arrival", "ringing", "data support", ...
  std::string measured;  // the figure, in words with units
  std::string limit;
  enum class Kind { kPass, kWarn, kRefuse } kind = Kind::kPass;
  std::string why;  // what it means and what to do
};

struct PipelineResult {
  std::vector<PipelineStep> steps;
  std::vector<std::string> exported;  // "controller.h (c-header)", in DIR
  std::vector<GateVerdict> verdicts;
  std::vector<std::string> fit_warnings;
  std::vector<std::string> notes;  // e.g. the widened bounds
  bool refused = false;
  std::string gains_file;   // the gains used (gains.json, or gains_widened.json)
  nlohmann::json deployed;  // the deployed loop's figures (margins, step, ringing)
  std::string report_file;  // DIR/report.md
};

// Writes fit.json, identify/, gains.json, step_response.{csv,png}, simulate.json,
// deployed.csv, bode.png, nyquist.png, controller.*, verification.json, recipe.yaml and
// report.md into options.out_dir (created; an existing file in the way is a user error). A
// step's user error throws InvalidArgument naming the step (exit 2); a step whose result is
// unusable, or a refusing gate, throws UnusableResult (exit 3) after writing report.md, which
// says why, and no controller file.
PipelineResult RunPipeline(const PipelineOptions& options,
                           const std::vector<std::pair<std::string, std::string>>& recipe = {});

// The report of a run (pipeline_report.cpp), from the files the steps wrote.
std::string PipelineReport(const PipelineOptions& options, const PipelineResult& result);

}  // namespace pzt::cli
