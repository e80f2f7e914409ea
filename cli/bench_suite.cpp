// pzt bench --suite NAME: every problem of a suite file (datasets/suites/NAME.json) swept into
// its own directory, then suite.md over all of them; pzt bench --list-suites.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "bench.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/io/table.hpp"
#include "pzt/sweep/suite.hpp"

namespace pzt::cli {

namespace {

namespace fs = std::filesystem;

// $PZT_DATASETS/suites, ./datasets/suites, then the source tree's (for a build tree).
std::vector<std::string> SuiteDirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("PZT_DATASETS")) dirs.push_back(std::string(env) + "/suites");
  dirs.push_back("datasets/suites");
  dirs.push_back(std::string(PZT_DATASETS_DIR) + "/suites");
  return dirs;
}

// CMA-ES and xNES, the references of black-box benchmarking, join every suite run.
std::vector<std::string> SuiteTuners(std::vector<std::string> tuners) {
  for (const char* reference : {"pagmo:cmaes", "pagmo:xnes"})
    if (std::find(tuners.begin(), tuners.end(), reference) == tuners.end())
      tuners.push_back(reference);
  return tuners;
}

}  // namespace

void ListSuites() {
  const auto files = sweep::SuiteFiles(SuiteDirs());
  if (files.empty()) std::cout << "no suites found (looked in datasets/suites)\n";
  for (const auto& file : files) {
    const sweep::Suite s = sweep::LoadSuite(file);
    std::cout << fs::path(file).stem().string() << " (suite " << s.name << " v" << s.version << ", "
              << file << "): " << s.description << "\n  default budget " << s.budget << ", seeds "
              << s.seeds << ", tuners";
    for (const auto& t : SuiteTuners(s.tuners)) std::cout << " " << t;
    std::cout << "\n";
    for (const auto& p : s.problems)
      std::cout << "  - " << p.name << " [" << IndexName(p.index) << "]"
                << (p.degenerate ? " (degenerate)" : "") << ": " << p.hard << "\n";
  }
}

void RunSuite(const BenchArgs& given, CLI::App* command) {
  if (given.out_dir.empty()) throw InvalidArgument("pzt bench --suite: --out DIR is required");
  if (command->count("--indices"))
    throw InvalidArgument("--suite: each problem has its index; drop --indices");
  const sweep::Suite suite = sweep::LoadSuite(sweep::FindSuiteFile(given.suite, SuiteDirs()));
  BenchArgs a = given;
  a.tuners = SuiteTuners(command->count("--tuners") ? given.tuners : suite.tuners);
  if (!command->count("--budget")) a.objective.budget = suite.budget;
  if (!command->count("--seeds")) a.seeds = suite.seeds;
  std::vector<std::vector<sweep::RunRecord>> runs;
  std::vector<size_t> dimensions;
  for (size_t i = 0; i < suite.problems.size(); ++i) {
    const sweep::SuiteProblem& p = suite.problems[i];
    CLI::App problem_command{"suite problem " + p.name};
    ObjectiveArgs objective;
    std::string poles;
    TargetArgs target;
    AddBenchObjectiveOptions(&problem_command, &objective, &poles, &target);
    try {
      problem_command.parse(std::vector<std::string>(p.args.rbegin(), p.args.rend()));
    } catch (const CLI::ParseError& e) {
      throw InputError(suite.file, 0, "problems[" + std::to_string(i) + "].args", e.what());
    }
    objective.budget = a.objective.budget;
    objective.seed = a.objective.seed;
    objective.threads = a.objective.threads;
    objective.quiet = a.objective.quiet;
    sweep::BestKnown known;
    if (!std::isnan(p.best_known)) known[p.index] = p.best_known;
    if (!a.objective.quiet)
      std::cerr << "pzt bench: suite " << suite.name << " problem " << i + 1 << "/"
                << suite.problems.size() << ": " << p.name << "\n";
    size_t dimension = 0;
    runs.push_back(SweepObjective(a, objective, poles, target, &problem_command, {p.index}, known,
                                  (fs::path(a.out_dir) / p.name).string(), &dimension));
    dimensions.push_back(dimension);
  }
  const std::string report = (fs::path(a.out_dir) / "suite.md").string();
  WriteFileAtomically(report,
                      sweep::SuiteReportMarkdown(suite, runs, dimensions, a.objective.budget));
  std::cout << "suite " << suite.name << " v" << suite.version << ": " << suite.problems.size()
            << " problems in " << a.out_dir << "; " << report << "\n";
}

}  // namespace pzt::cli
