#pragma once
// Each subcommand lives in its own cmd_*.cpp and registers itself with one line in main.cpp.

#include <functional>
#include <stdexcept>

#include <CLI/CLI.hpp>

namespace pzt::cli {

void RegisterSimulate(CLI::App& app);
void RegisterReproduce(CLI::App& app);
void RegisterIdentify(CLI::App& app);
void RegisterTune(CLI::App& app);
void RegisterExport(CLI::App& app);
void RegisterPipeline(CLI::App& app);
void RegisterBench(CLI::App& app);

// The command ran and wrote its outputs, but the result is unusable: the simulation diverged,
// the best gains found still diverge. main exits with code 3 (not 0: a script must not use the
// result; not 2: the input was valid).
class UnusableResult : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A subcommand's action; set with SetAction during registration and run after parsing, so
// that exceptions reach main's single handler.
void SetAction(CLI::App* command, std::function<void()> action);
void RunSelected(CLI::App& app);

}  // namespace pzt::cli
