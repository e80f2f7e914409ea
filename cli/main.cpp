// pzt: identify, simulate, tune and export piezo stages with Bouc-Wen hysteresis.
// Errors a user can act on are caught here once: message on stderr, exit code 2.
// Exit codes: 0 success; 2 a user error (bad option, bad or unreadable input, an output that
// exists or cannot be written); 3 the result is unusable (the simulation or the tuned loop
// diverges); 1 an internal error, which is a bug to report.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "pzt/core/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "pzt: Bouc-Wen models and hybrid controllers for piezoelectric stages.\n"
      "Run 'pzt COMMAND --help' for the options of a command."};
  app.set_version_flag("--version", "pzt 0.1.0");
  pzt::cli::RegisterCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // The same form as every other user error: the option named, exit code 2.
    std::cerr << "pzt: error: " << e.what() << "\nRun 'pzt --help' or 'pzt COMMAND --help'.\n";
    return 2;
  }
  try {
    pzt::cli::RunSelected(app);
  } catch (const pzt::InvalidArgument& e) {
    std::cerr << "pzt: error: " << e.what() << "\n";
    return 2;
  } catch (const pzt::InputError& e) {
    std::cerr << "pzt: error: " << e.what() << "\n";
    return 2;
  } catch (const pzt::cli::UnusableResult& e) {
    std::cerr << "pzt: error: " << e.what() << "\n";
    return 3;
  } catch (const std::filesystem::filesystem_error& e) {
    // Creating or reading a directory the user named: a permission, a file in the way.
    std::cerr << "pzt: error: " << e.code().message() << ": " << e.path1().string() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pzt: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
