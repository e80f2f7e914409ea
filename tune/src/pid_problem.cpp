#include "pzt/tune/pid_problem.hpp"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <type_traits>
#include <vector>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/io/signal_spec.hpp"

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
  if (!(min_phase_margin_deg == -std::numeric_limits<double>::infinity() ||
        (min_phase_margin_deg > 0 && min_phase_margin_deg < 180)))
    ThrowViolation("PidObjectiveOptions::min_phase_margin_deg", min_phase_margin_deg,
                   "in (0, 180) deg");
  if (!(max_sensitivity > 1))
    ThrowViolation("PidObjectiveOptions::max_sensitivity", max_sensitivity, "> 1 (Ms >= 1 always)");
  if (!(margin_penalty_per_pct > 0 && std::isfinite(margin_penalty_per_pct)))
    ThrowViolation("PidObjectiveOptions::margin_penalty_per_pct", margin_penalty_per_pct,
                   "finite and > 0");
  integrator.Validate();
}

bool PidObjectiveOptions::HasMarginConstraints() const {
  return std::isfinite(min_phase_margin_deg) || std::isfinite(max_sensitivity);
}

namespace {
// Caps of the margins in constraint values, which must stay finite: no gain crossover counts
// as 180 deg, an unstable linearisation as -180 deg and Ms = kSensitivityCap.
constexpr double kSensitivityCap = 1e3;
}  // namespace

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
  if (has_overshoot_constraint_) constraints_.push_back(Constraint::kOvershoot);
  if (std::isfinite(options_.min_phase_margin_deg))
    constraints_.push_back(Constraint::kPhaseMargin);
  if (std::isfinite(options_.max_sensitivity)) constraints_.push_back(Constraint::kSensitivity);
}

std::vector<std::string> PidProblem::constraint_names() const {
  std::vector<std::string> names;
  for (Constraint c : constraints_)
    names.push_back(c == Constraint::kOvershoot     ? "overshoot_pct - max_overshoot_pct"
                    : c == Constraint::kPhaseMargin ? "min_phase_margin_deg - phase_margin_deg"
                                                    : "Ms - max_sensitivity");
  return names;
}

void PidProblem::WorstMargins(const PidGains& gains,
                              const std::vector<OperatingPoint>& final_states,
                              double* phase_margin_deg, double* sensitivity_peak) const {
  *phase_margin_deg = 180.0;
  *sensitivity_peak = 1.0;
  for (size_t i = 0; i < final_states.size(); ++i) {
    const LoopMargins m = MarginsAt(Spec(i, gains), final_states[i]);
    const double pm = m.closed_loop_stable ? std::min(m.phase_margin_deg, 180.0) : -180.0;
    const double ms =
        m.closed_loop_stable ? std::min(m.sensitivity_peak, kSensitivityCap) : kSensitivityCap;
    *phase_margin_deg = std::min(*phase_margin_deg, pm);
    *sensitivity_peak = std::max(*sensitivity_peak, ms);
  }
}

std::vector<double> PidProblem::ConstraintValues(
    const PidGains& gains, double overshoot_pct,
    const std::vector<OperatingPoint>& final_states) const {
  double pm = 180.0, ms = 1.0;
  if (options_.HasMarginConstraints()) WorstMargins(gains, final_states, &pm, &ms);
  std::vector<double> g;
  for (Constraint c : constraints_)
    g.push_back(c == Constraint::kOvershoot     ? overshoot_pct - options_.max_overshoot_pct
                : c == Constraint::kPhaseMargin ? options_.min_phase_margin_deg - pm
                                                : ms - options_.max_sensitivity);
  return g;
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
                   PidAnalysis* analysis, std::vector<OperatingPoint>* final_states,
                   std::vector<Eigen::Matrix<double, 2, 3>>* final_state_gradients,
                   double abandon_above, bool* abandoned) const {
  *overshoot_pct = T(0.0);
  if (final_states) final_states->clear();
  if (final_state_gradients) final_state_gradients->clear();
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
    LoopSpec<T> spec = LoopSpecWithGains(base_, gains);
    spec.reference = references_[i];
    spec.observer_gain = observer_gain_;
    SimulationOptions sim;
    sim.t_end_s = s.t_end_s;
    sim.integrator = integrator;
    const bool track_peak = is_step_[i] && (has_overshoot_constraint_ || analysis);
    sim.output.every_step = track_peak || analysis || final_states;
    if (abandoned && abandon_above < std::numeric_limits<double>::infinity()) {
      // This scenario's share of what is left below the bound (weights are > 0).
      sim.abandonment = {options_.index, options_.weights, factor,
                         (abandon_above - ScalarValue(total)) / s.weight};
      sim.output.every_step = true;  // checked at every accepted step
    }
    T peak(-std::numeric_limits<double>::infinity());
    double last_t = 0.0;
    OperatingPoint last;
    T last_h(0.0), last_hhat(0.0);
    auto on_sample = [&](const LoopSample<T>& sample) {
      if (ScalarValue(sample.x_m) > ScalarValue(peak)) peak = sample.x_m;
      last = {ScalarValue(sample.h_m), ScalarValue(sample.hhat_m), ScalarValue(sample.u_V)};
      last_h = sample.h_m;
      last_hhat = sample.hhat_m;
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
    if (result.abandoned) {
      *abandoned = true;
      return total + s.weight * result.indices.Scaled(factor).Get(options_.index, options_.weights);
    }
    total_s += s.t_end_s;
    if (!result.ok()) {
      if (analysis) analysis->diverged = true;
      return T(kDivergedCost * (2.0 - std::clamp(result.stats.t_end_s / s.t_end_s, 0.0, 1.0)));
    }
    if (final_states) final_states->push_back(last);
    if (final_state_gradients) {
      Eigen::Matrix<double, 2, 3> rows = Eigen::Matrix<double, 2, 3>::Zero();
      if constexpr (!std::is_same_v<T, double>)
        rows << ScalarDerivatives(last_h).transpose(), ScalarDerivatives(last_hhat).transpose();
      final_state_gradients->push_back(rows);
    }
    const IndicesT<T> indices = result.indices.Scaled(factor);
    if (analysis) {
      analysis->indices.push_back(IndexValues(indices));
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
  if (f >= kDivergedCost) return f;
  for (size_t i = 0; i < constraints_.size(); ++i) {
    const double excess = std::max(0.0, g[i]);
    switch (constraints_[i]) {
      case Constraint::kOvershoot:
        f *= 1.0 + options_.overshoot_penalty_per_pct * excess;
        break;
      case Constraint::kPhaseMargin:
        f *= 1.0 + options_.margin_penalty_per_pct * 100.0 * excess / options_.min_phase_margin_deg;
        break;
      case Constraint::kSensitivity:
        f *= 1.0 + options_.margin_penalty_per_pct * 100.0 * excess / options_.max_sensitivity;
        break;
    }
  }
  return f;
}

double PidProblem::Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const {
  using J = ceres::Jet<double, 3>;
  const bool margins = options_.HasMarginConstraints();
  std::vector<OperatingPoint> final_states;
  std::vector<OperatingPoint>* states = margins ? &final_states : nullptr;
  const PidGains at{x[0], x[1], x[2]};
  const size_t m = constraints_.size();
  if (request.gradient || request.constraint_jacobian) {
    const PidGainsT<J> gains{J(x[0], 0), J(x[1], 1), J(x[2], 2)};
    J os;
    // The integrator controls the error of the Jets' derivative parts as well as the values
    // (integrator.hpp), so the gradient is that of an accurate solution.
    std::vector<Eigen::Matrix<double, 2, 3>> state_gradients;
    const J f = Cost(gains, options_.integrator, &os, nullptr, states, &state_gradients);
    const bool penalty = ScalarValue(f) >= kDivergedCost;
    // Constraint rows: the overshoot's from its Jet; the margins' by the chain rule: central
    // differences (margins are cheap linear algebra) in the gains with the final states held,
    // plus those in the final states times the states' Jet derivatives.
    std::vector<double> g = ConstraintValues(at, ScalarValue(os), final_states);
    std::vector<Eigen::Vector3d> rows(m, Eigen::Vector3d::Zero());
    for (size_t k = 0; k < m && !penalty; ++k)
      if (constraints_[k] == Constraint::kOvershoot)
        rows[k] = Eigen::Vector3d(ScalarDerivatives(os));
    if (margins && !penalty) {
      for (int i = 0; i < 3; ++i) {
        const double h = 1e-6 * (bounds_.upper[i] - bounds_.lower[i]);
        std::vector<double> hi = x, lo = x;
        hi[i] += h;
        lo[i] = std::max(bounds_.lower[i], x[i] - h);
        const auto g_hi = ConstraintValues({hi[0], hi[1], hi[2]}, ScalarValue(os), final_states);
        const auto g_lo = ConstraintValues({lo[0], lo[1], lo[2]}, ScalarValue(os), final_states);
        for (size_t k = 0; k < m; ++k)
          if (constraints_[k] != Constraint::kOvershoot)
            rows[k][i] = (g_hi[k] - g_lo[k]) / (hi[i] - lo[i]);
      }
      for (size_t p = 0; p < final_states.size(); ++p) {
        for (int s = 0; s < 2; ++s) {
          std::vector<OperatingPoint> up = final_states, down = final_states;
          double& v_up = s == 0 ? up[p].h_m : up[p].hhat_m;
          double& v_down = s == 0 ? down[p].h_m : down[p].hhat_m;
          const double h = 1e-7 * std::max(std::abs(v_up), 1e-7);
          v_up += h;
          v_down -= h;
          const auto g_up = ConstraintValues(at, ScalarValue(os), up),
                     g_down = ConstraintValues(at, ScalarValue(os), down);
          for (size_t k = 0; k < m; ++k)
            if (constraints_[k] != Constraint::kOvershoot)
              rows[k] += (g_up[k] - g_down[k]) / (2 * h) * state_gradients[p].row(s).transpose();
        }
      }
    }
    J penalised = f;
    if (!request.constraints && !penalty) {
      // d/dx of f * prod (1 + w_k max(0, g_k)) with the rows above.
      const double product = Penalised(1.0, g.data(), x);
      const double value = ScalarValue(f) * product;
      Eigen::Vector3d grad = Eigen::Vector3d(ScalarDerivatives(f)) * product;
      for (size_t k = 0; k < m; ++k) {
        if (g[k] <= 0) continue;
        std::vector<double> one(m, 0.0);
        one[k] = g[k];
        const double factor = Penalised(1.0, one.data(), x);  // 1 + w_k g_k
        grad +=
            value / factor * (factor - 1.0) / g[k] * rows[k];  // f prod w_k g_k' / (1 + w_k g_k)
      }
      penalised = J(value);
      for (int i = 0; i < 3; ++i) ScalarTraits<J>::SetDerivative(penalised, i, grad[i]);
    }
    if (request.gradient)
      for (int i = 0; i < 3; ++i) request.gradient[i] = ScalarTraits<J>::Derivative(penalised, i);
    if (request.constraints) {
      for (size_t k = 0; k < m; ++k) request.constraints[k] = g[k];
      if (request.constraint_jacobian)
        for (size_t k = 0; k < m; ++k)
          for (int i = 0; i < 3; ++i) request.constraint_jacobian[k * 3 + i] = rows[k][i];
    }
    return ScalarValue(penalised);
  }
  double os = 0.0;
  bool abandoned = false;
  const bool may_abandon = request.abandoned && !request.constraints;
  const double f =
      Cost(at, options_.integrator, &os, nullptr, states, nullptr,
           may_abandon ? request.abandon_above : std::numeric_limits<double>::infinity(),
           may_abandon ? &abandoned : nullptr);
  if (abandoned) {
    // A lower bound above the bound; the penalties (factors >= 1) would only raise it.
    *request.abandoned = true;
    return f;
  }
  if (m == 0) return f;
  const std::vector<double> g =
      f >= kDivergedCost ? std::vector<double>(m, 0.0) : ConstraintValues(at, os, final_states);
  if (request.constraints) {
    for (size_t k = 0; k < m; ++k) request.constraints[k] = g[k];
    return f;
  }
  return Penalised(f, g.data(), x);
}

PidAnalysis PidProblem::Analyse(const PidGains& gains) const {
  PidAnalysis a;
  double os = 0.0;
  std::vector<OperatingPoint> final_states;
  a.raw_cost = Cost(gains, options_.integrator, &os, &a, &final_states);
  const bool finished = a.raw_cost < kDivergedCost;
  const std::vector<double> g = finished ? ConstraintValues(gains, os, final_states)
                                         : std::vector<double>(constraints_.size(), 0.0);
  a.cost = Penalised(a.raw_cost, g.data(), {});
  if (finished && !final_states.empty()) {
    a.has_margins = true;
    a.margins = MarginsAt(Spec(0, gains), final_states[0], &a.margin_branches);
    for (size_t i = 1; i < final_states.size(); ++i)
      a.margins = Worse(a.margins, MarginsAt(Spec(i, gains), final_states[i]));
  }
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
  for (size_t k = 0; finished && k < constraints_.size(); ++k) {
    if (constraints_[k] == Constraint::kOvershoot || g[k] < -1e-3) continue;
    const bool pm = constraints_[k] == Constraint::kPhaseMargin;
    a.active.push_back(std::string(pm ? "min phase margin" : "max sensitivity") +
                       (g[k] > 1e-6 ? " (violated)" : ""));
  }
  if (a.has_margins && a.margins.saturated)
    a.active.push_back("saturated at the final state: margins of the unsaturated linearisation");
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
    sim.Validate();
    // t and x alone, reserved for the whole grid: a 1e-5 s grid is 1e5 samples per second, and
    // a full Trace grown sample by sample cost this function more than half its time.
    std::vector<double> t_s, x_m;
    const auto samples = static_cast<size_t>(sim.t_end_s / sample_interval_s) + 2;
    t_s.reserve(samples);
    x_m.reserve(samples);
    const auto keep = [&](const LoopSample<double>& s) {
      t_s.push_back(s.t_s);
      x_m.push_back(s.x_m);
    };
    if (!SimulateLoop(Spec(i, gains), sim, keep).ok()) return false;
    const double target_m = base_.model.d_m_per_V * references_[i]->Value(sim.t_end_s);
    *info = ComputeStepInfo(t_s, x_m, {}, target_m);
    return true;
  }
  return false;
}

}  // namespace pzt::tune
