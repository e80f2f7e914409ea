#pragma once
// The options of a step command offered by a command that runs it (pzt pipeline runs pzt
// identify and pzt tune): read from the step's own parser, so that the command offers every
// option of the step, with the step's help, and passes those given on to the step as they were
// typed. Nothing is copied by hand: a new option of the step reaches the pipeline by itself.

#include <map>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace pzt::cli {

class StepOptions {
 public:
  struct Spec {
    void (*register_step)(CLI::App&) = nullptr;  // RegisterIdentify, RegisterTune
    std::string step;                            // the step's subcommand name
    std::string group;                           // where they stand in the command's help
    // Flags the command sets itself and does not offer; a flag the command already has is
    // its own and is left out too.
    std::set<std::string> skip;
    std::map<std::string, std::string> renamed;  // step flag -> the command's (two steps' flag)
  };
  StepOptions(CLI::App* command, const Spec& spec);

  // The options given, as the step's arguments: the step's flag, then each value as typed.
  std::vector<std::string> Arguments() const;
  // The command's flags that are passed on.
  std::vector<std::string> Flags() const;

 private:
  struct Forwarded {
    const CLI::Option* option;  // the command's
    std::string step_flag;
    bool flag;  // takes no value
  };
  std::vector<Forwarded> forwarded_;
};

}  // namespace pzt::cli
