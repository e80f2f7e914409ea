#pragma once
// The PID gains of the loop a target will run, as a Problem: the continuous stage under the
// target's own discrete law at the sample time Ts, zero-order hold (SimulateSampledData),
// summed over the scenarios with their weights as PidProblem does. The law comes from a
// factory (the export library builds pzt's, ros2's, linuxcnc's, ...), so tune knows no file
// formats.
//
// Penalties (finite, never NaN): a run that diverges or stops early costs
// kDivergedCost (2 - t_reached / t_end); an overshoot above max_overshoot_pct multiplies the
// cost by 1 + overshoot_penalty_per_pct x excess (as PidProblem); ringing of the applied
// voltage after arrival (step scenarios) with an RMS of du/dt above max_du_rms_V_per_s
// multiplies it by 1 + ringing_penalty x (du_rms / max - 1).
// The sensor (SensorOptions): the law sees x + n plus quantisation, n white Gaussian noise
// drawn from the sensor's own seed afresh for every run, so that every candidate sees the same
// noise sequence (common random numbers: comparisons are not blurred by the draw); the
// indices are of the true x.
// No gradients: the laws clamp and switch; tuners use finite differences or none.

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "pzt/core/ringing.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/tune/pid_problem.hpp"

namespace pzt::tune {

// What the controller measures: y = Q(x + n), n ~ N(0, noise_rms_m^2) per sample, Q rounds to
// a multiple of quantum_m (an ADC or an encoder step); 0 = none.
struct SensorOptions {
  double noise_rms_m = 0.0;  // >= 0
  double quantum_m = 0.0;    // >= 0
  std::uint64_t seed = 1;    // of the noise sequence
  bool active() const { return noise_rms_m > 0 || quantum_m > 0; }
  void Validate() const;
};

// The law behind the sensor: measures y from x as SensorOptions says, the noise from seed.
SampledController WithSensor(SampledController law, const SensorOptions& sensor,
                             std::uint64_t seed);

struct SampledObjectiveOptions {
  PidObjectiveOptions objective;  // index, weights, error unit, scenarios, overshoot, integrator
  double sample_time_s = 1e-4;    // Ts [s]
  double max_du_rms_V_per_s = std::numeric_limits<double>::infinity();  // inf = no limit
  double ringing_penalty = 1.0;                                         // > 0
  SensorOptions sensor;
  // The stage when the first command arrives (SampledStart): at rest at 0 V by default.
  SampledStart initial_state = SampledStart::kRestAtZero;
  void Validate() const;
};

// A fresh controller for these gains; called once per run, possibly from several threads.
using SampledLawFactory = std::function<SampledController(const PidGains& gains)>;

struct SampledAnalysis {
  double cost = 0.0, raw_cost = 0.0;
  bool diverged = false;
  double overshoot_pct = std::numeric_limits<double>::quiet_NaN();  // max over step scenarios
  Ringing ringing;               // the worst (largest du_rms) over the step scenarios
  std::vector<Indices> indices;  // per scenario, in the error unit
  double u_min_seen_V = 0.0, u_max_seen_V = 0.0;  // of the held voltage
};

class SampledPidProblem : public Problem {
 public:
  SampledPidProblem(const StageParams& plant, double model_d_m_per_V, SampledLawFactory factory,
                    SampledObjectiveOptions options, Bounds bounds = DefaultGainBounds());
  std::string name() const override { return "pid-sampled"; }
  const Bounds& bounds() const override { return bounds_; }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const override;
  SampledAnalysis Analyse(const PidGains& gains) const;
  const SampledObjectiveOptions& options() const { return options_; }

 private:
  StageParams plant_;
  double model_d_m_per_V_;
  SampledLawFactory factory_;
  SampledObjectiveOptions options_;
  Bounds bounds_;
  std::vector<SignalPtr> references_;
  std::vector<bool> is_step_;
};

}  // namespace pzt::tune
