#pragma once
// The output policy of every command (output_policy.cpp, docs/usage.md#outputs).

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace pzt::cli {

// Gives --force to every command that writes a file and has no such flag yet.
void AddForceFlags(CLI::App* app);

// Checked when constructed, for a parsed command and its selected subcommands: an existing
// output file without --force, an output that is an input of the run, two outputs the same
// file, an output directory holding files without --force: InvalidArgument naming the option.
// `nested`: a step run by another command inside that command's own --out (pipeline), which
// replaces its files without --force. Unless Commit() is called, the destructor removes the
// output directories the command created and left without a file.
class OutputGuard {
 public:
  OutputGuard(CLI::App* command, bool nested);
  ~OutputGuard();
  OutputGuard(const OutputGuard&) = delete;
  OutputGuard& operator=(const OutputGuard&) = delete;
  void Commit() { committed_ = true; }

 private:
  std::vector<std::string> created_dirs_;
  bool committed_ = false;
};

}  // namespace pzt::cli
