#pragma once
// The alternation of IdentifyOptions::fit_lines (fitted_lines.hpp): the model on the logs less
// the lines, the lines on the logs less the model.

#include <functional>
#include <vector>

#include "pzt/identify/fit_types.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::identify::detail {

// From the fit `first` of logs: the spectral lines of its residuals (not those at a periodic
// input's harmonics) fitted per log, the logs less them refitted by `refit`, until the lines
// move by less than a tenth of their standard errors (at most kLineRounds refits). Returns
// the last fit, its logs' fitted_lines set; *cleaned: the logs less the lines (the logs
// themselves when the residuals show none).
constexpr int kLineRounds = 3;
IdentifyResult RefitWithLines(
    const std::vector<StageLog>& logs, IdentifyResult first,
    const std::function<IdentifyResult(const std::vector<StageLog>&)>& refit,
    std::vector<StageLog>* cleaned);

}  // namespace pzt::identify::detail
