#pragma once
// `pzt tune --target FORMAT --ts TS`: tune the sampled-data loop the target will run (its own
// discrete law at Ts, zero-order hold, optional computation delay) instead of the continuous
// design.

#include <limits>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "pzt/export/target_tuning.hpp"

namespace pzt::cli {

// The flags of --target fill pzt's target tuning options (export/target_tuning.hpp).
using TargetArgs = TargetTuningOptions;

void AddTargetOptions(CLI::App* command, TargetArgs* args);
// --initial-state, shared with `pzt export --verify`; group "" = the command's default.
void AddInitialStateOption(CLI::App* command, std::string* initial_state, const std::string& group);

}  // namespace pzt::cli
