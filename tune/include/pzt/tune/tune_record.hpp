#pragma once
// What a tuning run records beside its gains (the `tuning` record of the gains.json that
// `pzt tune` and pzt.tune write): the run, the design's step metrics, its constraint report and
// its stability margins. One place, so that the program and the Python module record the same.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/tune/loop_margins.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/robust_problem.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

// How the run was asked for (the program's flags).
struct TuneRunSettings {
  std::string tuner;                          // registry name
  std::vector<std::string> tuner_parameters;  // "key=value" (--param)
  std::uint64_t seed = 1;
  int threads = 1;
  long budget = 0;
};

// The record of run `r` of `problem` on the loop of `controller`, with the analysis of its
// gains (problem.Analyse(r.x)): index, cost, run counts, termination, history, scenarios,
// indices, step_metrics, constraints, margins.
nlohmann::json TuneRecordJson(const TuneRunSettings& run, const ControllerOptions& controller,
                              const PidProblem& problem, const TuneResult& r,
                              const PidAnalysis& analysis);

// The constraint report: bounds, voltage limit, anti-windup, constraint limits and the
// design's overshoot, saturation and active constraints.
nlohmann::json ConstraintsJson(const ControllerOptions& controller, const PidProblem& problem,
                               const PidAnalysis& analysis);

// The stability margins of an analysed design (null when it has none).
nlohmann::json MarginsJson(const LoopMargins& worst, const std::vector<LoopMargins>& branches);
nlohmann::json MarginsJson(const PidAnalysis& analysis);

// {"Kp": [lo, hi], ...}
nlohmann::json BoundsToJson(const Bounds& bounds);

// The record's "robust": how the plants were drawn and the statistic of their costs.
nlohmann::json RobustJson(const RobustOptions& options);
// The record's "robust"."check": the spread of the index, the step metrics and the margins of
// these gains over a fresh draw of plant_count plants (its own seed, derived from robust_seed)
// of the continuous loop, the observer and feedforward on base's model.
nlohmann::json RobustCheckJson(const PlantDistribution& distribution, int plant_count,
                               std::uint64_t robust_seed, const LoopSpec<double>& base,
                               const PidObjectiveOptions& objective, const Bounds& bounds,
                               const PidGains& gains);

}  // namespace pzt::tune
