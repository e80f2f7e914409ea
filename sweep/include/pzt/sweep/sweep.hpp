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

#include "pzt/sweep/plan.hpp"
#include "pzt/sweep/records.hpp"
#include "pzt/tune/parameters.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::sweep {

// The objective of one index; called once per index of the sweep.
using ProblemFactory = std::function<std::unique_ptr<tune::Problem>(IndexKind)>;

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
