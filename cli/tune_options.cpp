#include "tune_options.hpp"

#include <cmath>
#include <iostream>
#include <limits>

#include "option_group.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/step_metrics.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"

namespace pzt::cli {

void AddObjectiveOptions(CLI::App* c, ObjectiveArgs* a, bool with_index) {
  const OptionGroup objective(c, "Objective"), tuner(c, "Tuner"), robust(c, "Robust");
  AddLoopOptions(c, &a->loop);
  if (with_index) objective.Plain("--index", a->index, IndexNameList(" or "))->required();
  objective.Add("--index-unit", a->index_unit, "Unit of e in the index: V (thesis), m or um");
  objective.Add("--itse-weight", a->itse_weight, "Weight of ITSE in ITSE+AE");
  objective.Add("--iae-weight", a->iae_weight, "Weight of IAE in ITSE+AE");
  objective.Plain("--scenario", a->scenarios,
                  "Reference of a scenario (repeatable), kind:key=value,...; default: the "
                  "thesis' step:amplitude=80\n" +
                      SignalSpecHelp());
  c->add_option("--scenario-weights", a->scenario_weights,
                "Weights of the scenarios, one per --scenario (default 1 each)")
      ->delimiter(',')
      ->group("Objective");
  objective.Add("--t-end", a->t_end_s, "Horizon of every scenario [s]");
  objective.Plain("--bounds", a->bounds,
                  "Gain bounds KP_LO:KP_HI,KI_LO:KI_HI,KD_LO:KD_HI (default 0:300,0:300,0:0.1)");
  objective.Plain("--max-overshoot", a->max_overshoot_pct,
                  "Maximum overshoot of step scenarios [%]; a constraint for ipopt, a penalty "
                  "for the other tuners");
  objective.Add("--overshoot-penalty", a->overshoot_penalty_per_pct,
                "Penalised form: cost x (1 + this x excess overshoot in %)");
  objective.Plain("--min-phase-margin", a->min_phase_margin_deg,
                  "Phase margin at least this [deg] (0..180), of the loop linearised at the final "
                  "state of every scenario, both hysteresis branches; a constraint for ipopt, a "
                  "penalty for the other tuners");
  objective.Plain("--max-sensitivity", a->max_sensitivity,
                  "Peak sensitivity Ms = max |1/(1+L)| at most this (> 1; 1.4..2 is usual), as "
                  "--min-phase-margin");
  objective.Add("--margin-penalty", a->margin_penalty_per_pct,
                "Penalised form: cost x (1 + this x margin violation in % of its limit)");
  tuner.Add("--budget", a->budget, "Evaluations of the objective allowed");
  tuner.Add("--seed", a->seed, "Seed of every random draw");
  tuner.Add("--threads", a->threads, "Threads for the candidates of one iteration");
  tuner.Add("--time-limit", a->time_limit_s, "Wall-clock limit [s]; 0 = none");
  tuner.Add("--patience", a->patience,
            "Stop after this many evaluations without a relative improvement of 1e-6; "
            "0 = off");
  tuner.Flag("--quiet", a->quiet, "No progress bar on stderr");
  robust.Add("--robust", a->robust_plants,
             "Tune over N plants drawn from the uncertainty of the --plant fit (fit.json of "
             "'pzt identify': std_error and correlation, positive parameters lognormal); 0 = "
             "the nominal plant only");
  robust.Add("--robust-stat", a->robust_stat,
             "What is minimised over the N plants: mean, worst, cvar:ALPHA (mean of the worst "
             "ALPHA fraction) or nominal (the baseline: nominal plant, spread reported)");
  robust.Add("--robust-seed", a->robust_seed, "Seed of the plant draw (apart from --seed)");
  robust.Add("--robust-check", a->robust_check,
             "Plants of the fresh draw (another seed) the result is checked on");
}

tune::PidObjectiveOptions BuildObjective(const ObjectiveArgs& a) {
  tune::PidObjectiveOptions o;
  o.index = ParseIndexKind(a.index);
  o.error_unit = ParseErrorUnit(a.index_unit);
  o.weights = {a.itse_weight, a.iae_weight};
  if (!a.scenario_weights.empty() &&
      a.scenario_weights.size() != std::max<size_t>(1, a.scenarios.size()))
    throw InvalidArgument("--scenario-weights: " + std::to_string(a.scenario_weights.size()) +
                          " weights for " + std::to_string(a.scenarios.size()) + " scenarios");
  o.scenarios.clear();
  const std::vector<std::string> specs =
      a.scenarios.empty() ? std::vector<std::string>{tune::Scenario{}.spec} : a.scenarios;
  for (size_t i = 0; i < specs.size(); ++i) {
    tune::Scenario s;
    s.spec = specs[i];
    s.t_end_s = a.t_end_s;
    if (!a.scenario_weights.empty()) s.weight = a.scenario_weights[i];
    o.scenarios.push_back(s);
  }
  o.max_overshoot_pct = a.max_overshoot_pct;
  o.overshoot_penalty_per_pct = a.overshoot_penalty_per_pct;
  o.min_phase_margin_deg = a.min_phase_margin_deg;
  o.max_sensitivity = a.max_sensitivity;
  o.margin_penalty_per_pct = a.margin_penalty_per_pct;
  if (!(o.min_phase_margin_deg == -std::numeric_limits<double>::infinity() ||
        (o.min_phase_margin_deg > 0 && o.min_phase_margin_deg < 180)))
    ThrowViolation("--min-phase-margin", o.min_phase_margin_deg, "in (0, 180) deg");
  if (!(o.max_sensitivity > 1)) ThrowViolation("--max-sensitivity", o.max_sensitivity, "> 1");
  o.integrator = BuildIntegrator(a.loop);
  o.Validate();
  return o;
}

tune::Bounds BuildBounds(const ObjectiveArgs& a) {
  return a.bounds.empty() ? tune::DefaultGainBounds() : tune::ParseGainBounds(a.bounds);
}

tune::TuneOptions BuildTuneOptions(const ObjectiveArgs& a) {
  tune::TuneOptions o;
  o.seed = a.seed;
  o.max_evaluations = a.budget;
  o.threads = a.threads;
  if (a.time_limit_s < 0) ThrowViolation("--time-limit", a.time_limit_s, ">= 0");
  if (a.time_limit_s > 0) o.time_limit_s = a.time_limit_s;
  o.Validate(3);
  return o;
}

std::vector<std::unique_ptr<tune::Callback>> BuildCallbacks(const ObjectiveArgs& a) {
  if (a.patience < 0) ThrowViolation("--patience", a.patience, ">= 0");
  std::vector<std::unique_ptr<tune::Callback>> callbacks;
  if (!a.quiet) callbacks.push_back(std::make_unique<tune::ProgressBar>(std::cerr, 1.0));
  if (a.patience > 0) callbacks.push_back(std::make_unique<tune::PlateauStop>(a.patience));
  return callbacks;
}

std::vector<tune::Callback*> Pointers(const std::vector<std::unique_ptr<tune::Callback>>& c) {
  std::vector<tune::Callback*> out;
  for (const auto& p : c) out.push_back(p.get());
  return out;
}

namespace {
// say_conditional: warn when the draw uses the fit's conditional intervals (once per run).
tune::PlantDistribution RobustDistribution(const ObjectiveArgs& a, bool say_conditional) {
  if (a.loop.plant_file.empty())
    throw InvalidArgument("--robust needs --plant fit.json (a fit with its uncertainty)");
  tune::PlantDistribution d =
      tune::PlantDistribution::FromFitJson(ReadJsonFile(a.loop.plant_file), a.loop.plant_file);
  if (d.conditional && say_conditional)
    std::cerr << "pzt: warning: " << a.loop.plant_file
              << ": the fit does not explain its log (see its diagnostics), so it withholds its "
                 "intervals; the robust draw uses its conditional_uncertainty, which holds only "
                 "if the model is right\n";
  return d;
}

tune::RobustOptions RobustOptionsOf(const ObjectiveArgs& a) {
  tune::RobustOptions o;
  o.plants = a.robust_plants;
  o.statistic = tune::RobustStatistic::Parse(a.robust_stat);
  o.seed = a.robust_seed;
  o.Validate();
  return o;
}
}  // namespace

std::unique_ptr<tune::RobustProblem> BuildRobustProblem(const ObjectiveArgs& a,
                                                        const tune::PlantProblemFactory& factory) {
  if (a.robust_plants < 0) ThrowViolation("--robust", a.robust_plants, ">= 0");
  if (a.robust_plants == 0) {
    if (a.robust_stat != "mean") throw InvalidArgument("--robust-stat needs --robust N");
    return nullptr;
  }
  return std::make_unique<tune::RobustProblem>(RobustDistribution(a, true), RobustOptionsOf(a),
                                               factory);
}

nlohmann::json RobustJson(const ObjectiveArgs& a) {
  if (a.robust_plants == 0) return nullptr;
  return tune::RobustJson(RobustOptionsOf(a));
}

nlohmann::json RobustCheckJson(const ObjectiveArgs& a, const LoopSpec<double>& base,
                               const tune::PidObjectiveOptions& objective,
                               const tune::Bounds& bounds, const PidGains& gains) {
  if (a.robust_check < 1) ThrowViolation("--robust-check", a.robust_check, ">= 1");
  return tune::RobustCheckJson(RobustDistribution(a, false), a.robust_check, a.robust_seed, base,
                               objective, bounds, gains);
}

std::string MarginsLine(const tune::PidAnalysis& a) {
  if (!a.has_margins) return "margins: none (the run diverged or the loop is unstable)";
  const tune::LoopMargins& m = a.margins;
  char text[256];
  const auto gm = std::isfinite(m.gain_margin) ? std::to_string(m.gain_margin_dB()) + " dB"
                                               : std::string("inf");
  std::snprintf(text, sizeof text,
                "margins: GM %s, PM %.4g deg, Ms %.4g, bandwidth %.4g rad/s (%s%s%s)", gm.c_str(),
                m.phase_margin_deg, m.sensitivity_peak, m.bandwidth_rad_per_s, m.branch.c_str(),
                m.closed_loop_stable ? "" : "; linearised closed loop UNSTABLE",
                m.saturated ? "; saturated at the final state" : "");
  return text;
}

}  // namespace pzt::cli
