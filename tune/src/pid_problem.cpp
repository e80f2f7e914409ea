#include "pzt/tune/pid_problem.hpp"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/core/parse.hpp"

namespace pzt::tune {

nlohmann::json Scenario::ToJson() const {
  return {{"signal", ParseSignalSpec(spec)->ToJson()},
          {"spec", spec},
          {"t_end_s", t_end_s},
          {"weight", weight}};
}

Bounds DefaultGainBounds() { return {{0.0, 0.0, 0.0}, {300.0, 300.0, 0.1}}; }

Bounds ParseGainBounds(const std::string& text) {
  Bounds b;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t colon = item.find(':');
    const std::string lo = item.substr(0, colon);
    const std::string hi = colon == std::string::npos ? "" : item.substr(colon + 1);
    double l = 0.0, h = 0.0;
    const bool lo_ok = ParseDouble(lo, &l).empty(), hi_ok = ParseDouble(hi, &h).empty();
    if (colon == std::string::npos || !lo_ok || !hi_ok)
      throw InvalidArgument("--bounds '" + text +
                            "': expected KP_LO:KP_HI,KI_LO:KI_HI,KD_LO:KD_HI");
    b.lower.push_back(l);
    b.upper.push_back(h);
  }
  if (b.size() != 3)
    throw InvalidArgument("--bounds '" + text + "': expected three ranges (Kp, Ki, Kd), got " +
                          std::to_string(b.size()));
  b.Validate("--bounds");
  return b;
}

void PidObjectiveOptions::Validate() const {
  weights.Validate();
  if (scenarios.empty()) ThrowViolation("PidObjectiveOptions::scenarios.size()", 0, "> 0");
  for (const auto& s : scenarios) {
    if (!(s.t_end_s > 0 && std::isfinite(s.t_end_s)))
      ThrowViolation("Scenario::t_end_s", s.t_end_s, "finite and > 0");
    if (!(s.weight > 0 && std::isfinite(s.weight)))
      ThrowViolation("Scenario::weight", s.weight, "finite and > 0");
  }
  if (!(max_overshoot_pct >= 0))
    ThrowViolation("PidObjectiveOptions::max_overshoot_pct", max_overshoot_pct, ">= 0");
  if (!(overshoot_penalty_per_pct > 0 && std::isfinite(overshoot_penalty_per_pct)))
    ThrowViolation("PidObjectiveOptions::overshoot_penalty_per_pct", overshoot_penalty_per_pct,
                   "finite and > 0");
  integrator.Validate();
}

PidProblem::PidProblem(const LoopSpec<double>& base, PidObjectiveOptions options, Bounds bounds)
    : base_(base), options_(std::move(options)), bounds_(std::move(bounds)) {
  options_.Validate();
  bounds_.Validate("gain bounds");
  if (bounds_.size() != 3) ThrowViolation("gain bounds size", bounds_.size(), "== 3 (Kp, Ki, Kd)");
  for (const auto& s : options_.scenarios) {
    LoopSpec<double> spec = base_;
    spec.reference = ParseSignalSpec(s.spec);
    spec = PrepareLoopSpec(spec);  // validates plant, model and controller
    observer_gain_ = spec.observer_gain;
    references_.push_back(spec.reference);
    is_step_.push_back(spec.reference->ToJson().at("kind") == "step");
  }
  const bool any_step = std::find(is_step_.begin(), is_step_.end(), true) != is_step_.end();
  has_overshoot_constraint_ = any_step && std::isfinite(options_.max_overshoot_pct);
}

std::vector<std::string> PidProblem::constraint_names() const {
  if (!has_overshoot_constraint_) return {};
  return {"overshoot_pct - max_overshoot_pct"};
}

bool PidProblem::LinearlyStable(double kp, double ki, double kd) const {
  // x / d follows k / (m s^2 + b s + k) of the applied voltage; PID on e in volts.
  const auto& p = base_.plant;
  if (!base_.controller.UsesPid()) return true;
  const double a3 = p.m_kg, a2 = p.b_Ns_per_m + p.k_N_per_m * kd;
  const double a1 = p.k_N_per_m * (1.0 + kp), a0 = p.k_N_per_m * ki;
  if (ki == 0.0) return a2 > 0 && a1 > 0;  // PD: the quadratic m s^2 + a2 s + a1
  return a2 > 0 && a1 > 0 && a0 > 0 && a2 * a1 > a3 * a0;
}

template <typename T>
T PidProblem::Cost(const PidGainsT<T>& gains, const IntegratorOptions& integrator, T* overshoot_pct,
                   PidAnalysis* analysis) const {
  *overshoot_pct = T(0.0);
  if (!LinearlyStable(ScalarValue(gains.kp), ScalarValue(gains.ki), ScalarValue(gains.kd))) {
    if (analysis) analysis->stable = false;
    return T(kUnstableCost);
  }
  const auto& c = base_.controller;
  const double d = base_.model.d_m_per_V;
  const double factor = ErrorUnitFactor(options_.error_unit, d);
  T total(0.0);
  bool have_overshoot = false;
  double saturated_s = 0.0, total_s = 0.0;
  for (size_t i = 0; i < references_.size(); ++i) {
    const Scenario& s = options_.scenarios[i];
    LoopSpec<T> spec;
    spec.plant = base_.plant.template Cast<T>();
    spec.model = base_.model.template Cast<T>();
    spec.gains = gains;
    spec.controller = c;
    spec.reference = references_[i];
    spec.observer_gain = observer_gain_;
    SimulationOptions sim;
    sim.t_end_s = s.t_end_s;
    sim.integrator = integrator;
    const bool track_peak = is_step_[i] && (has_overshoot_constraint_ || analysis);
    sim.output.every_step = track_peak || analysis;
    T peak(-std::numeric_limits<double>::infinity());
    double last_t = 0.0;
    auto on_sample = [&](const LoopSample<T>& sample) {
      if (ScalarValue(sample.x_m) > ScalarValue(peak)) peak = sample.x_m;
      if (!analysis) return;
      const double u = ScalarValue(sample.u_V);
      analysis->u_min_seen_V = std::min(analysis->u_min_seen_V, u);
      analysis->u_max_seen_V = std::max(analysis->u_max_seen_V, u);
      const double tol = 1e-9 * std::max(1.0, std::abs(u));
      if (c.Saturates() && (u >= c.u_max_V - tol || u <= c.u_min_V + tol))
        saturated_s += sample.t_s - last_t;
      last_t = sample.t_s;
    };
    const SimulationResultT<T> result = SimulateLoop(spec, sim, on_sample);
    total_s += s.t_end_s;
    if (!result.ok()) {
      if (analysis) analysis->diverged = true;
      return T(kDivergedCost * (2.0 - std::clamp(result.stats.t_end_s / s.t_end_s, 0.0, 1.0)));
    }
    const IndicesT<T> indices = result.indices.Scaled(factor);
    if (analysis) {
      analysis->indices.push_back({ScalarValue(indices.iae), ScalarValue(indices.ise),
                                   ScalarValue(indices.itae), ScalarValue(indices.itse)});
    }
    total += s.weight * indices.Get(options_.index, options_.weights);
    if (track_peak) {
      const double target_m = d * references_[i]->Value(s.t_end_s);
      const T os = T(100.0) * (peak - T(target_m)) / T(std::abs(target_m));
      if (!have_overshoot || ScalarValue(os) > ScalarValue(*overshoot_pct)) *overshoot_pct = os;
      have_overshoot = true;
    }
  }
  if (analysis) {
    analysis->saturated_fraction = total_s > 0 ? saturated_s / total_s : 0.0;
    if (have_overshoot) analysis->overshoot_pct = ScalarValue(*overshoot_pct);
  }
  return total;
}

double PidProblem::Penalised(double f, const double* g, const std::vector<double>& x) const {
  (void)x;
  if (!has_overshoot_constraint_ || f >= kDivergedCost) return f;
  return f * (1.0 + options_.overshoot_penalty_per_pct * std::max(0.0, g[0]));
}

double PidProblem::Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const {
  using J = ceres::Jet<double, 3>;
  const double limit = options_.max_overshoot_pct;
  if (request.gradient || request.constraint_jacobian) {
    const PidGainsT<J> gains{J(x[0], 0), J(x[1], 1), J(x[2], 2)};
    J os;
    // The integrator controls the error of the Jets' derivative parts as well as the values
    // (integrator.hpp), so the gradient is that of an accurate solution.
    J f = Cost(gains, options_.integrator, &os, nullptr);
    const bool penalty = f.a >= kDivergedCost;
    if (!request.constraints && has_overshoot_constraint_ && !penalty && os.a > limit)
      f = f * (1.0 + options_.overshoot_penalty_per_pct * (os - limit));
    if (request.gradient)
      for (int i = 0; i < 3; ++i) request.gradient[i] = f.v[i];
    if (request.constraints && has_overshoot_constraint_) {
      request.constraints[0] = os.a - limit;
      if (request.constraint_jacobian)
        for (int i = 0; i < 3; ++i) request.constraint_jacobian[i] = penalty ? 0.0 : os.v[i];
    }
    return f.a;
  }
  double os = 0.0;
  const double f = Cost(PidGains{x[0], x[1], x[2]}, options_.integrator, &os, nullptr);
  const double g = os - limit;
  if (request.constraints && has_overshoot_constraint_) {
    request.constraints[0] = g;
    return f;
  }
  return has_overshoot_constraint_ ? Penalised(f, &g, x) : f;
}

PidAnalysis PidProblem::Analyse(const PidGains& gains) const {
  PidAnalysis a;
  double os = 0.0;
  a.raw_cost = Cost(gains, options_.integrator, &os, &a);
  const double g = os - options_.max_overshoot_pct;
  a.cost = has_overshoot_constraint_ ? Penalised(a.raw_cost, &g, {}) : a.raw_cost;
  const char* names[3] = {"Kp", "Ki", "Kd"};
  const double x[3] = {gains.kp, gains.ki, gains.kd};
  for (int i = 0; i < 3; ++i) {
    const double tol = 1e-4 * (bounds_.upper[i] - bounds_.lower[i]);
    std::ostringstream out;
    if (x[i] >= bounds_.upper[i] - tol) out << names[i] << " at upper bound " << bounds_.upper[i];
    if (x[i] <= bounds_.lower[i] + tol) out << names[i] << " at lower bound " << bounds_.lower[i];
    if (!out.str().empty()) a.active.push_back(out.str());
  }
  if (a.saturated_fraction > 0) {
    std::ostringstream out;
    out << "u-limit (saturated " << std::setprecision(3) << 100.0 * a.saturated_fraction
        << " % of the time)";
    a.active.push_back(out.str());
  }
  if (has_overshoot_constraint_ && !std::isnan(a.overshoot_pct) &&
      a.overshoot_pct >= options_.max_overshoot_pct - 0.01 - 1e-3 * options_.max_overshoot_pct)
    a.active.push_back(a.overshoot_pct > options_.max_overshoot_pct + 1e-6
                           ? "max overshoot (violated)"
                           : "max overshoot");
  if (!a.stable) a.active.push_back("unstable linear loop (penalty)");
  if (a.diverged) a.active.push_back("diverged (penalty)");
  return a;
}

LoopSpec<double> PidProblem::Spec(size_t scenario, const PidGains& gains) const {
  LoopSpec<double> spec = base_;
  spec.gains = gains;
  spec.reference = references_.at(scenario);
  spec.observer_gain = observer_gain_;
  return spec;
}

bool PidProblem::StepMetrics(const PidGains& gains, StepInfo* info,
                             double sample_interval_s) const {
  for (size_t i = 0; i < references_.size(); ++i) {
    if (!is_step_[i]) continue;
    SimulationOptions sim;
    sim.t_end_s = options_.scenarios[i].t_end_s;
    sim.integrator = options_.integrator;
    sim.output.interval_s = sample_interval_s;
    Trace trace;
    if (!SimulateTrace(Spec(i, gains), sim, &trace).ok()) return false;
    const double target_m = base_.model.d_m_per_V * references_[i]->Value(sim.t_end_s);
    *info = ComputeStepInfo(trace.t_s, trace.x_m, {}, target_m);
    return true;
  }
  return false;
}

}  // namespace pzt::tune
