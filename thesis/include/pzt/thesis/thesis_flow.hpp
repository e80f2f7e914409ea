#pragma once
// The thesis' tuning flow rerun (`pzt tune-thesis`): its PSO (4 particles x 20 iterations,
// c1 = c2 = 1.4, inertia 0.9 -> 0.4) for each of the five indices, beside tables 5.3 / 5.4
// and the cost of the thesis' own gains under our index; then, with the same scenario and
// bounds, which tuners find a lower cost than the thesis gains, and by how much.

#include <string>
#include <vector>

#include "pzt/thesis/thesis.hpp"
#include "pzt/tune/callbacks.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::thesis {

// pso, ga, nlopt:GN_DIRECT_L, nlopt:GN_CRS2_LM, nlopt:LN_BOBYQA, ipopt.
std::vector<std::string> DefaultComparisonTuners();

struct ThesisFlowOptions {
  LoopSpec<double> base;  // plant, model, controller (default: the thesis loop, no limit)
  tune::Bounds bounds = tune::DefaultGainBounds();
  tune::PidObjectiveOptions objective;  // its index is set per row
  std::uint64_t seed = 1;
  int threads = 1;
  // Tuners of the comparison, each with comparison_budget evaluations. Local ones start from
  // the thesis' gains of the row: the fair question is whether they improve on them.
  std::vector<std::string> comparison_tuners = DefaultComparisonTuners();
  long comparison_budget = 1000;
  void Validate() const;
};

struct PsoRun {
  tune::TuneResult result;
  tune::PidAnalysis analysis;
  StepInfo info;
  bool have_info = false;
};

struct ThesisFlowRow {
  PublishedStepRow published;  // table 5.3 gains, table 5.4 metrics
  double thesis_cost = 0.0;    // the thesis' gains under our index and scenario
  StepInfo thesis_info;        // and their step metrics in our kernel
  bool have_thesis_info = false;
  PsoRun thesis_init;  // thesis PSO with its own initialisation (Kp, Ki ~ U(0,1), Kd ~ U(0,0.01))
  PsoRun uniform;      // thesis PSO initialised uniformly in the bounds
};

struct ComparisonEntry {
  std::string tuner;
  IndexKind index;
  double thesis_cost = 0.0;
  tune::TuneResult result;
  std::vector<std::string> active;  // constraints active at the result
  // 100 (thesis_cost - cost) / thesis_cost: > 0 when the tuner beats the thesis gains.
  double improvement_pct() const { return 100.0 * (thesis_cost - result.value) / thesis_cost; }
};

struct ThesisFlowResult {
  std::vector<ThesisFlowRow> rows;
  std::vector<ComparisonEntry> comparison;
};

ThesisFlowResult RunThesisFlow(const ThesisFlowOptions& options,
                               const std::vector<tune::Callback*>& callbacks = {});

}  // namespace pzt::thesis
