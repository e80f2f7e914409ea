#pragma once
// Each subcommand lives in its own cmd_*.cpp (its options and its action), is declared here,
// called by RegisterCommands (actions.cpp) and has its --help text in command_help.cpp
// (docs/architecture.md, "A subcommand").

#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace pzt::cli {

void RegisterSimulate(CLI::App& app);
void RegisterReproduce(CLI::App& app);
void RegisterIdentify(CLI::App& app);
void RegisterTune(CLI::App& app);
void RegisterExport(CLI::App& app);
void RegisterPipeline(CLI::App& app);
void RegisterBench(CLI::App& app);

// The description `pzt COMMAND --help` opens with (command_help.cpp), for "simulate",
// "identify", ..., "bench merge".
const std::string& CommandHelp(const std::string& command);

// The command ran and wrote its outputs, but the result is unusable: the simulation diverged,
// the best gains found still diverge. main exits with code 3 (not 0: a script must not use the
// result; not 2: the input was valid).
class UnusableResult : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A subcommand's action; set with SetAction during registration and run after parsing, so
// that exceptions reach main's single handler. RunSelected applies the output policy
// (output_policy.hpp) first; `nested`: a step of another command (RunCommandLine).
void SetAction(CLI::App* command, std::function<void()> action);
void RunSelected(CLI::App& app, bool nested = false);
// Drops the actions of app's subcommands: a parser that dies before it runs (one built to run a
// command line in this process, or to read a command's options).
void ForgetActions(const CLI::App& app);

// Every subcommand, as `pzt` offers them (CLI11 double options refuse nan, inf, 1e400).
void RegisterCommands(CLI::App& app);
// One pzt command line run in this process, `args` as after "pzt" ({"tune", "--tuner",
// "pso", ...}): parsed by the commands' own parsers, so it does exactly what the same line
// does in a shell. A parse error throws InvalidArgument; the command's errors propagate as
// they reach main. The command's std::cout goes to `out` when given. It runs as a step of the
// calling command, inside that command's --out: it replaces its files without --force.
void RunCommandLine(const std::vector<std::string>& args, std::ostream* out = nullptr);
// "pzt ARGS" with the values a shell would split quoted, to show or rerun.
std::string CommandLineText(const std::vector<std::string>& args);

}  // namespace pzt::cli
