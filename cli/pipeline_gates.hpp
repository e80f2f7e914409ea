#pragma once
// The pipeline's checks of what it is about to hand over. Each gate either refuses (exit 3,
// no controller file, report.md says why) or warns (the verdict heads report.md). The rule
// for choosing: a confident wrong controller is the worst output, a false alarm the second
// worst, so a gate refuses only where the evidence says the controller is wrong or unsafe
// (units that make the model meaningless, a model worse than a straight line, a loop that
// never arrives, chatter beyond the limit, margins or stability lost, a crossover the log
// cannot have seen), and warns where the controller may be right but rests on less than it
// should (a fit that leaves more than noise, a crossover above the log's excitation band,
// gains pressed against their bounds). docs/export.md#pzt-pipeline lists them with their limits.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pipeline_options.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/identify/stage_log.hpp"
#include "pzt/tune/loop_margins.hpp"
#include "pzt/tune/sampled_margins.hpp"
#include "pzt/tune/sampled_pid_problem.hpp"

namespace pzt::cli {

// How the pipeline reads its logs (identify's options of the same names).
identify::LogReadOptions LogReadOptionsOf(const PipelineOptions& options);

// What the identification logs support: the lowest Nyquist frequency of their sampling and
// the frequency below which 99 % of their input's power lies (its mean and trend removed).
struct DataSupport {
  double nyquist_rad_per_s = 0.0;
  double excitation_rad_per_s = 0.0;
  double input_range_V = 0.0;  // max - min of the voltage over the logs
  double input_min_V = 0.0, input_max_V = 0.0;
};
DataSupport MeasureDataSupport(const PipelineOptions& options);

// The sensor noise a fit measured, as tuning and the checks use it (white, of this RMS): the
// largest RMS of its logs' noise models (identify's AR model of the residual over the whole
// band), else the fit's older estimate (diagnostics.noise_m, which sees only the top of the
// band and reads filtered noise far too low).
struct FitNoise {
  double rms_m = 0.0;
  std::string description;  // "9.95 nm RMS, the noise model of log.csv (... bandwidth 1.2 kHz)"
};
FitNoise FitNoiseOf(const nlohmann::json& fit);

// The deployed loop, as pipeline_report and the plots show it: the target's law at Ts on the
// fitted stage under the sensor noise (a seed apart from tuning's), and its frequency response
// beside the continuous design's.
struct DeployedLoop {
  Trace trace;  // of the noisy run
  double arrival_s = 0.0;
  bool arrived = false;
  double saturated_fraction = 0.0;  // of the samples after the first at a limit
  Ringing ringing;                  // from the arrival
  double chatter_V = 0.0;           // p-p of the command late after arrival (LateChatter_V)
  double overshoot_pct = 0.0;
  double drive_range_V = 0.0;
  tune::LoopMargins sampled, continuous;
  std::vector<tune::SampledLoopResponse> sampled_branches;  // rising, falling
  std::vector<tune::LinearLoop> continuous_branches;
  LoopSpec<double> spec;  // the continuous design (prepared)
};
DeployedLoop AnalyseDeployed(const PipelineOptions& options, const std::string& gains_file,
                             const std::string& scenario, double sensor_noise_m, double tf_s,
                             double drive_range_V);

// The gates that need only the fit (before tuning).
std::vector<GateVerdict> FitGates(const PipelineOptions& options, const nlohmann::json& fit);
// The gates of the tuned and deployed loop.
std::vector<GateVerdict> LoopGates(const PipelineOptions& options, const DeployedLoop& loop,
                                   const DataSupport& data, double max_crossover_rad_per_s);
// The gate of the verification (verification.json of export --verify).
GateVerdict VerificationGate(const PipelineOptions& options, const nlohmann::json& verification,
                             const nlohmann::json& tuned_target_run);
// The figures report.md shows (and deployed.json keeps).
nlohmann::json DeployedJson(const DeployedLoop& loop, double window_s);
bool Refuses(const std::vector<GateVerdict>& verdicts);

}  // namespace pzt::cli
