#pragma once
// How every option reads its value and which combinations are refused (option_checks.cpp,
// docs/usage.md#options).

#include <string>

#include <CLI/CLI.hpp>

namespace pzt::cli {

// The strict number check on every numeric option of app and its subcommands (whole string,
// decimal, in range, not empty, not a negative zero); a failure names the option, exit 2.
void InstallOptionChecks(CLI::App* app);

// Refuses options of a parsed command that contradict each other (two column options naming
// one column; --ts or --t-end <= 0): InvalidArgument naming both or the one.
void CheckContradictions(const CLI::App* command);

// `message` with a leading internal field name (SimulationOptions::t_end_s = ...) replaced by
// the option of `command` that set it, when that option was given.
std::string NameOptionsIn(const CLI::App* command, const std::string& message);

}  // namespace pzt::cli
