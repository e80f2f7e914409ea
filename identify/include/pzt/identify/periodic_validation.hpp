#pragma once
// `--validate-periodic LOG`: a log that holds one period of a periodic steady state (the
// Noel-Schoukens benchmark's multisine test set) predicted as that steady state, for any model.
//
// The log's input is repeated, the model runs from zero history over warm-up periods and one
// more (core/periodic.hpp doubles the warm-up until the last two periods agree), and the last
// period is scored like a --validate log: from the input alone, with only the sensor offset
// estimated.

#include <vector>

#include "pzt/core/periodic.hpp"
#include "pzt/identify/log_prediction.hpp"

namespace pzt::identify {

struct PeriodicLogFit {
  LogFit fit;
  int warmup_periods = 0;
  double period_change_m = 0.0;  // RMS difference of the last two simulated periods
  bool converged = false;
};

// Throws InvalidArgument when the model cannot simulate the repeated input.
PeriodicLogFit EvaluatePeriodicOnLog(const Model& model, const std::vector<double>& values,
                                     const StageLog& log, const ModelOptions& options,
                                     const PeriodicOptions& periodic = {},
                                     std::vector<double>* prediction_m = nullptr);

}  // namespace pzt::identify
