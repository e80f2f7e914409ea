#pragma once
// The fit file of `pzt identify --out`. "parameters" holds exactly the stage's keys, so that
// `pzt simulate --plant fit.json` reads it; nuisance parameters live under "logs".

#include <nlohmann/json.hpp>

#include "pzt/identify/identify.hpp"

namespace pzt::identify {

nlohmann::json LogFitToJson(const LogFit& fit);

// validation: EvaluateOnLog of the fitted model on other logs (may be empty).
nlohmann::json FitToJson(const IdentifyResult& result, const std::vector<LogFit>& validation,
                         const IdentifyOptions& options);

}  // namespace pzt::identify
