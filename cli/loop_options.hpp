#pragma once
// Command-line options shared by the commands that run the stage loop: plant, model,
// controller, gains and integrator.

#include <string>

#include <CLI/CLI.hpp>

#include "pzt/core/simulation.hpp"

namespace pzt::cli {

struct LoopArgs {
  std::string plant_file, model_file, gains_file;
  std::string mode = "hybrid";
  double kp = PidGains{}.kp, ki = PidGains{}.ki, kd = PidGains{}.kd;
  std::string derivative_on = "error";
  double derivative_filter_s = 0.0;
  std::string u_limit;  // "LO:HI"
  std::string anti_windup = "clamping";
  double slew_rate_V_per_s = 0.0;  // 0 = none
  std::string observer_drive = "reference";
  std::string observer_poles = "-10,-11,-12";
  std::string integrator = "expcol";
  double tolerance = IntegratorOptions{}.relative_tolerance;
  double step_s = IntegratorOptions{}.fixed_step_s;
};

void AddLoopOptions(CLI::App* command, LoopArgs* args);
// The loop the options describe (reference still unset).
LoopSpec<double> BuildLoopSpec(const LoopArgs& args, CLI::App* command);
IntegratorOptions BuildIntegrator(const LoopArgs& args);
// A plant file (--plant, --model: stage parameters or a fit.json); warns on stderr about the
// parameters it leaves at the thesis values.
StageParams ReadStageFile(const std::string& file);
// "LO:HI" -> (lo, hi), each a finite number or empty for no limit.
std::pair<double, double> ParseRange(const std::string& text, const std::string& what);

}  // namespace pzt::cli
