#pragma once
// The options of every command that reads a stage log (pzt identify, pzt pipeline): which
// columns, their units, the sample rate of a log without a time column, and what a gap in the
// time column means. One registration, so that the commands name and explain them alike.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "pzt/identify/stage_log.hpp"

namespace pzt::cli {

struct LogReadArgs {
  identify::LogReadOptions read;
  std::string gap_handling = "split";  // --gaps: split, refuse or ignore
  double gap_factor = identify::GapOptions{}.gap_factor;
  // The gap options these say (min_segment_samples from read.min_samples), validated.
  identify::GapOptions Gaps() const;
};

// --gaps, --gap-factor, --time-col, --input-col, --output-col, --rate, --time-unit,
// --input-unit, --output-unit, in `group` ("": the command's default group).
void AddLogReadOptions(CLI::App* command, LogReadArgs* args, const std::string& group = "");

// The same options as pzt identify's arguments (those that differ from the defaults), to pass
// them on to a step.
std::vector<std::string> LogReadArguments(const LogReadArgs& args);

}  // namespace pzt::cli
