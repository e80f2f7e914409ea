#include "pzt/tune/sampled_pid_problem.hpp"

#include <algorithm>
#include <cmath>

#include <memory>
#include <random>

#include "pzt/core/errors.hpp"
#include "pzt/tune/robust_problem.hpp"

namespace pzt::tune {

void SensorOptions::Validate() const {
  if (!(noise_rms_m >= 0 && std::isfinite(noise_rms_m)))
    ThrowViolation("SensorOptions::noise_rms_m", noise_rms_m, "finite and >= 0");
  if (!(quantum_m >= 0 && std::isfinite(quantum_m)))
    ThrowViolation("SensorOptions::quantum_m", quantum_m, "finite and >= 0");
}

SampledController WithSensor(SampledController law, const SensorOptions& sensor,
                             std::uint64_t seed) {
  if (!sensor.active()) return law;
  auto rng = std::make_shared<std::mt19937_64>(seed);
  return [law = std::move(law), sensor, rng](double t_s, double u_ref_V, double x_m) {
    double y = x_m + (sensor.noise_rms_m > 0 ? sensor.noise_rms_m * StandardNormal(*rng) : 0.0);
    if (sensor.quantum_m > 0) y = sensor.quantum_m * std::round(y / sensor.quantum_m);
    return law(t_s, u_ref_V, y);
  };
}

void SampledObjectiveOptions::Validate() const {
  objective.Validate();
  sensor.Validate();
  if (!(sample_time_s > 0 && std::isfinite(sample_time_s)))
    ThrowViolation("SampledObjectiveOptions::sample_time_s", sample_time_s, "finite and > 0");
  if (!(max_du_rms_V_per_s > 0))
    ThrowViolation("SampledObjectiveOptions::max_du_rms_V_per_s", max_du_rms_V_per_s, "> 0");
  if (!(ringing_penalty > 0 && std::isfinite(ringing_penalty)))
    ThrowViolation("SampledObjectiveOptions::ringing_penalty", ringing_penalty, "finite and > 0");
  for (const auto& s : objective.scenarios)
    if (!(s.t_end_s > sample_time_s))
      ThrowViolation("Scenario::t_end_s", s.t_end_s, "> the sample time");
}

SampledPidProblem::SampledPidProblem(const StageParams& plant, double model_d_m_per_V,
                                     SampledLawFactory factory, SampledObjectiveOptions options,
                                     Bounds bounds)
    : plant_(plant),
      model_d_m_per_V_(model_d_m_per_V),
      factory_(std::move(factory)),
      options_(std::move(options)),
      bounds_(std::move(bounds)) {
  options_.Validate();
  Validate(plant_);
  bounds_.Validate("gain bounds");
  if (bounds_.size() != 3) ThrowViolation("gain bounds size", bounds_.size(), "== 3 (Kp, Ki, Kd)");
  if (!factory_) throw InvalidArgument("SampledPidProblem: no control law factory");
  for (const auto& s : options_.objective.scenarios) {
    references_.push_back(ParseSignalSpec(s.spec));
    is_step_.push_back(references_.back()->ToJson().at("kind") == "step");
  }
}

SampledAnalysis SampledPidProblem::Analyse(const PidGains& gains) const {
  const PidObjectiveOptions& o = options_.objective;
  const double factor = ErrorUnitFactor(o.error_unit, model_d_m_per_V_);
  SampledAnalysis a;
  a.u_min_seen_V = std::numeric_limits<double>::infinity();
  a.u_max_seen_V = -a.u_min_seen_V;
  double total = 0.0;
  bool have_overshoot = false;
  for (size_t i = 0; i < references_.size(); ++i) {
    const Scenario& s = o.scenarios[i];
    SimulationOptions sim;
    sim.t_end_s = s.t_end_s;
    sim.integrator = o.integrator;
    // Each scenario has its own noise sequence, the same for every candidate.
    const SampledController law = WithSensor(factory_(gains), options_.sensor,
                                             options_.sensor.seed + 0x9E3779B97F4A7C15ull * i);
    const SampledDataResult r =
        SimulateSampledData(plant_, model_d_m_per_V_, references_[i], law, options_.sample_time_s,
                            sim, options_.initial_state);
    const double reached = r.trace.t_s.empty() ? 0.0 : r.trace.t_s.back() + options_.sample_time_s;
    if (r.status != IntegrationStatus::kSuccess || !std::isfinite(r.indices.iae)) {
      a.diverged = true;
      a.cost = a.raw_cost = kDivergedCost * (2.0 - std::clamp(reached / s.t_end_s, 0.0, 1.0));
      return a;
    }
    const Indices indices = r.indices.Scaled(factor);
    a.indices.push_back(indices);
    total += s.weight * indices.Get(o.index, o.weights);
    for (double u : r.trace.u_V) {
      a.u_min_seen_V = std::min(a.u_min_seen_V, u);
      a.u_max_seen_V = std::max(a.u_max_seen_V, u);
    }
    if (is_step_[i] && !r.trace.x_m.empty()) {
      const double target_m = model_d_m_per_V_ * references_[i]->Value(s.t_end_s);
      const double peak = *std::max_element(r.trace.x_m.begin(), r.trace.x_m.end());
      const double os = 100.0 * (peak - target_m) / std::abs(target_m);
      if (!have_overshoot || os > a.overshoot_pct) a.overshoot_pct = os;
      have_overshoot = true;
      const Ringing ringing =
          MeasureRinging(r.trace.t_s, r.trace.u_V, ArrivalTime(r.trace.t_s, r.trace.x_m, target_m));
      if (ringing.du_rms_V_per_s > a.ringing.du_rms_V_per_s) a.ringing = ringing;
    }
  }
  a.raw_cost = a.cost = total;
  if (have_overshoot && a.overshoot_pct > o.max_overshoot_pct)
    a.cost *= 1.0 + o.overshoot_penalty_per_pct * (a.overshoot_pct - o.max_overshoot_pct);
  if (a.ringing.du_rms_V_per_s > options_.max_du_rms_V_per_s)
    a.cost *= 1.0 + options_.ringing_penalty *
                        (a.ringing.du_rms_V_per_s / options_.max_du_rms_V_per_s - 1.0);
  return a;
}

double SampledPidProblem::Evaluate(const std::vector<double>& x, const EvaluationRequest&) const {
  return Analyse({x[0], x[1], x[2]}).cost;
}

}  // namespace pzt::tune
