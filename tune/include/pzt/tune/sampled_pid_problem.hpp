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
// multiplies it by 1 + ringing_penalty x (du_rms / max - 1), and its chatter (peak to peak
// over the second half of the horizon, once arrived: the arrival's own transient left out)
// above max_peak_to_peak_V by 1 + ringing_penalty x (p-p / max - 1).
// Margins (objective.min_phase_margin_deg, max_sensitivity, and max_crossover_rad_per_s) are
// of the deployed loop (sampled_margins.hpp: the law at Ts with its hold and delay, linearised
// at the first scenario's final state, both hysteresis branches), penalised as PidProblem
// penalises the continuous ones.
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
#include "pzt/tune/sampled_margins.hpp"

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
  double max_peak_to_peak_V = std::numeric_limits<double>::infinity();  // inf = no limit
  double ringing_penalty = 1.0;                                         // > 0
  // The deployed loop's gain crossover at most this [rad/s] (e.g. what the identification
  // log supports); inf = no limit.
  double max_crossover_rad_per_s = std::numeric_limits<double>::infinity();
  bool HasMarginConstraints() const;
  SensorOptions sensor;
  // The stage when the first command arrives (SampledStart): at rest at 0 V by default.
  SampledStart initial_state = SampledStart::kRestAtZero;
  void Validate() const;
};

// The derivative filter Tf [s] that keeps the noise the derivative adds to the command at
// budget_rms_V: white sensor noise of noise_rms_m per sample through the backward-Euler
// Kd s / (Tf s + 1) on y / d has the RMS (Kd / (Tf + Ts)) (noise / d) sqrt(2 / (1 + a)),
// a = Tf / (Tf + Ts), exactly; never below Ts (the fastest filter the sampling resolves).
double NoiseLimitedDerivativeFilter(double kd_s, double d_m_per_V, double noise_rms_m,
                                    double sample_time_s, double budget_rms_V);

// The chatter of a step's command: its peak to peak from the later of the arrival and half
// the horizon to the end (the transient of the arrival left out).
double LateChatter_V(const Trace& trace, double target_m, double t_end_s);

// A fresh controller for these gains; called once per run, possibly from several threads.
using SampledLawFactory = std::function<SampledController(const PidGains& gains)>;

struct SampledAnalysis {
  double cost = 0.0, raw_cost = 0.0;
  bool diverged = false;
  double overshoot_pct = std::numeric_limits<double>::quiet_NaN();  // max over step scenarios
  Ringing ringing;               // the worst (largest du_rms) over the step scenarios
  double chatter_V = 0.0;        // the largest p-p of the command late after arrival
  std::vector<Indices> indices;  // per scenario, in the error unit
  double u_min_seen_V = 0.0, u_max_seen_V = 0.0;  // of the held voltage
  OperatingPoint final_state;                     // of the first scenario
  bool has_margins = false;  // with margin constraints: the deployed loop's margins
  LoopMargins margins;
};

class SampledPidProblem : public Problem {
 public:
  SampledPidProblem(const StageParams& plant, double model_d_m_per_V, SampledLawFactory factory,
                    SampledObjectiveOptions options, Bounds bounds = DefaultGainBounds());
  std::string name() const override { return "pid-sampled"; }
  const Bounds& bounds() const override { return bounds_; }
  std::vector<std::string> parameter_names() const override { return {"Kp", "Ki", "Kd"}; }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const override;
  SampledAnalysis Analyse(const PidGains& gains) const;
  // One scenario's run as Analyse runs it (its sensor noise included), with its trace.
  SampledDataResult Run(const PidGains& gains, size_t scenario) const;
  // The deployed loop at the operating point (both branches; the worse, both in *branches).
  // memory_s: how long the law's impulse response is followed (sampled_margins.hpp).
  LoopMargins SampledMargins(const PidGains& gains, const OperatingPoint& point,
                             std::vector<SampledLoopResponse>* branches = nullptr,
                             double memory_s = 0.02) const;
  const SampledObjectiveOptions& options() const { return options_; }

 private:
  // Run with its samples to monitor (no trace kept) or, without one, with its trace.
  SampledDataResult Run(const PidGains& gains, size_t scenario, SampledMonitor* monitor) const;

  StageParams plant_;
  double model_d_m_per_V_;
  SampledLawFactory factory_;
  SampledObjectiveOptions options_;
  Bounds bounds_;
  std::vector<SignalPtr> references_;
  std::vector<bool> is_step_;
};

}  // namespace pzt::tune
