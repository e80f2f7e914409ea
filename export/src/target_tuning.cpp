// The sampled-data loop a target runs, as the tuners minimise it (target_tuning.hpp).

#include "pzt/export/target_tuning.hpp"

#include <cmath>

#include "pzt/core/errors.hpp"
#include "pzt/export/export_job.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"

namespace pzt {

std::unique_ptr<tune::SampledPidProblem> BuildTargetProblem(
    const TargetTuningOptions& a, const LoopSpec<double>& base,
    const tune::PidObjectiveOptions& objective, const tune::Bounds& bounds) {
  CheckTargetName(a.target);
  GainsFile start;
  start.gains = base.gains;
  start.controller = base.controller;
  start.has_plant = start.has_observer_model = true;
  start.plant = base.plant;
  start.observer_model = base.model;
  ExportSettings s;
  s.sample_time_s = a.ts_s;
  if (a.tf_s < 0) ThrowViolation("--tf", a.tf_s, ">= 0");
  s.derivative_filter_s = a.tf_s;
  s.ros_distro = ParseRosDistro(a.ros_distro);
  s.linuxcnc_error_previous_target = a.error_previous_target;
  s.reference = ParseSignalSpec(objective.scenarios.front().spec);
  s.t_end_s = objective.scenarios.front().t_end_s;
  const ExportSpec prototype = PlanExport(start, "", s).spec;
  const std::string target = a.target;
  const bool delay = a.computation_delay;
  const TargetTuningOptions args = a;
  const double d = base.model.d_m_per_V;
  tune::SampledLawFactory factory = [prototype, target, delay, args, d](const PidGains& g) {
    ExportSpec spec = prototype;
    DiscretizationOptions discretization = prototype.design.discretization;
    const double tf = TargetDerivativeFilter(args, g, d);
    if (tf > 0) discretization.derivative_filter_s = tf;
    spec.design = DesignDiscreteController(prototype.design.controller, g, prototype.design.model,
                                           discretization);
    return DeployedLaw(target, spec, delay);
  };
  tune::SampledObjectiveOptions o;
  o.objective = objective;
  o.sample_time_s = a.ts_s;
  o.max_du_rms_V_per_s = a.max_du_rms_V_per_s;
  o.max_peak_to_peak_V = a.max_peak_to_peak_V;
  o.max_crossover_rad_per_s = a.max_crossover_rad_per_s;
  o.ringing_penalty = a.ringing_penalty;
  o.sensor = {a.sensor_noise_m, a.sensor_quantum_m, a.sensor_seed};
  o.initial_state = ParseSampledStart(a.initial_state);
  return std::make_unique<tune::SampledPidProblem>(base.plant, base.model.d_m_per_V,
                                                   std::move(factory), o, bounds);
}

double TargetDerivativeFilter(const TargetTuningOptions& a, const PidGains& g, double d_m_per_V) {
  if (a.tf_s > 0) return a.tf_s;
  if (a.derivative_noise_V < 0) ThrowViolation("--derivative-noise", a.derivative_noise_V, ">= 0");
  if (a.derivative_noise_V > 0 && a.sensor_noise_m > 0 && a.target == "pzt")
    return tune::NoiseLimitedDerivativeFilter(g.kd, d_m_per_V, a.sensor_noise_m, a.ts_s,
                                              a.derivative_noise_V);
  return 0.0;
}

nlohmann::json TargetToJson(const TargetTuningOptions& a) {
  if (!a.active()) return nullptr;
  nlohmann::json j = {
      {"format", a.target}, {"sample_time_s", a.ts_s}, {"computation_delay", a.computation_delay}};
  if (a.target == "ros2") j["ros_distro"] = a.ros_distro;
  if (a.target == "linuxcnc") j["error_previous_target"] = a.error_previous_target;
  if (a.tf_s > 0) j["derivative_filter_s"] = a.tf_s;
  j["initial_state"] = a.initial_state;
  if (std::isfinite(a.max_du_rms_V_per_s)) j["max_du_rms_V_per_s"] = a.max_du_rms_V_per_s;
  if (std::isfinite(a.max_peak_to_peak_V)) j["max_peak_to_peak_V"] = a.max_peak_to_peak_V;
  if (std::isfinite(a.max_crossover_rad_per_s))
    j["max_crossover_rad_per_s"] = a.max_crossover_rad_per_s;
  if (a.tf_s == 0 && a.derivative_noise_V > 0) j["derivative_noise_V"] = a.derivative_noise_V;
  if (a.sensor_noise_m > 0 || a.sensor_quantum_m > 0)
    j["sensor"] = {{"noise_rms_m", a.sensor_noise_m},
                   {"quantum_m", a.sensor_quantum_m},
                   {"seed", a.sensor_seed}};
  return j;
}

nlohmann::json TargetAnalysisJson(const tune::SampledPidProblem& problem, const PidGains& gains,
                                  double derivative_filter_s) {
  const tune::SampledAnalysis a = problem.Analyse(gains);
  nlohmann::json j;
  j["cost"] = a.cost;
  j["raw_cost"] = a.raw_cost;
  j["diverged"] = a.diverged;
  if (!a.indices.empty())
    j["indices"] = IndicesToJson(a.indices.front(), problem.options().objective.weights);
  j["overshoot_pct"] =
      std::isnan(a.overshoot_pct) ? nlohmann::json() : nlohmann::json(a.overshoot_pct);
  j["applied_voltage_range_V"] = {a.u_min_seen_V, a.u_max_seen_V};
  j["ringing_after_arrival"] = RingingToJson(a.ringing);
  // The Tf the law ran with (0: the export default).
  j["derivative_filter_s"] = derivative_filter_s;
  if (a.has_margins) {
    const tune::LoopMargins& m = a.margins;
    j["margins"] = {
        {"phase_margin_deg",
         std::isfinite(m.phase_margin_deg) ? nlohmann::json(m.phase_margin_deg) : nlohmann::json()},
        {"gain_margin_dB",
         std::isfinite(m.gain_margin) ? nlohmann::json(m.gain_margin_dB()) : nlohmann::json()},
        {"sensitivity_peak_Ms",
         std::isfinite(m.sensitivity_peak) ? nlohmann::json(m.sensitivity_peak) : nlohmann::json()},
        {"gain_crossover_rad_per_s", std::isfinite(m.gain_crossover_rad_per_s)
                                         ? nlohmann::json(m.gain_crossover_rad_per_s)
                                         : nlohmann::json()},
        {"closed_loop_stable", m.closed_loop_stable},
        {"note", "the deployed law at Ts with its hold, linearised at the final state, as tuned"}};
  }
  return j;
}

}  // namespace pzt
