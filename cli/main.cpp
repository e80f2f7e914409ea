// pzt: identify, simulate, tune and export piezo stages with Bouc-Wen hysteresis.
// Errors a user can act on are caught here once: message on stderr, exit code 2.

#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "pzt/core/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "pzt: Bouc-Wen models and hybrid controllers for piezoelectric stages.\n"
      "Run 'pzt COMMAND --help' for the options of a command."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "pzt 0.1.0");
  pzt::cli::RegisterSimulate(app);
  pzt::cli::RegisterReproduce(app);
  pzt::cli::RegisterIdentify(app);
  pzt::cli::RegisterTune(app);
  pzt::cli::RegisterExport(app);
  pzt::cli::RegisterPipeline(app);
  pzt::cli::RegisterBench(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    pzt::cli::RunSelected(app);
  } catch (const pzt::InvalidArgument& e) {
    std::cerr << "pzt: error: " << e.what() << "\n";
    return 2;
  } catch (const pzt::InputError& e) {
    std::cerr << "pzt: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pzt: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
