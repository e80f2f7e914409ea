#pragma once
// Output-error identification of a model (model.hpp, the piezo stage by default) from logs of
// input and output with Ceres: the logged input drives the model and the simulated output is
// fitted to the measured one at every sample.

#include <vector>

#include "pzt/core/named_values.hpp"
#include "pzt/identify/diagnostics.hpp"
#include "pzt/identify/fit_types.hpp"
#include "pzt/identify/log_prediction.hpp"

namespace pzt::identify {

// Throws InvalidArgument for invalid options or spec (identifiability included) and when no
// start gives a usable fit.
IdentifyResult Identify(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                        const IdentifyOptions& options);

// The peak memory Identify takes on these logs [bytes], from the samples and what the fit
// holds per sample (docs/identify.md, "Long logs"): the solver's copy of the input, the
// predictions of the scoring and diagnostics, with a free delay the simulated outputs with
// their derivatives, and with a robust loss the per-sample Jacobian Ceres then needs. The logs
// themselves are not counted (the caller holds them). Measured by scripts/identify_long.sh.
double IdentifyMemory_bytes(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                            const IdentifyOptions& options);

}  // namespace pzt::identify
