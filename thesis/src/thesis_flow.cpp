#include "pzt/thesis/thesis_flow.hpp"

#include "pzt/core/errors.hpp"
#include "pzt/tune/pso.hpp"

namespace pzt::thesis {

using namespace pzt::tune;  // the flow is tuning throughout

std::vector<std::string> DefaultComparisonTuners() {
  return {"pso", "ga", "nlopt:GN_DIRECT_L", "nlopt:GN_CRS2_LM", "nlopt:LN_BOBYQA", "ipopt"};
}

void ThesisFlowOptions::Validate() const {
  bounds.Validate("ThesisFlowOptions::bounds");
  objective.Validate();
  if (threads < 1) ThrowViolation("ThesisFlowOptions::threads", threads, ">= 1");
  if (comparison_budget <= 0)
    ThrowViolation("ThesisFlowOptions::comparison_budget", comparison_budget, "> 0");
  for (const auto& name : comparison_tuners) CreateTuner(name);  // unknown names throw
}

namespace {

PsoRun RunPso(const PidProblem& problem, const PsoOptions& pso, const TuneOptions& options,
              const std::vector<Callback*>& callbacks) {
  PsoRun run;
  run.result = Minimize(Pso(pso), problem, options, callbacks);
  const PidGains g{run.result.x[0], run.result.x[1], run.result.x[2]};
  run.analysis = problem.Analyse(g);
  run.have_info = problem.StepMetrics(g, &run.info);
  return run;
}

}  // namespace

ThesisFlowResult RunThesisFlow(const ThesisFlowOptions& options,
                               const std::vector<Callback*>& callbacks) {
  options.Validate();
  ThesisFlowResult out;
  TuneOptions common;
  common.seed = options.seed;
  common.threads = options.threads;
  for (const PublishedStepRow& published : ThesisStepTable()) {
    PidObjectiveOptions objective = options.objective;
    objective.index = published.index;
    const PidProblem problem(options.base, objective, options.bounds);
    const PidGains& g = published.gains;
    ThesisFlowRow row;
    row.published = published;
    row.thesis_cost = problem.Evaluate({g.kp, g.ki, g.kd}, {});
    row.have_thesis_info = problem.StepMetrics(g, &row.thesis_info);
    PsoOptions pso = ThesisPsoOptions();
    TuneOptions thesis = common;
    thesis.max_evaluations = static_cast<long>(pso.swarm_size) * pso.iterations;
    row.thesis_init = RunPso(problem, pso, thesis, callbacks);
    pso.initialization = "uniform";
    row.uniform = RunPso(problem, pso, thesis, callbacks);
    for (const std::string& name : options.comparison_tuners) {
      TuneOptions o = common;
      o.max_evaluations = options.comparison_budget;
      o.initial_point = {g.kp, g.ki, g.kd};
      const auto sized = CreateTuner(name, {}, o.max_evaluations);
      ComparisonEntry e;
      e.tuner = name;
      e.index = published.index;
      e.thesis_cost = row.thesis_cost;
      e.result = Minimize(*sized, problem, o, callbacks);
      e.active = problem.Analyse({e.result.x[0], e.result.x[1], e.result.x[2]}).active;
      out.comparison.push_back(std::move(e));
    }
    out.rows.push_back(std::move(row));
  }
  return out;
}

}  // namespace pzt::thesis
