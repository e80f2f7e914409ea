#pragma once
// The options and the result of the pipeline (pipeline.hpp), apart from its entry point so
// that its stages (pipeline_gates, pipeline_plots) include these, not the pipeline.

#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "log_read_options.hpp"

namespace pzt::cli {

struct PipelineOptions {
  std::vector<std::string> logs;      // fitted together; the first one sets the scenario
  std::vector<std::string> validate;  // logs to validate the fit on
  LogReadArgs log;  // how to read the logs (pzt identify's options of the same names)
  // Further options of the identify and tune steps, as pzt identify's and pzt tune's
  // arguments ({"--loss", "huber", ...}); the pipeline's command line passes on every one of
  // theirs it does not set itself (StepOptions).
  std::vector<std::string> identify_arguments, tune_arguments;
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

}  // namespace pzt::cli
