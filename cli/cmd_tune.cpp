// pzt tune: PID gains of the stage loop by a tuner chosen by name; writes gains.json, which
// `pzt simulate --gains` replays.

#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/tune/gains_file.hpp"
#include "pzt/tune/tune_record.hpp"
#include "tune_options.hpp"
#include "tune_target.hpp"

namespace pzt::cli {

namespace {

struct TuneArgs {
  ObjectiveArgs objective;
  std::string tuner;
  std::vector<std::string> params;  // key=value
  std::string out_file;
  TargetArgs target;
};

nlohmann::json ResultJson(const TuneArgs& a, const LoopSpec<double>& base,
                          const tune::PidProblem& problem, const tune::TuneResult& r,
                          const tune::PidAnalysis& analysis) {
  return tune::TuneRecordJson(
      {a.tuner, a.params, a.objective.seed, a.objective.threads, a.objective.budget},
      base.controller, problem, r, analysis);
}

void Run(const TuneArgs& a, CLI::App* command) {
  const LoopSpec<double> base = BuildLoopSpec(a.objective.loop, command);
  const tune::PidProblem problem(base, BuildObjective(a.objective), BuildBounds(a.objective));
  tune::TuneOptions options = BuildTuneOptions(a.objective);
  // Explicit gains are the start of local tuners.
  if (command->count("--kp") || command->count("--ki") || command->count("--kd") ||
      !a.objective.loop.gains_file.empty()) {
    options.initial_point = {base.gains.kp, base.gains.ki, base.gains.kd};
    if (!problem.bounds().Contains(options.initial_point))
      throw InvalidArgument("the start gains (--kp/--ki/--kd or --gains) lie outside --bounds");
  }
  std::string joined;
  for (const auto& p : a.params) joined += (joined.empty() ? "" : ",") + p;
  const tune::Parameters params = tune::Parameters::Parse(joined);
  const auto tuner = tune::CreateTuner(a.tuner, params, options.max_evaluations);
  const auto owned = BuildCallbacks(a.objective);
  const std::vector<tune::Callback*> callbacks = Pointers(owned);
  // With --target the tuners minimise the sampled-data loop the target runs; the continuous
  // problem still describes the design (constraints, step metrics) in the record.
  const auto target_problem =
      a.target.active() ? BuildTargetProblem(a.target, base, problem.options(), problem.bounds())
                        : nullptr;
  // With --robust the same problem is built for every drawn plant (the observer and the
  // feedforward keep the nominal model) and a statistic of their costs is minimised.
  const auto robust = BuildRobustProblem(
      a.objective, [&](const StageParams& plant) -> std::unique_ptr<tune::Problem> {
        LoopSpec<double> spec = base;
        spec.plant = plant;
        if (a.target.active())
          return BuildTargetProblem(a.target, spec, problem.options(), problem.bounds());
        return std::make_unique<tune::PidProblem>(spec, problem.options(), problem.bounds());
      });
  const tune::Problem* minimised = &problem;
  if (target_problem) minimised = target_problem.get();
  if (robust) minimised = robust.get();
  const tune::TuneResult r = tune::Minimize(*tuner, *minimised, options, callbacks);
  const tune::PidAnalysis analysis = problem.Analyse({r.x[0], r.x[1], r.x[2]});
  nlohmann::json j = ResultJson(a, base, problem, r, analysis);
  if (target_problem)
    j["target_run"] = TargetAnalysisJson(
        *target_problem, {r.x[0], r.x[1], r.x[2]},
        TargetDerivativeFilter(a.target, {r.x[0], r.x[1], r.x[2]}, base.model.d_m_per_V));
  if (robust) {
    j["robust"] = RobustJson(a.objective);
    j["robust"]["check"] = RobustCheckJson(a.objective, base, problem.options(), problem.bounds(),
                                           {r.x[0], r.x[1], r.x[2]});
  }
  GainsFile gains_file;
  gains_file.gains = {r.x[0], r.x[1], r.x[2]};
  gains_file.controller = base.controller;
  gains_file.has_plant = gains_file.has_observer_model = true;
  gains_file.plant = base.plant;
  gains_file.observer_model = base.model;
  gains_file.tuning = j;
  // The continuous loop starts h = 0 at its first command; a target loop as asked.
  gains_file.initial_state = a.target.active() ? a.target.initial_state : "first-command";
  gains_file.target = TargetToJson(a.target);
  WriteGainsFile(a.out_file, gains_file);
  std::printf("%s %s: Kp %.6g Ki %.6g Kd %.6g, cost %.8g\n", a.tuner.c_str(),
              j["index"].get<std::string>().c_str(), r.x[0], r.x[1], r.x[2], r.value);
  std::printf("%s\n", r.BriefReport().c_str());
  std::printf("%s\n", MarginsLine(analysis).c_str());
  std::printf("active constraints: %s\n", j["constraints"]["active"].empty()
                                              ? "none"
                                              : j["constraints"]["active"].dump().c_str());
  if (robust) {
    const nlohmann::json& check = j["robust"]["check"];
    std::printf(
        "robust (%d plants, %s): on a fresh draw of %d the cost is median %.6g, q90 "
        "%.6g, max %.6g (nominal %.6g); %d diverged or unstable\n",
        a.objective.robust_plants, j["robust"]["statistic"].get<std::string>().c_str(),
        check["plants"].get<int>(), check["cost"]["median"].get<double>(),
        check["cost"]["q90"].get<double>(), check["cost"]["max"].get<double>(),
        check["nominal_cost"].get<double>(), check["diverged_or_unstable"].get<int>());
  }
  std::printf("wrote %s\n", a.out_file.c_str());
  if (r.value >= tune::kDivergedCost)
    throw UnusableResult("the best gains found still diverge or are unstable (cost " +
                         std::to_string(r.value) + " is the divergence penalty); " + a.out_file +
                         " records them for inspection, not for use");
}

}  // namespace

void RegisterTune(CLI::App& app) {
  auto args = std::make_shared<TuneArgs>();
  std::string names;
  for (const auto& n : tune::TunerNames()) names += (names.empty() ? "" : ", ") + n;
  CLI::App* c = app.add_subcommand("tune", CommandHelp("tune"));
  c->add_option("--tuner", args->tuner, "Tuner: " + names)->required()->group("Tuner");
  c->add_option("--param", args->params,
                "Hyperparameters of the tuner, key=value (repeatable or comma-separated), "
                "e.g. swarm_size=40")
      ->group("Tuner");
  c->add_option("--out", args->out_file, "Result file gains.json")->required();
  AddObjectiveOptions(c, &args->objective, true);
  AddTargetOptions(c, &args->target);
  SetAction(c, [args, c] { Run(*args, c); });
  RegisterTuneThesis(app);
}

}  // namespace pzt::cli
