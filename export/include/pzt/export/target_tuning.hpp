#pragma once
// Tuning for a target (`pzt tune --target FORMAT --ts TS`, pzt.tune(target=...)): the
// sampled-data loop the target will run (its own discrete law at Ts, zero-order hold, optional
// computation delay, sensor noise) as the problem the tuners minimise, and what the gains file
// records of it. The fields are the program's flags of the same names.

#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "pzt/core/simulation.hpp"
#include "pzt/tune/sampled_pid_problem.hpp"

namespace pzt {

// What --target and its options ask for (defaults: the program's).
struct TargetTuningOptions {
  std::string target;  // empty: the continuous loop
  double ts_s = 1e-4;
  bool computation_delay = false;
  std::string ros_distro = "jazzy";
  bool error_previous_target = false;
  double tf_s = 0.0;  // pzt's discrete derivative filter; 0: the loop's, else Tf = Ts
  double max_du_rms_V_per_s = std::numeric_limits<double>::infinity();
  double max_peak_to_peak_V = std::numeric_limits<double>::infinity();
  double ringing_penalty = tune::SampledObjectiveOptions{}.ringing_penalty;
  double max_crossover_rad_per_s = std::numeric_limits<double>::infinity();
  // > 0 (and no --tf): pzt's Tf per candidate from the sensor noise, so that the derivative
  // adds at most this RMS to the command [V] (NoiseLimitedDerivativeFilter).
  double derivative_noise_V = 0.0;
  double sensor_noise_m = 0.0;    // RMS of the measurement noise [m]
  double sensor_quantum_m = 0.0;  // quantisation step of the measurement [m]
  std::uint64_t sensor_seed = 1;
  std::string initial_state = SampledStartName(tune::SampledObjectiveOptions{}.initial_state);
  bool active() const { return !target.empty(); }
};

// The sampled-data problem of the target for the base loop and objective.
std::unique_ptr<tune::SampledPidProblem> BuildTargetProblem(
    const TargetTuningOptions& args, const LoopSpec<double>& base,
    const tune::PidObjectiveOptions& objective, const tune::Bounds& bounds);
// pzt's derivative filter for these gains: --tf, else the noise rule, else 0 (the default).
double TargetDerivativeFilter(const TargetTuningOptions& args, const PidGains& gains,
                              double d_m_per_V);
// gains.json's "target": what the gains were tuned for.
nlohmann::json TargetToJson(const TargetTuningOptions& args);
// The target run of these gains, for the tuning record.
nlohmann::json TargetAnalysisJson(const tune::SampledPidProblem& problem, const PidGains& gains,
                                  double derivative_filter_s);

}  // namespace pzt
