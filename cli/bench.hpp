#pragma once
// Shared by cmd_bench.cpp (pzt bench, pzt bench merge) and bench_suite.cpp (pzt bench --suite).

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "pzt/core/stage_loop.hpp"
#include "pzt/sweep/records.hpp"
#include "tune_options.hpp"
#include "tune_target.hpp"

namespace pzt::cli {

struct BenchArgs {
  ObjectiveArgs objective;
  std::string observer_pole_range;  // "LO:HI" [rad/s]: tune the observer poles too
  TargetArgs target;                // --target: the sampled-data loop of a deployment law
  std::vector<std::string> tuners = {"pso", "ga", "nlopt:GN_DIRECT_L", "nlopt:LN_BOBYQA", "ipopt"};
  std::vector<std::string> indices = {"iae", "ise", "itae", "itse", "itse+ae"};
  int seeds = 10;
  int jobs = 0;                     // 0 = the core count
  std::vector<std::string> params;  // TUNER:key=value
  bool list_tuners = false;
  std::string suite;  // name or file
  bool list_suites = false;
  std::string shard = "1/1";
  bool fixed_starts = false;
  bool no_plots = false;
  std::string out_dir;
};

// The objective options of `pzt bench`, which are also those of a suite problem's args.
void AddBenchObjectiveOptions(CLI::App* command, ObjectiveArgs* objective,
                              std::string* observer_pole_range, TargetArgs* target);

// One sweep of the objective (its options parsed by `command`) over indices into out_dir,
// with summary, report and plots; the sweep's settings (tuners, seeds, jobs, shard...) come
// from a. *dimension receives the number of tuned variables.
std::vector<sweep::RunRecord> SweepObjective(const BenchArgs& a, const ObjectiveArgs& objective,
                                             const std::string& observer_pole_range,
                                             const TargetArgs& target, CLI::App* command,
                                             const std::vector<IndexKind>& indices,
                                             const sweep::BestKnown& best_known,
                                             const std::string& out_dir, size_t* dimension);

// What a winner's gains file carries beside the run: the loop it was tuned on.
struct BestGainsContext {
  LoopSpec<double> base;
  TargetArgs target;
  long budget = 0;
  std::function<ControllerOptions(const sweep::RunRecord&)> controller_of;
};
// DIR/best_INDEX.gains.json (the gains file of `pzt tune`) for the best run of every index;
// returns the file names (bench_best.cpp).
std::vector<std::string> WriteBestGains(const std::string& dir,
                                        const std::vector<sweep::RunRecord>& runs,
                                        const BestGainsContext& context);
// A warning on stderr naming the runs that report "converged" far from the best.
void WarnConvergedFarFromBest(const std::vector<sweep::RunRecord>& runs,
                              const sweep::BestKnown& best_known);

// convergence.png and ecdf.png of the runs in dir (bench_plots.cpp); returns the files
// written (none, with a warning, without gnuplot).
std::vector<std::string> WriteBenchPlots(const std::string& dir,
                                         const std::vector<sweep::RunRecord>& runs,
                                         const sweep::SweepSettings& settings);

// pzt bench --suite NAME (command: the bench command, to tell given options from defaults).
void RunSuite(const BenchArgs& a, CLI::App* command);
void ListSuites();

}  // namespace pzt::cli
