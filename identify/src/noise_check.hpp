#pragma once
// The fit's residual held against an independent noise level (independent_noise.hpp): the
// check that runs after the fit, apart from the noise types so that fit_types.hpp can hold them.

#include <cstddef>
#include <vector>

#include "pzt/identify/fit_types.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::identify {

// The fit's residual of its fit log `index` over the fitted samples (empty when the model
// cannot simulate the log).
std::vector<double> FitResidual_m(const IdentifyResult& fit, const StageLog& log, size_t index);

// Every fit log's spectral lines (LogFit::spectral_lines) and independent noise (the user's when
// options.sensor_noise_m > 0, else the period-to-period one) against its residual
// (LogFit::independent_noise). A residual above it is a misfit: a warning, and the intervals are
// withheld. A residual below the user's noise is a warning that the given number does not describe
// the log; the intervals stay the residual noise model's.
void CheckIndependentNoise(const std::vector<StageLog>& logs, const IdentifyOptions& options,
                           IdentifyResult* result);

}  // namespace pzt::identify
