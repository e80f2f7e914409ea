#pragma once
// The hybrid controller in discrete time, as a controller running at sample time Ts executes
// it: a discretised PID (MATLAB's IFormula / DFormula choices), the hysteresis observer
// discretised exactly for a zero-order-hold input, and the feedforward.

#include <limits>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "pzt/core/controller.hpp"
#include "pzt/core/hysteresis.hpp"
#include "pzt/core/hysteresis_update.hpp"
#include "pzt/core/named_values.hpp"
#include "pzt/core/play_operator.hpp"
#include "pzt/core/stage.hpp"

namespace pzt {

// Named as MATLAB's pid object names them (IFormula, DFormula).
enum class DiscreteMethod { kForwardEuler, kBackwardEuler, kTrapezoidal };
inline constexpr NamedValue<DiscreteMethod> kDiscreteMethodNames[] = {
    {DiscreteMethod::kForwardEuler, "ForwardEuler"},
    {DiscreteMethod::kBackwardEuler, "BackwardEuler"},
    {DiscreteMethod::kTrapezoidal, "Trapezoidal"}};
// The names the CLI offers (--integral-method, --derivative-method).
inline constexpr NamedValue<DiscreteMethod> kDiscreteMethodOptionNames[] = {
    {DiscreteMethod::kForwardEuler, "forward-euler"},
    {DiscreteMethod::kBackwardEuler, "backward-euler"},
    {DiscreteMethod::kTrapezoidal, "tustin"}};
std::string DiscreteMethodName(DiscreteMethod method);  // kDiscreteMethodNames
// Accepts either table's names in any case, with or without '-' and '_' (so also
// "trapezoidal", "forward_euler").
DiscreteMethod ParseDiscreteMethod(const std::string& name);

struct DiscretizationOptions {
  double sample_time_s = 1e-4;  // Ts [s]
  DiscreteMethod integral_method = DiscreteMethod::kTrapezoidal;
  // Backward Euler keeps the filtered derivative free of ringing for any Tf (pole in [0, 1)).
  DiscreteMethod derivative_method = DiscreteMethod::kBackwardEuler;
  // Derivative filter Tf [s] of Kd s / (Tf s + 1). NaN picks the default Tf = Ts: the fastest
  // filter the sampling resolves. The stage loop leans on its derivative (Kd / d ~ 3e4 V per
  // m/s), so the filter should be as fast as possible; the usual Td / 10 costs the thesis
  // gains 80 % of their IAE. The high-frequency gain is then Kd / Ts: mind the sensor noise.
  double derivative_filter_s = std::numeric_limits<double>::quiet_NaN();
  void Validate() const;
};

// B of the observer's linear part, [x, x', h] driven by the voltage: [0, dx''/du, 0] from the
// stage's one equation of motion (StageMotion); A is StageStateMatrix (observer.hpp).
Eigen::Vector3d StageInputVector(const StageParams& model);

// Tf of these options (resolves the NaN default).
double DerivativeFilterTime(const DiscretizationOptions& options);

// u_k = kp e_k + I_k + D_k with
//   I_k = I_{k-1} + i_c0 e_k + i_c1 e_{k-1}     (I_0 = 0)
//   D_k = d_a1 D_{k-1} + d_b0 s_k + d_b1 s_{k-1}  (s = e, or -y/d on the measurement)
struct DiscretePid {
  double kp = 0, i_c0 = 0, i_c1 = 0, d_a1 = 0, d_b0 = 0, d_b1 = 0;
};
DiscretePid DiscretizePid(const PidGains& gains, const DiscretizationOptions& options);

// Observer state z = [xhat, vhat, hhat]. With the inputs held over a sample period,
//   z_{k+1} = Phi z_k + gamma_u u_k + gamma_y y_k,
// exact for the linear part; the hysteresis hhat jumps by the exact update when its input
// steps at a sample instant.
struct DiscreteObserver {
  Eigen::Matrix3d phi = Eigen::Matrix3d::Zero();
  Eigen::Vector3d gamma_u = Eigen::Vector3d::Zero(), gamma_y = Eigen::Vector3d::Zero();
  HysteresisCoefficients<double> hysteresis{0, 0, 0, 1.0};
};
DiscreteObserver DiscretizeObserver(const StageParams& model, const Eigen::Vector3d& L,
                                    double sample_time_s);

struct DiscreteControllerDesign {
  ControllerOptions controller;  // mode, limits, observer drive, derivative input
  PidGains gains;
  StageParams model;  // what the observer and feedforward assume
  DiscretizationOptions discretization;
  DiscretePid pid;
  DiscreteObserver observer;
  Eigen::Vector3d observer_gain = Eigen::Vector3d::Zero();
  double derivative_filter_s = 0;
  // Back-calculation: Tt [s] (TrackingTime) and the share of the saturation excess u - u_cmd
  // fed back into the integral per sample, 1 - exp(-Ts / Tt): the continuous tracking
  // dI/dt = (u - u_cmd) / Tt over one sample with the excess held (Ts / Tt for Ts << Tt, and
  // never more than the whole excess). 0 without back-calculation.
  double tracking_time_s = 0, back_calculation_gain = 0;
  // A Prandtl-Ishlinskii model with feedforward: its inverse operator, run on d u_ref in place
  // of the observer (hhat = d (P^-1[d u_ref] - u_ref)); null for Bouc-Wen.
  std::shared_ptr<const PlayOperator> inverse;
};
// Validates everything and computes the discrete coefficients.
DiscreteControllerDesign DesignDiscreteController(const ControllerOptions& controller,
                                                  const PidGains& gains, const StageParams& model,
                                                  const DiscretizationOptions& options);

// Runs the design one sample at a time:
//   e_k = u_ref_k - y_k / d;  I_k = I_k-1 + i_c0 e_k + i_c1 e_k-1;  D_k as above
//   u_cmd = [u_ref_k] + [hhat_k / d] + kp e_k + I_k + D_k;  u_k = clamp(u_cmd, u_min, u_max)
//   clamping: I_k = I_k-1 when u_cmd is beyond a limit and e_k pushes further into it;
//   back-calculation: I_k += back_calculation_gain (u_k - u_cmd) after the output.
class DiscreteController {
 public:
  explicit DiscreteController(const DiscreteControllerDesign& design)
      : d_(design), advance_observer_hysteresis_(design.observer.hysteresis) {}
  // Reference u_ref [V] and measured displacement [m] at a sample instant; returns the
  // voltage to hold until the next one.
  double Step(double u_ref_V, double y_m);
  double hhat_m() const { return z_[2]; }

 private:
  DiscreteControllerDesign d_;
  HysteresisUpdate advance_observer_hysteresis_;  // d_.observer.hysteresis
  bool started_ = false;
  double integral_ = 0, derivative_ = 0, e_prev_ = 0, s_prev_ = 0, u_obs_prev_ = 0;
  Eigen::Vector3d z_ = Eigen::Vector3d::Zero();
  PlayPath<double> inverse_path_;  // the inverse's plays (DiscreteControllerDesign::inverse)
};

}  // namespace pzt
