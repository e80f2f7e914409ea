#include "pzt/export/export_job.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"

namespace pzt {

using nlohmann::json;

void ExportSettings::Validate() const {
  DiscretizationOptions o;
  o.sample_time_s = sample_time_s;
  o.Validate();
  if (!(derivative_filter_s >= 0 && std::isfinite(derivative_filter_s)))
    ThrowViolation("ExportSettings::derivative_filter_s", derivative_filter_s, "finite and >= 0");
  if (!(t_end_s > 0 && std::isfinite(t_end_s)))
    ThrowViolation("ExportSettings::t_end_s", t_end_s, "finite and > 0");
}

namespace {

// The gains file's first tuning scenario, if it names one.
SignalPtr TuningReference(const GainsFile& g) {
  const json& t = g.tuning;
  if (t.contains("scenario") && t["scenario"].is_object() && t["scenario"].contains("scenarios") &&
      t["scenario"]["scenarios"].is_array() && !t["scenario"]["scenarios"].empty() &&
      t["scenario"]["scenarios"][0].contains("spec") &&
      t["scenario"]["scenarios"][0]["spec"].is_string())
    return ParseSignalSpec(t["scenario"]["scenarios"][0]["spec"].get<std::string>());
  return nullptr;
}

std::pair<double, double> Range(const SignalPtr& r, double t_end_s) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const int n = 20000;
  for (int k = 0; k <= n; ++k) {
    const double v = r->Value(t_end_s * k / n, Side::kRight);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

}  // namespace

ExportPlan PlanExport(const GainsFile& gains, const std::string& path, const ExportSettings& s) {
  s.Validate();
  ExportPlan plan;
  ControllerOptions c = gains.controller;
  if (!gains.missing.empty())
    plan.warnings.push_back(path +
                            " (gains file version 1) does not say the controller it was tuned "
                            "with; limits, anti-windup and observer are the defaults unless given");
  if (s.mode) c.mode = *s.mode;
  if (s.observer_drive) c.observer_drive = *s.observer_drive;
  if (s.anti_windup) c.anti_windup = *s.anti_windup;
  if (s.u_limit_V) {
    if (gains.missing.empty() &&
        (s.u_limit_V->first != c.u_min_V || s.u_limit_V->second != c.u_max_V)) {
      std::ostringstream w;
      w << "the limits " << s.u_limit_V->first << ":" << s.u_limit_V->second
        << " V replace those the gains were tuned with (" << c.u_min_V << ":" << c.u_max_V << " V)";
      plan.warnings.push_back(w.str());
    }
    c.u_min_V = s.u_limit_V->first;
    c.u_max_V = s.u_limit_V->second;
  }
  if (c.SlewLimited()) {
    std::ostringstream w;
    w << "the gains were tuned with an amplifier slew-rate limit of " << c.slew_rate_V_per_s
      << " V/s; it belongs to the amplifier, not to the exported controller, and is left out of "
         "the file and of the verification";
    plan.warnings.push_back(w.str());
    c.slew_rate_V_per_s = std::numeric_limits<double>::infinity();
  }
  plan.plant = s.plant ? *s.plant : (gains.has_plant ? gains.plant : StageParams{});
  const StageParams model = gains.has_observer_model ? gains.observer_model : plan.plant;

  DiscretizationOptions disc;
  disc.sample_time_s = s.sample_time_s;
  disc.integral_method = s.integral_method;
  disc.derivative_method = s.derivative_method;
  if (s.derivative_filter_s > 0) {
    disc.derivative_filter_s = s.derivative_filter_s;
  } else if (c.derivative_filter_s > 0) {
    disc.derivative_filter_s = c.derivative_filter_s;  // the tuned filter carries over
  }
  plan.spec.design = DesignDiscreteController(c, gains.gains, model, disc);
  if (std::isnan(disc.derivative_filter_s) && gains.gains.kd != 0) {
    std::ostringstream w;
    w << "the discrete derivative needs a filter; using the default Tf = "
      << plan.spec.design.derivative_filter_s << " s (one sample); set --tf to choose";
    plan.warnings.push_back(w.str());
  }
  plan.spec.unit = s.unit;
  plan.spec.dof = s.dof;
  plan.spec.ros_distro = s.ros_distro;
  plan.spec.linuxcnc_error_previous_target = s.linuxcnc_error_previous_target;
  plan.spec.source = path;
  plan.spec.tuning = gains.tuning;
  plan.reference = s.reference ? s.reference : TuningReference(gains);
  if (!plan.reference) plan.reference = std::make_shared<StepSignal>(80.0);
  // The ros2 clamps hold over the reference's range, and over rest at 0 V before it.
  auto [lo, hi] = Range(plan.reference, s.t_end_s);
  plan.spec.reference_min_V = std::min(lo, 0.0);
  plan.spec.reference_max_V = std::max(hi, 0.0);
  return plan;
}

json VerificationToJson(const VerifyResult& r, const VerifyOptions& v, double sample_time_s) {
  json j;
  j["target"] = v.target;
  j["sample_time_s"] = sample_time_s;
  j["computation_delay"] = v.computation_delay;
  j["index"] = IndexName(v.index);
  j["continuous"] = IndicesToJson(r.continuous);
  j["discrete"] = IndicesToJson(r.discrete);
  j["initial_state"] = SampledStartName(v.initial_state);
  j["degradation_pct"] = 100 * r.degradation;
  j["sampling_degradation_pct"] = 100 * r.sampling_degradation;
  j["stable"] = r.stable;
  if (r.has_step_info) {
    j["continuous_step_metrics"] = StepInfoToJson(r.continuous_step);
    j["discrete_step_metrics"] = StepInfoToJson(r.discrete_step);
  }
  j["applied_voltage_V"] = {r.applied_min_V, r.applied_max_V};
  j["commanded_voltage_V"] = {r.commanded.min_V, r.commanded.max_V};
  j["samples_commanded_beyond_limits"] = r.commanded.beyond_limits;
  j["ringing_after_arrival"] = {{"continuous", RingingToJson(r.continuous_ringing)},
                                {"discrete", RingingToJson(r.discrete_ringing)}};
  j["not_carried"] = r.not_carried;
  if (r.suggested_sample_time_s > 0) j["suggested_sample_time_s"] = r.suggested_sample_time_s;
  j["warnings"] = r.warnings;
  return j;
}

std::string VerifiedExportProblem(const VerifyResult& r, const VerifyOptions& v,
                                  double max_degradation_pct) {
  if (!r.stable)
    return "the exported loop is unstable under the " + v.target + " law (see the warnings)";
  if (100 * r.degradation > max_degradation_pct)
    return IndexName(v.index) + " degrades by " + std::to_string(100 * r.degradation) +
           " % under the " + v.target + " law, beyond --max-degradation " +
           std::to_string(max_degradation_pct) + " %";
  return "";
}

}  // namespace pzt
