#include "pzt/export/discrete.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

#include "pzt/core/errors.hpp"
#include "pzt/core/observer.hpp"
#include "pzt/core/stage_hysteresis.hpp"

namespace pzt {

std::string DiscreteMethodName(DiscreteMethod m) { return NameOf(kDiscreteMethodNames, m); }

DiscreteMethod ParseDiscreteMethod(const std::string& name) {
  const auto normalised = [](const std::string& text) {
    std::string n;
    for (char c : text)
      if (c != '-' && c != '_') n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return n;
  };
  for (const auto* table : {&kDiscreteMethodOptionNames, &kDiscreteMethodNames})
    for (const NamedValue<DiscreteMethod>& entry : *table)
      if (normalised(name) == normalised(entry.name)) return entry.value;
  throw InvalidArgument("unknown discretisation '" + name +
                        "'; valid: " + JoinNames(kDiscreteMethodOptionNames) + " (" +
                        JoinNames(kDiscreteMethodNames) + ")");
}

void DiscretizationOptions::Validate() const {
  if (!(std::isfinite(sample_time_s) && sample_time_s > 0))
    ThrowViolation("DiscretizationOptions::sample_time_s", sample_time_s, "finite and > 0");
  if (!std::isnan(derivative_filter_s) &&
      !(std::isfinite(derivative_filter_s) && derivative_filter_s > 0))
    ThrowViolation("DiscretizationOptions::derivative_filter_s", derivative_filter_s,
                   "finite and > 0 (a discrete derivative needs a filter)");
  if (derivative_method == DiscreteMethod::kForwardEuler && !std::isnan(derivative_filter_s) &&
      derivative_filter_s < sample_time_s / 2)
    ThrowViolation("DiscretizationOptions::derivative_filter_s", derivative_filter_s,
                   "Tf >= Ts / 2 with a forward-Euler derivative (otherwise it is unstable)");
}

double DerivativeFilterTime(const DiscretizationOptions& o) {
  return std::isnan(o.derivative_filter_s) ? o.sample_time_s : o.derivative_filter_s;
}

DiscretePid DiscretizePid(const PidGains& g, const DiscretizationOptions& o) {
  o.Validate();
  const double ts = o.sample_time_s, tf = DerivativeFilterTime(o);
  DiscretePid p;
  p.kp = g.kp;
  switch (o.integral_method) {
    case DiscreteMethod::kForwardEuler:
      p.i_c1 = g.ki * ts;
      break;
    case DiscreteMethod::kBackwardEuler:
      p.i_c0 = g.ki * ts;
      break;
    case DiscreteMethod::kTrapezoidal:
      p.i_c0 = p.i_c1 = 0.5 * g.ki * ts;
      break;
  }
  // Kd / (Tf + DF(z)) with DF = Ts/(z-1), Ts z/(z-1) or Ts/2 (z+1)/(z-1).
  double denominator = tf, a1_numerator = tf;
  switch (o.derivative_method) {
    case DiscreteMethod::kForwardEuler:
      denominator = tf;
      a1_numerator = tf - ts;
      break;
    case DiscreteMethod::kBackwardEuler:
      denominator = tf + ts;
      a1_numerator = tf;
      break;
    case DiscreteMethod::kTrapezoidal:
      denominator = tf + ts / 2;
      a1_numerator = tf - ts / 2;
      break;
  }
  p.d_a1 = a1_numerator / denominator;
  p.d_b0 = g.kd / denominator;
  p.d_b1 = -g.kd / denominator;
  return p;
}

Eigen::Vector3d StageInputVector(const StageParams& model) {
  return {0.0, StageMotion<double>(model).Acceleration(0.0, 0.0, 1.0, 0.0), 0.0};
}

DiscreteObserver DiscretizeObserver(const StageParams& model, const Eigen::Vector3d& L, double ts) {
  // exp([[M, G], [0, 0]] Ts) = [[Phi, Gamma], [0, I]] with M = A - L C, G = [B_u, L].
  Eigen::Matrix<double, 5, 5> aug = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix3d m = StageStateMatrix(model);
  m.col(0) -= L;
  aug.topLeftCorner<3, 3>() = m;
  aug.block<3, 1>(0, 3) = StageInputVector(model);
  aug.block<3, 1>(0, 4) = L;
  const Eigen::Matrix<double, 5, 5> e = (aug * ts).exp();
  DiscreteObserver o;
  o.phi = e.topLeftCorner<3, 3>();
  o.gamma_u = e.block<3, 1>(0, 3);
  o.gamma_y = e.block<3, 1>(0, 4);
  o.hysteresis = HysteresisCoefficients<double>::FromStage(model);
  return o;
}

DiscreteControllerDesign DesignDiscreteController(const ControllerOptions& controller,
                                                  const PidGains& gains, const StageParams& model,
                                                  const DiscretizationOptions& options) {
  controller.Validate();
  Validate(gains);
  Validate(model);
  options.Validate();
  if (controller.SlewLimited())
    throw InvalidArgument(
        "a slew-rate limit belongs to the amplifier, not the exported controller");
  DiscreteControllerDesign d;
  d.controller = controller;
  d.gains = gains;
  d.model = model;
  d.discretization = options;
  d.derivative_filter_s = DerivativeFilterTime(options);
  d.pid = DiscretizePid(gains, options);
  d.observer_gain = DesignObserver(model, controller.observer_poles_rad_per_s).L;
  d.observer = DiscretizeObserver(model, d.observer_gain, options.sample_time_s);
  if (model.play) {
    CheckPlayModel(model, controller, &d.observer_gain);
    d.observer = DiscretizeObserver(model, d.observer_gain, options.sample_time_s);
    if (controller.UsesFeedforward())
      d.inverse = std::make_shared<const PlayOperator>(model.play->Inverse());
  }
  if (controller.anti_windup == AntiWindup::kBackCalculation) {
    d.tracking_time_s = TrackingTime(controller, gains.ki, gains.kd);
    d.back_calculation_gain = -std::expm1(-options.sample_time_s / d.tracking_time_s);
  }
  return d;
}

double DiscreteController::Step(double u_ref_V, double y_m) {
  const ControllerOptions& c = d_.controller;
  const double inv_d = 1.0 / d_.model.d_m_per_V;
  const double e = u_ref_V - y_m * inv_d;
  const double s = c.derivative_on == DerivativeOn::kError ? e : -y_m * inv_d;
  const bool reference_drive = c.observer_drive == ObserverDrive::kReference;
  if (!started_) {
    // As the continuous loop starts: states zero, signals at their first value, no kicks.
    e_prev_ = e;
    s_prev_ = s;
    u_obs_prev_ = u_ref_V;
  }
  // The observer's hysteresis steps with its input; driven by the reference that input is
  // known now, driven by the applied voltage it is the previous output (causal).
  if (d_.inverse) {  // PI: the inverse operator from rest, on d u_ref
    const double v = d_.model.d_m_per_V * u_ref_V;
    if (!started_)
      inverse_path_ = PlayPath<double>(*d_.inverse, v);
    else
      inverse_path_.MoveTo(v);
    z_[2] = d_.model.d_m_per_V * (inverse_path_.anchor_output() - u_ref_V);
  } else if (reference_drive) {
    z_[2] = advance_observer_hysteresis_(z_[2], u_ref_V - u_obs_prev_);
    u_obs_prev_ = u_ref_V;
  }
  double pid = 0.0;
  const double integral_before = integral_;
  if (c.UsesPid()) {
    if (started_) {
      integral_ += d_.pid.i_c0 * e + d_.pid.i_c1 * e_prev_;
      derivative_ = d_.pid.d_a1 * derivative_ + d_.pid.d_b0 * s + d_.pid.d_b1 * s_prev_;
    }
    pid = d_.pid.kp * e + integral_ + derivative_;
  }
  double u_cmd = c.mode == LoopMode::kPid ? pid : u_ref_V + pid;
  if (c.UsesFeedforward()) u_cmd += z_[2] * inv_d;
  const double u = std::clamp(u_cmd, c.u_min_V, c.u_max_V);
  if (u != u_cmd && c.UsesPid()) {
    if (c.anti_windup == AntiWindup::kClamping) {
      // Conditional integration: keep the integrator where it was while the output saturates
      // in the direction of the error.
      if ((u_cmd > c.u_max_V && e > 0) || (u_cmd < c.u_min_V && e < 0)) integral_ = integral_before;
    } else if (c.anti_windup == AntiWindup::kBackCalculation) {
      integral_ += d_.back_calculation_gain * (u - u_cmd);
    }
  }
  const double u_obs = reference_drive ? u_ref_V : u;
  if (!reference_drive) {
    if (!started_) u_obs_prev_ = u;
    z_[2] = advance_observer_hysteresis_(z_[2], u - u_obs_prev_);
    u_obs_prev_ = u;
  }
  if (!d_.inverse)
    z_ = d_.observer.phi * z_ + d_.observer.gamma_u * u_obs + d_.observer.gamma_y * y_m;
  e_prev_ = e;
  s_prev_ = s;
  started_ = true;
  return u;
}

}  // namespace pzt
