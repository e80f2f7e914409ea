#pragma once
// A fitted model on one log: the initial state chosen for it, its prediction with known or
// fitted nuisance parameters, the statistics of the residual, and the static linear baseline
// the fit is compared with.

#include <string>
#include <vector>

#include "pzt/identify/fit_types.hpp"

namespace pzt::identify {

// The initial-state kind for a log under `choice`, and why (for the output). auto: zero-history
// when the first input is far from 0 relative to the input range (the log starts with a jump
// from a stage at rest at 0 V), estimate for a segment after a time gap (the stage was moving),
// else rest.
InitialStateKind ChooseInitialState(const StageLog& log, InitialStateChoice choice,
                                    std::string* reason);

// The fitted model predicting a log from its input alone: initial state `kind` with no memory
// given (h0 = 0), the given delay, and the output offset (unknown for a sensor with arbitrary
// zero) by least squares.
LogFit EvaluateOnLog(const Model& model, const std::vector<double>& values, const StageLog& log,
                     double delay_s, InitialStateKind kind, const ModelOptions& options,
                     std::vector<double>* prediction_m = nullptr);

// The prediction with known nuisance values (SI: offset, drift, delay, then the initial
// states), and the statistics of its residual. input: the log's input as a signal, when the
// caller has one (else a copy of the log's is made).
std::vector<double> PredictOutput(const Model& model, const std::vector<double>& values,
                                  const StageLog& log, const std::vector<double>& nuisance,
                                  InitialStateKind kind, const ModelOptions& options,
                                  const SampledSignal* input = nullptr);
LogFit ScoreFit(const StageLog& log, const std::vector<double>& prediction_m, size_t skip = 0);

LinearBaseline FitLinearBaseline(const std::vector<StageLog>& logs,
                                 const std::vector<StageLog>& validation);

}  // namespace pzt::identify
