#pragma once
// A sweep: every (tuner, index, seed) run under the same budget of objective evaluations, in
// an output directory that is resumable (runs already in runs.csv are skipped) and shardable
// (--shard K/N runs a deterministic slice; MergeSweeps combines the slices).
//
// Runs execute on `jobs` threads, each run deterministic from its own seed, so the results do
// not depend on the number of jobs; tuners whose library keeps process-wide state
// (TunerInfo::concurrent_runs false: Ipopt) never overlap with one another. Further
// parallelism: threads inside a run (population tuners) and shards in separate processes.
//
// Every directory's sweep.json names its sweep (sweep_id: a hash of the settings, tuners,
// indices and seeds) and its shard, so that a merge can refuse shards of different sweeps,
// missing or repeated shards, and shards with missing or extra runs.

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pzt/sweep/records.hpp"
#include "pzt/tune/parameters.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::sweep {

// Slice K of N (1-based): the runs whose position in the canonical plan is K - 1 modulo N, so
// that every slice gets a similar mix of tuners and indices.
struct Shard {
  int index = 1;                                // K, 1 <= K <= count
  int count = 1;                                // N >= 1
  static Shard Parse(const std::string& text);  // "K/N"; errors name --shard
  void Validate() const;
  bool Owns(size_t position) const { return static_cast<int>(position % count) == index - 1; }
};

struct SweepOptions {
  std::vector<std::string> tuners = {"pso", "ga"};  // registry names, no duplicates
  std::vector<IndexKind> indices = {IndexKind::kIAE};
  int seeds = 10;   // runs per (tuner, index), >= 1
  int threads = 1;  // TuneOptions::threads of every run (results do not depend on it), >= 1
  int jobs = 1;     // runs at once (results do not depend on it), >= 1
  // Hyperparameters per tuner name ("pso" -> swarm_size=40); the rest are the tuner's
  // defaults, with its loop length sized to the budget (TunerInfo::make).
  std::map<std::string, tune::Parameters> parameters;
  Shard shard;
  SweepSettings settings;
  std::ostream* progress = nullptr;  // a line per run (stderr in the CLI); nullptr = silent
  void Validate() const;
};

// The objective of one index; called once per index of the sweep.
using ProblemFactory = std::function<std::unique_ptr<tune::Problem>(IndexKind)>;

// The whole sweep in canonical order (RunKey::operator<), and this shard's part of it.
std::vector<RunKey> Plan(const SweepOptions& options);
std::vector<RunKey> ShardPlan(const SweepOptions& options);

// TuneOptions::seed of a run: a hash of (tuner, index, seed, base seed), the same on every
// machine and independent of which other runs the sweep holds.
std::uint64_t RunSeed(const RunKey& key, std::uint64_t base_seed);

// The hyperparameters every tuner of the sweep runs with, as JSON text
// {"pso": {"iterations": "20", ...}, ...}; SweepSettings::tuner_parameters.
std::string TunerParametersJson(const SweepOptions& options);

// The sweep id: a hash (16 hex digits) of everything that decides the runs and their results:
// the settings (budget, base seed, starts, objective, hyperparameters), tuners, indices and
// seeds. Not the shard, not the jobs or threads.
std::string SweepId(const SweepOptions& options);

// Start of a local tuner's run (with random_starts): uniform in the bounds from run_seed.
std::vector<double> RandomStart(const tune::Bounds& bounds, std::uint64_t run_seed);

struct SweepOutcome {
  int ran = 0;                      // runs made now
  int skipped = 0;                  // of this shard, found already recorded
  std::vector<RunRecord> runs;      // every run recorded in the directory, canonical
  SweepSettings settings;           // as written to sweep.json (with tuner_parameters)
  std::vector<DamagedRow> damaged;  // rows of runs.csv dropped as unreadable (their runs redone)
};

// Runs this shard's missing runs into dir, rewriting dir/runs.csv atomically after each run
// (an interrupted sweep loses at most the run in progress). Rows that do not read back whole
// are dropped, listed in SweepOutcome::damaged and on the progress stream, and their runs
// made again (when they belong to this shard). Writes dir/sweep.json; a
// directory swept with other settings is an InvalidArgument.
SweepOutcome RunSweep(const std::string& dir, const SweepOptions& options,
                      const ProblemFactory& make_problem);

// The runs of shard directories as one sweep; writes out_dir/runs.csv and out_dir/sweep.json.
// *settings receives the shared settings. Refused (InvalidArgument naming the directories):
// shards of different sweeps (sweep_id) or splits, a shard given twice or missing, a shard
// lacking some of its runs or holding runs of another.
std::vector<RunRecord> MergeSweeps(const std::vector<std::string>& dirs, const std::string& out_dir,
                                   SweepSettings* settings);

// summary.csv and report.md of the runs in dir (plot_files: PNGs already in dir, for the
// report).
void WriteResults(const std::string& dir, const std::vector<RunRecord>& runs,
                  const SweepSettings& settings, const std::vector<std::string>& plot_files);

}  // namespace pzt::sweep
