#pragma once
// Command-line options shared by `pzt tune` and `pzt tune-thesis`: the loop (loop_options),
// the objective (index, scenarios, constraints), the gain bounds and the common tuner options.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "loop_options.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/robust_problem.hpp"
#include "pzt/tune/tune_record.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::cli {

struct ObjectiveArgs {
  LoopArgs loop;
  std::string index = "IAE";
  std::string index_unit = "V";
  double itse_weight = 1.0, iae_weight = 1.0;
  std::vector<std::string> scenarios;  // empty: the thesis' 80 V step
  std::vector<double> scenario_weights;
  double t_end_s = 1.0;
  std::string bounds;  // "KP_LO:KP_HI,KI_LO:KI_HI,KD_LO:KD_HI"
  double max_overshoot_pct = std::numeric_limits<double>::infinity();  // [%], inf = none
  double overshoot_penalty_per_pct = tune::PidObjectiveOptions{}.overshoot_penalty_per_pct;
  double min_phase_margin_deg = tune::PidObjectiveOptions{}.min_phase_margin_deg;
  double max_sensitivity = tune::PidObjectiveOptions{}.max_sensitivity;
  double margin_penalty_per_pct = tune::PidObjectiveOptions{}.margin_penalty_per_pct;
  long budget = tune::TuneOptions{}.max_evaluations;
  std::uint64_t seed = tune::TuneOptions{}.seed;
  int threads = 1;
  double time_limit_s = 0.0;  // 0 = none
  long patience = 0;          // evaluations without improvement before stopping; 0 = off
  int robust_plants = 0;      // --robust N: plants drawn from the --plant fit; 0 = nominal only
  std::string robust_stat = "mean";
  std::uint64_t robust_seed = tune::RobustOptions{}.seed;
  int robust_check = 20;  // plants of the fresh draw the result is checked on
  bool quiet = false;
};

void AddObjectiveOptions(CLI::App* command, ObjectiveArgs* args, bool with_index);
tune::PidObjectiveOptions BuildObjective(const ObjectiveArgs& args);
tune::Bounds BuildBounds(const ObjectiveArgs& args);
tune::TuneOptions BuildTuneOptions(const ObjectiveArgs& args);
// Progress bar (unless --quiet) and early stopping (--patience).
std::vector<std::unique_ptr<tune::Callback>> BuildCallbacks(const ObjectiveArgs& args);
std::vector<tune::Callback*> Pointers(const std::vector<std::unique_ptr<tune::Callback>>& c);
// --robust N: the problem of factory(plant) over N plants drawn from the --plant fit's
// uncertainty; nullptr without --robust.
std::unique_ptr<tune::RobustProblem> BuildRobustProblem(const ObjectiveArgs& args,
                                                        const tune::PlantProblemFactory& factory);
// What --robust reports: the spread of the index, the step metrics and the margins of these
// gains over a fresh draw (--robust-check plants, its own seed) of the continuous loop.
nlohmann::json RobustCheckJson(const ObjectiveArgs& args, const LoopSpec<double>& base,
                               const tune::PidObjectiveOptions& objective,
                               const tune::Bounds& bounds, const PidGains& gains);
// The robust options for a sweep's description (null without --robust).
nlohmann::json RobustJson(const ObjectiveArgs& args);
// `pzt tune-thesis` (tune_thesis.cpp), registered by RegisterTune.
void RegisterTuneThesis(CLI::App& app);
// The gains' bounds and the stability margins as gains.json records them (tune_record.hpp), and
// one line for stdout: "margins: GM 12.3 dB, PM 61.2 deg, Ms 1.31, bandwidth 1.2e3 rad/s (...)".
using tune::BoundsToJson;
using tune::MarginsJson;
std::string MarginsLine(const tune::PidAnalysis& analysis);

}  // namespace pzt::cli
