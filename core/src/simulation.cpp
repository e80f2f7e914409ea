#include "pzt/core/simulation.hpp"

#include <cmath>

#include "pzt/core/errors.hpp"
#include "pzt/core/observer.hpp"
#include "pzt/core/stage_hysteresis.hpp"

namespace pzt {

void IntegratorOptions::Validate() const {
  if (!(relative_tolerance > 0 && std::isfinite(relative_tolerance)))
    ThrowViolation("IntegratorOptions::relative_tolerance", relative_tolerance, "> 0");
  if (!(absolute_tolerance > 0 && std::isfinite(absolute_tolerance)))
    ThrowViolation("IntegratorOptions::absolute_tolerance", absolute_tolerance, "> 0");
  if (!(pi_beta >= 0 && pi_beta < 0.2))
    ThrowViolation("IntegratorOptions::pi_beta", pi_beta, "0 <= pi_beta < 0.2");
  if (!(initial_step_s >= 0))
    ThrowViolation("IntegratorOptions::initial_step_s", initial_step_s, ">= 0");
  if (!(max_step_s > 0)) ThrowViolation("IntegratorOptions::max_step_s", max_step_s, "> 0");
  if (!(min_step_s > 0)) ThrowViolation("IntegratorOptions::min_step_s", min_step_s, "> 0");
  if (!(fixed_step_s > 0 && std::isfinite(fixed_step_s)))
    ThrowViolation("IntegratorOptions::fixed_step_s", fixed_step_s, "> 0");
  if (max_steps <= 0) ThrowViolation("IntegratorOptions::max_steps", max_steps, "> 0");
}

std::string IntegratorMethodName(IntegratorMethod method) {
  return NameOf(kIntegratorMethodNames, method);
}
IntegratorMethod ParseIntegratorMethod(const std::string& name) {
  return ParseName(kIntegratorMethodNames, "integrator", name);
}
std::string IntegrationStatusName(IntegrationStatus status) {
  return NameOf(kIntegrationStatusNames, status);
}

void SimulationOptions::Validate() const {
  if (!(t_end_s > 0 && std::isfinite(t_end_s)))
    ThrowViolation("SimulationOptions::t_end_s", t_end_s, "finite and > 0");
  if (!(output.interval_s >= 0 && std::isfinite(output.interval_s)))
    ThrowViolation("SimulationOptions::output.interval_s", output.interval_s, ">= 0");
  if (!(divergence_limit_m > 0))
    ThrowViolation("SimulationOptions::divergence_limit_m", divergence_limit_m, "> 0");
  if (std::isnan(abandonment.above_value) || !(abandonment.scale > 0))
    ThrowViolation("SimulationOptions::abandonment", abandonment.above_value,
                   "a bound that is not NaN, with a scale > 0");
  abandonment.weights.Validate();
  integrator.Validate();
}

LoopSpec<double> PrepareLoopSpec(LoopSpec<double> spec) {
  Validate(spec.plant);
  Validate(spec.model);
  Validate(spec.gains);
  spec.controller.Validate();
  if (!spec.reference) throw InvalidArgument("LoopSpec::reference is not set");
  spec.observer_gain = DesignObserver(spec.model, spec.controller.observer_poles_rad_per_s).L;
  if (spec.model.play) CheckPlayModel(spec.model, spec.controller, &spec.observer_gain);
  return spec;
}

void Trace::Reserve(size_t samples) {
  for (auto* column : {&t_s, &u_ref_V, &u_V, &x_m, &h_m, &hhat_m, &e_V}) column->reserve(samples);
}

void Trace::Append(const LoopSample<double>& s) {
  t_s.push_back(s.t_s);
  u_ref_V.push_back(s.u_ref_V);
  u_V.push_back(s.u_V);
  x_m.push_back(s.x_m);
  h_m.push_back(s.h_m);
  hhat_m.push_back(s.hhat_m);
  e_V.push_back(s.e_V);
}

SimulationResult SimulateTrace(const LoopSpec<double>& spec, const SimulationOptions& options,
                               Trace* trace) {
  options.Validate();
  return SimulateLoop(spec, options, [&](const LoopSample<double>& s) {
    if (trace) trace->Append(s);
  });
}

}  // namespace pzt
