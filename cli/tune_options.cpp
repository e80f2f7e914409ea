#include "tune_options.hpp"

#include <cmath>
#include <iostream>
#include <limits>

#include "pzt/core/errors.hpp"

namespace pzt::cli {

void AddObjectiveOptions(CLI::App* c, ObjectiveArgs* a, bool with_index) {
  AddLoopOptions(c, &a->loop);
  if (with_index)
    c->add_option("--index", a->index, "IAE, ISE, ITAE, ITSE or ITSE+AE")
        ->required()
        ->group("Objective");
  c->add_option("--index-unit", a->index_unit, "Unit of e in the index: V (thesis), m or um")
      ->capture_default_str()
      ->group("Objective");
  c->add_option("--itse-weight", a->itse_weight, "Weight of ITSE in ITSE+AE")
      ->capture_default_str()
      ->group("Objective");
  c->add_option("--iae-weight", a->iae_weight, "Weight of IAE in ITSE+AE")
      ->capture_default_str()
      ->group("Objective");
  c->add_option("--scenario", a->scenarios,
                "Reference of a scenario (repeatable), kind:key=value,...; default: the "
                "thesis' step:amplitude=80\n" +
                    SignalSpecHelp())
      ->group("Objective");
  c->add_option("--scenario-weights", a->scenario_weights,
                "Weights of the scenarios, one per --scenario (default 1 each)")
      ->delimiter(',')
      ->group("Objective");
  c->add_option("--t-end", a->t_end_s, "Horizon of every scenario [s]")
      ->capture_default_str()
      ->group("Objective");
  c->add_option("--bounds", a->bounds,
                "Gain bounds KP_LO:KP_HI,KI_LO:KI_HI,KD_LO:KD_HI (default 0:300,0:300,0:0.1)")
      ->group("Objective");
  c->add_option("--max-overshoot", a->max_overshoot_pct,
                "Maximum overshoot of step scenarios [%]; a constraint for ipopt, a penalty "
                "for the other tuners")
      ->group("Objective");
  c->add_option("--overshoot-penalty", a->overshoot_penalty_per_pct,
                "Penalised form: cost x (1 + this x excess overshoot in %)")
      ->capture_default_str()
      ->group("Objective");
  c->add_option("--budget", a->budget, "Evaluations of the objective allowed")
      ->capture_default_str()
      ->group("Tuner");
  c->add_option("--seed", a->seed, "Seed of every random draw")
      ->capture_default_str()
      ->group("Tuner");
  c->add_option("--threads", a->threads, "Threads for the candidates of one iteration")
      ->capture_default_str()
      ->group("Tuner");
  c->add_option("--time-limit", a->time_limit_s, "Wall-clock limit [s]; 0 = none")
      ->capture_default_str()
      ->group("Tuner");
  c->add_option("--patience", a->patience,
                "Stop after this many evaluations without a relative improvement of 1e-6; "
                "0 = off")
      ->capture_default_str()
      ->group("Tuner");
  c->add_flag("--quiet", a->quiet, "No progress bar on stderr")->group("Tuner");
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

nlohmann::json BoundsToJson(const tune::Bounds& b) {
  return {{"Kp", {b.lower[0], b.upper[0]}},
          {"Ki", {b.lower[1], b.upper[1]}},
          {"Kd", {b.lower[2], b.upper[2]}}};
}

}  // namespace pzt::cli
