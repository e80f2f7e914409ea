#pragma once
// pzt identify --model auto --report DIR: the model comparison (model_selection.md, .png) and
// each family's hysteresis loops against the measured ones, training and validation logs
// (loops_FAMILY.png).

#include <string>

#include "pzt/identify/model_selection.hpp"
#include "pzt/identify/workflow.hpp"

namespace pzt::cli {

void WriteModelSelectionReport(const std::string& dir, const identify::ModelSelection& selection,
                               const identify::IdentifyLogs& logs);

}  // namespace pzt::cli
