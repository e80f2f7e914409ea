// The tuning record of gains.json (tune_record.hpp).

#include "pzt/tune/tune_record.hpp"

#include <cmath>

#include "pzt/core/step_metrics.hpp"
#include "pzt/io/json_io.hpp"

namespace pzt::tune {

namespace {
nlohmann::json FiniteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json OneMargins(const LoopMargins& m) {
  return {{"gain_margin", FiniteOrNull(m.gain_margin)},
          {"gain_margin_dB", FiniteOrNull(m.gain_margin_dB())},
          {"phase_crossover_rad_per_s", FiniteOrNull(m.phase_crossover_rad_per_s)},
          {"phase_margin_deg", FiniteOrNull(m.phase_margin_deg)},
          {"gain_crossover_rad_per_s", FiniteOrNull(m.gain_crossover_rad_per_s)},
          {"sensitivity_peak_Ms", FiniteOrNull(m.sensitivity_peak)},
          {"sensitivity_peak_rad_per_s", FiniteOrNull(m.sensitivity_peak_rad_per_s)},
          {"bandwidth_rad_per_s", FiniteOrNull(m.bandwidth_rad_per_s)},
          {"closed_loop_stable", m.closed_loop_stable},
          {"saturated", m.saturated},
          {"branch", m.branch}};
}
}  // namespace

nlohmann::json MarginsJson(const PidAnalysis& a) {
  return a.has_margins ? MarginsJson(a.margins, a.margin_branches) : nlohmann::json();
}

nlohmann::json MarginsJson(const LoopMargins& worst,
                           const std::vector<LoopMargins>& branch_margins) {
  nlohmann::json j = OneMargins(worst);
  nlohmann::json branches = nlohmann::json::array();
  for (const auto& b : branch_margins) {
    nlohmann::json one = OneMargins(b);
    one["plant_hysteresis_slope_m_per_V"] = b.plant_slope;
    branches.push_back(one);
  }
  j["branches_first_scenario"] = branches;
  j["null_means"] =
      "no crossing: the phase never reaches -180 deg (gain margin) or |L| never crosses 1 "
      "(phase margin); Ms null: the linearised closed loop is unstable";
  j["linearisation"] =
      "loop broken at the plant input (applied voltage), linearised at the final state of "
      "every scenario; hysteresis as its local slope dh/du on the rising and the falling "
      "branch; the worst over scenarios and branches";
  return j;
}

nlohmann::json ConstraintsJson(const ControllerOptions& c, const PidProblem& problem,
                               const PidAnalysis& a) {
  nlohmann::json j;
  j["bounds"] = BoundsToJson(problem.bounds());
  j["u_limit_V"] = c.Saturates() ? nlohmann::json{c.u_min_V, c.u_max_V} : nlohmann::json();
  j["anti_windup"] = AntiWindupName(c.anti_windup);
  const double max_os = problem.options().max_overshoot_pct;
  j["max_overshoot_pct"] = std::isfinite(max_os) ? nlohmann::json(max_os) : nlohmann::json();
  const auto& o = problem.options();
  j["min_phase_margin_deg"] = std::isfinite(o.min_phase_margin_deg)
                                  ? nlohmann::json(o.min_phase_margin_deg)
                                  : nlohmann::json();
  j["max_sensitivity"] =
      std::isfinite(o.max_sensitivity) ? nlohmann::json(o.max_sensitivity) : nlohmann::json();
  j["overshoot_pct"] =
      std::isnan(a.overshoot_pct) ? nlohmann::json() : nlohmann::json(a.overshoot_pct);
  j["saturated_fraction"] = a.saturated_fraction;
  j["applied_voltage_range_V"] = {a.u_min_seen_V, a.u_max_seen_V};
  j["stable"] = a.stable;
  j["diverged"] = a.diverged;
  j["active"] = a.active;
  if (!c.Saturates())
    j["note"] =
        "no voltage limit: every index falls as the gains grow (docs/model.md#no-voltage-limit), "
        "so an "
        "optimum on the upper gain bounds is expected; give --u-limit for a real amplifier";
  return j;
}

nlohmann::json TuneRecordJson(const TuneRunSettings& run, const ControllerOptions& controller,
                              const PidProblem& problem, const TuneResult& r,
                              const PidAnalysis& analysis) {
  const PidGains gains{r.x[0], r.x[1], r.x[2]};
  nlohmann::json j = GainsToJson(gains);
  j["index"] = IndexName(problem.options().index);
  j["cost"] = r.value;
  j["tuner"] = run.tuner;
  j["tuner_parameters"] = run.tuner_parameters;
  j["seed"] = run.seed;
  j["threads"] = run.threads;
  j["budget"] = run.budget;
  j["evaluations"] = r.evaluations;
  j["gradient_evaluations"] = r.gradient_evaluations;
  j["non_finite_evaluations"] = r.non_finite_evaluations;
  j["wall_time_s"] = r.wall_time_s;
  j["termination"] = tune::TerminationName(r.termination);
  j["native_code"] = r.native_code;
  j["message"] = r.message;
  StepInfo info;
  if (problem.StepMetrics(gains, &info)) {
    j["step_metrics"] = StepInfoToJson(info);
    j["step_metrics"]["steady_state_error_nm"] = info.steady_state_error * 1e9;
  } else {
    j["step_metrics"] = nullptr;
  }
  nlohmann::json history = nlohmann::json::array();
  for (const auto& h : r.history)
    history.push_back({{"evaluations", h.evaluations}, {"best", h.best}});
  j["history"] = history;
  nlohmann::json scenarios = nlohmann::json::array();
  for (const auto& s : problem.options().scenarios) scenarios.push_back(s.ToJson());
  j["scenario"] = {{"error_unit", ErrorUnitName(problem.options().error_unit)},
                   {"scenarios", scenarios}};
  if (!analysis.indices.empty())
    j["indices"] = IndicesToJson(analysis.indices.front(), problem.options().weights);
  j["constraints"] = ConstraintsJson(controller, problem, analysis);
  j["margins"] = MarginsJson(analysis);
  return j;
}

nlohmann::json BoundsToJson(const Bounds& b) {
  return {{"Kp", {b.lower[0], b.upper[0]}},
          {"Ki", {b.lower[1], b.upper[1]}},
          {"Kd", {b.lower[2], b.upper[2]}}};
}

nlohmann::json RobustJson(const RobustOptions& options) {
  return {
      {"plants", options.plants}, {"statistic", options.statistic.Name()}, {"seed", options.seed}};
}

namespace {
// The fresh draw the result is checked on: its own seed, never the tuning draw's.
constexpr std::uint64_t kCheckSeedOffset = 0x9E3779B97F4A7C15ull;
}  // namespace

nlohmann::json RobustCheckJson(const PlantDistribution& distribution, int plant_count,
                               std::uint64_t robust_seed, const LoopSpec<double>& base,
                               const PidObjectiveOptions& objective, const Bounds& bounds,
                               const PidGains& gains) {
  const std::vector<StageParams> plants =
      distribution.Draw(plant_count, robust_seed + kCheckSeedOffset);
  std::vector<double> cost, raw, overshoot, settling_ms, phase_margin, ms;
  int diverged = 0;
  for (const StageParams& plant : plants) {
    LoopSpec<double> spec = base;
    spec.plant = plant;
    const PidProblem problem(spec, objective, bounds);
    const PidAnalysis analysis = problem.Analyse(gains);
    diverged += analysis.diverged || !analysis.stable;
    cost.push_back(analysis.cost);
    raw.push_back(analysis.raw_cost);
    overshoot.push_back(analysis.overshoot_pct);
    phase_margin.push_back(analysis.has_margins ? analysis.margins.phase_margin_deg : NAN);
    ms.push_back(analysis.has_margins ? analysis.margins.sensitivity_peak : NAN);
    StepInfo info;
    settling_ms.push_back(problem.StepMetrics(gains, &info) ? 1e3 * info.settling_time_s : NAN);
  }
  const PidAnalysis nominal = PidProblem(base, objective, bounds).Analyse(gains);
  return {{"plants", plants.size()},
          {"seed", robust_seed + kCheckSeedOffset},
          {"diverged_or_unstable", diverged},
          {"nominal_cost", nominal.cost},
          {"cost", SpreadJson(cost)},
          {"raw_index", SpreadJson(raw)},
          {"overshoot_pct", SpreadJson(overshoot)},
          {"settling_time_ms", SpreadJson(settling_ms)},
          {"phase_margin_deg", SpreadJson(phase_margin)},
          {"sensitivity_peak_Ms", SpreadJson(ms)},
          {"note",
           "the continuous loop with these gains on a fresh draw from the fit's "
           "uncertainty (its own seed), the observer and feedforward on the nominal "
           "model"}};
}

}  // namespace pzt::tune
