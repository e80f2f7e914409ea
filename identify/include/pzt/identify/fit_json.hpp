#pragma once
// The fit file of `pzt identify --out`. "model" is the model's tag and "parameters" holds
// exactly its keys (for the stage, those `pzt simulate --plant fit.json` reads); nuisance
// parameters and the initial state live under "logs".

#include <nlohmann/json.hpp>

#include "pzt/identify/fit_types.hpp"

namespace pzt::identify {

nlohmann::json LogFitToJson(const Model& model, const LogFit& fit);

// validation: EvaluateOnLog of the fitted model on other logs (may be empty).
nlohmann::json FitToJson(const IdentifyResult& result, const std::vector<LogFit>& validation,
                         const IdentifyOptions& options);

}  // namespace pzt::identify
