#pragma once
// What the sweep tests share (sweep_test.cpp, sweep_checks_test.cpp): a small sweep of a fast
// problem, scratch directories per process, CSV helpers and one reference sweep.

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pzt/sweep/summary.hpp"
#include "pzt/sweep/sweep.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::sweep::sweep_test {

namespace fs = std::filesystem;

inline SweepOptions SmallSweep() {
  SweepOptions o;
  o.tuners = {"pso", "nlopt:LN_BOBYQA"};  // stochastic global, deterministic local
  o.indices = {IndexKind::kITAE};
  o.seeds = 2;
  o.settings.budget_evaluations = 30;
  o.settings.problem = R"({"horizon_s": 0.05})";
  return o;
}

inline std::unique_ptr<tune::Problem> MakeProblem(IndexKind index) {
  tune::PidObjectiveOptions o;
  o.index = index;
  o.scenarios[0].t_end_s = 0.05;
  return std::make_unique<tune::PidProblem>(LoopSpec<double>{}, o);
}

// Per process: ctest runs the tests of this file in parallel processes.
inline fs::path ProcessDir() {
  return fs::path(::testing::TempDir()) / ("pzt_bench_test_" + std::to_string(::getpid()));
}

class RemoveProcessDir : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(ProcessDir()); }
};
inline const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new RemoveProcessDir);

inline std::string FreshDir(const std::string& name) {
  const fs::path dir = ProcessDir() / name;
  fs::remove_all(dir);
  return dir.string();
}

inline std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.emplace_back();  // an empty last cell
  return cells;
}

// The CSV with the named column blanked: wall times are the only figures allowed to differ.
inline std::string Without(const std::string& csv, const std::string& column) {
  std::string out;
  int at = -1;
  for (const std::string& line : Lines(csv)) {
    std::vector<std::string> cells = Cells(line);
    if (at < 0)
      at = static_cast<int>(std::find(cells.begin(), cells.end(), column) - cells.begin());
    if (at < static_cast<int>(cells.size())) cells[at].clear();
    for (const auto& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

inline SweepOutcome Sweep(const std::string& dir, const SweepOptions& o = SmallSweep()) {
  SweepOutcome outcome = RunSweep(dir, o, MakeProblem);
  WriteResults(dir, outcome.runs, o.settings, {});
  return outcome;
}

// One full sweep, made once and compared against by the tests.
inline const std::string& Reference() {
  static const std::string dir = [] {
    const std::string d = FreshDir("reference");
    Sweep(d);
    return d;
  }();
  return dir;
}

}  // namespace pzt::sweep::sweep_test
