#pragma once
// The PID gains (Kp, Ki, Kd) of the stage loop as a Problem.
//
// Cost: the chosen index (IAE, ISE, ITAE, ITSE, ITSE+AE; docs/model.md#indices-and-step-metrics) of
// the error in V, m or um, summed over the scenarios with their weights. The default scenario is
// the thesis' hybrid 80 V step over [0, 1] s without voltage limit, so costs compare with `pzt
// reproduce`. The loop's own options (mode, u-limits with anti-windup, slew rate, ...) come from
// the base LoopSpec.
//
// Constraints and penalties (all finite, never NaN):
//  - voltage limits are not a constraint on the gains but saturation inside the loop;
//  - maximum overshoot (step scenarios, peak of x over the accepted steps against d u_final):
//    g = overshoot_pct - max_overshoot_pct <= 0; in the penalised form the cost is multiplied
//    by 1 + overshoot_penalty_per_pct * excess_pct (continuous at the limit, unit-free);
//  - stability margins of the loop linearised at the final state of every scenario, both
//    hysteresis branches (loop_margins.hpp): g = min_phase_margin_deg - PM <= 0 and
//    g = Ms - max_sensitivity <= 0; in the penalised form the cost is multiplied by
//    1 + margin_penalty_per_pct * (violation in % of the limit) for each;
//  - closed-loop stability: gains whose linear loop m s^3 + (b + k Kd) s^2 + k (1 + Kp) s + k Ki
//    fails Routh-Hurwitz cost kUnstableCost without simulating;
//  - a run that diverges (|x| > 1 m) or stops early costs kDivergedCost (2 - t_reached / t_end),
//    so that lasting longer is better.
// Gradients by forward-mode autodiff: the kernel runs with ceres::Jet<double, 3>.

#include <limits>
#include <string>
#include <vector>

#include "pzt/core/simulation.hpp"
#include "pzt/core/step_metrics.hpp"
#include "pzt/tune/loop_margins.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::tune {

constexpr double kUnstableCost = 1e10;
constexpr double kDivergedCost = 1e9;

struct Scenario {
  std::string spec = "step:amplitude=80";  // ParseSignalSpec form
  double t_end_s = 1.0;                    // horizon [s]
  double weight = 1.0;                     // > 0
  nlohmann::json ToJson() const;
};

// Kp in [0, 300] V/V, Ki in [0, 300] 1/s, Kd in [0, 0.1] s: all of the thesis' table 5.3
// (Kp up to 113, Ki up to 82, Kd 0.015-0.03) with room to spare on every side.
Bounds DefaultGainBounds();
// "0:300,0:300,0:0.1" -> bounds; errors name the option.
Bounds ParseGainBounds(const std::string& text);

struct PidObjectiveOptions {
  IndexKind index = IndexKind::kIAE;
  CompositeWeights weights;                 // of ITSE+AE
  ErrorUnit error_unit = ErrorUnit::kVolt;  // the thesis' gains act on e in volts
  std::vector<Scenario> scenarios = {Scenario{}};
  double max_overshoot_pct = std::numeric_limits<double>::infinity();  // [%], >= 0
  double overshoot_penalty_per_pct = 1.0;  // relative cost increase per % of excess, > 0
  // Phase margin at least this [deg], in (0, 180); -infinity = no constraint.
  double min_phase_margin_deg = -std::numeric_limits<double>::infinity();
  // Peak sensitivity Ms at most this, > 1; infinity = no constraint.
  double max_sensitivity = std::numeric_limits<double>::infinity();
  double margin_penalty_per_pct = 1.0;  // relative cost increase per % of violation, > 0
  bool HasMarginConstraints() const;
  IntegratorOptions integrator;
  void Validate() const;
};

// What one gain set does, for reports: the cost and why.
struct PidAnalysis {
  double cost = 0.0;      // penalised, as the tuners saw it
  double raw_cost = 0.0;  // the weighted index without penalties
  bool stable = true;     // linear loop passes Routh-Hurwitz
  bool diverged = false;  // some scenario stopped early
  double overshoot_pct = std::numeric_limits<double>::quiet_NaN();  // max over step scenarios
  double saturated_fraction = 0.0;  // of the time with the applied voltage at a limit
  double u_min_seen_V = 0.0, u_max_seen_V = 0.0;
  std::vector<Indices> indices;     // per scenario, in the error unit
  std::vector<std::string> active;  // "Kp at upper bound 300", "u-limit", "max overshoot"
  // Of the loop linearised at the final state, the worst over the scenarios and the two
  // hysteresis branches; margin_branches: both branches at the first scenario's final state.
  bool has_margins = false;
  LoopMargins margins;
  std::vector<LoopMargins> margin_branches;
};

class PidProblem : public Problem {
 public:
  // base: plant, model and controller options (the gains and reference are ignored).
  PidProblem(const LoopSpec<double>& base, PidObjectiveOptions options,
             Bounds bounds = DefaultGainBounds());
  std::string name() const override { return "pid"; }
  const Bounds& bounds() const override { return bounds_; }
  std::vector<std::string> parameter_names() const override { return {"Kp", "Ki", "Kd"}; }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const override;
  bool provides_gradient() const override { return true; }
  // The index is a weighted sum of integrals of non-negative integrands and every penalty
  // multiplies it by >= 1, so the running cost is a lower bound of the final one.
  bool can_abandon() const override { return true; }
  int constraint_count() const override { return static_cast<int>(constraints_.size()); }
  std::vector<std::string> constraint_names() const override;
  double Penalised(double f, const double* g, const std::vector<double>& x) const override;

  PidAnalysis Analyse(const PidGains& gains) const;
  // The prepared loop of scenario i with these gains (for traces and step metrics).
  LoopSpec<double> Spec(size_t scenario, const PidGains& gains) const;
  // stepinfo of x against d u_final on a sample_interval_s grid for the first step scenario;
  // false when there is none or the run did not finish.
  bool StepMetrics(const PidGains& gains, StepInfo* info, double sample_interval_s = 1e-5) const;
  const PidObjectiveOptions& options() const { return options_; }
  const std::vector<SignalPtr>& references() const { return references_; }

  // Routh-Hurwitz of the linear loop (hysteresis left out) with these gains.
  bool LinearlyStable(double kp, double ki, double kd) const;

 private:
  enum class Constraint { kOvershoot, kPhaseMargin, kSensitivity };
  template <typename T>
  T Cost(const PidGainsT<T>& gains, const IntegratorOptions& integrator, T* overshoot_pct,
         PidAnalysis* analysis, std::vector<OperatingPoint>* final_states,
         std::vector<Eigen::Matrix<double, 2, 3>>* final_state_gradients = nullptr,
         double abandon_above = std::numeric_limits<double>::infinity(),
         bool* abandoned = nullptr) const;
  // The constraint values g (constraints_ order) of gains whose overshoot and final states
  // are given.
  std::vector<double> ConstraintValues(const PidGains& gains, double overshoot_pct,
                                       const std::vector<OperatingPoint>& final_states) const;
  // Phase margin and Ms, the worst over the final states, capped to finite values.
  void WorstMargins(const PidGains& gains, const std::vector<OperatingPoint>& final_states,
                    double* phase_margin_deg, double* sensitivity_peak) const;

  LoopSpec<double> base_;
  PidObjectiveOptions options_;
  Bounds bounds_;
  std::vector<SignalPtr> references_;
  std::vector<bool> is_step_;
  Eigen::Vector3d observer_gain_;
  bool has_overshoot_constraint_ = false;
  std::vector<Constraint> constraints_;
};

}  // namespace pzt::tune
