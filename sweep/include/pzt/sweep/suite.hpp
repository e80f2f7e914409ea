#pragma once
// A suite: a fixed, versioned set of tuning problems a controls engineer recognises, one JSON
// file per suite in datasets/suites/ (format in docs/benchmarks.md). Each problem is the
// objective options of `pzt bench` (plant, amplifier, scenarios, constraints, bounds), one
// index, the best cost known for it (so that targets do not depend on the runs of one sweep)
// and a sentence on what makes it hard. `pzt bench --suite NAME` sweeps every problem into
// its own directory and writes a suite report over all of them.

#include <limits>
#include <string>
#include <vector>

#include "pzt/sweep/records.hpp"

namespace pzt::sweep {

struct SuiteProblem {
  std::string name;  // [a-z0-9-]+, the problem's directory
  std::string hard;  // what makes it hard (or degenerate), for the report
  bool degenerate = false;
  // `pzt bench` objective options, e.g. {"--u-limit", "0:150"}; relative file names after
  // --plant / --model are relative to the suite file.
  std::vector<std::string> args;
  IndexKind index = IndexKind::kIAE;
  double best_known = std::numeric_limits<double>::quiet_NaN();  // NaN: none recorded
  std::string best_known_by;         // how it was found ("pagmo:cmaes, budget 3000, 5 seeds")
  std::vector<double> best_known_x;  // the point, when recorded
};

struct Suite {
  std::string name;
  int version = 1;
  std::string description;
  std::vector<std::string> tuners;  // the suite's default tuners
  long budget = 400;                // default evaluations per run
  int seeds = 5;                    // default runs per (tuner, problem)
  std::vector<SuiteProblem> problems;
  std::string file;  // where it was read from
};

// Reads and validates a suite file; errors are InputError naming the file and the field.
Suite LoadSuite(const std::string& path);

// A suite by name (NAME.json in one of dirs) or by path; InvalidArgument listing the suites
// found when there is none.
std::string FindSuiteFile(const std::string& name_or_path, const std::vector<std::string>& dirs);
// Every NAME.json in dirs, sorted, the first directory winning on equal names.
std::vector<std::string> SuiteFiles(const std::vector<std::string>& dirs);

// suite.md: the suite's problems and, per problem and tuner, the summary of its runs.
// runs[i] are the runs of suite.problems[i]; dimensions[i] its number of tuned variables.
std::string SuiteReportMarkdown(const Suite& suite, const std::vector<std::vector<RunRecord>>& runs,
                                const std::vector<size_t>& dimensions, long budget);

}  // namespace pzt::sweep
