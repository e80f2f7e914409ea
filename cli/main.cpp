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
#include "pzt/core/parse.hpp"

namespace {

// CLI11 reads "nan", "inf" and 1e400 (as inf) into a double option; no pzt option means them.
void RequireFiniteNumbers(CLI::App* app) {
  const CLI::Validator finite(
      [](std::string& text) {
        double v = 0.0;
        return pzt::ParseDouble(text, &v);
      },
      "", "finite");
  for (CLI::Option* option : app->get_options())
    if (option->get_type_name().rfind("FLOAT", 0) == 0) option->check(finite);
  for (CLI::App* sub : app->get_subcommands({})) RequireFiniteNumbers(sub);
}

}  // namespace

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
  RequireFiniteNumbers(&app);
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
